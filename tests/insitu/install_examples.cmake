# cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -DGENERATOR=... -DREADELF=... -DWITH_FORTRAN=0|1
#       -DWITH_MPI=0|1 [-DMPIEXEC=mpirun] [-DMFEM_DIR=<folder of MFEMConfig.cmake>] -P install_examples.cmake
# What a solver does with pbvr: install it into a prefix, then build against the installed
# package from a separate build folder (find_package(pbvr) for examples/heat, examples/fortran
# and, given MFEM_DIR, examples/mfem; pkg-config for a plain C compile of
# examples/heat/minimal.c) and run them.
include("${CMAKE_CURRENT_LIST_DIR}/../run_command.cmake")

file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
run("${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${prefix}")
file(GLOB_RECURSE installed_libs "${prefix}/*/libpbvr.so.*")
list(GET installed_libs 0 installed_lib)
run("${READELF}" -d "${installed_lib}")
if(run_output MATCHES "R(UN)?PATH")
  message(FATAL_ERROR "${installed_lib} carries a library search path:\n${run_output}")
endif()

# The C++ example, as a solver's CMake project would build it.
run("${CMAKE_COMMAND}" -S "${SOURCE_DIR}/examples/heat" -B "${WORK_DIR}/heat" -G "${GENERATOR}"
    -DCMAKE_BUILD_TYPE=Release "-DCMAKE_PREFIX_PATH=${prefix}")
run("${CMAKE_COMMAND}" --build "${WORK_DIR}/heat")
run("${WORK_DIR}/heat/pbvr_heat" --out "${WORK_DIR}/out-heat" --steps 3 --cells 4 --size 32x32 --repetitions 2 --tf-change-at 1)
foreach(file pbvr.cdb/data.csv pbvr.cdb/image/pbvr_000002.png pbvr.cdb/image/pbvr_000001_tf1.png pbvr_log.jsonl)
  if(NOT EXISTS "${WORK_DIR}/out-heat/${file}")
    message(FATAL_ERROR "pbvr_heat built against the installed package wrote no ${file}")
  endif()
endforeach()

# The package says whether libpbvr has MPI; with it, the installed example runs on 2 ranks.
file(GLOB_RECURSE configs "${prefix}/*/pbvrConfig.cmake")
file(READ "${configs}" config)
if(WITH_MPI)
  set(expected_mpi ON)
else()
  set(expected_mpi OFF)
endif()
if(NOT config MATCHES "set\\(pbvr_MPI ${expected_mpi}\\)")
  message(FATAL_ERROR "the installed pbvrConfig.cmake does not set pbvr_MPI ${expected_mpi}")
endif()
if(WITH_MPI AND MPIEXEC)
  run("${MPIEXEC}" --oversubscribe -np 2 "${WORK_DIR}/heat/pbvr_heat" --mpi --out "${WORK_DIR}/out-heat-mpi" --steps 2 --cells 4 --size 32x32
      --repetitions 2)
  if(NOT EXISTS "${WORK_DIR}/out-heat-mpi/pbvr.cdb/image/pbvr_000001.png")
    message(FATAL_ERROR "pbvr_heat --mpi built against the installed package wrote no image")
  endif()
endif()

# A plain C compile with pkg-config's flags.
file(GLOB_RECURSE pc_files "${prefix}/*/pbvr.pc")
list(GET pc_files 0 pc_file)
get_filename_component(pc_dir "${pc_file}" DIRECTORY)
set(ENV{PKG_CONFIG_PATH} "${pc_dir}")
run(pkg-config --cflags --libs pbvr)
string(STRIP "${run_output}" flags)
separate_arguments(flags UNIX_COMMAND "${flags}")
run(cc -std=c99 -Wall -Wextra -Werror "${SOURCE_DIR}/examples/heat/minimal.c" ${flags} -o "${WORK_DIR}/minimal")
get_filename_component(lib_dir "${installed_lib}" DIRECTORY)
set(ENV{LD_LIBRARY_PATH} "${lib_dir}")
run("${WORK_DIR}/minimal" "${WORK_DIR}/out-minimal")
unset(ENV{LD_LIBRARY_PATH})

if(WITH_FORTRAN)
  run("${CMAKE_COMMAND}" -S "${SOURCE_DIR}/examples/fortran" -B "${WORK_DIR}/fortran" -G "${GENERATOR}"
      -DCMAKE_BUILD_TYPE=Release "-DCMAKE_PREFIX_PATH=${prefix}")
  run("${CMAKE_COMMAND}" --build "${WORK_DIR}/fortran")
  run("${WORK_DIR}/fortran/pbvr_heat_fortran" "${WORK_DIR}/out-fortran" 2 4)
  if(NOT EXISTS "${WORK_DIR}/out-fortran/pbvr.cdb/image/pbvr_000001.png")
    message(FATAL_ERROR "pbvr_heat_fortran built against the installed package wrote no image")
  endif()
endif()
if(MFEM_DIR)
  run("${CMAKE_COMMAND}" -S "${SOURCE_DIR}/examples/mfem" -B "${WORK_DIR}/mfem" -G "${GENERATOR}"
      -DCMAKE_BUILD_TYPE=Release "-DCMAKE_PREFIX_PATH=${prefix}" "-DMFEM_DIR=${MFEM_DIR}")
  run("${CMAKE_COMMAND}" --build "${WORK_DIR}/mfem")
  run("${WORK_DIR}/mfem/pbvr_heat_mfem" --out "${WORK_DIR}/out-mfem" --refine 1 --steps 2 --size 32x32 --repetitions 2)
  if(NOT EXISTS "${WORK_DIR}/out-mfem/pbvr.cdb/image/pbvr_000001.png")
    message(FATAL_ERROR "pbvr_heat_mfem built against the installed package wrote no image")
  endif()
endif()
message(STATUS "installed pbvr at ${prefix}: examples built and ran")
