#version 460
// Process 2, cell particles, per repetition: each cell draws its count (randomised rounding),
// places its particles with the configured sampler (shared/cell_particle_body.h) and splats them
// with the user's radius and the colour of the scalar at the particle. One thread per cell loops
// over the pass's repetitions; cells whose count is 0 (alpha = 0) stop at once. Nothing is
// stored between repetitions.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require

#include "shared/limits.h"
#include "shared/records.h"
#include "method.glsl"

layout(local_size_x = PBVR_WORKGROUP_SIZE) in;
layout(std430, binding = 0) readonly buffer Params { RenderParams params; };
layout(std430, binding = 1) readonly buffer Table { vec4 tf[]; };
layout(std430, binding = 2) readonly buffer Nodes { NodeRecord nodes[]; };
layout(std430, binding = 3) readonly buffer Cells { CellParticleRecord cells[]; };
layout(std430, binding = 4) readonly buffer Connectivity { uint connectivity[]; };
layout(std430, binding = 5) readonly buffer Counts { CellCount counts[]; };
layout(std430, binding = 6) buffer Samples { uint64_t samples[]; };
layout(std430, binding = 7) buffer Counters { RenderCounters counters; };
layout(push_constant) uniform Push { PassConstants pass; };

NodeRecord node_at(uint i) { return nodes[i]; }
uint connectivity_at(uint k) { return connectivity[k]; }
vec4 table_entry(uint i) { return tf[i]; }

#include "shared/table_body.h"
#include "shared/cell_particle_body.h"
#include "samples.glsl"
#include "splat.glsl"

void main() {
  uint local = gl_GlobalInvocationID.x;
  if (local >= pass.item_count) return;
  uint cell = pass.item_offset + local;
  CellCount count = counts[cell];
  if (!(count.sigma_volume > 0.0)) {
    if (cells[cell].usable != 0u) atomicAdd(counters.skipped_alpha, pass.reps_in_pass);
    return;
  }
  CellParticleRecord rec = cells[cell];
  CellNodes c = load_cell(rec);
  for (uint k = 0u; k < pass.reps_in_pass; ++k) {
    uint repetition = pass.repetition_base + k;
    uint n = cell_particle_count(count, cell, repetition);
    if (n == params.max_per_cell) atomicAdd(counters.capped, 1u);
    for (uint i = 0u; i < n; ++i) {
      CellParticle p = cell_particle(c, rec, count, cell, repetition, i);
      splat(p.center, params.cell_radius, pack_color(tf_lookup(p.scalar).rgb), k);
    }
  }
}
