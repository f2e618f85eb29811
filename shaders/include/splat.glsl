// Splatting one particle into sample buffer k with a 64-bit atomicMin on (view depth, payload):
// the nearest particle wins (method.md §2). Footprint and coverage: shared/splat_body.h.
// Needs `params`, `samples`, `counters`.
#ifndef PBVR_SPLAT_GLSL
#define PBVR_SPLAT_GLSL

#include "shared/splat_body.h"

void splat(vec3 center, float radius, uint payload, uint k) {
  Footprint f = footprint(center, radius);
  if (f.capped) atomicAdd(counters.capped, 1u);
  if (f.culled) {
    atomicAdd(counters.culled, 1u);
    return;
  }
  uint64_t value = pack_sample(f.depth, payload);
  uint base = k * params.sample_count;
  uint row = params.width * params.subpixel;
  for (int y = f.y0; y <= f.y1; ++y) {
    for (int x = f.x0; x <= f.x1; ++x) {
      if (!covers(f, x, y)) continue;
      uint index = base + uint(y) * row + uint(x);
      // Early out: most samples already hold a nearer particle; skip their atomic.
      if (value < samples[index]) atomicMin(samples[index], value);
    }
  }
  atomicAdd(counters.drawn, 1u);
}

#endif
