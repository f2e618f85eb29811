! pbvr_heat_fortran: examples/heat's solver loop in Fortran 2008, coupled through the pbvr module
! (ISO_C_BINDING over pbvr.h): the same lattice of (n+1)^3 nodes split into Kuhn tetrahedra, the
! same explicit heat equation with a circling Gaussian source, pbvr_execute every step.
!   pbvr_heat_fortran [OUTPUT_DIR [STEPS [CELLS]]]
! Exit status 1 when any pbvr call failed (the run goes on regardless).
program pbvr_heat_fortran
  use, intrinsic :: iso_c_binding
  use pbvr
  implicit none
  integer, parameter :: substeps = 10
  real(c_double), parameter :: kappa = 0.05d0, pi = 3.14159265358979323846d0
  character(len=512) :: arg
  character(kind=c_char, len=:), allocatable, target :: out_dir, field_name, tf_name
  integer :: steps = 20, n = 12, m, i, j, k, p, s, step, c, base, node, failures
  integer(c_int) :: status
  real(c_double), allocatable, target :: x(:), y(:), z(:), temperature(:), next(:)
  integer(c_int32_t), allocatable, target :: tets(:)
  integer :: order(3, 6), stride(3), tet(4)
  real(c_double) :: h, dt, t, laplace, r2, cx, cy, q
  type(pbvr_options) :: options
  type(pbvr_mesh) :: mesh
  type(pbvr_state) :: state
  type(pbvr_field), target :: field
  type(c_ptr) :: handle
  integer(c_int64_t) :: clock_start, clock_end, clock_rate

  arg = "out/heat_fortran"
  if (command_argument_count() >= 1) call get_command_argument(1, arg)
  out_dir = pbvr_c_string(arg)
  if (command_argument_count() >= 2) then
    call get_command_argument(2, arg)
    read(arg, *) steps
  end if
  if (command_argument_count() >= 3) then
    call get_command_argument(3, arg)
    read(arg, *) n
  end if
  field_name = pbvr_c_string("T")
  tf_name = pbvr_c_string("inferno")

  ! The lattice and its tetrahedra (0-based node ids, VTK order, as pbvr reads them).
  m = n + 1
  allocate(x(m**3), y(m**3), z(m**3), temperature(m**3), next(m**3), tets(24 * n**3))
  do k = 0, n
    do j = 0, n
      do i = 0, n
        node = 1 + i + m * (j + m * k)
        x(node) = real(i, c_double) / n
        y(node) = real(j, c_double) / n
        z(node) = real(k, c_double) / n
      end do
    end do
  end do
  order = reshape([0, 1, 2, 1, 2, 0, 2, 0, 1, 0, 2, 1, 2, 1, 0, 1, 0, 2], [3, 6])
  stride = [1, m, m * m]
  c = 0
  do k = 0, n - 1
    do j = 0, n - 1
      do i = 0, n - 1
        base = i + m * (j + m * k)
        do p = 1, 6
          tet(1) = base
          do s = 1, 3
            tet(s + 1) = tet(s) + stride(order(s, p) + 1)
          end do
          if (p > 3) tet([3, 4]) = tet([4, 3])
          tets(c + 1:c + 4) = int(tet, c_int32_t)
          c = c + 4
        end do
      end do
    end do
  end do
  temperature = 0
  next = 0

  options%output_dir = c_loc(out_dir)
  options%field = c_loc(field_name)
  options%tf = c_loc(tf_name)
  options%width = 256
  options%height = 256
  options%repetitions = 16
  options%overwrite = 1
  options%range = [0d0, 1d0]
  options%camera_fields = ior(PBVR_CAMERA_EYE, PBVR_CAMERA_TARGET)
  options%eye = [2.2d0, 1.6d0, 2.6d0]
  options%target = [0.5d0, 0.5d0, 0.5d0]
  status = pbvr_initialize(options, handle)
  if (status /= PBVR_OK) then
    write(*, '(a, a)') "pbvr_heat_fortran: pbvr_initialize: ", pbvr_last_error(handle)
    status = pbvr_finalize(handle)
    stop 1
  end if

  mesh%shape = PBVR_SHAPE_TET
  mesh%topology_version = 1
  mesh%node_count = size(x, kind=c_int64_t)
  mesh%cell_count = size(tets, kind=c_int64_t) / 4
  mesh%coords(1) = pbvr_array_of(x)
  mesh%coords(2) = pbvr_array_of(y)
  mesh%coords(3) = pbvr_array_of(z)
  mesh%connectivity = pbvr_array_of(tets)
  field%name = c_loc(field_name)
  field%component_count = 1
  mesh%fields = c_loc(field)
  mesh%field_count = 1

  h = 1d0 / n
  dt = 0.9d0 * h * h / (6d0 * kappa)
  t = 0
  failures = 0
  do step = 0, steps - 1
    call system_clock(clock_start, clock_rate)
    do s = 1, substeps
      cx = 0.5d0 + 0.25d0 * cos(2 * pi * t)
      cy = 0.5d0 + 0.25d0 * sin(2 * pi * t)
      do k = 1, n - 1
        do j = 1, n - 1
          do i = 1, n - 1
            c = 1 + i + m * (j + m * k)
            laplace = (temperature(c - 1) + temperature(c + 1) + temperature(c - m) + temperature(c + m) + &
                       temperature(c - m * m) + temperature(c + m * m) - 6 * temperature(c)) / (h * h)
            r2 = (x(c) - cx)**2 + (y(c) - cy)**2 + (z(c) - 0.5d0)**2
            q = 20d0 * exp(-r2 / (2d0 * 0.08d0**2))
            next(c) = temperature(c) + dt * (kappa * laplace + q)
          end do
        end do
      end do
      temperature = next
      t = t + dt
    end do
    call system_clock(clock_end)
    field%components(1) = pbvr_array_of(temperature)
    state%cycle = step
    state%time = t
    state%solver_step_s = real(clock_end - clock_start, c_double) / clock_rate
    status = pbvr_execute(handle, mesh, state)
    if (status /= PBVR_OK) then
      failures = failures + 1
      write(*, '(a, i0, a, a)') "pbvr_heat_fortran: step ", step, ": ", pbvr_last_error(handle)
    end if
  end do
  write(*, '(a, i0, a, a)') "pbvr_heat_fortran: ", steps, " steps; pbvr: ", pbvr_about(handle)
  status = pbvr_finalize(handle)
  if (failures > 0) stop 1
end program pbvr_heat_fortran
