// The sample buffers: K repetitions of W L x H L packed (depth, payload) values (method.md §2),
// 0xFFFFFFFFFFFFFFFF where nothing was drawn. The payload is the particle's scalar (float bits),
// or, with shading, its table coordinate (16 bits) and octahedral normal (2 x 8 bits).
// Needs `params` and table_body.h.
#ifndef PBVR_SAMPLES_GLSL
#define PBVR_SAMPLES_GLSL

const uint64_t kEmptySample = 0xFFFFFFFFFFFFFFFFul;

uint64_t pack_sample(float depth, uint payload) { return (uint64_t(floatBitsToUint(depth)) << 32) | uint64_t(payload); }
float sample_depth(uint64_t v) { return uintBitsToFloat(uint(v >> 32)); }
uint sample_payload(uint64_t v) { return uint(v & 0xFFFFFFFFul); }

// Octahedral normal encoding (Cigolle et al. 2014), 8 bits per axis.
vec2 octahedral(vec3 n) {
  n /= abs(n.x) + abs(n.y) + abs(n.z);
  vec2 p = n.xy;
  if (n.z < 0.0) p = (1.0 - abs(n.yx)) * vec2(n.x >= 0.0 ? 1.0 : -1.0, n.y >= 0.0 ? 1.0 : -1.0);
  return p;
}
vec3 from_octahedral(vec2 p) {
  vec3 n = vec3(p, 1.0 - abs(p.x) - abs(p.y));
  if (n.z < 0.0) n.xy = (1.0 - abs(n.yx)) * vec2(n.x >= 0.0 ? 1.0 : -1.0, n.y >= 0.0 ? 1.0 : -1.0);
  return normalize(n);
}

uint shaded_payload(float s, vec3 normal) {
  uint q = uint(round(table_coordinate(s) * 65535.0));
  vec2 o = clamp(octahedral(normal) * 0.5 + 0.5, 0.0, 1.0);
  return (q << 16) | (uint(round(o.x * 255.0)) << 8) | uint(round(o.y * 255.0));
}

#endif
