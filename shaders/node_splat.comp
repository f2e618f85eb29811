#version 460
// Process 1, node particles: one particle per node and repetition (shared/node_particle_body.h),
// splatted into the pass's sample buffer for its repetition. One thread per node loops over the
// pass's repetitions: on CPU implementations (lavapipe) the cost of a workgroup dwarfs that of a
// small particle, so fewer, longer threads win; on GPUs the node count alone fills the device.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_EXT_buffer_reference : require

#include "shared/limits.h"
#include "shared/records.h"
#include "method.glsl"
#include "cell_type.glsl"

layout(local_size_x = PBVR_WORKGROUP_SIZE) in;
#include "params.glsl"
layout(std430, binding = 1) readonly buffer Table { vec4 tf[]; };
layout(std430, binding = 2) buffer Samples { uint64_t samples[]; };
layout(std430, binding = 3) buffer Counters { RenderCounters counters; };
layout(push_constant) uniform Push { PassConstants pass; };
#define PBVR_LARGE_BINDING 4
// The mesh arrays (arrays.glsl): the node records, read as pairs of vec4 (x, y, z, scalar), then
// (measure, dimension, corner_begin, corner_count) as bits: a CPU implementation loads a vector
// in one loop over the SIMD lanes, a struct field by field, a loop each; the nodes' shares of
// their cells (corners), the cells, the connectivity, the gradients, the key of each node's
// random stream (its index, or its global id on a rank of a distributed run), and the nodes in
// the order this pass visits them (core::NodeParticles::order).
#include "arrays.glsl"

NodeRecord node_at(uint i) {
  NodeWords w = node_words_at(i);
  vec4 a = w.words[0];
  uvec4 b = floatBitsToUint(w.words[1]);
  return NodeRecord(a.x, a.y, a.z, a.w, uintBitsToFloat(b.x), b.y, b.z, b.w);
}
vec4 node_point(uint i) { return node_words_at(i).words[0]; }
// With one cell type whose cells list their nodes in order (cell e's at e n, n = kMeshCellNodes;
// vk/node_renderer.cpp), no cell record is read.
layout(constant_id = PBVR_SPEC_CELL_NODES) const uint kMeshCellNodes = 0u;
CellRecord cell_at(uint e) {
  if (kMeshCellNodes != 0u) return CellRecord(kMeshCellType, e * kMeshCellNodes);
  CellRecord c = cell_record_at(e);
  c.type = mesh_cell_type(c.type);
  return c;
}
vec4 table_entry(uint i) { return tf[i]; }

#include "shared/table_body.h"
#include "shared/node_particle_body.h"
#include "samples.glsl"
#include "splat.glsl"

void main() {
  uint local = gl_GlobalInvocationID.x;
  if (local >= pass.item_count) return;
  load_params();
  uint node = order_at(pass.item_offset + local);
  NodeRecord n = node_at(node);
  NodeParticleSize size = node_particle_size(n);
  if (size.status == kAlphaZero && counting_band()) splat_skipped = pass.reps_in_pass;
  if (size.status == kParticleDrawn) {
    // The colour of the node's particles: one per node, or each particle's own.
    bool per_particle = params.node_tf_at_particle != 0u;
    vec3 normal = params.shading != 0u ? gradient_at(node).xyz : vec3(0.0);
    uint payload = per_particle ? 0u : node_payload(n.scalar, normal);
    int inline_side = splat_inline_side(pass.reps_in_pass);
    uint key = key_at(node);
    uint transparent = 0u;
    for (uint k = 0u; k < pass.reps_in_pass; ++k) {
      NodeParticle p = place_node_particle(n, size, key, pass.repetition_base + k);
      if (p.status == kParticleDrawn) splat(p.center, p.radius, per_particle ? node_payload(p.scalar, normal) : payload, k, inline_side);
      else if (p.status == kAlphaZero) ++transparent;
    }
    if (counting_band()) splat_skipped += transparent;
  }
  flush_splat_counts();
}
