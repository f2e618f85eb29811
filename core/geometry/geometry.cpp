#include "core/geometry/geometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

namespace pbvr::core {

namespace {

using glm::dvec3;

// 2-point Gauss-Legendre on [0, 1]: exact for polynomials of degree 3 per variable.
constexpr double kGaussLo = 0.5 - 0.28867513459481288225;  // 0.5 - 0.5/sqrt(3)
constexpr double kGaussHi = 0.5 + 0.28867513459481288225;
constexpr std::array<double, 2> kGauss2 = {kGaussLo, kGaussHi};

dvec3 bilinear(const dvec3& q0, const dvec3& q1, const dvec3& q2, const dvec3& q3, double u, double v) {
  return (1 - u) * (1 - v) * q0 + u * (1 - v) * q1 + u * v * q2 + (1 - u) * v * q3;
}

// x_u x x_v of the bilinear patch q0 q1 q2 q3 at (u, v).
dvec3 bilinear_normal(const dvec3& q0, const dvec3& q1, const dvec3& q2, const dvec3& q3, double u, double v) {
  const dvec3 du = (1 - v) * (q1 - q0) + v * (q2 - q3);
  const dvec3 dv = (1 - u) * (q3 - q0) + u * (q2 - q1);
  return glm::cross(du, dv);
}

// Integral of (x - c) . n dA over one face, n the outward normal (right-hand rule).
double face_flux(const Face& face, std::span<const dvec3> p, const dvec3& c) {
  const dvec3 a = p[face.nodes[0]] - c, b = p[face.nodes[1]] - c, d = p[face.nodes[2]] - c;
  if (face.count == 3) return 0.5 * glm::dot(a, glm::cross(b - a, d - a));
  const dvec3 e = p[face.nodes[3]] - c;
  double flux = 0.0;
  for (double u : kGauss2) {
    for (double v : kGauss2) flux += glm::dot(bilinear(a, b, d, e, u, v), bilinear_normal(a, b, d, e, u, v));
  }
  return 0.25 * flux;
}

// Gauss 3x3 on [0, 1]: nodes and weights.
constexpr std::array<double, 3> kGauss3x = {0.11270166537925831148, 0.5, 0.88729833462074168852};
constexpr std::array<double, 3> kGauss3w = {5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0};

double patch_area(const dvec3& q0, const dvec3& q1, const dvec3& q2, const dvec3& q3, double u0, double u1,
                  double v0, double v1) {
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double u = u0 + (u1 - u0) * kGauss3x[i], v = v0 + (v1 - v0) * kGauss3x[j];
      sum += kGauss3w[i] * kGauss3w[j] * glm::length(bilinear_normal(q0, q1, q2, q3, u, v));
    }
  }
  return sum * (u1 - u0) * (v1 - v0);
}

// Adaptive: split into four until the split changes the estimate by < tol.
double adaptive_area(const dvec3& q0, const dvec3& q1, const dvec3& q2, const dvec3& q3, double u0, double u1,
                     double v0, double v1, double whole, double tol, int depth) {
  const double um = 0.5 * (u0 + u1), vm = 0.5 * (v0 + v1);
  const double a = patch_area(q0, q1, q2, q3, u0, um, v0, vm), b = patch_area(q0, q1, q2, q3, um, u1, v0, vm);
  const double c = patch_area(q0, q1, q2, q3, u0, um, vm, v1), d = patch_area(q0, q1, q2, q3, um, u1, vm, v1);
  const double split = a + b + c + d;
  if (depth == 0 || std::abs(split - whole) <= tol) return split;
  const double t = 0.25 * tol;
  return adaptive_area(q0, q1, q2, q3, u0, um, v0, vm, a, t, depth - 1) +
         adaptive_area(q0, q1, q2, q3, um, u1, v0, vm, b, t, depth - 1) +
         adaptive_area(q0, q1, q2, q3, u0, um, vm, v1, c, t, depth - 1) +
         adaptive_area(q0, q1, q2, q3, um, u1, vm, v1, d, t, depth - 1);
}

}  // namespace

double signed_volume(CellType type, std::span<const dvec3> p) {
  if (type == CellType::tetra) return glm::dot(glm::cross(p[1] - p[0], p[2] - p[0]), p[3] - p[0]) / 6.0;
  const auto faces = cell_faces(type);
  if (faces.empty()) return 0.0;
  dvec3 c(0.0);
  const int n = nodes_per_cell(type);
  for (int k = 0; k < n; ++k) c += p[k];
  c /= static_cast<double>(n);
  double flux = 0.0;
  for (const Face& face : faces) flux += face_flux(face, p, c);
  return flux / 3.0;
}

double area(CellType type, std::span<const dvec3> p) {
  if (type == CellType::triangle) return 0.5 * glm::length(glm::cross(p[1] - p[0], p[2] - p[0]));
  if (type != CellType::quad) return 0.0;
  const double whole = patch_area(p[0], p[1], p[2], p[3], 0, 1, 0, 1);
  return adaptive_area(p[0], p[1], p[2], p[3], 0, 1, 0, 1, whole, 1e-13 * whole, 8);
}

double measure(CellType type, std::span<const dvec3> p) {
  switch (dimension(type)) {
    case 3: return std::abs(signed_volume(type, p));
    case 2: return area(type, p);
    case 1: return glm::length(p[1] - p[0]);
    default: return 0.0;
  }
}

double max_edge_length(CellType type, std::span<const dvec3> p) {
  double longest = 0.0;
  for (const Edge& e : cell_edges(type)) longest = std::max(longest, glm::length(p[e[1]] - p[e[0]]));
  return longest;
}

int gather_cell_points(const MeshView& mesh, std::int64_t cell, std::span<dvec3, kMaxCellNodes> out) {
  std::array<std::int64_t, kMaxCellNodes> ids{};
  const int n = mesh.cell_nodes(cell, ids);
  for (int k = 0; k < n; ++k) out[k] = mesh.point(ids[k]);
  return n;
}

std::vector<double> cell_measures(const MeshView& mesh) {
  std::vector<double> out(mesh.cell_count);
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, mesh.cell_count, 4096), [&](const auto& range) {
    std::array<dvec3, kMaxCellNodes> p;
    for (std::int64_t e = range.begin(); e != range.end(); ++e) {
      const CellType type = mesh.cell_type(e);
      const int n = gather_cell_points(mesh, e, p);
      const std::span<const dvec3> pts(p.data(), n);
      out[e] = dimension(type) == 3 ? signed_volume(type, pts) : measure(type, pts);
    }
  });
  return out;
}

bool zero_measure(CellType type, double measure, std::span<const dvec3> p) {
  constexpr double kTolerance = 1e-12;
  return !(std::abs(measure) > kTolerance * std::pow(max_edge_length(type, p), dimension(type)));
}

NodeMeasures node_measures(const MeshView& mesh, std::span<const double> measures) {
  NodeMeasures out;
  out.usable.assign(mesh.cell_count, 0);
  out.dimension.assign(mesh.node_count, 0);
  out.claim.assign(mesh.node_count, 0.0);
  out.dual.assign(mesh.node_count, 0.0);
  out.cells.assign(mesh.node_count, 0);
  std::array<std::int64_t, kMaxCellNodes> ids{};
  std::array<dvec3, kMaxCellNodes> p{};
  for (std::int64_t e = 0; e < mesh.cell_count; ++e) {
    const CellType type = mesh.cell_type(e);
    const int n = mesh.cell_nodes(e, ids);
    for (int k = 0; k < n; ++k) p[k] = mesh.point(ids[k]);
    if (zero_measure(type, measures[e], std::span(p.data(), n))) continue;
    out.usable[e] = 1;
    const auto dim = static_cast<std::uint8_t>(dimension(type));
    for (int k = 0; k < n; ++k) out.dimension[ids[k]] = std::max(out.dimension[ids[k]], dim);
  }
  for (std::int64_t e = 0; e < mesh.cell_count; ++e) {
    if (!out.usable[e]) continue;
    const CellType type = mesh.cell_type(e);
    const int n = mesh.cell_nodes(e, ids);
    for (int k = 0; k < n; ++k) {
      const std::int64_t i = ids[k];
      if (out.dimension[i] != dimension(type)) continue;
      out.claim[i] += std::abs(measures[e]);
      out.dual[i] += std::abs(measures[e]) / n;
      ++out.cells[i];
    }
  }
  return out;
}

void Bounds::extend(const dvec3& p) {
  if (empty) {
    lo = hi = p;
    empty = false;
    return;
  }
  lo = glm::min(lo, p);
  hi = glm::max(hi, p);
}

double Bounds::diagonal() const { return empty ? 0.0 : glm::length(hi - lo); }

Bounds bounds(const MeshView& mesh) {
  Bounds b;
  for (std::int64_t i = 0; i < mesh.node_count; ++i) b.extend(mesh.point(i));
  return b;
}

namespace {

// The 10 low bits of v spread to every third bit.
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x3FF;
  v = (v | v << 16) & 0x030000FF;
  v = (v | v << 8) & 0x0300F00F;
  v = (v | v << 4) & 0x030C30C3;
  v = (v | v << 2) & 0x09249249;
  return v;
}

}  // namespace

std::vector<std::uint32_t> morton_order(std::int64_t count, const Bounds& box,
                                        const std::function<glm::dvec3(std::int64_t)>& point) {
  // Key: the 30-bit code above the index, so one sort of integers orders by code, then index.
  std::vector<std::uint64_t> keys(static_cast<std::size_t>(count));
  const dvec3 extent = glm::max(box.hi - box.lo, dvec3(std::numeric_limits<double>::min()));
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, count, 4096), [&](const auto& range) {
    for (std::int64_t i = range.begin(); i != range.end(); ++i) {
      const dvec3 q = glm::clamp((point(i) - box.lo) / extent * 1024.0, dvec3(0.0), dvec3(1023.0));
      const std::uint64_t code = spread_bits(static_cast<std::uint64_t>(q.x)) | spread_bits(static_cast<std::uint64_t>(q.y)) << 1 |
                                 spread_bits(static_cast<std::uint64_t>(q.z)) << 2;
      keys[static_cast<std::size_t>(i)] = code << 32 | static_cast<std::uint64_t>(i);
    }
  });
  tbb::parallel_sort(keys.begin(), keys.end());
  std::vector<std::uint32_t> order(keys.size());
  for (std::size_t j = 0; j < keys.size(); ++j) order[j] = static_cast<std::uint32_t>(keys[j]);
  return order;
}

namespace {

// Calls f(length) for every edge of every cell that is not a ghost, in parallel over the cells;
// `reduce` combines per-range results of type T.
template <class T, class PerEdge, class Combine>
T over_edges(const MeshView& mesh, PerEdge per_edge, Combine combine) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::int64_t>(0, mesh.cell_count, 4096), T{},
      [&](const auto& range, T acc) {
        std::array<dvec3, kMaxCellNodes> p;
        for (std::int64_t e = range.begin(); e != range.end(); ++e) {
          if (mesh.is_ghost(e)) continue;
          const CellType type = mesh.cell_type(e);
          gather_cell_points(mesh, e, p);
          for (const Edge& edge : cell_edges(type)) per_edge(acc, glm::length(p[edge[1]] - p[edge[0]]));
        }
        return acc;
      },
      combine);
}

__extension__ typedef unsigned __int128 Units;  // a sum of < 2^40 edges of < 2^53 units each

}  // namespace

int longest_edge_exponent(const MeshView& mesh) {
  const double longest = over_edges<double>(
      mesh, [](double& m, double length) { m = std::max(m, length); }, [](double a, double b) { return std::max(a, b); });
  if (!(longest > 0.0)) return std::numeric_limits<int>::min();
  int exponent = 0;
  (void)std::frexp(longest, &exponent);  // longest < 2^exponent
  return exponent;
}

EdgeLengthSum edge_length_sum(const MeshView& mesh, int exponent) {
  struct Partial {
    Units units = 0;
    std::uint64_t edges = 0;
  };
  const Partial total = over_edges<Partial>(
      mesh,
      [exponent](Partial& s, double length) {
        s.units += static_cast<std::uint64_t>(std::llround(std::ldexp(length, 53 - exponent)));
        ++s.edges;
      },
      [](Partial a, const Partial& b) {
        a.units += b.units;
        a.edges += b.edges;
        return a;
      });
  EdgeLengthSum out;
  for (std::size_t k = 0; k < out.limbs.size(); ++k) out.limbs[k] = static_cast<std::uint64_t>(total.units >> (32 * k)) & 0xFFFFFFFFu;
  out.edges = total.edges;
  return out;
}

double mean_edge_length(const EdgeLengthSum& sum, int exponent) {
  if (sum.edges == 0) return 0.0;
  Units units = 0;
  for (std::size_t k = 0; k < sum.limbs.size(); ++k) units += static_cast<Units>(sum.limbs[k]) << (32 * k);
  return std::ldexp(static_cast<double>(units), exponent - 53) / static_cast<double>(sum.edges);
}

double mean_edge_length(const MeshView& mesh) {
  const int exponent = longest_edge_exponent(mesh);
  return mean_edge_length(edge_length_sum(mesh, exponent), exponent);
}

}  // namespace pbvr::core
