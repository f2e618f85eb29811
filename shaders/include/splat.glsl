// Splatting one particle into sample buffer k (depth_test.glsl); footprint and coverage:
// shared/splat_body.h. Needs `params`, `pass`, `samples`, `counters`, and PBVR_LARGE_BINDING, the binding
// of the queue of large particles (large_splat.comp).
#ifndef PBVR_SPLAT_GLSL
#define PBVR_SPLAT_GLSL

#include "shared/splat_body.h"
#include "depth_test.glsl"

layout(std430, binding = PBVR_LARGE_BINDING) writeonly buffer LargeQueue { LargeParticle large_queue[]; };

// The widest footprint (in samples, either side) a thread splats itself when it splats
// `particles` of them: the sample loop of one particle then runs at most side^2 + 1 times for
// the SIMD group, so `particles` of them stay within PBVR_LOOP_BUDGET.
int splat_inline_side(uint particles) { return max(int(sqrt(float(PBVR_LOOP_BUDGET / max(particles, 1u)))) - 2, 1); }

// What this thread's splats counted (and the particles it skipped for zero opacity), added to the
// counters by flush_splat_counts(), summed over the subgroup first: every thread of a pass adds
// to the same few addresses, and an atomic per particle, or even per thread, makes the threads
// (the cores, on a CPU implementation) queue for them. Needs GL_KHR_shader_subgroup_arithmetic.
uint splat_drawn = 0u;
uint splat_capped = 0u;
uint splat_culled = 0u;
uint splat_skipped = 0u;
uint splat_tested = 0u;

// Called by every thread that counted, in the same place.
void flush_splat_counts() {
  uint drawn = subgroupAdd(splat_drawn), capped = subgroupAdd(splat_capped);
  uint culled = subgroupAdd(splat_culled), skipped = subgroupAdd(splat_skipped);
  // In float: a subgroup's footprints may pass 2^32 samples, and a statistic needs no more.
  float tested = subgroupAdd(float(splat_tested));
  if (!subgroupElect()) return;
  if (tested != 0.0) atomicAdd(counters.samples_tested, uint64_t(tested));
  if (drawn != 0u) atomicAdd(counters.drawn, uint64_t(drawn));
  if (capped != 0u) atomicAdd(counters.capped, uint64_t(capped));
  if (culled != 0u) atomicAdd(counters.culled, uint64_t(culled));
  if (skipped != 0u) atomicAdd(counters.skipped_alpha, uint64_t(skipped));
}

void splat(vec3 center, float radius, uint payload, uint k, int inline_side) {
  Footprint f = footprint(center, radius);
  bool counting = counting_band();
  if (f.capped && counting) ++splat_capped;
  if (f.culled) {
    if (counting) ++splat_culled;
    return;
  }
  if (counting) ++splat_drawn;
  if (f.y0 > f.y1) return;  // not in this band
  if (f.x0 <= f.x1) splat_tested += uint(f.x1 - f.x0 + 1) * uint(f.y1 - f.y0 + 1);
  if (f.x1 - f.x0 >= inline_side || f.y1 - f.y0 >= inline_side) {
    // Queued; a queue too short for the pass is seen by the host, which enlarges it and runs
    // the pass again.
    uint slot = atomicAdd(counters.large, 1u);
    if (slot < uint(large_queue.length())) {
      large_queue[slot] = LargeParticle(float[3](center.x, center.y, center.z), radius, payload, k, 0u, 0u);
    }
    return;
  }
  uint64_t value = pack_sample(f.depth, payload);
  // One loop over the footprint's samples, row by row: a SIMD group then runs as many
  // iterations as its largest footprint has samples, not its tallest footprint's rows times its
  // widest footprint's columns.
  if (f.x0 > f.x1 || f.y0 > f.y1) return;
  int x = f.x0, y = f.y0;
  while (y <= f.y1) {
    if (covers(f, x, y)) depth_test(sample_index(band_sample(x, y), k), value);
    bool wrap = x == f.x1;
    x = wrap ? f.x0 : x + 1;
    y = wrap ? y + 1 : y;
  }
}

#endif
