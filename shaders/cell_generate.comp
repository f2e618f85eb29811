#version 460
// Process 2, per repetition, step 3 of 3: one thread per particle (dispatched indirectly with
// the repetition's count) finds its cell by binary search over the run offsets (between two
// buckets of the index cell_scan_blocks.comp writes) and the in-run prefixes, places the
// particle with the configured sampler from (cell, repetition, index, seed) and splats it into
// the pass's sample buffer of this repetition. Every thread has a particle,
// so no lane idles on empty cells.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_buffer_reference : require
#extension GL_EXT_shader_atomic_int64 : require
#extension GL_KHR_shader_subgroup_arithmetic : require

#include "shared/limits.h"
#include "shared/records.h"
#include "method.glsl"
#include "cell_type.glsl"

layout(local_size_x = PBVR_WORKGROUP_SIZE) in;
#include "params.glsl"
layout(std430, binding = 1) readonly buffer Table { vec4 tf[]; };
layout(std430, binding = 2) readonly buffer Dispatch { uint dispatch[4]; };
layout(std430, binding = 3) buffer Samples { uint64_t samples[]; };
layout(std430, binding = 4) buffer Counters { RenderCounters counters; };
#define PBVR_SIGMA_BINDING 5
#include "sigma_table.glsl"
layout(push_constant) uniform Push { PassConstants pass; };
#define PBVR_LARGE_BINDING 6
layout(std430, binding = 7) readonly buffer Buckets { uint buckets[]; };
// Reads the nodes, cells, connectivity, counts, prefixes, run offsets and cell keys.
#include "arrays.glsl"
#include "cell_record.glsl"

NodeRecord node_at(uint i) { return node_record_at(i); }
vec4 table_entry(uint i) { return tf[i]; }

#include "shared/table_body.h"
#include "shared/cell_particle_body.h"
#include "samples.glsl"
#include "splat.glsl"

void main() {
  load_params();
  uint particle = gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x + gl_GlobalInvocationID.x;
  if (particle >= dispatch[3]) return;
  // The last run whose offset is <= particle, then the last cell in it whose prefix is. The run
  // lies between the runs holding the bucket starts before and after it (cell_scan_blocks.comp).
  uint run_count = (pass.item_count + uint(PBVR_CELL_RUN) - 1u) / uint(PBVR_CELL_RUN);
  uint lo = 0u, hi = run_count - 1u;
  uint bucket = particle / uint(PBVR_WORKGROUP_SIZE);
  uint bucket_count = uint(buckets.length());
  if (bucket < bucket_count && buckets[bucket] != PBVR_BUCKET_UNSET) lo = buckets[bucket];
  if (bucket + 1u < bucket_count && buckets[bucket + 1u] != PBVR_BUCKET_UNSET) hi = buckets[bucket + 1u];
  while (lo < hi) {
    uint mid = (lo + hi + 1u) / 2u;
    if (block_element(mid).value <= particle) lo = mid;
    else hi = mid - 1u;
  }
  uint run = lo;
  uint local = particle - block_element(run).value;
  uint first = run * uint(PBVR_CELL_RUN);
  lo = first;
  hi = min(first + uint(PBVR_CELL_RUN), pass.item_count) - 1u;
  while (lo < hi) {
    uint mid = (lo + hi + 1u) / 2u;
    if (prefix_element(mid).value <= local) lo = mid;
    else hi = mid - 1u;
  }
  uint cell = lo;
  uint index = local - prefix_element(cell).value;
  CellParticleRecord rec = cell_record(cell);
  CellParticle p = cell_particle(load_cell(rec), rec, count_element(cell).value, key_at(cell), pass.repetition_base, index);
  splat(p.center, params.cell_radius, pack_color(tf_lookup(p.scalar).rgb), pass.sample_buffer, splat_inline_side(1u));
  flush_splat_counts();
}
