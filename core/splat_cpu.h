// The CPU twin of the node-particle pass: the same shared sources (shaders/shared/
// table_body.h, node_particle_body.h, splat_body.h) compiled in float. It is the benchmark's
// baseline (a plain multithreaded C++ splat loop over the same particles) and the second path
// the device is checked against.
#pragma once

#include <atomic>
#include <memory>
#include <cstdint>
#include <optional>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "core/gpu_records.h"
#include "core/node_particles.h"

namespace pbvr::core {

struct Particle {
  glm::vec3 center;
  float radius;
};

class NodeKernel {
 public:
  NodeKernel(const NodeParticles& mesh, const std::vector<glm::vec4>& table, const gpu::RenderParams& params);
  ~NodeKernel();
  NodeKernel(const NodeKernel&) = delete;
  NodeKernel& operator=(const NodeKernel&) = delete;

  // The particle of `node` in `repetition`, or nothing, exactly as node_splat.comp computes it.
  std::optional<Particle> particle(std::uint32_t node, std::uint32_t repetition) const;

  // Splats a particle into one repetition's samples (W L x H L packed depth/payload values)
  // with an atomic min, as splat.glsl does; false when it was culled.
  bool splat(const Particle& particle, std::uint32_t payload, std::atomic<std::uint64_t>* samples) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pbvr::core
