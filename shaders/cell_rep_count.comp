#version 460
// Process 2, per repetition, step 1 of 3: each cell's particle count (randomised rounding,
// shared/cell_particle_body.h) and its exclusive prefix within its run of PBVR_CELL_RUN cells,
// one thread per run; the run's total goes to `blocks`.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_buffer_reference : require
#extension GL_EXT_shader_atomic_int64 : require

#include "shared/limits.h"
#include "shared/records.h"
#include "method.glsl"

layout(local_size_x = PBVR_WORKGROUP_SIZE) in;
#include "params.glsl"
layout(std430, binding = 1) readonly buffer Table { vec4 tf[]; };
layout(std430, binding = 2) buffer Counters { RenderCounters counters; };
#define PBVR_SIGMA_BINDING 3
#include "sigma_table.glsl"
layout(push_constant) uniform Push { PassConstants pass; };
// Reads the counts and the key of each cell's random stream, writes the prefixes and run totals.
#include "arrays.glsl"

NodeRecord node_at(uint i) { return node_record_at(i); }
vec4 table_entry(uint i) { return tf[i]; }

#include "shared/table_body.h"
#include "shared/cell_particle_body.h"

void main() {
  load_params();
  uint run = gl_GlobalInvocationID.x;
  uint first = run * uint(PBVR_CELL_RUN);
  if (first >= pass.item_count) return;
  uint end = min(first + uint(PBVR_CELL_RUN), pass.item_count);
  uint total = 0u;
  for (uint cell = first; cell < end; ++cell) {
    prefix_element(cell).value = total;
    CellCount count = count_element(cell).value;
    if (count.sigma_volume > 0.0) {
      uint n = cell_particle_count(count, key_at(cell), pass.repetition_base);
      if (n == params.max_per_cell && counting_band()) atomicAdd(counters.capped, uint64_t(1u));
      total += n;
    }
  }
  block_element(run).value = total;
}
