#include "core/particles/cell_particles.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <numeric>

#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/geometry/cell_map.h"
#include "core/geometry/geometry.h"
#include "core/method.h"

namespace pbvr::core {

namespace {

// Degree-2 values at 0, 1/2, 1 to Bernstein coefficients: b0 = f0, b1 = 2 f(1/2) - (f0 + f1) / 2, b2 = f1.
std::array<double, 3> bernstein2(double f0, double fh, double f1) { return {f0, 2.0 * fh - 0.5 * (f0 + f1), f1}; }

double det_at(CellType type, std::span<const glm::dvec3> p, const glm::dvec3& pc) {
  const glm::dmat3 j = jacobian(type, p, pc);
  return glm::dot(j[0], glm::cross(j[1], j[2]));
}

}  // namespace

double jacobian_bound(CellType type, std::span<const glm::dvec3> p) {
  constexpr double kAt[3] = {0.0, 0.5, 1.0};
  double bound = 0.0;
  if (type == CellType::hexahedron) {
    // Tensor-product Bernstein form of degree (2, 2, 2) from the 27 values on {0, 1/2, 1}^3.
    double f[3][3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) f[i][j][k] = det_at(type, p, {kAt[i], kAt[j], kAt[k]});
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const auto b = bernstein2(f[i][j][0], f[i][j][1], f[i][j][2]);
        for (int k = 0; k < 3; ++k) f[i][j][k] = b[k];
      }
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) {
        const auto b = bernstein2(f[i][0][k], f[i][1][k], f[i][2][k]);
        for (int j = 0; j < 3; ++j) f[i][j][k] = b[j];
      }
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) {
        const auto b = bernstein2(f[0][j][k], f[1][j][k], f[2][j][k]);
        for (int i = 0; i < 3; ++i) bound = std::max(bound, std::abs(b[i]));
      }
    return bound;
  }
  if (type == CellType::wedge) {
    // Linear over the triangle (values at its corners are its Bernstein coefficients) times
    // degree 2 in t.
    const glm::dvec3 corners[3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    for (const auto& c : corners) {
      const auto b = bernstein2(det_at(type, p, {c.x, c.y, 0.0}), det_at(type, p, {c.x, c.y, 0.5}), det_at(type, p, {c.x, c.y, 1.0}));
      for (double v : b) bound = std::max(bound, std::abs(v));
    }
    return bound;
  }
  if (type == CellType::pyramid) {
    // det J = (1 - t)^2 h(r, s), h of degree (2, 2): its Bernstein coefficients from det J / (1 - t)^2 at t = 0.
    double f[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) f[i][j] = det_at(type, p, {kAt[i], kAt[j], 0.0});
    for (int i = 0; i < 3; ++i) {
      const auto b = bernstein2(f[i][0], f[i][1], f[i][2]);
      for (int j = 0; j < 3; ++j) f[i][j] = b[j];
    }
    for (int j = 0; j < 3; ++j) {
      const auto b = bernstein2(f[0][j], f[1][j], f[2][j]);
      for (double v : b) bound = std::max(bound, std::abs(v));
    }
    return bound;
  }
  // Tetrahedra: constant Jacobian.
  return std::abs(det_at(type, p, {0.25, 0.25, 0.25}));
}

std::vector<glm::vec4> sigma_table(std::span<const glm::vec4> entries, double lo, double hi, double dt) {
  static constexpr double kX[8] = {0.0198550717512319, 0.1016667612931866, 0.2372337950418355, 0.4082826787521751,
                                   0.5917173212478249, 0.7627662049581645, 0.8983332387068134, 0.9801449282487681};
  static constexpr double kW[8] = {0.0506142681451881, 0.1111905172266872, 0.1568533229389436, 0.1813418916891810,
                                   0.1813418916891810, 0.1568533229389436, 0.1111905172266872, 0.0506142681451881};
  if (entries.size() < 2) return {};
  const auto n = static_cast<std::uint32_t>(entries.size() - 1);
  std::vector<glm::vec4> out(method::f32::sigma_table_slots(n), glm::vec4(0.0f));
  const double width = (hi - lo) / static_cast<double>(n);
  std::vector<glm::dvec3> moments(n);
  double total = 0.0;
  for (std::uint32_t k = 0; k < n; ++k) {
    const double a0 = entries[k].a, a1 = entries[k + 1].a;
    glm::dvec3 m(0.0);
    for (int g = 0; g < 8; ++g) {
      const double sigma = method::f64::sigma_from_alpha(a0 + (a1 - a0) * kX[g], dt);
      m += kW[g] * sigma * glm::dvec3(1.0, kX[g], kX[g] * kX[g]);
    }
    moments[k] = m * width;
    total += moments[k].x;
  }
  // The sparse table of the nodes' sigma.
  const std::uint32_t levels = method::f32::sigma_levels(n);
  for (std::uint32_t k = 0; k <= n; ++k) {
    out[method::f32::sigma_levels_slot(n, 0) + k].x = static_cast<float>(method::f64::sigma_from_alpha(entries[k].a, dt));
  }
  for (std::uint32_t l = 1; l < levels; ++l) {
    const std::uint32_t half = 1u << (l - 1);
    for (std::uint32_t k = 0; k + 2 * half <= n + 1; ++k) {
      out[method::f32::sigma_levels_slot(n, l) + k][l & 3] =
          std::max(out[method::f32::sigma_levels_slot(n, l - 1) + k][(l - 1) & 3],
                   out[method::f32::sigma_levels_slot(n, l - 1) + k + half][(l - 1) & 3]);
    }
  }
  // Fixed point: the pass forms sums of at most 9 n^2 sum(m0) (cell_particle_body.h,
  // whole_segments), kept below 2^62; m1, m2 <= m0.
  const double nn = static_cast<double>(n) * n;
  const double scale = total > 0.0 ? std::min(std::ldexp(1.0, 59) / (nn * total), 1e300) : 1.0;
  out[0].x = static_cast<float>(1.0 / scale);
  std::int64_t sums[6] = {};
  for (std::uint32_t k = 0; k <= n; ++k) {
    std::memcpy(&out[method::f32::sigma_prefix_slot(n, k)], sums, sizeof sums);
    if (k == n) break;
    const auto q0 = std::llround(moments[k].x * scale), q1 = std::llround(moments[k].y * scale), q2 = std::llround(moments[k].z * scale);
    const std::int64_t kk = k;
    const std::int64_t add[6] = {q0, kk * q0, kk * kk * q0, q1, kk * q1, q2};
    for (int j = 0; j < 6; ++j) sums[j] += add[j];
  }
  return out;
}

Status set_cell_scalars(CellParticles& particles, const ScalarField& scalar) {
  const bool cell_field = scalar.association == Association::cell;
  const std::size_t expected = cell_field ? particles.cells.size() : particles.nodes.size();
  if (scalar.values.size() != expected) {
    return error(Code::invalid_argument, cat("scalar has ", scalar.values.size(), " values, the mesh has ", expected, " ",
                                             cell_field ? "cells" : "nodes"));
  }
  particles.cell_field = cell_field;
  particles.unusable_cells = 0;
  for (std::size_t e = 0; e < particles.cells.size(); ++e) {
    gpu::CellParticleRecord& c = particles.cells[e];
    bool finite = true;
    if (cell_field) {
      finite = std::isfinite(scalar.values[e]);
      c.scalar = finite ? static_cast<float>(scalar.values[e]) : 0.0f;
    } else {
      const int n = nodes_per_cell(static_cast<CellType>(c.type));
      for (int k = 0; k < n; ++k) finite = finite && std::isfinite(scalar.values[particles.connectivity[c.first + k]]);
    }
    c.usable = particles.solid[e] != 0 && finite ? 1u : 0u;
    if (c.usable == 0) ++particles.unusable_cells;
  }
  if (!cell_field) {
    for (std::size_t i = 0; i < particles.nodes.size(); ++i) {
      const double s = scalar.values[i];
      particles.nodes[i].scalar = std::isfinite(s) ? static_cast<float>(s) : 0.0f;
    }
  }
  return Status::success();
}

Status set_part_keys(CellParticles& particles, std::span<const std::int64_t> global_cells) {
  if (global_cells.size() != particles.cells.size()) {
    return error(Code::invalid_argument, cat("part has ", global_cells.size(), " global ids for ", particles.cells.size(), " cells"));
  }
  for (std::size_t e = 0; e < global_cells.size(); ++e) {
    if (global_cells[e] < 0 || global_cells[e] > std::int64_t{0xFFFFFFFF}) {
      return error(Code::unsupported, DataLoc{.cell = static_cast<std::int64_t>(e)},
                   cat("global cell id ", global_cells[e], " does not fit the 32-bit random key"));
    }
    particles.keys[e] = static_cast<std::uint32_t>(global_cells[e]);
  }
  return Status::success();
}

Result<CellParticles> build_cell_particles(const MeshView& mesh, const ScalarField& scalar) {
  if (mesh.node_count >= (std::int64_t{1} << 32) || mesh.cell_count >= (std::int64_t{1} << 32)) {
    return error(Code::unsupported, cat("mesh of ", mesh.node_count, " nodes and ", mesh.cell_count, " cells exceeds the device indices"));
  }
  CellParticles out;
  out.nodes.resize(mesh.node_count);
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, mesh.node_count, 4096), [&](const auto& range) {
    for (std::int64_t i = range.begin(); i != range.end(); ++i) {
      const glm::dvec3 x = mesh.point(i);
      out.nodes[i].x = static_cast<float>(x.x);
      out.nodes[i].y = static_cast<float>(x.y);
      out.nodes[i].z = static_cast<float>(x.z);
    }
  });
  PackedCells packed = pack_cells(mesh);
  out.connectivity = std::move(packed.connectivity);
  out.cells.resize(mesh.cell_count);
  out.solid.resize(mesh.cell_count);
  out.keys.resize(mesh.cell_count);
  std::iota(out.keys.begin(), out.keys.end(), 0u);
  for (std::int64_t e = 0; e < mesh.cell_count; ++e) out.ghost_cells += mesh.is_ghost(e) ? 1 : 0;  // drawn by the rank that owns it
  // Each cell on its own (the volume and the Jacobian bound dominate): in parallel.
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, mesh.cell_count, 1024), [&](const auto& range) {
    std::array<glm::dvec3, kMaxCellNodes> p{};
    for (std::int64_t e = range.begin(); e != range.end(); ++e) {
      const CellType type = mesh.cell_type(e);
      const int n = nodes_per_cell(type);
      gpu::CellParticleRecord& c = out.cells[e];
      c.type = static_cast<std::uint32_t>(vtk_id(type));
      c.first = packed.first[e];
      for (int k = 0; k < n; ++k) p[k] = mesh.point(out.connectivity[c.first + k]);
      if (dimension(type) != 3 || mesh.is_ghost(e)) continue;
      const std::span<const glm::dvec3> pts(p.data(), n);
      const double volume = std::abs(signed_volume(type, pts));
      if (zero_measure(type, volume, pts)) continue;
      c.volume = static_cast<float>(volume);
      c.jacobian_bound = static_cast<float>(jacobian_bound(type, pts) * (1.0 + 1e-6));  // float round-off margin
      out.solid[e] = 1;
    }
  });
  // A mesh of surface or line cells only would render as the bare background: say so instead.
  // (No cells at all is an empty piece, e.g. of a partitioned mesh: the background is right.)
  if (mesh.cell_count > 0 && std::find(out.solid.begin(), out.solid.end(), 1) == out.solid.end()) {
    const bool any_solid_type = [&] {
      for (std::int64_t e = 0; e < mesh.cell_count; ++e) {
        if (dimension(mesh.cell_type(e)) == 3) return true;
      }
      return false;
    }();
    return error(Code::invalid_argument, any_solid_type ? cat("cell particles need solid cells of non-zero volume; all ", mesh.cell_count,
                                                              " solid cells of this mesh have zero volume")
                                                        : cat("cell particles live in solid cells; this mesh has only surface or line "
                                                              "cells (", mesh.cell_count, "): use the node mode"));
  }
  PBVR_TRY(set_cell_scalars(out, scalar));
  return out;
}

}  // namespace pbvr::core
