# A minimal project using pbvr's shader function (see ../broken_shader_check.cmake).
cmake_minimum_required(VERSION 3.25)
project(pbvr_shader_scratch CXX)
set(CMAKE_CXX_STANDARD 20)
find_program(PBVR_GLSLANG_VALIDATOR glslangValidator REQUIRED)
include("${PBVR_SOURCE_DIR}/cmake/pbvr_shaders.cmake")
pbvr_add_shaders(scratch_shaders NAMESPACE scratch SOURCES "${SHADER}"
  INCLUDE_DIRS "${PBVR_SOURCE_DIR}/shaders" "${PBVR_SOURCE_DIR}/shaders/include")
