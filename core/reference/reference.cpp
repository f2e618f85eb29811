#include "core/reference/reference.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/geometry/cell_map.h"
#include "core/geometry/geometry.h"
#include "core/method.h"

namespace pbvr::core {

namespace {

using glm::dvec3;

// Cells are grown by this fraction of their size for the inside tests, so that no ray slips
// between neighbours through round-off; the interval sweep integrates the overlap once.
constexpr double kCellGrowth = 1e-9;

// Dormand-Prince 5(4) (Dormand & Prince 1980): nodes, coefficients, 5th-order weights and the
// difference to the embedded 4th-order weights.
constexpr double kC[7] = {0.0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1.0, 1.0};
constexpr double kA[7][6] = {{},
                             {1.0 / 5},
                             {3.0 / 40, 9.0 / 40},
                             {44.0 / 45, -56.0 / 15, 32.0 / 9},
                             {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729},
                             {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656},
                             {35.0 / 384, 0.0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84}};
constexpr double kE[7] = {71.0 / 57600, 0.0, -71.0 / 16695, 71.0 / 1920, -17253.0 / 339200, 22.0 / 525, -1.0 / 40};

struct State {
  dvec3 radiance{0.0};
  double tau = 0.0;
  double depth = 0.0;  // integral of z sigma e^-tau

  State operator+(const State& o) const { return {radiance + o.radiance, tau + o.tau, depth + o.depth}; }
  State operator*(double h) const { return {radiance * h, tau * h, depth * h}; }
};

struct Interval {
  double t0, t1;
  std::int32_t cell;
};

// Ray hits with the bilinear patch q0 q1 q2 q3 (parameters u, v in [0, 1], grown by `grow`):
// the patch point must lie on two planes that contain the ray, which gives a quadratic in u.
template <class Out>
void bilinear_hits(const Ray& ray, const dvec3& q0, const dvec3& q1, const dvec3& q2, const dvec3& q3, double grow, Out&& out) {
  const dvec3 d = ray.direction;
  const dvec3 helper = std::abs(d.x) < 0.6 ? dvec3(1, 0, 0) : (std::abs(d.y) < 0.6 ? dvec3(0, 1, 0) : dvec3(0, 0, 1));
  const dvec3 e1 = glm::normalize(glm::cross(d, helper)), e2 = glm::cross(d, e1);
  // P(u, v) = q0 + u (q1 - q0) + v (q3 - q0) + u v (q0 - q1 + q2 - q3); f_k = e_k . (P - o)
  const dvec3 pa = q0 - ray.origin, pb = q1 - q0, pc = q3 - q0, pd = q0 - q1 + q2 - q3;
  const double a1 = glm::dot(e1, pa), b1 = glm::dot(e1, pb), c1 = glm::dot(e1, pc), d1 = glm::dot(e1, pd);
  const double a2 = glm::dot(e2, pa), b2 = glm::dot(e2, pb), c2 = glm::dot(e2, pc), d2 = glm::dot(e2, pd);
  // (a2 + b2 u)(c1 + d1 u) - (c2 + d2 u)(a1 + b1 u) = 0
  const double qa = b2 * d1 - d2 * b1, qb = a2 * d1 + b2 * c1 - c2 * b1 - d2 * a1, qc = a2 * c1 - c2 * a1;
  double roots[2];
  int n = 0;
  const double scale = std::max({std::abs(qa), std::abs(qb), std::abs(qc)});
  if (!(scale > 0.0)) return;
  if (std::abs(qa) <= 1e-12 * scale) {
    if (std::abs(qb) > 0.0) roots[n++] = -qc / qb;
  } else {
    const double disc = qb * qb - 4 * qa * qc;
    if (disc < -1e-12 * qb * qb) return;
    const double sq = std::sqrt(std::max(disc, 0.0));
    const double q = -0.5 * (qb + std::copysign(sq, qb));
    roots[n++] = q / qa;
    if (q != 0.0) roots[n++] = qc / q;
  }
  for (int k = 0; k < n; ++k) {
    const double u = roots[k];
    if (!(u >= -grow && u <= 1 + grow)) continue;
    const double den1 = c1 + d1 * u, den2 = c2 + d2 * u;
    const double v = std::abs(den1) >= std::abs(den2) ? -(a1 + b1 * u) / den1 : -(a2 + b2 * u) / den2;
    if (!(v >= -grow && v <= 1 + grow)) continue;
    const dvec3 p = q0 + u * pb + v * pc + u * v * pd;
    out(glm::dot(p - ray.origin, d));
  }
}

}  // namespace

Result<ReferenceScene> ReferenceScene::build(const MeshView& mesh, const ScalarField& scalar) {
  const std::int64_t expected = scalar.association == Association::node ? mesh.node_count : mesh.cell_count;
  if (static_cast<std::int64_t>(scalar.values.size()) != expected) {
    return error(Code::invalid_argument, cat("scalar has ", scalar.values.size(), " values, the mesh has ", expected, " ",
                                             association_name(scalar.association), "s"));
  }
  ReferenceScene scene;
  std::vector<Box> boxes;
  std::array<std::int64_t, kMaxCellNodes> ids{};
  std::array<dvec3, kMaxCellNodes> p{};
  for (std::int64_t e = 0; e < mesh.cell_count; ++e) {
    const CellType type = mesh.cell_type(e);
    const int n = mesh.cell_nodes(e, ids);
    if (dimension(type) != 3) continue;
    for (int k = 0; k < n; ++k) p[k] = mesh.point(ids[k]);
    const std::span<const dvec3> pts(p.data(), n);
    const double size = max_edge_length(type, pts);
    bool finite = true;
    if (scalar.association == Association::node) {
      for (int k = 0; k < n; ++k) finite = finite && std::isfinite(scalar.values[ids[k]]);
    } else {
      finite = std::isfinite(scalar.values[e]);
    }
    if (!finite || zero_measure(type, signed_volume(type, pts), pts)) continue;
    scene.types_.push_back(type);
    scene.start_.push_back(static_cast<std::int64_t>(scene.points_.size()));
    scene.sizes_.push_back(size);
    Box box{p[0], p[0]};
    for (int k = 0; k < n; ++k) {
      scene.points_.push_back(p[k]);
      scene.bounds_.extend(p[k]);
      box.lo = glm::min(box.lo, p[k]);
      box.hi = glm::max(box.hi, p[k]);
      if (scalar.association == Association::node) scene.values_.push_back(scalar.values[ids[k]]);
    }
    if (scalar.association == Association::cell) scene.cell_values_.push_back(scalar.values[e]);
    const double grow = kCellGrowth * size;
    boxes.push_back({box.lo - grow, box.hi + grow});
    if (type != CellType::tetra) {
      scene.tet_index_.push_back(-1);
      continue;
    }
    scene.tet_index_.push_back(static_cast<std::int64_t>(scene.planes_.size() / 4));
    for (const Face& f : cell_faces(type)) {
      const dvec3 a = p[f.nodes[0]];
      dvec3 normal = glm::normalize(glm::cross(p[f.nodes[1]] - a, p[f.nodes[2]] - a));
      // Orient away from the opposite vertex (0+1+2+3 - the face's three), so inverted cells
      // clip correctly too.
      const dvec3 opposite = p[6 - f.nodes[0] - f.nodes[1] - f.nodes[2]];
      if (glm::dot(normal, opposite - a) > 0) normal = -normal;
      scene.planes_.push_back({normal, glm::dot(normal, a)});
    }
    if (scalar.association == Association::node) {
      const glm::dmat3 edges(p[1] - p[0], p[2] - p[0], p[3] - p[0]);
      const dvec3 ds(scalar.values[ids[1]] - scalar.values[ids[0]], scalar.values[ids[2]] - scalar.values[ids[0]],
                     scalar.values[ids[3]] - scalar.values[ids[0]]);
      scene.gradient_.push_back(glm::inverse(glm::transpose(edges)) * ds);
    }
  }
  scene.bvh_ = Bvh(boxes);
  return scene;
}

// The integration of one ray through a scene (per-thread scratch lives here).
class ReferenceRay {
 public:
  ReferenceRay(const ReferenceScene& scene, const TransferFunction& tf, const std::vector<double>& breakpoints,
               const Camera& camera, const ReferenceOptions& options)
      : scene_(scene), tf_(tf), breakpoints_(breakpoints), camera_(camera), options_(options),
        diagonal_(std::max(scene.bounds().diagonal(), 1e-300)) {}

  struct Result {
    dvec3 radiance{0.0};
    double transmittance = 1.0;
    double depth_moment = 0.0;
  };

  Result integrate(const Ray& ray) {
    ray_ = ray;
    z_origin_ = camera_.view_depth(ray.origin);
    z_slope_ = glm::dot(ray.direction, camera_.forward());
    intervals_.clear();
    scene_.bvh_.intersect(ray, 0.0, std::numeric_limits<double>::infinity(), [&](std::int32_t cell) { cell_intervals(cell); });
    std::sort(intervals_.begin(), intervals_.end(), [](const Interval& a, const Interval& b) {
      return a.t0 < b.t0 || (a.t0 == b.t0 && a.cell < b.cell);
    });
    state_ = State{};
    double covered = 0.0;
    for (const Interval& iv : intervals_) {
      const double a = std::max(iv.t0, covered);
      if (!(a < iv.t1)) continue;
      integrate_cell(iv.cell, a, iv.t1);
      covered = iv.t1;
      if (std::exp(-state_.tau) < cutoff()) break;
    }
    return {state_.radiance, std::exp(-state_.tau), state_.depth};
  }

  std::int64_t pieces = 0;
  std::int64_t steps = 0;

 private:
  double cutoff() const { return 0.01 * options_.tolerance; }

  void cell_intervals(std::int32_t cell) {
    const std::int64_t tet = scene_.tet_index_[cell];
    const double grow = kCellGrowth * scene_.sizes_[cell];
    if (tet >= 0) {
      double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 4; ++k) {
        const auto& plane = scene_.planes_[4 * tet + k];
        const double nd = glm::dot(plane.normal, ray_.direction);
        const double outside = glm::dot(plane.normal, ray_.origin) - plane.offset - grow;
        if (nd == 0.0) {
          if (outside > 0.0) return;
          continue;
        }
        const double t = -outside / nd;
        if (nd < 0.0) t0 = std::max(t0, t);
        else t1 = std::min(t1, t);
      }
      if (t0 < t1) intervals_.push_back({t0, t1, cell});
      return;
    }
    const CellType type = scene_.types_[cell];
    const std::span<const dvec3> p(scene_.points_.data() + scene_.start_[cell], nodes_per_cell(type));
    Box box{p[0], p[0]};
    for (const dvec3& q : p) {
      box.lo = glm::min(box.lo, q);
      box.hi = glm::max(box.hi, q);
    }
    // The ray's range inside the grown bounding box, then every face crossing inside it.
    double ta = 0.0, tb = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      const double inv = 1.0 / ray_.direction[a];
      double lo = (box.lo[a] - grow - ray_.origin[a]) * inv, hi = (box.hi[a] + grow - ray_.origin[a]) * inv;
      if (lo > hi) std::swap(lo, hi);
      if (lo > ta) ta = lo;
      if (hi < tb) tb = hi;
    }
    if (!(ta < tb)) return;
    crossings_.assign({ta, tb});
    auto add = [&](double t) {
      if (t > ta && t < tb) crossings_.push_back(t);
    };
    const double param_grow = 1e-9;
    for (const Face& f : cell_faces(type)) {
      const dvec3 a = p[f.nodes[0]], b = p[f.nodes[1]], c = p[f.nodes[2]];
      if (f.count == 4) {
        bilinear_hits(ray_, a, b, c, p[f.nodes[3]], param_grow, add);
        continue;
      }
      const dvec3 normal = glm::cross(b - a, c - a);
      const double den = glm::dot(normal, ray_.direction);
      if (den == 0.0) continue;
      const double t = glm::dot(normal, a - ray_.origin) / den;
      const dvec3 x = ray_.origin + t * ray_.direction;
      const double area2 = glm::dot(normal, normal);
      const double u = glm::dot(glm::cross(c - b, x - b), normal) / area2, v = glm::dot(glm::cross(a - c, x - c), normal) / area2;
      if (u >= -param_grow && v >= -param_grow && u + v <= 1 + param_grow) add(t);
    }
    std::sort(crossings_.begin(), crossings_.end());
    for (std::size_t k = 0; k + 1 < crossings_.size(); ++k) {
      const double t0 = crossings_[k], t1 = crossings_[k + 1];
      if (!(t1 > t0)) continue;
      dvec3 pc = parametric_center(type);
      const dvec3 mid = ray_.origin + 0.5 * (t0 + t1) * ray_.direction;
      if (!world_to_parametric(type, p, mid, pc) || parametric_outside(type, pc) > param_grow) continue;
      if (!intervals_.empty() && intervals_.back().cell == cell && intervals_.back().t1 == t0) intervals_.back().t1 = t1;
      else intervals_.push_back({t0, t1, cell});
    }
  }

  // Derivative of the state at parameter t for scalar value s.
  State derivative(double t, double s, const State& y) const {
    const double sigma = method::f64::sigma_from_alpha(tf_.alpha(s), options_.dt);
    if (!(sigma > 0.0)) return {};
    const double weight = sigma * std::exp(-y.tau);
    return {tf_.color(s) * weight, sigma, (z_origin_ + t * z_slope_) * weight};
  }

  template <class ScalarAt>
  void integrate_piece(double a, double b, ScalarAt&& scalar_at) {
    if (std::exp(-state_.tau) < cutoff()) return;
    ++pieces;
    const double min_step = 1e-12 * diagonal_;
    double h = b - a, t = a;
    State k[7];
    k[0] = derivative(t, scalar_at(t), state_);
    while (t < b) {
      h = std::min(h, b - t);
      for (int stage = 1; stage < 7; ++stage) {
        State y = state_;
        for (int j = 0; j < stage; ++j) {
          if (kA[stage][j] != 0.0) y = y + k[j] * (h * kA[stage][j]);
        }
        const double ts = t + kC[stage] * h;
        k[stage] = derivative(ts, scalar_at(ts), y);
      }
      State err{};
      for (int j = 0; j < 7; ++j) err = err + k[j] * (h * kE[j]);
      const double transmittance = std::exp(-state_.tau);
      const double z_scale = diagonal_ + std::abs(z_origin_ + t * z_slope_);
      const double norm = std::max({std::abs(err.radiance.x), std::abs(err.radiance.y), std::abs(err.radiance.z),
                                    std::abs(err.tau) * transmittance, std::abs(err.depth) / z_scale});
      const double allowed = options_.tolerance * h / diagonal_;
      if (norm <= allowed || h <= min_step) {
        State next = state_;
        for (int j = 0; j < 6; ++j) {
          if (kA[6][j] != 0.0) next = next + k[j] * (h * kA[6][j]);
        }
        state_ = next;
        t += h;
        k[0] = k[6];  // first same as last
        ++steps;
        if (std::exp(-state_.tau) < cutoff()) return;
      }
      // Error per unit step scales as h^4.
      const double factor = norm > 0.0 ? 0.9 * std::pow(allowed / norm, 0.25) : 5.0;
      h *= std::clamp(factor, 0.2, 5.0);
      h = std::max(h, min_step);
    }
  }

  void integrate_cell(std::int32_t cell, double a, double b) {
    const std::int64_t tet = scene_.tet_index_[cell];
    if (!scene_.cell_values_.empty()) {
      const double s = scene_.cell_values_[cell];
      integrate_piece(a, b, [s](double) { return s; });
      return;
    }
    const std::int64_t start = scene_.start_[cell];
    if (tet >= 0) {
      // Linear along the ray: split where it crosses a TF control point.
      const dvec3& g = scene_.gradient_[tet];
      const double s0 = scene_.values_[start] + glm::dot(g, ray_.origin - scene_.points_[start]);
      const double slope = glm::dot(g, ray_.direction);
      auto scalar_at = [s0, slope](double t) { return s0 + slope * t; };
      splits_.clear();
      if (slope != 0.0) {
        const double sa = scalar_at(a), sb = scalar_at(b);
        const double lo = std::min(sa, sb), hi = std::max(sa, sb);
        auto first = std::upper_bound(breakpoints_.begin(), breakpoints_.end(), lo);
        auto last = std::lower_bound(breakpoints_.begin(), breakpoints_.end(), hi);
        for (auto it = first; it < last; ++it) splits_.push_back((*it - s0) / slope);
        if (slope < 0) std::reverse(splits_.begin(), splits_.end());
      }
      integrate_between_splits(a, b, scalar_at);
      return;
    }
    const CellType type = scene_.types_[cell];
    const std::span<const dvec3> p(scene_.points_.data() + start, nodes_per_cell(type));
    const std::span<const double> values(scene_.values_.data() + start, nodes_per_cell(type));
    dvec3 pc = parametric_center(type);
    const auto scalar_at = [&](double t) {
      world_to_parametric(type, p, ray_.origin + t * ray_.direction, pc);
      return interpolate(type, pc, values);
    };
    // S is not linear along the ray here. An adaptive step that straddles a narrow TF feature
    // sees none of it in any stage (the error estimate is then 0) and steps over it, so the piece
    // is split, as in tetrahedra, where S crosses a TF control point: S sampled at
    // kCrossingSamples + 1 points, each control point between two neighbours' values located by
    // bisection. A feature that enters and leaves between two samples (narrower than 1 /
    // kCrossingSamples of the piece in S's extent) can still be missed.
    constexpr int kCrossingSamples = 16;
    splits_.clear();
    double t0 = a, s0 = scalar_at(a);
    for (int k = 1; k <= kCrossingSamples; ++k) {
      const double t1 = a + (b - a) * k / kCrossingSamples;
      const double s1 = scalar_at(t1);
      const double lo = std::min(s0, s1), hi = std::max(s0, s1);
      for (auto it = std::upper_bound(breakpoints_.begin(), breakpoints_.end(), lo);
           it != breakpoints_.end() && *it < hi; ++it) {
        double l = t0, r = t1;
        const bool rising = s1 > s0;
        for (int i = 0; i < 60 && r - l > 1e-13 * diagonal_; ++i) {
          const double m = 0.5 * (l + r);
          ((scalar_at(m) < *it) == rising ? l : r) = m;
        }
        splits_.push_back(0.5 * (l + r));
      }
      t0 = t1;
      s0 = s1;
    }
    std::sort(splits_.begin(), splits_.end());
    integrate_between_splits(a, b, scalar_at);
  }

  // [a, b] integrated piece by piece between the ascending split points of splits_ inside it.
  template <typename ScalarAt>
  void integrate_between_splits(double a, double b, ScalarAt&& scalar_at) {
    double from = a;
    for (double t : splits_) {
      if (t > from && t < b) {
        integrate_piece(from, t, scalar_at);
        from = t;
      }
    }
    integrate_piece(from, b, scalar_at);
  }

  const ReferenceScene& scene_;
  const TransferFunction& tf_;
  const std::vector<double>& breakpoints_;
  const Camera& camera_;
  const ReferenceOptions& options_;
  const double diagonal_;
  Ray ray_;
  double z_origin_ = 0.0, z_slope_ = 0.0;
  State state_;
  std::vector<Interval> intervals_;
  std::vector<double> crossings_;
  std::vector<double> splits_;
};

namespace {

// One pixel of the reference: its L x L rays averaged; RGBA and the expected depth of the first hit.
struct ReferencePixel {
  glm::dvec4 rgba{0.0};
  float depth = std::numeric_limits<float>::infinity();
};

ReferencePixel integrate_pixel(ReferenceRay& integrator, const Camera& camera, const ReferenceOptions& options, int i, int j) {
  const int level = options.subpixel_level;
  const double samples = static_cast<double>(level) * level;
  dvec3 rgb(0.0);
  double coverage = 0.0, depth = 0.0;
  for (int sj = 0; sj < level; ++sj) {
    for (int si = 0; si < level; ++si) {
      const Ray ray = camera.ray(Camera::sample_position(i, si, level), Camera::sample_position(j, sj, level));
      const auto r = integrator.integrate(ray);
      rgb += r.radiance + options.background * r.transmittance;
      coverage += 1.0 - r.transmittance;
      depth += r.depth_moment;
    }
  }
  ReferencePixel p;
  p.rgba = glm::dvec4(rgb / samples, coverage / samples);
  if (coverage > 1e-12) p.depth = static_cast<float>(depth / coverage);
  return p;
}

}  // namespace

Status ReferenceScene::check(const Camera& camera, const ReferenceOptions& options) {
  PBVR_TRY(camera.validate());
  if (!(options.dt > 0.0) || !std::isfinite(options.dt)) return error(Code::invalid_argument, cat("dt must be positive, got ", options.dt));
  if (options.subpixel_level < 1 || options.subpixel_level > 16) {
    return error(Code::invalid_argument, cat("subpixel level must be in [1, 16], got ", options.subpixel_level));
  }
  if (!(options.tolerance > 0.0)) return error(Code::invalid_argument, cat("tolerance must be positive, got ", options.tolerance));
  return Status::success();
}

Result<Image> ReferenceScene::render(const TransferFunction& tf, const Camera& camera, const ReferenceOptions& options,
                                     ReferenceStats* stats) const {
  PBVR_TRY(check(camera, options));
  const auto started = std::chrono::steady_clock::now();
  const std::vector<double> breakpoints = tf.breakpoints();
  Image image = Image::make(camera.width, camera.height, true);
  std::atomic<std::int64_t> pieces{0}, steps{0};
  tbb::parallel_for(tbb::blocked_range<int>(0, camera.height), [&](const tbb::blocked_range<int>& rows) {
    ReferenceRay integrator(*this, tf, breakpoints, camera, options);
    for (int j = rows.begin(); j != rows.end(); ++j) {
      for (int i = 0; i < camera.width; ++i) {
        const ReferencePixel p = integrate_pixel(integrator, camera, options, i, j);
        image.set_pixel(i, j, glm::vec4(p.rgba));
        image.depth[image.index(i, j)] = p.depth;
      }
    }
    pieces += integrator.pieces;
    steps += integrator.steps;
  });
  if (stats != nullptr) {
    stats->rays = static_cast<std::int64_t>(camera.width) * camera.height * options.subpixel_level * options.subpixel_level;
    stats->cell_intervals = pieces;
    stats->steps = steps;
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  }
  return image;
}

Result<std::vector<glm::vec4>> ReferenceScene::render_pixels(const TransferFunction& tf, const Camera& camera,
                                                             const ReferenceOptions& options,
                                                             std::span<const std::int64_t> pixels) const {
  PBVR_TRY(check(camera, options));
  const std::int64_t count = static_cast<std::int64_t>(camera.width) * camera.height;
  for (const std::int64_t p : pixels) {
    if (p < 0 || p >= count) return error(Code::invalid_argument, cat("pixel ", p, " is outside the ", camera.width, "x", camera.height, " image"));
  }
  const std::vector<double> breakpoints = tf.breakpoints();
  std::vector<glm::vec4> out(pixels.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pixels.size()), [&](const tbb::blocked_range<std::size_t>& range) {
    ReferenceRay integrator(*this, tf, breakpoints, camera, options);
    for (std::size_t k = range.begin(); k != range.end(); ++k) {
      const int i = static_cast<int>(pixels[k] % camera.width);
      const int j = static_cast<int>(pixels[k] / camera.width);
      out[k] = glm::vec4(integrate_pixel(integrator, camera, options, i, j).rgba);
    }
  });
  return out;
}

}  // namespace pbvr::core
