# Distributed rendering (issue 7), under mpirun with 1, 2 and 4 ranks (label mpi). As root, as in
# CI containers, OpenMPI needs its run-as-root variables; --oversubscribe lets 4 ranks share 2 cores.
# Not under the sanitizers (label no_sanitizer): OpenMPI's runtime leaks at MPI_Finalize by design,
# which LeakSanitizer reports as a failure of every rank; the partitioner these tests rely on is
# tested under ASan in pbvr_core_tests (Partition.*).
set(PBVR_MPI_TEST_ENVIRONMENT OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1)

add_executable(pbvr_mpi_tests ranks_test.cpp ../core/test_util.cpp)
pbvr_target(pbvr_mpi_tests)
target_link_libraries(pbvr_mpi_tests PRIVATE pbvr_insitu GTest::gtest)
target_compile_definitions(pbvr_mpi_tests PRIVATE PBVR_DATA_DIR="${PBVR_DATA_DIR}" PBVR_CLI="$<TARGET_FILE:pbvr>")

foreach(ranks 1 2 4)
  add_test(NAME Mpi.Ranks.np${ranks} COMMAND "${MPIEXEC_EXECUTABLE}" --oversubscribe -np ${ranks} $<TARGET_FILE:pbvr_mpi_tests>)
  set_tests_properties(Mpi.Ranks.np${ranks} PROPERTIES LABELS "mpi;gpu;no_sanitizer" TIMEOUT 120
                                                       ENVIRONMENT "${PBVR_MPI_TEST_ENVIRONMENT}")
  # mpirun -np N pbvr render == pbvr render, bit for bit: tetrahedra (node and cell particles) and
  # MFEM's mixed hexahedra/wedges/pyramids/tetrahedra (coincident nodes merged first).
  foreach(scene "bluntfin_node;vtk/bluntfin_tets.vtu;--mode node"
                "bluntfin_cell;vtk/bluntfin_tets.vtu;--mode cell"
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
    set_tests_properties(${test} PROPERTIES LABELS "mpi;gpu;no_sanitizer" TIMEOUT 120 ENVIRONMENT "${PBVR_MPI_TEST_ENVIRONMENT}")
  endforeach()
  # Batch: pbvr replay --distribute steps.
  add_test(NAME Mpi.ReplayStepsMatchOneRank.np${ranks}
    COMMAND "${CMAKE_COMMAND}" -DPBVR=$<TARGET_FILE:pbvr> -DMPIEXEC=${MPIEXEC_EXECUTABLE} -DRANKS=${ranks}
            -DINPUT=${PBVR_DATA_DIR}/mfem/tinyzoo/heat.pvd -DWORK=${CMAKE_CURRENT_BINARY_DIR}/replay_np${ranks}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/replay_ranks.cmake)
  set_tests_properties(Mpi.ReplayStepsMatchOneRank.np${ranks} PROPERTIES LABELS "mpi;gpu;no_sanitizer" TIMEOUT 120
                                                                      ENVIRONMENT "${PBVR_MPI_TEST_ENVIRONMENT}")
endforeach()
