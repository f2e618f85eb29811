# The shader build path: embedded SPIR-V is valid, and a broken shader fails the build.
add_executable(pbvr_shader_tests embedded_test.cpp)
pbvr_target(pbvr_shader_tests)
target_link_libraries(pbvr_shader_tests PRIVATE pbvr_shaders GTest::gtest_main)
gtest_discover_tests(pbvr_shader_tests PROPERTIES LABELS shaders)

add_test(NAME ShaderBuild.BrokenShaderFailsTheBuild
  COMMAND "${CMAKE_COMMAND}"
    -DPBVR_SOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/scratch_builds
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/broken_shader_check.cmake)
set_tests_properties(ShaderBuild.BrokenShaderFailsTheBuild PROPERTIES LABELS "shaders;no_sanitizer")
