# cmake -DSERIAL=EXE -DEXAMPLE=EXE -DMPI_FLAG=--mpi|"" -DARGS="...;@OUT@;..." -DSUMMARY=PREFIX
#       -DIMAGES="a.png;b.png" -DLOG_LINES=N -DMPIEXEC=mpirun -DRANKS=N -DWORK=DIR -P heat_ranks.cmake
# A heat example over MPI (z slabs with ghost layers, node_owner and global ids) renders
# collectively: `mpirun -np N EXAMPLE MPI_FLAG ARGS` writes IMAGES from rank 0 alone (LOG_LINES log
# lines, one Cinema row per image, nothing else in the folder, one summary line starting with
# SUMMARY), each equal byte for byte to SERIAL ARGS's on one process without a communicator.
file(REMOVE_RECURSE "${WORK}")
list(TRANSFORM ARGS REPLACE "@OUT@" "${WORK}/one" OUTPUT_VARIABLE serial_args)
execute_process(COMMAND "${SERIAL}" ${serial_args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${SERIAL} failed (${rc}): ${out}${err}")
endif()
list(TRANSFORM ARGS REPLACE "@OUT@" "${WORK}/ranks" OUTPUT_VARIABLE rank_args)
execute_process(COMMAND "${MPIEXEC}" --oversubscribe -np ${RANKS} "${EXAMPLE}" ${MPI_FLAG} ${rank_args}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${RANKS} ranks failed (${rc}): ${out}${err}")
endif()
string(REGEX MATCHALL "(^|\n)${SUMMARY}" summaries "${out}")
list(LENGTH summaries summary_count)
if(NOT summary_count EQUAL 1 OR NOT out MATCHES "\"ranks\":${RANKS}[,}]")
  message(FATAL_ERROR "not one summary, from rank 0, with pbvr_about's \"ranks\":${RANKS}:\n${out}")
endif()

list(TRANSFORM IMAGES PREPEND "pbvr.cdb/image/" OUTPUT_VARIABLE images)
set(expected ${images} pbvr.cdb/data.csv pbvr_log.jsonl)
list(SORT expected)
file(GLOB_RECURSE written RELATIVE "${WORK}/ranks" "${WORK}/ranks/*")
list(FILTER written EXCLUDE REGEX "_tf\\.json")  # the TF file the example writes there
list(SORT written)
if(NOT written STREQUAL expected)
  message(FATAL_ERROR "${RANKS} ranks wrote\n  ${written}\nnot\n  ${expected}")
endif()
file(STRINGS "${WORK}/ranks/pbvr_log.jsonl" log_lines)
file(STRINGS "${WORK}/ranks/pbvr.cdb/data.csv" csv_lines)
list(LENGTH log_lines log_count)
list(LENGTH csv_lines csv_count)
list(LENGTH images image_count)
math(EXPR expected_csv "${image_count} + 1")  # the header, one row per image
if(NOT log_count EQUAL LOG_LINES OR NOT csv_count EQUAL expected_csv)
  message(FATAL_ERROR "${log_count} log lines and ${csv_count} Cinema lines, not ${LOG_LINES} and ${expected_csv}")
endif()
foreach(image IN LISTS images)
  file(SHA256 "${WORK}/one/${image}" one)
  file(SHA256 "${WORK}/ranks/${image}" ranks)
  if(NOT one STREQUAL ranks)
    message(FATAL_ERROR "${image}: ${RANKS} ranks differ from ${SERIAL} on one process")
  endif()
endforeach()
message(STATUS "${RANKS} ranks: ${image_count} images from rank 0, identical to one process")
