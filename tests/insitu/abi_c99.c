/* pbvr.h as a C solver compiles it: strict C99, warnings as errors (tests/insitu/CMakeLists.txt).
 * Reports the struct sizes C sees and what its INIT macros give, for abi_test.cpp to compare. */
#include <stddef.h>

#include "pbvr.h"

size_t pbvr_c99_size(int which);
uint32_t pbvr_c99_init_size(int which);

/* 0 array, 1 field, 2 mesh, 3 state, 4 options. */
size_t pbvr_c99_size(int which) {
  switch (which) {
    case 0: return sizeof(pbvr_array);
    case 1: return sizeof(pbvr_field);
    case 2: return sizeof(pbvr_mesh);
    case 3: return sizeof(pbvr_state);
    case 4: return sizeof(pbvr_options);
    default: return 0;
  }
}

uint32_t pbvr_c99_init_size(int which) {
  pbvr_field field = PBVR_FIELD_INIT;
  pbvr_mesh mesh = PBVR_MESH_INIT;
  pbvr_state state = PBVR_STATE_INIT;
  pbvr_options options = PBVR_OPTIONS_INIT;
  switch (which) {
    case 1: return field.struct_size;
    case 2: return mesh.struct_size;
    case 3: return state.struct_size;
    case 4: return options.struct_size + (uint32_t)options.width + (uint32_t)options.mode;
    default: return 0;
  }
}
