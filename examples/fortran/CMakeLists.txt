# examples/heat's loop in Fortran, through the pbvr module (pbvr.f90, compiled into the program):
# pbvr_heat_fortran, and pbvr_heat_fortran_mpi over MPI ranks where pbvr::fortran_mpi exists
# (libpbvr with MPI, and MPI's mpi_f08). Both compile the solver, heat_solver.f90.
# In the pbvr tree, or on its own against an installed pbvr:
#   cmake -S examples/fortran -B build-fortran -DCMAKE_PREFIX_PATH=<pbvr prefix>
cmake_minimum_required(VERSION 3.20)
project(pbvr_heat_fortran LANGUAGES C Fortran)
if(NOT TARGET pbvr::fortran)
  find_package(pbvr 0.1 REQUIRED)
endif()
add_executable(pbvr_heat_fortran heat.f90 heat_solver.f90)
target_link_libraries(pbvr_heat_fortran PRIVATE pbvr::fortran)
set(programs pbvr_heat_fortran)
if(TARGET pbvr::fortran_mpi)
  add_executable(pbvr_heat_fortran_mpi heat_mpi.f90 heat_solver.f90)
  target_link_libraries(pbvr_heat_fortran_mpi PRIVATE pbvr::fortran_mpi)
  list(APPEND programs pbvr_heat_fortran_mpi)
endif()
foreach(program IN LISTS programs)
  # Each program compiles the pbvr and heat_solver modules itself, into a module folder of its own.
  set_target_properties(${program} PROPERTIES Fortran_MODULE_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/modules/${program}")
  target_compile_options(${program} PRIVATE -std=f2008 -Wall)
  if(PBVR_SANITIZE)
    target_link_options(${program} PRIVATE -fsanitize=address,undefined)
  endif()
endforeach()
