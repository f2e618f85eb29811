# pbvr_heat_mfem: MFEM's heat equation (example 16) rendered in situ. Built in the pbvr tree when
# MFEM is found (./pbvr.sh setup --mfem installs it), or on its own against an installed pbvr:
#   cmake -S examples/mfem -B build-mfem -DCMAKE_PREFIX_PATH="<pbvr prefix>;<MFEM prefix>" && cmake --build build-mfem
# where the MFEM prefix holds lib/cmake/mfem (in the PyPI wheel: site-packages/mfem/external/ser).
cmake_minimum_required(VERSION 3.20)
project(pbvr_heat_mfem LANGUAGES CXX)
if(NOT TARGET pbvr::pbvr)
  find_package(pbvr 0.1 REQUIRED)
endif()
if(NOT TARGET mfem)
  # The venv ./pbvr.sh setup --mfem makes, as a hint after the usual search paths.
  file(GLOB _pbvr_mfem_venv "${CMAKE_CURRENT_LIST_DIR}/../../.deps/mfem/lib/python3*/site-packages/mfem/external/ser")
  find_package(MFEM CONFIG REQUIRED HINTS ${_pbvr_mfem_venv})
endif()

# The wheel's MFEMTargets.cmake names its build machine's zlib (/usr/lib64/libz.so, absent on
# Debian). MFEM's headers call zlib themselves (general/zstr.hpp), so link this machine's instead.
get_target_property(_pbvr_mfem_libs mfem INTERFACE_LINK_LIBRARIES)
if(_pbvr_mfem_libs)
  list(FILTER _pbvr_mfem_libs EXCLUDE REGEX "/libz\\.(so|a)$")
else()
  set(_pbvr_mfem_libs)
endif()
if(MFEM_USE_ZLIB)
  find_package(ZLIB REQUIRED)
  list(APPEND _pbvr_mfem_libs ZLIB::ZLIB)
endif()
set_target_properties(mfem PROPERTIES INTERFACE_LINK_LIBRARIES "${_pbvr_mfem_libs}")

# The default mesh is MFEM's fichera-mixed-16.mesh when MFEM ships its data folder (the wheel does).
set(_pbvr_mfem_mesh "${MFEM_LIBRARY_DIR}/../data/fichera-mixed-16.mesh")
if(NOT EXISTS "${_pbvr_mfem_mesh}")
  set(_pbvr_mfem_mesh "")
endif()
cmake_path(NORMAL_PATH _pbvr_mfem_mesh)

add_executable(pbvr_heat_mfem heat_mfem.cpp)
target_compile_features(pbvr_heat_mfem PRIVATE cxx_std_17)
target_compile_definitions(pbvr_heat_mfem PRIVATE PBVR_MFEM_DEFAULT_MESH="${_pbvr_mfem_mesh}")
# libmfem.so is found at run time through the build tree's RPATH (CMake adds its folder).
target_link_libraries(pbvr_heat_mfem PRIVATE pbvr::pbvr mfem)

# In the pbvr tree: the project's warnings, and its sanitizers (libpbvr is sanitized too then).
if(TARGET pbvr_build_flags)
  target_link_libraries(pbvr_heat_mfem PRIVATE pbvr_build_flags)
endif()
