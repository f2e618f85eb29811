# Distributed rendering, under mpirun with 1, 2 and 4 ranks (label mpi). As root, as in
# CI containers, OpenMPI needs its run-as-root variables; --oversubscribe lets 4 ranks share 2 cores.
set(PBVR_MPI_TEST_ENVIRONMENT OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1)
# Under ASan + UBSan they run with leak detection off (this overrides ./pbvr.sh test's ASAN_OPTIONS
# for these tests only): OpenMPI 4.1 leaves what MPI_Init and its dlopen'ed components allocate at
# MPI_Finalize, in frames LeakSanitizer cannot name (the components are unloaded), so no
# suppression file matches them. Memory errors and undefined behaviour are still checked; leaks of
# the partitioner are checked by pbvr_core_tests (Partition.*).
if(PBVR_SANITIZE)
  list(APPEND PBVR_MPI_TEST_ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

add_executable(pbvr_mpi_tests ranks_test.cpp ../core/test_util.cpp)
pbvr_target(pbvr_mpi_tests)
target_link_libraries(pbvr_mpi_tests PRIVATE pbvr_insitu GTest::gtest)
target_compile_definitions(pbvr_mpi_tests PRIVATE PBVR_DATA_DIR="${PBVR_DATA_DIR}" PBVR_CLI="$<TARGET_FILE:pbvr>")

# The in-situ adaptor over a communicator, through the C ABI (libpbvr), as a solver drives it.
add_executable(pbvr_mpi_insitu_tests insitu_ranks_test.cpp)
pbvr_target(pbvr_mpi_insitu_tests)
target_link_libraries(pbvr_mpi_insitu_tests PRIVATE pbvr_shared pbvr_core MPI::MPI_C GTest::gtest nlohmann_json::nlohmann_json)
target_compile_definitions(pbvr_mpi_insitu_tests PRIVATE PBVR_TEST_WORK="${CMAKE_CURRENT_BINARY_DIR}/insitu" OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)

# A mesh written as a parallel writer leaves it: pieces with their ghost layers, a .pvtu, a .pvd.
add_executable(pbvr_test_write_pieces write_pieces.cpp)
pbvr_target(pbvr_test_write_pieces)
target_link_libraries(pbvr_test_write_pieces PRIVATE pbvr_core)

foreach(ranks 1 2 4)
  add_test(NAME Mpi.Insitu.np${ranks} COMMAND "${MPIEXEC_EXECUTABLE}" --oversubscribe -np ${ranks} $<TARGET_FILE:pbvr_mpi_insitu_tests>)
  set_tests_properties(Mpi.Insitu.np${ranks} PROPERTIES LABELS "mpi;gpu" TIMEOUT 300 ENVIRONMENT "${PBVR_MPI_TEST_ENVIRONMENT}")
  # The heat examples over MPI: one image per step, from rank 0 alone, each equal to the serial
  # run's. C++: with a steered TF after step 1, and at 4 ranks over 3 cell layers (an empty rank).
  add_test(NAME Mpi.HeatMatchesOneProcess.np${ranks}
    COMMAND "${CMAKE_COMMAND}" -DSERIAL=$<TARGET_FILE:pbvr_heat> -DEXAMPLE=$<TARGET_FILE:pbvr_heat> -DMPI_FLAG=--mpi
            "-DARGS=--out;@OUT@;--steps;3;--cells;3;--size;64x64;--tf-change-at;1" "-DSUMMARY=pbvr_heat: 3 steps"
            "-DIMAGES=pbvr_000000.png;pbvr_000001.png;pbvr_000001_tf1.png;pbvr_000002.png" -DLOG_LINES=5
            -DMPIEXEC=${MPIEXEC_EXECUTABLE} -DRANKS=${ranks} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/heat_np${ranks}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/heat_ranks.cmake)
  set_tests_properties(Mpi.HeatMatchesOneProcess.np${ranks} PROPERTIES LABELS "mpi;gpu" TIMEOUT 120
                                                                       ENVIRONMENT "${PBVR_MPI_TEST_ENVIRONMENT}")
  if(TARGET pbvr_heat_fortran_mpi)
    add_test(NAME Mpi.FortranHeatMatchesOneProcess.np${ranks}
      COMMAND "${CMAKE_COMMAND}" -DSERIAL=$<TARGET_FILE:pbvr_heat_fortran> -DEXAMPLE=$<TARGET_FILE:pbvr_heat_fortran_mpi>
              "-DARGS=@OUT@;3;6" "-DSUMMARY=pbvr_heat_fortran_mpi: 3 steps"
              "-DIMAGES=pbvr_000000.png;pbvr_000001.png;pbvr_000002.png" -DLOG_LINES=3
              -DMPIEXEC=${MPIEXEC_EXECUTABLE} -DRANKS=${ranks} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/heat_fortran_np${ranks}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/heat_ranks.cmake)
    set_tests_properties(Mpi.FortranHeatMatchesOneProcess.np${ranks} PROPERTIES LABELS "mpi;gpu" TIMEOUT 120
                                                                           ENVIRONMENT "${PBVR_MPI_TEST_ENVIRONMENT}")
  endif()
  add_test(NAME Mpi.Ranks.np${ranks} COMMAND "${MPIEXEC_EXECUTABLE}" --oversubscribe -np ${ranks} $<TARGET_FILE:pbvr_mpi_tests>)
  set_tests_properties(Mpi.Ranks.np${ranks} PROPERTIES LABELS "mpi;gpu" TIMEOUT 120
                                                       ENVIRONMENT "${PBVR_MPI_TEST_ENVIRONMENT}")
  # mpirun -np N pbvr render == pbvr render, bit for bit: tetrahedra (node and cell particles) and
  # MFEM's mixed hexahedra/wedges/pyramids/tetrahedra (coincident nodes merged first).
  foreach(scene "bluntfin_node;vtk/bluntfin_tets.vtu;--mode node"
                "bluntfin_cell;vtk/bluntfin_tets.vtu;--mode cell"
                "bluntfin_cell_budget;vtk/bluntfin_tets.vtu;--mode cell --max-particles 1000"
                "fichera_node;mfem/fichera16/heat.pvd;--mode node --step 4"
                "fichera_cell;mfem/fichera16/heat.pvd;--mode cell --step 4")
    list(GET scene 0 name)
    list(GET scene 1 file)
    list(GET scene 2 mode)
    set(test Mpi.RenderMatchesOneRank.${name}.np${ranks})
    add_test(NAME ${test}
      COMMAND "${CMAKE_COMMAND}" -DPBVR=$<TARGET_FILE:pbvr> -DMPIEXEC=${MPIEXEC_EXECUTABLE} -DRANKS=${ranks}
              -DINPUT=${PBVR_DATA_DIR}/${file} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/${name}_np${ranks}
              "-DARGS=${mode} --size 128x128 --repetitions 4 --seed 3"
              -P ${CMAKE_CURRENT_SOURCE_DIR}/render_ranks.cmake)
    set_tests_properties(${test} PROPERTIES LABELS "mpi;gpu" TIMEOUT 120 ENVIRONMENT "${PBVR_MPI_TEST_ENVIRONMENT}")
  endforeach()
  # --distribute image of a series of 4-piece .pvtu steps: each rank reads its own pieces.
  add_test(NAME Mpi.Replay.image_pieces.np${ranks}
    COMMAND "${CMAKE_COMMAND}" -DPBVR=$<TARGET_FILE:pbvr> -DWRITE_PIECES=$<TARGET_FILE:pbvr_test_write_pieces>
            -DMPIEXEC=${MPIEXEC_EXECUTABLE} -DRANKS=${ranks} -DINPUT=${PBVR_DATA_DIR}/vtk/post.vtk
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/replay_pieces_np${ranks} -P ${CMAKE_CURRENT_SOURCE_DIR}/replay_pieces.cmake)
  set_tests_properties(Mpi.Replay.image_pieces.np${ranks} PROPERTIES LABELS "mpi;gpu" TIMEOUT 120
                                                                   ENVIRONMENT "${PBVR_MPI_TEST_ENVIRONMENT}")
  # Batch: pbvr replay --distribute steps (round-robin) and image (each step on all ranks): node
  # particles over MFEM's discontinuous mixed cells (merged first), cell particles.
  foreach(case "steps;--mode;node" "image;--mode;node" "image;--mode;cell")
    list(GET case 0 distribute)
    list(GET case 2 mode)
    set(test Mpi.Replay.${distribute}.${mode}.np${ranks})
    add_test(NAME ${test}
      COMMAND "${CMAKE_COMMAND}" -DPBVR=$<TARGET_FILE:pbvr> -DMPIEXEC=${MPIEXEC_EXECUTABLE} -DRANKS=${ranks} -DDISTRIBUTE=${distribute}
              "-DMODE=--mode;${mode}" -DINPUT=${PBVR_DATA_DIR}/mfem/tinyzoo/heat.pvd
              -DWORK=${CMAKE_CURRENT_BINARY_DIR}/replay_${distribute}_${mode}_np${ranks}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/replay_ranks.cmake)
    set_tests_properties(${test} PROPERTIES LABELS "mpi;gpu" TIMEOUT 120 ENVIRONMENT "${PBVR_MPI_TEST_ENVIRONMENT}")
  endforeach()
endforeach()
