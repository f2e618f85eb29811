include(GNUInstallDirs)

# pbvr_insitu: the adaptor in C++ (options, steering, outputs, the step loop). Internal and static;
# solvers see it only through libpbvr's C ABI.
add_library(pbvr_insitu STATIC options.cpp steering.cpp outputs.cpp adaptor.cpp build_info.cpp distributed.cpp)
pbvr_target(pbvr_insitu)
set_target_properties(pbvr_insitu PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                             VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(pbvr_insitu PUBLIC pbvr_vk pbvr_core Threads::Threads PRIVATE pbvr_shaders nlohmann_json::nlohmann_json)
target_compile_definitions(pbvr_insitu PRIVATE PBVR_VERSION="${PROJECT_VERSION}")
# MPI only inside distributed.cpp: no pbvr header includes mpi.h.
if(MPI_C_FOUND)
  target_link_libraries(pbvr_insitu PRIVATE MPI::MPI_C)
  # OMPI_SKIP_MPICXX: the C API only (OpenMPI would pull in its deprecated C++ bindings).
  set_source_files_properties(distributed.cpp PROPERTIES COMPILE_DEFINITIONS "PBVR_HAVE_MPI;OMPI_SKIP_MPICXX;MPICH_SKIP_MPICXX")
endif()

# libpbvr.so: the C ABI (pbvr.h). It exports exactly the functions in pbvr.symbols.txt (a version
# script made from that list hides everything else, the static core/vk/insitu code included), so
# it brings no symbol of ours into the solver beyond them. SOVERSION changes only with an ABI change
# that breaks older callers: none yet (ABI version 2 appended fields, and version-1 structs are still read).
file(STRINGS pbvr.symbols.txt PBVR_EXPORTED_SYMBOLS)
list(JOIN PBVR_EXPORTED_SYMBOLS ";\n    " _pbvr_globals)
set(PBVR_VERSION_SCRIPT "${CMAKE_CURRENT_BINARY_DIR}/pbvr.map")
file(CONFIGURE OUTPUT "${PBVR_VERSION_SCRIPT}" CONTENT "{\n  global:\n    ${_pbvr_globals};\n  local: *;\n};\n")
add_library(pbvr_shared SHARED c_api.cpp)
pbvr_target(pbvr_shared)
set_target_properties(pbvr_shared PROPERTIES OUTPUT_NAME pbvr EXPORT_NAME pbvr VERSION ${PROJECT_VERSION} SOVERSION 1
                                             CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                                             LINK_DEPENDS "${PBVR_VERSION_SCRIPT}")
target_include_directories(pbvr_shared INTERFACE "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>"
                                                 "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/pbvr>")
target_link_libraries(pbvr_shared PRIVATE pbvr_insitu nlohmann_json::nlohmann_json)
target_link_options(pbvr_shared PRIVATE "LINKER:--version-script=${PBVR_VERSION_SCRIPT}" "LINKER:--no-undefined")
# No search path in the library, in the build tree either (CMake would add MPI's library folder):
# a solver's MPI comes from its own environment, and Debian's libmpi is in the default path.
set_target_properties(pbvr_shared PROPERTIES SKIP_BUILD_RPATH ON)
add_library(pbvr::pbvr ALIAS pbvr_shared)

# The Fortran module (pbvr.f90) is compiled into each program that uses it: .mod files are
# compiler-specific, so it is shipped as source.
if(CMAKE_Fortran_COMPILER)
  add_library(pbvr_fortran INTERFACE)
  target_sources(pbvr_fortran INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}/pbvr.f90")
  target_link_libraries(pbvr_fortran INTERFACE pbvr_shared)
  add_library(pbvr::fortran ALIAS pbvr_fortran)
  # pbvr::fortran_mpi adds the pbvr_mpi module (pbvr_use_communicator for mpi_f08's MPI_Comm) and
  # MPI's Fortran bindings, when the library has MPI and MPI has mpi_f08.
  if(MPI_C_FOUND AND MPI_Fortran_FOUND AND MPI_Fortran_HAVE_F08_MODULE)
    add_library(pbvr_fortran_mpi INTERFACE)
    target_sources(pbvr_fortran_mpi INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}/pbvr_mpi.f90")
    target_link_libraries(pbvr_fortran_mpi INTERFACE pbvr_fortran MPI::MPI_Fortran)
    add_library(pbvr::fortran_mpi ALIAS pbvr_fortran_mpi)
  endif()
endif()

# cmake --install: headers, libpbvr, the CMake package (find_package(pbvr) -> pbvr::pbvr, and
# pbvr::fortran in projects with Fortran enabled, pbvr::fortran_mpi with MPI too) and pkg-config's
# pbvr.pc. pbvr_mpi.f90 only when the library has MPI.
include(CMakePackageConfigHelpers)
if(MPI_C_FOUND)
  set(PBVR_PACKAGE_MPI ON)
  set(PBVR_MPI_NAME "${MPI_C_LIBRARIES}")
else()
  set(PBVR_PACKAGE_MPI OFF)
  set(PBVR_MPI_NAME "none")
endif()
set(PBVR_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/pbvr")
install(TARGETS pbvr_shared EXPORT pbvrTargets LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}")
install(FILES pbvr.h pbvr.hpp pbvr.f90 DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/pbvr")
if(MPI_C_FOUND)
  install(FILES pbvr_mpi.f90 DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/pbvr")
endif()
install(EXPORT pbvrTargets NAMESPACE pbvr:: DESTINATION "${PBVR_CMAKE_DIR}")
configure_package_config_file(pbvrConfig.cmake.in "${CMAKE_CURRENT_BINARY_DIR}/pbvrConfig.cmake" INSTALL_DESTINATION "${PBVR_CMAKE_DIR}")
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/pbvrConfigVersion.cmake" COMPATIBILITY SameMajorVersion)
file(RELATIVE_PATH PBVR_PC_TO_PREFIX "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
configure_file(pbvr.pc.in "${CMAKE_CURRENT_BINARY_DIR}/pbvr.pc" @ONLY)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/pbvrConfig.cmake" "${CMAKE_CURRENT_BINARY_DIR}/pbvrConfigVersion.cmake"
        DESTINATION "${PBVR_CMAKE_DIR}")
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/pbvr.pc" DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
