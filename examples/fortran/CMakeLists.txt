# examples/heat's loop in Fortran, through the pbvr module (pbvr.f90, compiled into the program).
# In the pbvr tree, or on its own against an installed pbvr:
#   cmake -S examples/fortran -B build-fortran -DCMAKE_PREFIX_PATH=<pbvr prefix>
cmake_minimum_required(VERSION 3.20)
project(pbvr_heat_fortran LANGUAGES C Fortran)
if(NOT TARGET pbvr::fortran)
  find_package(pbvr 0.1 REQUIRED)
endif()
add_executable(pbvr_heat_fortran heat.f90)
target_compile_options(pbvr_heat_fortran PRIVATE -std=f2008 -Wall)
target_link_libraries(pbvr_heat_fortran PRIVATE pbvr::fortran)
if(PBVR_SANITIZE)
  target_link_options(pbvr_heat_fortran PRIVATE -fsanitize=address,undefined)
endif()
