! pbvr in situ from Fortran 2008: the C ABI of pbvr.h through ISO_C_BINDING. The same enumerator
! values, the same struct layouts (bind(c) types whose struct_size is preset, so a declared
! variable is ready to fill), the same functions, and helpers for arrays and strings. The rules of
! pbvr.h hold: every array and string is borrowed for the duration of a call (pass contiguous
! arrays with the TARGET attribute), a failed call returns its status and pbvr_last_error(handle)
! says why, and the calls are collective only with options%use_communicator = 1 (pbvr.h, MPI).
! The module needs no MPI: pbvr_use_communicator_handle takes the communicator's integer handle,
! and the pbvr_mpi module (pbvr_mpi.f90) adds pbvr_use_communicator for mpi_f08's
! type(MPI_Comm). tests/insitu/abi_test.cpp checks the values against the C header.
module pbvr
  use, intrinsic :: iso_c_binding
  implicit none

  integer(c_int), parameter :: PBVR_ABI_VERSION = 2
  integer(c_int), parameter :: PBVR_MAX_COMPONENTS = 9

  enum, bind(c)
    enumerator :: PBVR_OK = 0, PBVR_INVALID_ARGUMENT = 1, PBVR_IO_ERROR = 2, PBVR_UNSUPPORTED = 3, &
                  PBVR_OUT_OF_MEMORY = 4, PBVR_DEVICE_ERROR = 5, PBVR_INTERNAL = 6, PBVR_DISABLED = 7
  end enum
  enum, bind(c)
    enumerator :: PBVR_TYPE_NONE = 0, PBVR_FLOAT32 = 1, PBVR_FLOAT64 = 2, PBVR_INT32 = 3, PBVR_INT64 = 4, &
                  PBVR_UINT8 = 5
  end enum
  enum, bind(c)
    enumerator :: PBVR_SHAPE_MIXED = 0, PBVR_SHAPE_LINE = 3, PBVR_SHAPE_TRIANGLE = 5, PBVR_SHAPE_QUAD = 9, &
                  PBVR_SHAPE_TET = 10, PBVR_SHAPE_HEX = 12, PBVR_SHAPE_WEDGE = 13, PBVR_SHAPE_PYRAMID = 14
  end enum
  enum, bind(c)
    enumerator :: PBVR_ASSOCIATION_VERTEX = 0, PBVR_ASSOCIATION_ELEMENT = 1
  end enum
  enum, bind(c)
    enumerator :: PBVR_MODE_NODE = 0, PBVR_MODE_CELL = 1
  end enum
  enum, bind(c)
    enumerator :: PBVR_SAMPLER_UNIFORM = 0, PBVR_SAMPLER_METROPOLIS = 1, PBVR_SAMPLER_REJECTION = 2
  end enum
  enum, bind(c)
    enumerator :: PBVR_OUTPUT_PNG = 1, PBVR_OUTPUT_EXR = 2
  end enum
  enum, bind(c)
    enumerator :: PBVR_CAMERA_EYE = 1, PBVR_CAMERA_TARGET = 2, PBVR_CAMERA_UP = 4, PBVR_CAMERA_FOVY = 8, &
                  PBVR_CAMERA_ORTHO = 16
  end enum

  ! sizeof() of the C structs (ABI version 2); the abi test compares them with C and c_sizeof.
  integer(c_int32_t), parameter :: PBVR_ARRAY_SIZE = 40, PBVR_FIELD_SIZE = 384, PBVR_MESH_SIZE = 448, &
                                   PBVR_STATE_SIZE = 32, PBVR_OPTIONS_SIZE = 296

  type, bind(c) :: pbvr_array
    type(c_ptr) :: data = c_null_ptr
    integer(c_int64_t) :: count = 0
    integer(c_int64_t) :: offset = 0
    integer(c_int64_t) :: stride = 0
    integer(c_int32_t) :: type = PBVR_TYPE_NONE
    integer(c_int32_t) :: reserved = 0
  end type pbvr_array

  type, bind(c) :: pbvr_field
    integer(c_int32_t) :: struct_size = PBVR_FIELD_SIZE
    integer(c_int32_t) :: association = PBVR_ASSOCIATION_VERTEX
    type(c_ptr) :: name = c_null_ptr
    integer(c_int32_t) :: component_count = 0
    integer(c_int32_t) :: reserved = 0
    type(pbvr_array) :: components(PBVR_MAX_COMPONENTS)
  end type pbvr_field

  type, bind(c) :: pbvr_mesh
    integer(c_int32_t) :: struct_size = PBVR_MESH_SIZE
    integer(c_int32_t) :: shape = PBVR_SHAPE_MIXED
    integer(c_int64_t) :: topology_version = 0
    integer(c_int64_t) :: node_count = 0
    integer(c_int64_t) :: cell_count = 0
    type(pbvr_array) :: coords(3)
    type(pbvr_array) :: connectivity
    type(pbvr_array) :: shapes
    type(pbvr_array) :: offsets
    type(pbvr_array) :: ghost_cells
    type(pbvr_array) :: node_owner
    type(c_ptr) :: fields = c_null_ptr
    integer(c_int32_t) :: field_count = 0
    integer(c_int32_t) :: reserved = 0
    ! ABI version 2: optional global ids (int32 or int64), the keys of the particles' random streams
    type(pbvr_array) :: global_node_ids
    type(pbvr_array) :: global_cell_ids
  end type pbvr_mesh

  type, bind(c) :: pbvr_state
    integer(c_int32_t) :: struct_size = PBVR_STATE_SIZE
    integer(c_int32_t) :: communicator = 0
    integer(c_int64_t) :: cycle = 0
    real(c_double) :: time = 0
    real(c_double) :: solver_step_s = 0
  end type pbvr_state

  type, bind(c) :: pbvr_options
    integer(c_int32_t) :: struct_size = PBVR_OPTIONS_SIZE
    integer(c_int32_t) :: mode = PBVR_MODE_NODE
    type(c_ptr) :: output_dir = c_null_ptr
    type(c_ptr) :: file_template = c_null_ptr
    type(c_ptr) :: field = c_null_ptr
    type(c_ptr) :: tf = c_null_ptr
    type(c_ptr) :: device = c_null_ptr
    integer(c_int32_t) :: width = 0, height = 0
    integer(c_int32_t) :: repetitions = 0
    integer(c_int32_t) :: subpixel_level = 0
    integer(c_int32_t) :: outputs = 0
    integer(c_int32_t) :: save_data = 0
    integer(c_int32_t) :: overwrite = 0
    integer(c_int32_t) :: max_failures = 0
    integer(c_int32_t) :: seed = 0
    integer(c_int32_t) :: camera_fields = 0
    integer(c_int32_t) :: range_from_data = 0
    integer(c_int32_t) :: validation = 0
    real(c_double) :: time_budget_s = 0
    real(c_double) :: dt = 0
    real(c_double) :: range(2) = 0
    real(c_double) :: eye(3) = 0, target(3) = 0, up(3) = 0
    real(c_double) :: fovy_degrees = 0
    real(c_double) :: ortho_height = 0
    real(c_double) :: background(3) = 0
    real(c_double) :: steering_interval_s = 0
    integer(c_int32_t) :: sampler = PBVR_SAMPLER_UNIFORM
    integer(c_int32_t) :: reserved = 0
    real(c_double) :: cell_radius = 0
    real(c_double) :: cell_radius_pixels = 0
    integer(c_int64_t) :: max_particles = 0
    ! ABI version 2: set both with pbvr_use_communicator_handle (or pbvr_mpi's pbvr_use_communicator)
    integer(c_int32_t) :: use_communicator = 0
    integer(c_int32_t) :: communicator = 0
    integer(c_int32_t) :: node_tf_at_node = 0   ! 1: node particles read the TF at their node's scalar
    integer(c_int32_t) :: linear_colors = 0
  end type pbvr_options

  interface
    ! pbvr_status pbvr_initialize(const pbvr_options*, pbvr_handle** out)
    integer(c_int) function pbvr_initialize(options, handle) bind(c, name="pbvr_initialize")
      import :: c_int, c_ptr, pbvr_options
      type(pbvr_options), intent(in) :: options
      type(c_ptr), intent(out) :: handle
    end function pbvr_initialize
    integer(c_int) function pbvr_execute(handle, mesh, state) bind(c, name="pbvr_execute")
      import :: c_int, c_ptr, pbvr_mesh, pbvr_state
      type(c_ptr), value :: handle
      type(pbvr_mesh), intent(in) :: mesh
      type(pbvr_state), intent(in) :: state
    end function pbvr_execute
    integer(c_int) function pbvr_steer(handle) bind(c, name="pbvr_steer")
      import :: c_int, c_ptr
      type(c_ptr), value :: handle
    end function pbvr_steer
    integer(c_int) function pbvr_finalize(handle) bind(c, name="pbvr_finalize")
      import :: c_int, c_ptr
      type(c_ptr), value :: handle
    end function pbvr_finalize
    type(c_ptr) function pbvr_last_error_c(handle) bind(c, name="pbvr_last_error")
      import :: c_ptr
      type(c_ptr), value :: handle
    end function pbvr_last_error_c
    type(c_ptr) function pbvr_about_c(handle) bind(c, name="pbvr_about")
      import :: c_ptr
      type(c_ptr), value :: handle
    end function pbvr_about_c
    integer(c_size_t) function pbvr_strlen(text) bind(c, name="strlen")
      import :: c_size_t, c_ptr
      type(c_ptr), value :: text
    end function pbvr_strlen
  end interface

  ! pbvr_array_of(x): the pbvr_array over a contiguous TARGET array of real(c_float),
  ! real(c_double), integer(c_int32_t), integer(c_int64_t) or integer(c_int8_t) (as uint8).
  interface pbvr_array_of
    module procedure array_f32, array_f64, array_i32, array_i64, array_u8
  end interface pbvr_array_of

contains

  ! Makes pbvr_initialize and the calls on its handle collective over the communicator whose
  ! Fortran handle (MPI_Fint) is `handle`: an integer communicator of `use mpi` or mpif.h, or
  ! comm%MPI_VAL of mpi_f08.
  subroutine pbvr_use_communicator_handle(options, handle)
    type(pbvr_options), intent(inout) :: options
    integer, intent(in) :: handle
    options%use_communicator = 1
    options%communicator = int(handle, c_int32_t)
  end subroutine pbvr_use_communicator_handle

  ! The text of a C string (what pbvr_last_error and pbvr_about return).
  function pbvr_text(c_text) result(text)
    type(c_ptr), intent(in) :: c_text
    character(len=:), allocatable :: text
    character(kind=c_char), pointer :: chars(:)
    integer :: i, n
    n = int(pbvr_strlen(c_text))
    call c_f_pointer(c_text, chars, [n])
    allocate(character(len=n) :: text)
    do i = 1, n
      text(i:i) = chars(i)
    end do
  end function pbvr_text

  function pbvr_last_error(handle) result(text)
    type(c_ptr), intent(in) :: handle
    character(len=:), allocatable :: text
    text = pbvr_text(pbvr_last_error_c(handle))
  end function pbvr_last_error

  function pbvr_about(handle) result(text)
    type(c_ptr), intent(in) :: handle
    character(len=:), allocatable :: text
    text = pbvr_text(pbvr_about_c(handle))
  end function pbvr_about

  ! A NUL-terminated copy of `text` to keep in an allocatable TARGET variable and pass by c_loc.
  function pbvr_c_string(text) result(c_text)
    character(len=*), intent(in) :: text
    character(kind=c_char, len=:), allocatable :: c_text
    c_text = trim(text) // c_null_char
  end function pbvr_c_string

  function array_f32(x) result(a)
    real(c_float), intent(in), target, contiguous :: x(:)
    type(pbvr_array) :: a
    a%data = c_loc(x)
    a%count = size(x, kind=c_int64_t)
    a%type = PBVR_FLOAT32
  end function array_f32

  function array_f64(x) result(a)
    real(c_double), intent(in), target, contiguous :: x(:)
    type(pbvr_array) :: a
    a%data = c_loc(x)
    a%count = size(x, kind=c_int64_t)
    a%type = PBVR_FLOAT64
  end function array_f64

  function array_i32(x) result(a)
    integer(c_int32_t), intent(in), target, contiguous :: x(:)
    type(pbvr_array) :: a
    a%data = c_loc(x)
    a%count = size(x, kind=c_int64_t)
    a%type = PBVR_INT32
  end function array_i32

  function array_i64(x) result(a)
    integer(c_int64_t), intent(in), target, contiguous :: x(:)
    type(pbvr_array) :: a
    a%data = c_loc(x)
    a%count = size(x, kind=c_int64_t)
    a%type = PBVR_INT64
  end function array_i64

  function array_u8(x) result(a)
    integer(c_int8_t), intent(in), target, contiguous :: x(:)
    type(pbvr_array) :: a
    a%data = c_loc(x)
    a%count = size(x, kind=c_int64_t)
    a%type = PBVR_UINT8
  end function array_u8

end module pbvr
