! Prints every enumerator and struct size of the pbvr Fortran module as "NAME VALUE" lines, for
! tests/insitu/abi_test.cpp to check against pbvr.h.
program fortran_abi
  use pbvr
  implicit none
  type(pbvr_array) :: a
  type(pbvr_field) :: f
  type(pbvr_mesh) :: m
  type(pbvr_state) :: s
  type(pbvr_options) :: o

  call put("PBVR_ABI_VERSION", int(PBVR_ABI_VERSION, c_int64_t))
  call put("PBVR_MAX_COMPONENTS", int(PBVR_MAX_COMPONENTS, c_int64_t))
  call put("PBVR_OK", int(PBVR_OK, c_int64_t))
  call put("PBVR_INVALID_ARGUMENT", int(PBVR_INVALID_ARGUMENT, c_int64_t))
  call put("PBVR_IO_ERROR", int(PBVR_IO_ERROR, c_int64_t))
  call put("PBVR_UNSUPPORTED", int(PBVR_UNSUPPORTED, c_int64_t))
  call put("PBVR_OUT_OF_MEMORY", int(PBVR_OUT_OF_MEMORY, c_int64_t))
  call put("PBVR_DEVICE_ERROR", int(PBVR_DEVICE_ERROR, c_int64_t))
  call put("PBVR_INTERNAL", int(PBVR_INTERNAL, c_int64_t))
  call put("PBVR_DISABLED", int(PBVR_DISABLED, c_int64_t))
  call put("PBVR_TYPE_NONE", int(PBVR_TYPE_NONE, c_int64_t))
  call put("PBVR_FLOAT32", int(PBVR_FLOAT32, c_int64_t))
  call put("PBVR_FLOAT64", int(PBVR_FLOAT64, c_int64_t))
  call put("PBVR_INT32", int(PBVR_INT32, c_int64_t))
  call put("PBVR_INT64", int(PBVR_INT64, c_int64_t))
  call put("PBVR_UINT8", int(PBVR_UINT8, c_int64_t))
  call put("PBVR_SHAPE_MIXED", int(PBVR_SHAPE_MIXED, c_int64_t))
  call put("PBVR_SHAPE_LINE", int(PBVR_SHAPE_LINE, c_int64_t))
  call put("PBVR_SHAPE_TRIANGLE", int(PBVR_SHAPE_TRIANGLE, c_int64_t))
  call put("PBVR_SHAPE_QUAD", int(PBVR_SHAPE_QUAD, c_int64_t))
  call put("PBVR_SHAPE_TET", int(PBVR_SHAPE_TET, c_int64_t))
  call put("PBVR_SHAPE_HEX", int(PBVR_SHAPE_HEX, c_int64_t))
  call put("PBVR_SHAPE_WEDGE", int(PBVR_SHAPE_WEDGE, c_int64_t))
  call put("PBVR_SHAPE_PYRAMID", int(PBVR_SHAPE_PYRAMID, c_int64_t))
  call put("PBVR_ASSOCIATION_VERTEX", int(PBVR_ASSOCIATION_VERTEX, c_int64_t))
  call put("PBVR_ASSOCIATION_ELEMENT", int(PBVR_ASSOCIATION_ELEMENT, c_int64_t))
  call put("PBVR_MODE_NODE", int(PBVR_MODE_NODE, c_int64_t))
  call put("PBVR_MODE_CELL", int(PBVR_MODE_CELL, c_int64_t))
  call put("PBVR_SAMPLER_UNIFORM", int(PBVR_SAMPLER_UNIFORM, c_int64_t))
  call put("PBVR_SAMPLER_METROPOLIS", int(PBVR_SAMPLER_METROPOLIS, c_int64_t))
  call put("PBVR_SAMPLER_REJECTION", int(PBVR_SAMPLER_REJECTION, c_int64_t))
  call put("PBVR_OUTPUT_PNG", int(PBVR_OUTPUT_PNG, c_int64_t))
  call put("PBVR_OUTPUT_EXR", int(PBVR_OUTPUT_EXR, c_int64_t))
  call put("PBVR_CAMERA_EYE", int(PBVR_CAMERA_EYE, c_int64_t))
  call put("PBVR_CAMERA_TARGET", int(PBVR_CAMERA_TARGET, c_int64_t))
  call put("PBVR_CAMERA_UP", int(PBVR_CAMERA_UP, c_int64_t))
  call put("PBVR_CAMERA_FOVY", int(PBVR_CAMERA_FOVY, c_int64_t))
  call put("PBVR_CAMERA_ORTHO", int(PBVR_CAMERA_ORTHO, c_int64_t))
  ! Sizes twice: as the types lay out (c_sizeof) and as the preset struct_size says.
  call put("sizeof(pbvr_array)", int(c_sizeof(a), c_int64_t))
  call put("sizeof(pbvr_field)", int(c_sizeof(f), c_int64_t))
  call put("sizeof(pbvr_mesh)", int(c_sizeof(m), c_int64_t))
  call put("sizeof(pbvr_state)", int(c_sizeof(s), c_int64_t))
  call put("sizeof(pbvr_options)", int(c_sizeof(o), c_int64_t))
  call put("pbvr_field.struct_size", int(f%struct_size, c_int64_t))
  call put("pbvr_mesh.struct_size", int(m%struct_size, c_int64_t))
  call put("pbvr_state.struct_size", int(s%struct_size, c_int64_t))
  call put("pbvr_options.struct_size", int(o%struct_size, c_int64_t))

contains

  subroutine put(name, value)
    character(len=*), intent(in) :: name
    integer(c_int64_t), intent(in) :: value
    write(*, '(a, 1x, i0)') name, value
  end subroutine put

end program fortran_abi
