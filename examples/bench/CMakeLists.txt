# Benchmarks (not tests): warm-up, several runs, medians, a JSON report.
add_library(pbvr_bench_util STATIC bench_util.cpp)
pbvr_target(pbvr_bench_util)
target_link_libraries(pbvr_bench_util PUBLIC pbvr_core nlohmann_json::nlohmann_json)

add_executable(pbvr_bench_reference reference_bench.cpp)
pbvr_target(pbvr_bench_reference)
target_link_libraries(pbvr_bench_reference PRIVATE pbvr_bench_util)
target_compile_definitions(pbvr_bench_reference PRIVATE PBVR_DATA_DIR="${PBVR_DATA_DIR}")

if(NOT PBVR_CORE_ONLY)
  add_executable(pbvr_bench_node node_bench.cpp)
  pbvr_target(pbvr_bench_node)
  target_link_libraries(pbvr_bench_node PRIVATE pbvr_bench_util pbvr_vk)
  target_compile_definitions(pbvr_bench_node PRIVATE PBVR_DATA_DIR="${PBVR_DATA_DIR}")
endif()
