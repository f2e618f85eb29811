#version 460
// The last pass: averages the sums over R repetitions and L x L samples, adds the background
// where no particle was hit, and writes RGBA + depth (core/image/image.h conventions), for the pixels
// pass.item_offset .. + item_count (a distributed render's rows; else the whole image).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_buffer_reference : require
#include "shared/limits.h"
#include "shared/records.h"

layout(local_size_x = PBVR_WORKGROUP_SIZE) in;
#include "params.glsl"
layout(push_constant) uniform Push { PassConstants pass; };
// Reads the per-pixel sums, writes the colours and depths.
#include "arrays.glsl"

void main() {
  load_params();
  uint index = gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x + gl_GlobalInvocationID.x;
  if (index >= pass.item_count) return;
  uint pixel = pass.item_offset + index;
  vec4 color = sum_element(2u * pixel).value;
  float depth_sum = sum_element(2u * pixel + 1u).value.x;
  float total = float(params.repetitions * params.subpixel * params.subpixel);
  float hits = color.a;
  rgba_element(pixel).value = vec4((color.rgb + (total - hits) * params.background) / total, hits / total);
  depth_element(pixel).value = hits > 0.0 ? depth_sum / hits : uintBitsToFloat(0x7F800000u);
}
