#version 460
// Adds the K repetitions of one pass into the per-pixel sums (docs/method.md §2: the depth test has
// happened per repetition, in the sample buffers; only now are they averaged). Each pixel sums
// its L x L samples of every repetition in a fixed order, so the result is deterministic.
// Threads: one per pixel of pass.item_offset .. + item_count: the pass's band of rows (the whole
// image unless it renders in bands), within a distributed render's rows.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_buffer_reference : require
#include "shared/limits.h"
#include "shared/records.h"
#include "method.glsl"

layout(local_size_x = PBVR_WORKGROUP_SIZE) in;
#include "params.glsl"
layout(std430, binding = 1) readonly buffer Table { vec4 tf[]; };
layout(std430, binding = 2) readonly buffer Samples { uint64_t samples[]; };
layout(push_constant) uniform Push { PassConstants pass; };
// Adds into the per-pixel sums.
#include "arrays.glsl"

vec4 table_entry(uint i) { return tf[i]; }

#include "shared/table_body.h"
#include "samples.glsl"

void main() {
  load_params();
  uint index = gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x + gl_GlobalInvocationID.x;
  if (index >= pass.item_count) return;
  uint pixel = pass.item_offset + index;
  uint px = pixel % params.width, py = pixel / params.width;
  uint l = params.subpixel;
  uint row = params.width * l;
  Vec4Out color_sum = sum_element(2u * pixel), depth_sum = sum_element(2u * pixel + 1u);
  vec4 color = color_sum.value;
  vec4 depth = depth_sum.value;
  for (uint sy = 0u; sy < l; ++sy) {
    for (uint sx = 0u; sx < l; ++sx) {
      uint first = sample_index(((py - params.band_first_row) * l + sy) * row + px * l + sx, 0u);
      for (uint k = 0u; k < pass.reps_in_pass; ++k) {
        uint64_t v = samples[first + k];
        if (v == kEmptySample) continue;
        color += vec4(unpack_color(sample_payload(v)), 1.0);
        depth.x += sample_depth(v);
      }
    }
  }
  color_sum.value = color;
  depth_sum.value = depth;
}
