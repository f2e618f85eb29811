#version 460
// Fills a uint buffer with a value: the smallest real pass, used to clear sample buffers and to
// prove the shader build path (compile at build time, embed, run). Push constants: count, value.
#extension GL_GOOGLE_include_directive : require
#include "shared/limits.h"

layout(local_size_x = PBVR_WORKGROUP_SIZE) in;
layout(std430, binding = 0) writeonly buffer Target { uint words[]; };
layout(push_constant) uniform Push { uint count; uint value; } push;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i < push.count) words[i] = push.value;
}
