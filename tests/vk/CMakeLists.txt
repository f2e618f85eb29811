# Vulkan tests: they run on whatever device the machine has (lavapipe in CI) with validation on;
# a validation message fails the test.
file(GLOB PBVR_VK_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
add_executable(pbvr_vk_tests ${PBVR_VK_TEST_SOURCES} vk_test_util.cpp ../core/test_util.cpp)
pbvr_target(pbvr_vk_tests)
target_link_libraries(pbvr_vk_tests PRIVATE pbvr_vk pbvr_shaders pbvr_bench_util GTest::gtest_main nlohmann_json::nlohmann_json TBB::tbb)
target_compile_definitions(pbvr_vk_tests PRIVATE PBVR_DATA_DIR="${PBVR_DATA_DIR}" PBVR_CLI="$<TARGET_FILE:pbvr>")
add_dependencies(pbvr_vk_tests pbvr)
gtest_discover_tests(pbvr_vk_tests DISCOVERY_TIMEOUT 120 PROPERTIES LABELS "vk;gpu")
