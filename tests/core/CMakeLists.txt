# One executable for all core tests; every *_test.cpp here is part of it.
file(GLOB PBVR_CORE_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
add_executable(pbvr_core_tests ${PBVR_CORE_TEST_SOURCES} test_util.cpp)
pbvr_target(pbvr_core_tests)
target_link_libraries(pbvr_core_tests PRIVATE pbvr_core GTest::gtest_main nlohmann_json::nlohmann_json ZLIB::ZLIB)
if(PBVR_WITH_OPENVDB)
  target_link_libraries(pbvr_core_tests PRIVATE OpenVDB::openvdb)
endif()
target_compile_definitions(pbvr_core_tests PRIVATE
  PBVR_DATA_DIR="${PBVR_DATA_DIR}"
  PBVR_CLI="$<TARGET_FILE:pbvr>")
add_dependencies(pbvr_core_tests pbvr)
gtest_discover_tests(pbvr_core_tests DISCOVERY_TIMEOUT 120 PROPERTIES LABELS core)
