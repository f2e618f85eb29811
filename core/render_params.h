// What a particle render is asked for, and the RenderParams record the passes (and their CPU
// twin) read: one home for turning a camera, a TF table and the settings into it.
#pragma once

#include <cstdint>

#include <glm/vec3.hpp>

#include "core/camera.h"
#include "core/gpu_records.h"
#include "core/transfer_function.h"

namespace pbvr::core {

struct ParticleSettings {
  int repetitions = 16;       // R
  int subpixel_level = 1;     // L
  std::uint32_t seed = 0;
  double dt = 0.0;            // > 0
  glm::dvec3 background{0.0};
  bool shading = false;       // Lambert shading from node gradients
  double radius_cap_pixels = 64.0;
  double line_radius = 0.0;         // world radius of rod particles; 0: line_radius_pixels
  double line_radius_pixels = 1.0;
};

gpu::RenderParams render_params(const Camera& camera, const TransferTable& table, const ParticleSettings& settings,
                                std::uint64_t node_count, std::uint32_t reps_per_pass);

}  // namespace pbvr::core
