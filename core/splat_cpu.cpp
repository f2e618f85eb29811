#include "core/splat_cpu.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "core/method.h"

namespace pbvr::core {

namespace kernel {

using namespace method::f32;  // pbvr_real, pbvr_vec3, the formulas, random and sampling
using glm::dot;
using glm::mix;
using glm::normalize;
using std::abs;
using std::ceil;
using std::floor;
using std::max;
using std::min;
using pbvr_vec4 = glm::vec4;
using gpu::CellRecord;
using gpu::CornerRecord;
using gpu::NodeRecord;

// The shared bodies become member functions; the accessors read the host copies of the
// buffers the shader reads.
struct Kernel {
  const NodeParticles& mesh;
  const std::vector<glm::vec4>& table;
  gpu::RenderParams params;

  NodeRecord node_at(uint i) const { return mesh.nodes[i]; }
  pbvr_vec3 node_xyz(uint i) const { return {mesh.nodes[i].x, mesh.nodes[i].y, mesh.nodes[i].z}; }
  CornerRecord corner_at(uint c) const { return mesh.corners[c]; }
  CellRecord cell_at(uint e) const { return mesh.cells[e]; }
  uint connectivity_at(uint k) const { return mesh.connectivity[k]; }
  pbvr_vec4 table_entry(uint i) const { return table[i]; }

#define PBVR_SHARED
#define PBVR_CONST static constexpr
#include "shaders/shared/table_body.h"
#include "shaders/shared/node_particle_body.h"
#include "shaders/shared/splat_body.h"
#undef PBVR_SHARED
#undef PBVR_CONST
};

}  // namespace kernel

struct NodeKernel::Impl {
  kernel::Kernel k;
};

NodeKernel::NodeKernel(const NodeParticles& mesh, const std::vector<glm::vec4>& table, const gpu::RenderParams& params)
    : impl_(std::make_unique<Impl>(Impl{kernel::Kernel{mesh, table, params}})) {}

NodeKernel::~NodeKernel() = default;

std::optional<Particle> NodeKernel::particle(std::uint32_t node, std::uint32_t repetition) const {
  const gpu::NodeRecord n = impl_->k.node_at(node);
  const auto p = impl_->k.place_node_particle(n, impl_->k.node_particle_size(n), node, repetition);
  if (p.status != kernel::Kernel::kParticleDrawn) return std::nullopt;
  return Particle{p.center, p.radius};
}

bool NodeKernel::splat(const Particle& particle, std::uint32_t payload, std::atomic<std::uint64_t>* samples) const {
  const auto f = impl_->k.footprint(particle.center, particle.radius);
  if (f.culled) return false;
  const std::uint64_t value = (std::uint64_t{std::bit_cast<std::uint32_t>(f.depth)} << 32) | payload;
  const std::size_t row = std::size_t{impl_->k.params.width} * impl_->k.params.subpixel;
  for (int y = f.y0; y <= f.y1; ++y) {
    for (int x = f.x0; x <= f.x1; ++x) {
      if (!impl_->k.covers(f, x, y)) continue;
      std::atomic<std::uint64_t>& s = samples[static_cast<std::size_t>(y) * row + static_cast<std::size_t>(x)];
      std::uint64_t old = s.load(std::memory_order_relaxed);
      while (value < old && !s.compare_exchange_weak(old, value, std::memory_order_relaxed)) {
      }
    }
  }
  return true;
}

}  // namespace pbvr::core
