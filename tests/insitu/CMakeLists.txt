# In-situ tests: the C++ adaptor (pbvr_insitu_tests), the C ABI through libpbvr.so
# (pbvr_abi_tests), the exported symbols, and the installed package as a solver uses it.
add_executable(pbvr_insitu_tests adaptor_test.cpp replay_test.cpp ../core/test_util.cpp)
pbvr_target(pbvr_insitu_tests)
target_link_libraries(pbvr_insitu_tests PRIVATE pbvr_insitu GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(pbvr_insitu_tests PRIVATE PBVR_DATA_DIR="${PBVR_DATA_DIR}" PBVR_CLI="$<TARGET_FILE:pbvr>")
add_dependencies(pbvr_insitu_tests pbvr)
gtest_discover_tests(pbvr_insitu_tests DISCOVERY_TIMEOUT 120 PROPERTIES LABELS "insitu;gpu")

# pbvr.h as strict C99 with warnings as errors, as a C solver would include it.
add_library(pbvr_abi_c99 STATIC abi_c99.c)
target_include_directories(pbvr_abi_c99 PRIVATE "${PROJECT_SOURCE_DIR}/insitu")
set_target_properties(pbvr_abi_c99 PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(pbvr_abi_c99 PRIVATE -Wall -Wextra -pedantic-errors -Werror)

add_executable(pbvr_abi_tests abi_test.cpp c_api_test.cpp ../core/test_util.cpp)
pbvr_target(pbvr_abi_tests)
target_link_libraries(pbvr_abi_tests PRIVATE pbvr_shared pbvr_abi_c99 pbvr_core GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(pbvr_abi_tests PRIVATE PBVR_DATA_DIR="${PBVR_DATA_DIR}" PBVR_CLI="$<TARGET_FILE:pbvr>"
                           PBVR_TEST_BUILT_WITH_MPI=$<BOOL:${MPI_C_FOUND}>)
if(CMAKE_Fortran_COMPILER)
  add_executable(pbvr_fortran_abi fortran_abi.f90)
  target_link_libraries(pbvr_fortran_abi PRIVATE pbvr::fortran)
  if(PBVR_SANITIZE)
    target_link_options(pbvr_fortran_abi PRIVATE -fsanitize=address,undefined)
  endif()
  target_compile_definitions(pbvr_abi_tests PRIVATE PBVR_FORTRAN_ABI="$<TARGET_FILE:pbvr_fortran_abi>")
  add_dependencies(pbvr_abi_tests pbvr_fortran_abi)
endif()
gtest_discover_tests(pbvr_abi_tests DISCOVERY_TIMEOUT 120 PROPERTIES LABELS "insitu;gpu")

add_test(NAME Insitu.ExportsExactlyTheSymbolList
  COMMAND "${CMAKE_COMMAND}" -DLIBRARY=$<TARGET_FILE:pbvr_shared> -DSYMBOLS=${PROJECT_SOURCE_DIR}/insitu/pbvr.symbols.txt
          -DNM=${CMAKE_NM} -DREADELF=${CMAKE_READELF} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_symbols.cmake)
set_tests_properties(Insitu.ExportsExactlyTheSymbolList PROPERTIES LABELS insitu)

# Installs into a scratch prefix and builds the examples against it from scratch build folders
# (sanitized libraries would need the sanitizer runtime in every consumer: not under ASan).
add_test(NAME Insitu.InstalledPackageBuildsTheExamples
  COMMAND "${CMAKE_COMMAND}" -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/installed -DGENERATOR=${CMAKE_GENERATOR}
          -DREADELF=${CMAKE_READELF} -DWITH_FORTRAN=$<BOOL:${CMAKE_Fortran_COMPILER}>
          -DWITH_MPI=$<BOOL:${MPI_C_FOUND}> "-DMPIEXEC=${MPIEXEC_EXECUTABLE}"
          "-DMFEM_DIR=$<$<TARGET_EXISTS:pbvr_heat_mfem>:${MFEM_DIR}>"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install_examples.cmake)
set_tests_properties(Insitu.InstalledPackageBuildsTheExamples PROPERTIES LABELS "insitu;gpu;no_sanitizer" TIMEOUT 600
                     ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")

# examples/mfem, built when MFEM was found (./pbvr.sh setup --mfem): MFEM's heat equation through
# the adaptor, fields-only steps after the first, MFEM's cells converted to VTK's node order.
if(TARGET pbvr_heat_mfem)
  add_test(NAME Insitu.MfemHeatExample
    COMMAND "${CMAKE_COMMAND}" -DEXAMPLE=$<TARGET_FILE:pbvr_heat_mfem> -DPBVR_CLI=$<TARGET_FILE:pbvr>
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/mfem -P ${CMAKE_CURRENT_SOURCE_DIR}/run_mfem_example.cmake)
  set_tests_properties(Insitu.MfemHeatExample PROPERTIES LABELS "insitu;gpu;mfem" TIMEOUT 300)
endif()
