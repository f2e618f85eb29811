// The one cell type of the mesh, when it has one, as a specialisation constant (0: several
// types): the compiler then drops every branch of the other types, which a CPU implementation
// (lavapipe) would otherwise run for every particle, masked. vk::common_cell_type sets it.
#ifndef PBVR_CELL_TYPE_GLSL
#define PBVR_CELL_TYPE_GLSL

layout(constant_id = PBVR_SPEC_CELL_TYPE) const uint kMeshCellType = 0u;

// A record's type, constant when the mesh has one.
uint mesh_cell_type(uint type) { return kMeshCellType != 0u ? kMeshCellType : type; }

#endif
