#version 460
// Point-rasterisation variant of shaders/node_splat.comp (benchmark only, raster_bench.cpp): one
// vertex per node, one draw per repetition. The particle and its footprint come from the same
// shared bodies as the compute splat; the point is a square holding every sample the footprint
// tests, and raster_particle.frag keeps exactly those that covers() accepts. The depth buffer
// (test LESS) picks the nearest particle, as the compute splat's atomicMin does.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

#include "shared/records.h"
#include "raster_records.h"
#include "method.glsl"

#include "params.glsl"
layout(std430, binding = 1) readonly buffer Table { vec4 tf[]; };
layout(std430, binding = 2) readonly buffer Nodes { NodeRecord nodes[]; };
layout(std430, binding = 3) readonly buffer Corners { CornerRecord corners[]; };
layout(std430, binding = 4) readonly buffer Cells { CellRecord cells[]; };
layout(std430, binding = 5) readonly buffer Connectivity { uint connectivity[]; };
layout(push_constant) uniform Push { RasterConstants pass; };

NodeRecord node_at(uint i) { return nodes[i]; }
vec4 node_point(uint i) { return vec4(nodes[i].x, nodes[i].y, nodes[i].z, nodes[i].scalar); }
CornerRecord corner_at(uint c) { return corners[c]; }
CellRecord cell_at(uint e) { return cells[e]; }
uint connectivity_at(uint k) { return connectivity[k]; }
vec4 table_entry(uint i) { return tf[i]; }

#include "shared/table_body.h"
#include "shared/node_particle_body.h"
#include "shared/splat_body.h"
#include "raster_point_body.h"

// What covers() reads of the footprint, constant over the point.
layout(location = 0) flat out vec4 v_offset;  // offset_right, offset_up, depth, radius
layout(location = 1) flat out vec4 v_ray;     // a0, a1, b0, b1
layout(location = 2) flat out vec3 v_center;  // cx, cy, r_samples
layout(location = 3) flat out ivec4 v_range;  // x0, x1, y0, y1
layout(location = 4) flat out uint v_payload;

void main() {
  load_params();
  // No particle: a point outside the clip volume, which is discarded before rasterisation.
  gl_Position = vec4(0.0, 0.0, 2.0, 1.0);
  gl_PointSize = 1.0;
  uint node = uint(gl_VertexIndex);
  NodeRecord n = nodes[node];
  NodeParticleSize size = node_particle_size(n);
  if (size.status != kParticleDrawn) return;
  NodeParticle p = place_node_particle(n, size, node, pass.repetition);
  if (p.status != kParticleDrawn) return;
  Footprint f = footprint(p.center, p.radius);
  if (f.culled) return;
  gl_Position = vec4((f.cx + pass.margin) * pass.ndc_scale_x - 1.0, (f.cy + pass.margin) * pass.ndc_scale_y - 1.0,
                     f.depth * pass.depth_scale, 1.0);
  gl_PointSize = point_size(f);
  v_offset = vec4(f.offset_right, f.offset_up, f.depth, f.radius);
  v_ray = vec4(f.a0, f.a1, f.b0, f.b1);
  v_center = vec3(f.cx, f.cy, f.r_samples);
  v_range = ivec4(f.x0, f.x1, f.y0, f.y1);
  v_payload = node_payload(p.scalar, vec3(0.0));
}
