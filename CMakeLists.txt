cmake_minimum_required(VERSION 3.25)
project(pbvr VERSION 0.1.0 DESCRIPTION "Particle-based volume rendering on Vulkan" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(PBVR_WERROR "Treat compiler warnings as errors (CI sets this)" OFF)
option(PBVR_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(PBVR_WITH_OPENVDB "Read OpenVDB .vdb grids" ON)
option(PBVR_BUILD_TESTS "Build the test suite" ON)
set(PBVR_DATA_DIR "${PROJECT_SOURCE_DIR}/examples/data" CACHE PATH "The sample meshes the demo, tests and benchmarks read")

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/lib")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/lib")

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(pbvr_options)
include(pbvr_dependencies)
include(pbvr_shaders)

add_subdirectory(core)
add_subdirectory(shaders)
add_subdirectory(vk)
# Fortran, when there is a compiler, for the Fortran module's example and ABI check.
include(CheckLanguage)
check_language(Fortran)
if(CMAKE_Fortran_COMPILER)
  enable_language(Fortran)
  # MPI's Fortran 2008 bindings (mpi_f08) for insitu/pbvr_mpi.f90 and the Fortran MPI example,
  # when the library has MPI (C, cmake/pbvr_dependencies.cmake).
  if(MPI_C_FOUND)
    find_package(MPI COMPONENTS Fortran)
  endif()
endif()
add_subdirectory(insitu)
add_subdirectory(examples)

if(PBVR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
