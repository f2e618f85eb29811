// Splatting one opaque particle (method.md §2) into sample buffer k: every sample whose ray
// passes within `radius` of the centre is covered (the exact test: point-to-ray distance for
// perspective, distance in the image plane for orthographic), with a 64-bit atomicMin on
// (view depth, payload) so the nearest particle wins. No sample is rounded up: a disc smaller
// than a sample covers only the samples it contains. Needs `params`, `samples`, `counters`.
#ifndef PBVR_SPLAT_GLSL
#define PBVR_SPLAT_GLSL

void splat(vec3 center, float radius, uint payload, uint k) {
  vec3 eye = vec3(params.eye[0], params.eye[1], params.eye[2]);
  vec3 forward = vec3(params.forward[0], params.forward[1], params.forward[2]);
  vec3 right = vec3(params.right[0], params.right[1], params.right[2]);
  vec3 up = vec3(params.up[0], params.up[1], params.up[2]);
  vec3 d = center - eye;
  float z = dot(d, forward);
  if (z <= params.near_depth) {
    atomicAdd(counters.culled, 1u);
    return;
  }
  float w = float(params.width * params.subpixel), h = float(params.height * params.subpixel);
  bool ortho = params.orthographic != 0u;
  // Centre and radius in sample units; the perspective bound uses z - r (the sphere's
  // silhouette is wider than r / z off-axis), the coverage test below is exact.
  float scale = ortho ? params.half_height : z * params.tan_half_fovy;
  float cx = (dot(d, right) / (scale * params.aspect) + 1.0) * 0.5 * w;
  float cy = (1.0 - dot(d, up) / scale) * 0.5 * h;
  float samples_per_unit = h / (2.0 * scale);
  float r_samples = radius * samples_per_unit;
  if (r_samples > params.radius_cap) {
    radius *= params.radius_cap / r_samples;
    r_samples = params.radius_cap;
    atomicAdd(counters.capped, 1u);
  }
  float bound = ortho ? r_samples : radius * h / (2.0 * params.tan_half_fovy * max(z - radius, params.near_depth));
  int x0 = max(int(floor(cx - bound)), 0), x1 = min(int(ceil(cx + bound)), int(w) - 1);
  int y0 = max(int(floor(cy - bound)), 0), y1 = min(int(ceil(cy + bound)), int(h) - 1);
  if (x0 > x1 || y0 > y1) {
    atomicAdd(counters.culled, 1u);
    return;
  }
  uint64_t value = pack_sample(z, payload);
  uint base = k * params.sample_count;
  float r2 = radius * radius;
  float rs2 = r_samples * r_samples;
  float dd = dot(d, d);
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      bool covered;
      if (ortho) {
        float dx = float(x) + 0.5 - cx, dy = float(y) + 0.5 - cy;
        covered = dx * dx + dy * dy <= rs2;
      } else {
        float nx = 2.0 * (float(x) + 0.5) / w - 1.0, ny = 1.0 - 2.0 * (float(y) + 0.5) / h;
        vec3 dir = normalize(forward + nx * params.tan_half_fovy * params.aspect * right + ny * params.tan_half_fovy * up);
        float along = dot(d, dir);
        covered = dd - along * along <= r2;
      }
      if (!covered) continue;
      uint index = base + uint(y) * uint(w) + uint(x);
      // Early out: most samples already hold a nearer particle; skip their atomic.
      if (value < samples[index]) atomicMin(samples[index], value);
    }
  }
  atomicAdd(counters.drawn, 1u);
}

#endif
