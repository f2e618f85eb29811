# Configures a scratch project that uses cmake/pbvr_shaders.cmake twice: with a valid shader the
# build succeeds, with a broken one it fails and names the shader.
set(scratch "${PBVR_SOURCE_DIR}/tests/shaders/scratch")
foreach(case good broken)
  set(dir "${WORK_DIR}/${case}")
  file(REMOVE_RECURSE "${dir}")
  if(case STREQUAL "good")
    set(shader "${PBVR_SOURCE_DIR}/shaders/fill.comp")
  else()
    set(shader "${scratch}/broken.comp")
  endif()
  execute_process(
    COMMAND "${CMAKE_COMMAND}" -S "${scratch}" -B "${dir}" -G "${GENERATOR}"
            -DPBVR_SOURCE_DIR=${PBVR_SOURCE_DIR} -DSHADER=${shader}
    RESULT_VARIABLE configure_rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT configure_rc EQUAL 0)
    message(FATAL_ERROR "configuring the ${case} scratch project failed:\n${out}\n${err}")
  endif()
  execute_process(COMMAND "${CMAKE_COMMAND}" --build "${dir}"
    RESULT_VARIABLE build_rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(case STREQUAL "good" AND NOT build_rc EQUAL 0)
    message(FATAL_ERROR "the valid shader did not build:\n${out}\n${err}")
  endif()
  if(case STREQUAL "broken")
    if(build_rc EQUAL 0)
      message(FATAL_ERROR "the broken shader built")
    endif()
    if(NOT "${out}${err}" MATCHES "broken.comp")
      message(FATAL_ERROR "the build failed without naming the shader:\n${out}\n${err}")
    endif()
  endif()
endforeach()
message(STATUS "valid shader builds, broken shader fails the build")
