#version 460
// Process 1, node particles (method.md §3; patent claims 1-3, 6, 7): one particle per node and
// repetition. Its opacity and radius come from the node's scalar through the TF table, here on
// the device, so a TF change re-runs only this pass. Its position is drawn, from a hash of
// (node, repetition, seed), uniformly in the node's share of one of its cells (picked with
// probability V_E / k_E over V_i^dual): the particles of one repetition are then independent
// and their average over repetitions converges to the integral instead of freezing on the
// lattice. Threads: x = node, y = repetition within the pass.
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
layout(std430, binding = 3) readonly buffer Corners { CornerRecord corners[]; };
layout(std430, binding = 4) readonly buffer Cells { CellRecord cells[]; };
layout(std430, binding = 5) readonly buffer Connectivity { uint connectivity[]; };
layout(std430, binding = 6) buffer Samples { uint64_t samples[]; };
layout(std430, binding = 7) buffer Counters { RenderCounters counters; };
layout(std430, binding = 8) readonly buffer Gradients { vec4 gradients[]; };
layout(push_constant) uniform Push { PassConstants pass; };

#include "samples.glsl"
#include "splat.glsl"

void main() {
  uint local = gl_GlobalInvocationID.x;
  if (local >= pass.item_count) return;
  uint node = pass.item_offset + local;
  uint k = gl_GlobalInvocationID.y;
  uint repetition = pass.repetition_base + k;
  NodeRecord n = nodes[node];
  if (n.dimension == 0u) return;
  float alpha = clamp_alpha(tf_lookup(n.scalar).a);
  uint stream = random_stream(node, repetition, params.seed);
  if (!(alpha > 0.0)) {
    atomicAdd(counters.skipped_alpha, 1u);
    return;
  }
  // Radius by the dimension of the node's cells (method.md §5).
  float radius;
  if (n.dimension == 3u) {
    radius = node_radius(alpha, 1.0 / n.measure, params.dt);
  } else if (n.dimension == 2u) {
    radius = slab_radius(alpha, n.measure, params.dt);
  } else {
    // Rods: the radius drops out of the density, so it is the user's, and the TF opacity is
    // the probability that the node's particle is drawn.
    if (uniform_open(random_draw(stream, 5u)) >= alpha) return;
    radius = params.line_radius;
  }
  // The node's share of one of its cells.
  float pick = uniform_open(random_draw(stream, 0u));
  uint c = n.corner_begin;
  uint last = n.corner_begin + n.corner_count - 1u;
  while (c < last && corners[c].cdf < pick) ++c;
  uint cell = corners[c].cell_corner >> 3;
  int corner = int(corners[c].cell_corner & 7u);
  CellRecord rec = cells[cell];
  vec3 pc = corner_sample(int(rec.type), corner, uniform_open(random_draw(stream, 1u)), uniform_open(random_draw(stream, 2u)),
                          uniform_open(random_draw(stream, 3u)), uniform_open(random_draw(stream, 4u)));
  ShapeWeights w = shape_weights(int(rec.type), pc);
  vec3 center = vec3(0.0);
  for (uint j = 0u; j < 8u; ++j) {
    if (w.n[j] == 0.0) continue;
    NodeRecord m = nodes[connectivity[rec.first + j]];
    center += w.n[j] * vec3(m.x, m.y, m.z);
  }
  if (n.dimension == 1u && params.line_radius <= 0.0) {
    // Rod radius given in pixels: the footprint at the particle's depth.
    vec3 eye = vec3(params.eye[0], params.eye[1], params.eye[2]);
    float z = dot(center - eye, vec3(params.forward[0], params.forward[1], params.forward[2]));
    float scale = params.orthographic != 0u ? params.half_height : max(z, params.near_depth) * params.tan_half_fovy;
    radius = params.line_radius_px * 2.0 * scale / float(params.height);
  }
  uint payload = params.shading != 0u ? shaded_payload(n.scalar, gradients[node].xyz) : floatBitsToUint(n.scalar);
  splat(center, radius, payload, k);
}
