# Benchmarks (not tests): warm-up, several runs, medians, a JSON report.
# The benchmarks run as the pbvr command does (examples/cli/huge_pages.h).
add_library(pbvr_bench_util STATIC bench_util.cpp stability_scenes.cpp ../cli/huge_pages.cpp)
pbvr_target(pbvr_bench_util)
target_link_libraries(pbvr_bench_util PUBLIC pbvr_core nlohmann_json::nlohmann_json)

add_executable(pbvr_bench_reference reference_bench.cpp)
pbvr_target(pbvr_bench_reference)
target_link_libraries(pbvr_bench_reference PRIVATE pbvr_bench_util)
target_compile_definitions(pbvr_bench_reference PRIVATE PBVR_DATA_DIR="${PBVR_DATA_DIR}")

add_executable(pbvr_bench_node node_bench.cpp)
pbvr_target(pbvr_bench_node)
target_link_libraries(pbvr_bench_node PRIVATE pbvr_bench_util pbvr_vk)
target_compile_definitions(pbvr_bench_node PRIVATE PBVR_DATA_DIR="${PBVR_DATA_DIR}")

# The patent's Fig. 3, node against cell particles.
add_executable(pbvr_bench_modes modes_bench.cpp)
pbvr_target(pbvr_bench_modes)
target_link_libraries(pbvr_bench_modes PRIVATE pbvr_bench_util pbvr_vk)
target_compile_definitions(pbvr_bench_modes PRIVATE PBVR_DATA_DIR="${PBVR_DATA_DIR}")

# Speed against accuracy, every mode x R x L, and --auto.
add_executable(pbvr_bench_sweep sweep_bench.cpp)
pbvr_target(pbvr_bench_sweep)
target_link_libraries(pbvr_bench_sweep PRIVATE pbvr_bench_util pbvr_vk)
target_compile_definitions(pbvr_bench_sweep PRIVATE PBVR_DATA_DIR="${PBVR_DATA_DIR}")

# The depth composite across MPI ranks (run under mpirun).
if(MPI_C_FOUND)
  add_executable(pbvr_bench_composite composite_bench.cpp)
  pbvr_target(pbvr_bench_composite)
  target_link_libraries(pbvr_bench_composite PRIVATE pbvr_bench_util pbvr_insitu)
endif()

# Point rasterisation against the compute splat. Its shaders include the shared bodies
# but stay out of the production shader library.
pbvr_add_shaders(pbvr_bench_raster_shaders
  NAMESPACE pbvr::bench::shaders
  SOURCES raster_particle.vert raster_particle.frag
  INCLUDE_DIRS "${PROJECT_SOURCE_DIR}/shaders" "${PROJECT_SOURCE_DIR}/shaders/include" "${CMAKE_CURRENT_SOURCE_DIR}")
add_executable(pbvr_bench_raster raster_bench.cpp)
pbvr_target(pbvr_bench_raster)
target_link_libraries(pbvr_bench_raster PRIVATE pbvr_bench_util pbvr_vk pbvr_shaders pbvr_bench_raster_shaders)
target_compile_definitions(pbvr_bench_raster PRIVATE PBVR_DATA_DIR="${PBVR_DATA_DIR}")

# How every phase grows with the mesh, 0.4M to 50M cells (one child process per case).
add_executable(pbvr_bench_scale scale_bench.cpp)
pbvr_target(pbvr_bench_scale)
target_link_libraries(pbvr_bench_scale PRIVATE pbvr_bench_util pbvr_vk)

# The benchmark box as a .vtu, for other renderers' harnesses (kvs_side_by_side.py).
add_executable(pbvr_bench_box write_box.cpp)
pbvr_target(pbvr_bench_box)
target_link_libraries(pbvr_bench_box PRIVATE pbvr_bench_util)

# The stability suite's scenes as files, for benchmarks that run the pbvr command (auto_bench.py).
add_executable(pbvr_bench_stability write_stability.cpp)
pbvr_target(pbvr_bench_stability)
target_link_libraries(pbvr_bench_stability PRIVATE pbvr_bench_util)
