add_executable(pbvr_core_tests
  geometry_test.cpp)
pbvr_target(pbvr_core_tests)
target_link_libraries(pbvr_core_tests PRIVATE pbvr_core GTest::gtest_main)
target_compile_definitions(pbvr_core_tests PRIVATE PBVR_DATA_DIR="${PBVR_DATA_DIR}")
gtest_discover_tests(pbvr_core_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core)
