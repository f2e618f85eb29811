# cmake -DEXAMPLE=<pbvr_heat_mfem> -DPBVR_CLI=<pbvr> -DWORK_DIR=... -P run_mfem_example.cmake
# A short run of MFEM's heat equation through the adaptor (examples/mfem), on its default mesh
# (fichera-mixed-16.mesh: hexahedra, prisms, pyramids, tetrahedra) when MFEM ships it: every step
# is rendered, only the first sets the mesh up (the later ones pass new temperatures only), and
# the cells pbvr received, converted from MFEM's vertex order to VTK's, are none of them inverted.
include("${CMAKE_CURRENT_LIST_DIR}/../run_command.cmake")

file(REMOVE_RECURSE "${WORK_DIR}")
set(steps 3)
run("${EXAMPLE}" --out "${WORK_DIR}" --refine 2 --steps ${steps} --size 32x32 --repetitions 2 --save-data)
foreach(file pbvr.cdb/data.csv pbvr.cdb/image/pbvr_000000.png pbvr.cdb/image/pbvr_000002.png pbvr_log.jsonl
             data/pbvr_000002.vtu)
  if(NOT EXISTS "${WORK_DIR}/${file}")
    message(FATAL_ERROR "pbvr_heat_mfem wrote no ${file}")
  endif()
endforeach()

file(STRINGS "${WORK_DIR}/pbvr_log.jsonl" lines)
set(step_lines 0)
set(setups "")
foreach(line IN LISTS lines)
  string(JSON event GET "${line}" event)
  if(event STREQUAL "step")
    math(EXPR step_lines "${step_lines} + 1")
    string(JSON setup GET "${line}" mesh_setup)
    list(APPEND setups "${setup}")
  endif()
endforeach()
if(NOT step_lines EQUAL steps OR NOT setups STREQUAL "ON;OFF;OFF")
  message(FATAL_ERROR "expected ${steps} steps, a mesh set-up in the first only; the log says mesh_setup: ${setups}")
endif()

run("${PBVR_CLI}" info "${WORK_DIR}/data/pbvr_000002.vtu")
if(NOT run_output MATCHES "inverted cells: 0\n" OR NOT run_output MATCHES "zero-volume cells: 0\n")
  message(FATAL_ERROR "the cells pbvr received are not all positively oriented:\n${run_output}")
endif()
message(STATUS "pbvr_heat_mfem: ${steps} steps, one mesh set-up, no inverted cells")
