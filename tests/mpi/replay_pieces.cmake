# cmake -DPBVR=pbvr -DWRITE_PIECES=pbvr_test_write_pieces -DMPIEXEC=mpirun -DRANKS=N -DINPUT=MESH -DWORK=DIR
#       -P replay_pieces.cmake
# `pbvr replay --distribute image` of a series whose steps are .pvtu files of 4 pieces: each rank
# reads its share of the pieces only and draws the nodes it has (interface nodes by both sides,
# each with its own cells' volume), so the image is not the one-rank image's bits but one of the
# same distribution: it lies as close to the one-rank image as a one-rank image of another seed.
cmake_policy(VERSION 3.20)
include("${CMAKE_CURRENT_LIST_DIR}/../run_command.cmake")
file(REMOVE_RECURSE "${WORK}")
run("${WRITE_PIECES}" "${INPUT}" "${WORK}/pieces" 4)
set(args --size 96x96 --repetitions 32 --exr)
run("${PBVR}" replay "${WORK}/pieces/series.pvd" ${args} --seed 1 -o "${WORK}/one")
run("${PBVR}" replay "${WORK}/pieces/series.pvd" ${args} --seed 2 -o "${WORK}/other_seed")
run("${MPIEXEC}" --oversubscribe -np ${RANKS} "${PBVR}" replay "${WORK}/pieces/series.pvd" ${args} --seed 1 --distribute image
    -o "${WORK}/ranks")
foreach(step 000000 000001)
  set(one "${WORK}/one/pbvr.cdb/image/pbvr_${step}.exr")
  run("${PBVR}" compare "${one}" "${WORK}/other_seed/pbvr.cdb/image/pbvr_${step}.exr" --json)
  string(JSON seeds GET "${run_output}" psnr)
  run("${PBVR}" compare "${one}" "${WORK}/ranks/pbvr.cdb/image/pbvr_${step}.exr" --json)
  string(JSON ranks GET "${run_output}" psnr)
  string(REGEX REPLACE "\\..*" "" whole_db "${seeds}")
  math(EXPR limit "${whole_db} - 3")
  if(ranks LESS limit)
    message(FATAL_ERROR "step ${step}: ${RANKS} ranks reading their pieces are ${ranks} dB from one rank, another seed ${seeds} dB")
  endif()
  message(STATUS "step ${step}: ${RANKS} ranks ${ranks} dB from one rank (another seed: ${seeds} dB)")
endforeach()
