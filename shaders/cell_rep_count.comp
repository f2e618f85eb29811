#version 460
// Process 2, per repetition, step 1 of 3: each cell's particle count (randomised rounding,
// shared/cell_particle_body.h), and its exclusive prefix within its block of PBVR_SCAN_SIZE
// cells; the block's total goes to `blocks`.
#extension GL_GOOGLE_include_directive : require

#include "shared/limits.h"
#include "shared/records.h"
#include "method.glsl"

layout(local_size_x = PBVR_SCAN_SIZE) in;
layout(std430, binding = 0) readonly buffer Params { RenderParams params; };
layout(std430, binding = 1) readonly buffer Table { vec4 tf[]; };
layout(std430, binding = 2) readonly buffer Nodes { NodeRecord nodes[]; };
layout(std430, binding = 3) readonly buffer Counts { CellCount counts[]; };
layout(std430, binding = 4) writeonly buffer Prefix { uint prefix[]; };
layout(std430, binding = 5) writeonly buffer Blocks { uint blocks[]; };
layout(std430, binding = 6) buffer Counters { RenderCounters counters; };
layout(std430, binding = 7) readonly buffer Moments { vec4 moments[]; };
layout(push_constant) uniform Push { PassConstants pass; };

NodeRecord node_at(uint i) { return nodes[i]; }
uint connectivity_at(uint k) { return 0u; }
vec4 table_entry(uint i) { return tf[i]; }
vec4 sigma_moment(uint k) { return moments[k]; }

#include "shared/table_body.h"
#include "shared/cell_particle_body.h"
#include "scan.glsl"

void main() {
  uint cell = gl_GlobalInvocationID.x;
  uint n = 0u;
  if (cell < pass.item_count) {
    CellCount count = counts[cell];
    if (count.sigma_volume > 0.0) {
      n = cell_particle_count(count, cell, pass.repetition_base);
      if (n == params.max_per_cell) atomicAdd(counters.capped, 1u);
    }
  }
  uint total;
  uint before = workgroup_exclusive_scan(n, total);
  if (cell < pass.item_count) prefix[cell] = before;
  if (gl_LocalInvocationID.x == 0u) blocks[gl_WorkGroupID.x] = total;
}
