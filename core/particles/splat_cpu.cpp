#include "core/particles/splat_cpu.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <span>

#include <glm/common.hpp>
#include <glm/ext/vector_int2_sized.hpp>
#include <glm/geometric.hpp>

#include "core/method.h"

namespace pbvr::core {

namespace kernel {

using namespace method::f32;  // pbvr_real, pbvr_vec3, the formulas, random and sampling
using glm::cross;
using glm::dot;
using glm::mix;
using glm::normalize;
using std::abs;
using std::ceil;
using std::cos;
using std::exp;
using std::floor;
using std::max;
using std::min;
using pbvr_vec4 = glm::vec4;
using i64vec2 = glm::i64vec2;
using method::findMSB;
using gpu::CellCount;
using gpu::CellParticleRecord;
using gpu::CellRecord;
using gpu::CornerRecord;
using gpu::NodeRecord;

// The shared bodies become member functions; the accessors read host copies of the buffers the
// shaders read.
struct Kernel {
  std::span<const NodeRecord> nodes;
  std::span<const CornerRecord> corners;
  std::span<const CellRecord> node_cells;
  std::span<const CellParticleRecord> cells;
  std::span<const std::uint32_t> connectivity;
  std::span<const glm::vec4> table;
  std::span<const glm::vec4> sigma_entries;  // core::sigma_table
  gpu::RenderParams params;

  NodeRecord node_at(uint i) const { return nodes[i]; }
  pbvr_vec4 node_point(uint i) const { return {nodes[i].x, nodes[i].y, nodes[i].z, nodes[i].scalar}; }
  CornerRecord corner_at(uint c) const { return corners[c]; }
  CellRecord cell_at(uint e) const { return node_cells[e]; }
  uint connectivity_at(uint k) const { return connectivity[k]; }
  pbvr_vec4 table_entry(uint i) const { return table[i]; }
  pbvr_vec4 sigma_slot(uint i) const { return sigma_entries[i]; }
  i64vec2 sigma_wide(uint i) const {
    i64vec2 v;
    std::memcpy(&v, &sigma_entries[i], sizeof v);
    return v;
  }

#define PBVR_SHARED
#define PBVR_CONST static constexpr
#include "shaders/shared/table_body.h"
#include "shaders/shared/node_particle_body.h"
#include "shaders/shared/splat_body.h"
#include "shaders/shared/cell_particle_body.h"
#undef PBVR_SHARED
#undef PBVR_CONST
};

}  // namespace kernel

NodeKernel::NodeKernel(const NodeParticles& mesh, const std::vector<glm::vec4>& table, const gpu::RenderParams& params)
    : k_(std::make_unique<kernel::Kernel>(
          kernel::Kernel{mesh.nodes, mesh.corners, mesh.cells, {}, mesh.connectivity, table, {}, params})),
      keys_(mesh.keys) {}

NodeKernel::~NodeKernel() = default;

std::optional<Particle> NodeKernel::particle(std::uint32_t node, std::uint32_t repetition) const {
  const gpu::NodeRecord n = k_->node_at(node);
  const auto p = k_->place_node_particle(n, k_->node_particle_size(n), keys_[node], repetition);
  if (p.status != kernel::Kernel::kParticleDrawn) return std::nullopt;
  return Particle{p.center, p.radius, k_->node_payload(p.scalar, glm::vec3(0.0f))};
}

namespace {

// splat.glsl on the host: the footprint, then an atomic min of (depth, payload) per covered sample.
std::optional<std::uint64_t> splat_into(kernel::Kernel& k, glm::vec3 center, float radius, std::uint32_t payload,
                                        std::atomic<std::uint64_t>* samples) {
  const auto f = k.footprint(center, radius);
  if (f.culled) return std::nullopt;
  const std::uint64_t value = (std::uint64_t{std::bit_cast<std::uint32_t>(f.depth)} << 32) | payload;
  const std::size_t row = std::size_t{k.params.width} * k.params.subpixel;
  for (int y = f.y0; y <= f.y1; ++y) {
    for (int x = f.x0; x <= f.x1; ++x) {
      if (!k.covers(f, x, y)) continue;
      std::atomic<std::uint64_t>& s = samples[static_cast<std::size_t>(y) * row + static_cast<std::size_t>(x)];
      std::uint64_t old = s.load(std::memory_order_relaxed);
      while (value < old && !s.compare_exchange_weak(old, value, std::memory_order_relaxed)) {
      }
    }
  }
  return f.x0 <= f.x1 && f.y0 <= f.y1 ? std::uint64_t(f.x1 - f.x0 + 1) * std::uint64_t(f.y1 - f.y0 + 1) : 0;
}

}  // namespace

std::optional<std::uint64_t> NodeKernel::splat(const Particle& particle, std::uint32_t payload, std::atomic<std::uint64_t>* samples) const {
  return splat_into(*k_, particle.center, particle.radius, payload, samples);
}

CellKernel::CellKernel(const CellParticles& mesh, const std::vector<glm::vec4>& table, const gpu::RenderParams& params)
    : sigma_(sigma_table(table, params.table_lo, params.table_hi, params.dt)),
      k_(std::make_unique<kernel::Kernel>(kernel::Kernel{mesh.nodes, {}, {}, mesh.cells, mesh.connectivity, table, sigma_, params})),
      keys_(mesh.keys) {}

CellKernel::~CellKernel() = default;

gpu::CellCount CellKernel::count(std::uint32_t cell) const { return k_->count_cell(k_->cells[cell]); }

std::uint32_t CellKernel::particles(const gpu::CellCount& count, std::uint32_t cell, std::uint32_t repetition) const {
  return k_->cell_particle_count(count, keys_[cell], repetition);
}

std::pair<glm::vec3, float> CellKernel::particle(const gpu::CellCount& count, std::uint32_t cell, std::uint32_t repetition,
                                                 std::uint32_t index) const {
  const auto& rec = k_->cells[cell];
  const auto p = k_->cell_particle(k_->load_cell(rec), rec, count, keys_[cell], repetition, index);
  return {p.center, p.scalar};
}

glm::vec4 device_tf_lookup(const std::vector<glm::vec4>& table, const gpu::RenderParams& params, float scalar) {
  kernel::Kernel k{.table = table, .params = params};
  return k.tf_lookup(scalar);
}

std::optional<std::uint64_t> CellKernel::splat(glm::vec3 center, float scalar, std::atomic<std::uint64_t>* samples) const {
  return splat_into(*k_, center, k_->params.cell_radius, k_->pack_color(glm::vec3(k_->tf_lookup(scalar))), samples);
}

}  // namespace pbvr::core
