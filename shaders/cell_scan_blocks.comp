#version 460
// Process 2, per repetition, step 2 of 3: one workgroup turns the block totals into exclusive
// block offsets (in place), writes the repetition's particle count and the indirect dispatch of
// step 3, and the bucket index: for every PBVR_WORKGROUP_SIZE-th particle, the run holding it, so
// that step 3 searches only the runs between two buckets (the host clears the buckets to
// PBVR_BUCKET_UNSET; one left unset, beyond the buffer or a thread's write budget, widens the search).

#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_buffer_reference : require
#include "shared/limits.h"
#include "shared/records.h"

layout(local_size_x = PBVR_SCAN_SIZE) in;
// (groups x, groups y, 1, particles): the dispatch of cell_generate.comp and its particle count,
// below 2^32 (vk::CellRenderer bounds the cells and the particles per repetition).
layout(std430, binding = 0) writeonly buffer Dispatch { uint dispatch[4]; };
layout(std430, binding = 1) writeonly buffer Buckets { uint buckets[]; };
layout(push_constant) uniform Push { PassConstants pass; };
// The block totals, turned into offsets in place.
#include "arrays.glsl"

#include "scan.glsl"

void main() {
  // item_count = number of blocks; each thread scans a contiguous run of them.
  uint per_thread = (pass.item_count + uint(PBVR_SCAN_SIZE) - 1u) / uint(PBVR_SCAN_SIZE);
  uint begin = gl_LocalInvocationID.x * per_thread;
  uint end = min(begin + per_thread, pass.item_count);
  uint run = 0u;
  for (uint b = begin; b < end; ++b) run += block_element(b).value;
  uint total;
  uint offset = workgroup_exclusive_scan(run, total);
  uint bucket_count = uint(buckets.length());
  uint budget = uint(PBVR_LOOP_BUDGET) / 2u;  // bucket writes of this thread
  for (uint b = begin; b < end; ++b) {
    UintElement block = block_element(b);
    uint value = block.value;
    block.value = offset;
    for (uint k = (offset + uint(PBVR_WORKGROUP_SIZE) - 1u) / uint(PBVR_WORKGROUP_SIZE);
         k * uint(PBVR_WORKGROUP_SIZE) < offset + value && k < bucket_count && budget > 0u; ++k) {
      buckets[k] = b;
      --budget;
    }
    offset += value;
  }
  if (gl_LocalInvocationID.x == 0u) {
    uint groups = (total + uint(PBVR_WORKGROUP_SIZE) - 1u) / uint(PBVR_WORKGROUP_SIZE);
    uint max_x = 65535u;
    dispatch[0] = groups < max_x ? max(groups, 1u) : max_x;
    dispatch[1] = groups < max_x ? 1u : (groups + max_x - 1u) / max_x;
    dispatch[2] = 1u;
    dispatch[3] = total;
  }
}
