#version 460
// Particles whose footprint is too large to splat in the thread that placed them
// (splat.glsl: splat_inline_side): one workgroup per particle, its threads striding over the
// footprint's samples. The same footprint, coverage test and atomicMin as an inline splat, so
// the image does not depend on which path drew a particle.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require

#include "shared/limits.h"
#include "shared/records.h"
#include "method.glsl"

layout(local_size_x = PBVR_LARGE_SPLAT_SIZE) in;
#include "params.glsl"
layout(std430, binding = 1) buffer Samples { uint64_t samples[]; };
layout(std430, binding = 2) readonly buffer Large { LargeParticle large[]; };
layout(push_constant) uniform Push { PassConstants pass; };

#include "samples.glsl"
#include "shared/splat_body.h"
#include "depth_test.glsl"

void main() {
  load_params();
  LargeParticle q = large[pass.item_offset + gl_WorkGroupID.x];
  Footprint f = footprint(vec3(q.center[0], q.center[1], q.center[2]), q.radius);
  uint64_t value = pack_sample(f.depth, q.payload);
  int w = f.x1 - f.x0 + 1;
  int n = w * (f.y1 - f.y0 + 1);
  // At most sample_count / PBVR_LARGE_SPLAT_SIZE iterations per thread.
  for (int i = int(gl_LocalInvocationID.x); i < n; i += PBVR_LARGE_SPLAT_SIZE) {
    int x = f.x0 + i % w;
    int y = f.y0 + i / w;
    if (covers(f, x, y)) depth_test(sample_index(band_sample(x, y), q.sample_buffer), value);
  }
}
