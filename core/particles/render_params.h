// What a particle render is asked for, and the RenderParams record the passes (and their CPU
// twin) read: one home for turning a camera, a TF table and the settings into it.
#pragma once

#include <cstdint>

#include <glm/vec3.hpp>

#include "core/color/transfer_function.h"
#include "core/image/camera.h"
#include "core/particles/gpu_records.h"

namespace pbvr::core {

struct ParticleSettings {
  int repetitions = 16;       // R
  int subpixel_level = 1;     // L
  std::uint32_t seed = 0;
  double dt = 0.0;            // > 0
  glm::dvec3 background{0.0};
  bool shading = false;       // Lambert shading from node gradients
  // Node particles: the TF read at each particle's scalar, interpolated in its cell at the point
  // it is placed (the extinction follows sigma(S(x))), or at its node's scalar (sigma(S_i) over the
  // node's whole share). docs/method.md §3.
  bool node_tf_at_particle = true;
  // Particle radii above this many pixels are capped (counted). 0: no cap. A footprint is
  // clipped to the image, so one particle never costs more than the image's samples, while any
  // cap shrinks the coverage of the particles it bites (a fixed 64 px made a camera inside the
  // volume 12 dB and a 1000x zoom 10 dB worse: tests/vk/stability_test.cpp).
  double radius_cap_pixels = 0.0;
  double line_radius = 0.0;         // world radius of rod particles; 0: line_radius_pixels
  double line_radius_pixels = 1.0;
};

gpu::RenderParams render_params(const Camera& camera, const TransferTable& table, const ParticleSettings& settings);

}  // namespace pbvr::core
