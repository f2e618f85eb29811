// Process 2's cell records, their type constant when the mesh has one (cell_type.glsl). Needs
// arrays.glsl.
#ifndef PBVR_CELL_RECORD_GLSL
#define PBVR_CELL_RECORD_GLSL

CellParticleRecord cell_record(uint e) {
  CellParticleRecord r = cell_particle_record_at(e);
  r.type = mesh_cell_type(r.type);
  return r;
}

#endif
