# The in-situ examples a solver can copy: pbvr_heat (a C++ heat solver, pbvr.hpp) and
# pbvr_minimal (the smallest C caller). Built in the pbvr tree, or on their own against an
# installed pbvr, as a solver builds:
#   cmake -S examples/heat -B build-heat -DCMAKE_PREFIX_PATH=<pbvr prefix> && cmake --build build-heat
cmake_minimum_required(VERSION 3.20)
project(pbvr_heat LANGUAGES C CXX)
if(NOT TARGET pbvr::pbvr)
  find_package(pbvr 0.1 REQUIRED)
endif()

add_executable(pbvr_heat heat.cpp)
target_compile_features(pbvr_heat PRIVATE cxx_std_17)
target_link_libraries(pbvr_heat PRIVATE pbvr::pbvr)
# --mpi: the slab-decomposed solver over MPI_COMM_WORLD, with the MPI libpbvr links (OpenMPI here).
if(NOT DEFINED MPI_C_FOUND)
  find_package(MPI COMPONENTS C)
endif()
if(MPI_C_FOUND)
  target_compile_definitions(pbvr_heat PRIVATE PBVR_HEAT_MPI OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
  target_link_libraries(pbvr_heat PRIVATE MPI::MPI_C)
endif()
add_executable(pbvr_minimal minimal.c)
set_target_properties(pbvr_minimal PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
target_link_libraries(pbvr_minimal PRIVATE pbvr::pbvr)

# In the pbvr tree: the project's warnings, and its sanitizers (libpbvr is sanitized too then).
if(TARGET pbvr_build_flags)
  target_link_libraries(pbvr_heat PRIVATE pbvr_build_flags)
  target_compile_options(pbvr_minimal PRIVATE -Wall -Wextra -pedantic-errors $<$<BOOL:${PBVR_WERROR}>:-Werror>)
  if(PBVR_SANITIZE)
    target_link_options(pbvr_minimal PRIVATE -fsanitize=address,undefined)
  endif()
endif()
