#include "examples/bench/stability_scenes.h"

#include <cmath>
#include <limits>
#include <utility>

#include <glm/geometric.hpp>

#include "core/geometry/geometry.h"
#include "core/mesh/generate.h"
#include "examples/bench/bench_util.h"

namespace pbvr::bench {
namespace {

StabilityScene blob_box(int n, core::BoxCells cells, int pixels) {
  StabilityScene s;
  s.mesh = core::box_mesh({n, n, n}, glm::dvec3(0.0), glm::dvec3(1.0), cells);
  finish_scene(s, stability_blob, pixels);
  return s;
}

// Cell volumes over six orders of magnitude: spacing graded by 100 along each axis.
StabilityScene graded(int pixels) {
  StabilityScene s;
  s.mesh = core::box_mesh({12, 12, 12}, glm::dvec3(0.0), glm::dvec3(1.0), core::BoxCells::tetrahedra);
  double* p = s.mesh.points.data_as<double>();
  auto grade = [](double x) { return (std::pow(100.0, x) - 1.0) / 99.0; };  // spacing 1/99 .. 100/99 (x12)
  for (std::int64_t i = 0; i < 3 * s.mesh.node_count(); ++i) p[i] = grade(p[i]);
  finish_scene(s, stability_blob, pixels);
  return s;
}

// Zero-volume cells (four nodes of one face) and slivers (a node 1e-9 above a face) added to the
// blob's box.
StabilityScene slivers(int pixels) {
  StabilityScene s;
  s.mesh = core::box_mesh({10, 10, 10}, glm::dvec3(0.0), glm::dvec3(1.0), core::BoxCells::tetrahedra);
  const std::int64_t n = 11;
  auto id = [n](std::int64_t i, std::int64_t j, std::int64_t k) { return i + n * (j + n * k); };
  const double* p = s.mesh.points.data_as<double>();
  for (std::int64_t i = 1; i + 1 < n; i += 2) {
    for (std::int64_t j = 1; j + 1 < n; j += 2) {
      const std::int64_t flat[] = {id(i, j, 5), id(i + 1, j, 5), id(i, j + 1, 5), id(i + 1, j + 1, 5)};
      s.mesh.add_cell(core::CellType::tetra, flat);
    }
  }
  std::vector<double> points(p, p + 3 * s.mesh.node_count());
  for (std::int64_t i = 1; i + 1 < n; i += 3) {
    const std::int64_t a = id(i, i, 3), b = id(i + 1, i, 3), d = id(i, i + 1, 3);
    points.insert(points.end(), {(static_cast<double>(i) + 0.3) / 10.0, (static_cast<double>(i) + 0.3) / 10.0, 0.3 + 1e-9});
    const std::int64_t apex = static_cast<std::int64_t>(points.size() / 3) - 1;
    const std::int64_t sliver[] = {a, b, d, apex};
    s.mesh.add_cell(core::CellType::tetra, sliver);
  }
  s.mesh.points = core::DataArray::from(points, 3);
  finish_scene(s, stability_blob, pixels);
  return s;
}

// One cell of the unit cube, T = x.
StabilityScene one_cell(core::BoxCells kind, int pixels) {
  StabilityScene s;
  s.mesh = core::box_mesh({1, 1, 1}, glm::dvec3(0.0), glm::dvec3(1.0), kind);
  if (kind == core::BoxCells::tetrahedra) {
    s.mesh.cell_types.resize(1);
    s.mesh.offsets.resize(2);
    s.mesh.connectivity.resize(4);
  }
  finish_scene(s, [](glm::dvec3 q) { return q.x; }, pixels);
  return s;
}

using Builder = StabilityScene (*)(int pixels);

StabilityScene blob10(int pixels) { return blob_box(10, core::BoxCells::tetrahedra, pixels); }

// Each scene and how it is made; the tests say why each is hard.
const std::vector<std::pair<std::string, Builder>>& builders() {
  static const std::vector<std::pair<std::string, Builder>> list = {
      {"smooth_blob", blob10},
      {"opacity_near_one",
       [](int px) {
         StabilityScene s = blob10(px);
         for (auto& o : s.tf.opacity) o.alpha = 0.9999;
         return s;
       }},
      {"opaque_tf",
       [](int px) {
         StabilityScene s = blob10(px);
         s.tf = opaque_tf(s.tf);
         return s;
       }},
      {"narrow_peaks",
       [](int px) {
         StabilityScene s = blob10(px);
         s.tf = peaks_tf(s.tf);
         return s;
       }},
      {"tf_256_points",
       [](int px) {
         StabilityScene s = blob10(px);
         s.tf = oscillating_tf();
         return s;
       }},
      {"dt_much_smaller",
       [](int px) {
         StabilityScene s = blob10(px);
         s.dt /= 20.0;
         return s;
       }},
      {"opacity_zero",
       [](int px) {
         StabilityScene s = blob_box(6, core::BoxCells::tetrahedra, px);
         for (auto& o : s.tf.opacity) o.alpha = 0.0;
         return s;
       }},
      {"graded_mesh", graded},
      {"slivers", slivers},
      {"non_finite_scalars",
       [](int px) {
         // NaN and Inf at a tenth of the nodes.
         StabilityScene s = blob10(px);
         double* v = s.mesh.fields[0].data.data_as<double>();
         for (std::int64_t i = 0; i < s.mesh.node_count(); i += 10) {
           v[i] = i % 20 == 0 ? std::numeric_limits<double>::quiet_NaN() : std::numeric_limits<double>::infinity();
         }
         return s;
       }},
      {"camera_inside",
       [](int px) {
         // The eye at the blob's centre, looking along +z with a 60 degree view.
         StabilityScene s = blob10(px);
         s.camera.eye = {0.5, 0.45, 0.5};
         s.camera.target = {0.5, 0.45, 1.0};
         s.camera.up = {0.0, 1.0, 0.0};
         s.camera.fovy_degrees = 60.0;
         return s;
       }},
      {"zoom_in",
       [](int px) {
         // Zoomed in 1000 times: a pixel is 1e-3 of a cell.
         StabilityScene s = blob10(px);
         s.camera.fovy_degrees /= 1000.0;
         return s;
       }},
      {"zoom_out",
       [](int px) {
         // The blob covers a few pixels.
         StabilityScene s = blob10(px);
         s.camera.eye = s.camera.target + (s.camera.eye - s.camera.target) * 30.0;
         return s;
       }},
      {"one_hexahedron", [](int px) { return one_cell(core::BoxCells::hexahedra, px); }},
      {"one_tetrahedron", [](int px) { return one_cell(core::BoxCells::tetrahedra, px); }},
  };
  return list;
}

}  // namespace

double stability_blob(glm::dvec3 p) {
  const glm::dvec3 d = p - glm::dvec3(0.5, 0.45, 0.5);
  return std::exp(-glm::dot(d, d) / 0.08);
}

void finish_scene(StabilityScene& scene, const std::function<double(glm::dvec3)>& f, int pixels) {
  std::vector<double> t(static_cast<std::size_t>(scene.mesh.node_count()));
  const core::MeshView v = scene.mesh.view();
  for (std::int64_t i = 0; i < scene.mesh.node_count(); ++i) t[i] = f(v.point(i));
  scene.mesh.fields.push_back({"T", core::Association::node, core::DataArray::from(t)});
  if (scene.mesh.cell_count() > 0) {
    scene.camera = core::default_camera(core::bounds(scene.mesh.view()), pixels, pixels);
    scene.dt = core::mean_edge_length(scene.mesh.view());
  } else {
    scene.camera.width = scene.camera.height = pixels;
    scene.dt = 0.1;
  }
}

const std::vector<std::string>& stability_scene_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& [name, build] : builders()) n.push_back(name);
    return n;
  }();
  return names;
}

core::Result<StabilityScene> stability_scene(std::string_view name, int pixels) {
  for (const auto& [known, build] : builders()) {
    if (known == name) return build(pixels);
  }
  std::string list;
  for (const std::string& n : stability_scene_names()) list += (list.empty() ? "" : ", ") + n;
  return core::error(core::Code::invalid_argument, core::cat("no stability scene '", name, "' (there are: ", list, ")"));
}

}  // namespace pbvr::bench
