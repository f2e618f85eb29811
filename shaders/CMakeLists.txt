# One compute shader per pass. Formulas shared with C++ live in shaders/shared/*.h (the subset
# both C++20 and GLSL 4.60 accept); GLSL-only helpers in shaders/include/*.glsl.
pbvr_add_shaders(pbvr_shaders
  NAMESPACE pbvr::shaders
  SOURCES fill.comp node_splat.comp accumulate.comp resolve.comp cell_count.comp cell_rep_count.comp cell_scan_blocks.comp cell_generate.comp large_splat.comp
  INCLUDE_DIRS "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/include")
