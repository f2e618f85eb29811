#version 460
// Process 2's count pass, once per TF change: each cell's integral of sigma and the bounds its
// samplers need (shared/cell_particle_body.h count_cell). One thread per cell.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_buffer_reference : require
#include "shared/limits.h"
#include "shared/records.h"
#include "method.glsl"
#include "cell_type.glsl"

layout(local_size_x = PBVR_WORKGROUP_SIZE) in;
#include "params.glsl"
layout(std430, binding = 1) readonly buffer Table { vec4 tf[]; };
#define PBVR_SIGMA_BINDING 2
#include "sigma_table.glsl"
layout(push_constant) uniform Push { PassConstants pass; };
// Reads the nodes, cells and connectivity, writes the counts.
#include "arrays.glsl"
#include "cell_record.glsl"

NodeRecord node_at(uint i) { return node_record_at(i); }
vec4 table_entry(uint i) { return tf[i]; }

#include "shared/table_body.h"
#include "shared/cell_particle_body.h"

void main() {
  load_params();
  uint local = gl_GlobalInvocationID.x;
  if (local >= pass.item_count) return;
  uint cell = pass.item_offset + local;
  count_element(cell).value = count_cell(cell_record(cell));
}
