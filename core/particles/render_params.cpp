#include "core/particles/render_params.h"

#include <cmath>
#include <limits>

namespace pbvr::core {

gpu::RenderParams render_params(const Camera& camera, const TransferTable& table, const ParticleSettings& s) {
  gpu::RenderParams p{};
  p.eye = glm::vec3(camera.eye);
  p.forward = glm::vec3(camera.forward());
  p.right = glm::vec3(camera.right());
  p.up = glm::vec3(camera.true_up());
  p.tan_half_fovy = static_cast<float>(std::tan(0.5 * camera.fovy_degrees * 3.14159265358979323846 / 180.0));
  p.half_height = static_cast<float>(0.5 * camera.ortho_height);
  p.aspect = static_cast<float>(static_cast<double>(camera.width) / camera.height);
  p.orthographic = camera.projection == Projection::orthographic ? 1u : 0u;
  p.width = static_cast<std::uint32_t>(camera.width);
  p.height = static_cast<std::uint32_t>(camera.height);
  p.subpixel = static_cast<std::uint32_t>(s.subpixel_level);
  p.repetitions = static_cast<std::uint32_t>(s.repetitions);
  p.dt = static_cast<float>(s.dt);
  p.radius_cap = s.radius_cap_pixels > 0.0 ? static_cast<float>(s.radius_cap_pixels * s.subpixel_level)
                                           : std::numeric_limits<float>::infinity();
  // Perspective: a near plane a millionth of the way to the target keeps depths positive.
  p.near_depth = p.orthographic ? 0.0f : static_cast<float>(1e-6 * camera.view_depth(camera.target));
  p.line_radius = static_cast<float>(s.line_radius);
  p.line_radius_px = static_cast<float>(s.line_radius_pixels);
  p.table_lo = static_cast<float>(table.lo);
  p.table_hi = static_cast<float>(table.hi);
  p.table_size = static_cast<std::uint32_t>(table.entries.size());
  p.seed = s.seed;
  p.shading = s.shading ? 1u : 0u;
  p.node_tf_at_particle = s.node_tf_at_particle ? 1u : 0u;
  p.background = glm::vec3(s.background);
  p.sample_count = p.width * p.subpixel * p.height * p.subpixel;
  p.band_first_row = 0;
  p.band_rows = p.height;
  return p;
}

}  // namespace pbvr::core
