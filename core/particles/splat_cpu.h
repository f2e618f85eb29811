// The CPU twins of the particle passes: the same shared sources (shaders/shared/*_body.h)
// compiled in float. They are the benchmark's baseline (a plain multithreaded C++ splat loop over
// the same particles) and the second path the device is checked against; the cell twin also lets
// tests measure the samplers' statistics directly.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "core/particles/cell_particles.h"
#include "core/particles/gpu_records.h"
#include "core/particles/node_particles.h"

namespace pbvr::core {

struct Particle {
  glm::vec3 center;
  float radius;
  std::uint32_t payload;  // its packed colour (unshaded)
};

namespace kernel {
struct Kernel;
}

class NodeKernel {
 public:
  NodeKernel(const NodeParticles& mesh, const std::vector<glm::vec4>& table, const gpu::RenderParams& params);
  ~NodeKernel();
  NodeKernel(const NodeKernel&) = delete;
  NodeKernel& operator=(const NodeKernel&) = delete;

  // The particle of `node` in `repetition` (its stream keyed by mesh.keys), or nothing, exactly as
  // node_splat.comp computes it.
  std::optional<Particle> particle(std::uint32_t node, std::uint32_t repetition) const;

  // Splats a particle into one repetition's samples (W L x H L packed depth/payload values)
  // with an atomic min, as splat.glsl does: the footprint's samples tested, nullopt when it was
  // culled.
  std::optional<std::uint64_t> splat(const Particle& particle, std::uint32_t payload, std::atomic<std::uint64_t>* samples) const;

 private:
  std::unique_ptr<kernel::Kernel> k_;
  std::span<const std::uint32_t> keys_;
};

class CellKernel {
 public:
  CellKernel(const CellParticles& mesh, const std::vector<glm::vec4>& table, const gpu::RenderParams& params);
  ~CellKernel();
  CellKernel(const CellKernel&) = delete;
  CellKernel& operator=(const CellKernel&) = delete;

  // cell_count.comp for one cell.
  gpu::CellCount count(std::uint32_t cell) const;
  // The number of particles and particle `index` of a cell in a repetition, as cell_splat.comp
  // draws them (world position and the scalar there; streams keyed by mesh.keys).
  std::uint32_t particles(const gpu::CellCount& count, std::uint32_t cell, std::uint32_t repetition) const;
  std::pair<glm::vec3, float> particle(const gpu::CellCount& count, std::uint32_t cell, std::uint32_t repetition,
                                       std::uint32_t index) const;
  // Splats a particle (radius params.cell_radius, the TF colour of `scalar`) as cell_generate.comp
  // does; false when it was culled.
  std::optional<std::uint64_t> splat(glm::vec3 center, float scalar, std::atomic<std::uint64_t>* samples) const;

 private:
  std::vector<glm::vec4> sigma_;
  std::unique_ptr<kernel::Kernel> k_;
  std::span<const std::uint32_t> keys_;
};

// The TF lookup of the passes (tf_lookup of table_body.h) for the table and range in `params`.
glm::vec4 device_tf_lookup(const std::vector<glm::vec4>& table, const gpu::RenderParams& params, float scalar);

}  // namespace pbvr::core
