! The solver of pbvr_heat_fortran and pbvr_heat_fortran_mpi: examples/heat's lattice of n^3
! hexahedra on the unit cube, (n+1)^3 nodes, each hexahedron split into 6 Kuhn tetrahedra, and its
! explicit heat equation with a Gaussian source circling at z = 0.5; boundary nodes stay 0.
! A slab is the node layers node_k0..node_k1 (global k, all of them in the serial program) and the
! hexahedron layers between them. Both programs update a node with the same arithmetic from the
! same neighbour values, so its value does not depend on the slab it is in.
module heat_solver
  use, intrinsic :: iso_c_binding
  use pbvr
  implicit none
  private
  public :: heat_slab, heat_exchange, heat_setup, heat_slab_build, heat_couple, heat_run

  integer, parameter :: substeps = 10
  real(c_double), parameter :: kappa = 0.05d0, pi = 3.14159265358979323846d0
  ! Borrowed by pbvr_initialize (options) and by every pbvr_execute (the field's name).
  character(kind=c_char, len=:), allocatable, target :: out_dir, field_name, tf_name

  type :: heat_slab
    integer :: n = 0, m = 0               ! hexahedra and nodes per axis
    integer :: node_k0 = 0, node_k1 = -1  ! the node layers held; none when node_k1 < node_k0
    integer :: own_k0 = 0, own_k1 = -1    ! the node layers owned: updated here, drawn by this rank
    real(c_double), allocatable :: x(:), y(:), z(:), temperature(:), next(:)
    integer(c_int32_t), allocatable :: tets(:)  ! 0-based ids of the slab's nodes, VTK order
  end type heat_slab

  ! Fills the held node layers that are not owned with their owners' values (a halo exchange).
  abstract interface
    subroutine heat_exchange(values)
      import :: c_double
      real(c_double), intent(inout), contiguous, asynchronous :: values(:)
    end subroutine heat_exchange
  end interface

contains

  ! [OUTPUT_DIR [STEPS [CELLS]]] from the command line, and the options both programs render with.
  subroutine heat_setup(default_dir, options, steps, n)
    character(len=*), intent(in) :: default_dir
    type(pbvr_options), intent(inout) :: options
    integer, intent(out) :: steps, n
    character(len=512) :: arg
    arg = default_dir
    if (command_argument_count() >= 1) call get_command_argument(1, arg)
    out_dir = pbvr_c_string(arg)
    steps = 20
    if (command_argument_count() >= 2) then
      call get_command_argument(2, arg)
      read(arg, *) steps
    end if
    n = 12
    if (command_argument_count() >= 3) then
      call get_command_argument(3, arg)
      read(arg, *) n
    end if
    field_name = pbvr_c_string("T")
    tf_name = pbvr_c_string("inferno")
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
  end subroutine heat_setup

  ! The slab of node layers node_k0..node_k1 of an n^3 lattice, updating own_k0..own_k1, at T = 0.
  ! Its nodes and tetrahedra are in ascending global order: slab node l is global node
  ! l + (n+1)^2 node_k0, slab tetrahedron c global tetrahedron c + 6 n^2 node_k0.
  subroutine heat_slab_build(slab, n, node_k0, node_k1, own_k0, own_k1)
    type(heat_slab), intent(out) :: slab
    integer, intent(in) :: n, node_k0, node_k1, own_k0, own_k1
    integer :: m, layers, i, j, k, p, s, c, node, base, order(3, 6), stride(3), tet(4)
    m = n + 1
    layers = max(node_k1 - node_k0 + 1, 0)
    slab%n = n
    slab%m = m
    slab%node_k0 = node_k0
    slab%node_k1 = node_k1
    slab%own_k0 = own_k0
    slab%own_k1 = own_k1
    allocate(slab%x(m * m * layers), slab%y(m * m * layers), slab%z(m * m * layers), &
             slab%temperature(m * m * layers), slab%next(m * m * layers), &
             slab%tets(24 * n * n * max(layers - 1, 0)))
    do k = node_k0, node_k1
      do j = 0, n
        do i = 0, n
          node = 1 + i + m * (j + m * (k - node_k0))
          slab%x(node) = real(i, c_double) / n
          slab%y(node) = real(j, c_double) / n
          slab%z(node) = real(k, c_double) / n
        end do
      end do
    end do
    order = reshape([0, 1, 2, 1, 2, 0, 2, 0, 1, 0, 2, 1, 2, 1, 0, 1, 0, 2], [3, 6])
    stride = [1, m, m * m]
    c = 0
    do k = node_k0, node_k1 - 1
      do j = 0, n - 1
        do i = 0, n - 1
          base = i + m * (j + m * (k - node_k0))
          do p = 1, 6
            tet(1) = base
            do s = 1, 3
              tet(s + 1) = tet(s) + stride(order(s, p) + 1)
            end do
            if (p > 3) tet([3, 4]) = tet([4, 3])
            slab%tets(c + 1:c + 4) = int(tet, c_int32_t)
            c = c + 4
          end do
        end do
      end do
    end do
    slab%temperature = 0
    slab%next = 0
  end subroutine heat_slab_build

  ! The mesh and field pbvr reads, pointing into the slab (both TARGET in the caller).
  subroutine heat_couple(slab, mesh, field)
    type(heat_slab), intent(in), target :: slab
    type(pbvr_mesh), intent(inout) :: mesh
    type(pbvr_field), intent(inout), target :: field
    mesh%shape = PBVR_SHAPE_TET
    mesh%topology_version = 1
    mesh%node_count = size(slab%x, kind=c_int64_t)
    mesh%cell_count = size(slab%tets, kind=c_int64_t) / 4
    mesh%coords(1) = pbvr_array_of(slab%x)
    mesh%coords(2) = pbvr_array_of(slab%y)
    mesh%coords(3) = pbvr_array_of(slab%z)
    mesh%connectivity = pbvr_array_of(slab%tets)
    field%name = c_loc(field_name)
    field%component_count = 1
    mesh%fields = c_loc(field)
    mesh%field_count = 1
  end subroutine heat_couple

  ! `steps` steps of `substeps` explicit updates, pbvr_execute after each (the run goes on when it
  ! fails; report: print its message). exchange, when given, runs after every update. Returns the
  ! number of failed pbvr_execute calls.
  integer function heat_run(slab, steps, handle, mesh, field, program_name, report, exchange) result(failures)
    type(heat_slab), intent(inout), target :: slab
    integer, intent(in) :: steps
    type(c_ptr), intent(in) :: handle
    type(pbvr_mesh), intent(in) :: mesh
    type(pbvr_field), intent(inout), target :: field  ! mesh%fields points to it
    character(len=*), intent(in) :: program_name
    logical, intent(in) :: report
    procedure(heat_exchange), optional :: exchange
    type(pbvr_state) :: state
    integer :: step, s
    integer(c_int) :: status
    integer(c_int64_t) :: clock_start, clock_end, clock_rate
    real(c_double) :: h, dt, t
    h = 1d0 / slab%n
    dt = 0.9d0 * h * h / (6d0 * kappa)
    t = 0
    failures = 0
    do step = 0, steps - 1
      call system_clock(clock_start, clock_rate)
      do s = 1, substeps
        call update(slab, h, dt, t)
        if (present(exchange)) call exchange(slab%temperature)
        t = t + dt
      end do
      call system_clock(clock_end)
      field%components(1) = pbvr_array_of(slab%temperature)
      state%cycle = step
      state%time = t
      state%solver_step_s = real(clock_end - clock_start, c_double) / clock_rate
      status = pbvr_execute(handle, mesh, state)
      if (status /= PBVR_OK) then
        failures = failures + 1
        if (report) write(*, '(a, a, i0, a, a)') program_name, ": step ", step, ": ", pbvr_last_error(handle)
      end if
    end do
  end function heat_run

  ! One explicit update at time t of the interior nodes of the owned layers.
  subroutine update(slab, h, dt, t)
    type(heat_slab), intent(inout) :: slab
    real(c_double), intent(in) :: h, dt, t
    integer :: i, j, k, c, m, first, last
    real(c_double) :: cx, cy, laplace, r2, q
    m = slab%m
    cx = 0.5d0 + 0.25d0 * cos(2 * pi * t)
    cy = 0.5d0 + 0.25d0 * sin(2 * pi * t)
    do k = max(slab%own_k0, 1), min(slab%own_k1, slab%n - 1)
      do j = 1, slab%n - 1
        do i = 1, slab%n - 1
          c = 1 + i + m * (j + m * (k - slab%node_k0))
          laplace = (slab%temperature(c - 1) + slab%temperature(c + 1) + slab%temperature(c - m) + &
                     slab%temperature(c + m) + slab%temperature(c - m * m) + slab%temperature(c + m * m) - &
                     6 * slab%temperature(c)) / (h * h)
          r2 = (slab%x(c) - cx)**2 + (slab%y(c) - cy)**2 + (slab%z(c) - 0.5d0)**2
          q = 20d0 * exp(-r2 / (2d0 * 0.08d0**2))
          slab%next(c) = slab%temperature(c) + dt * (kappa * laplace + q)
        end do
      end do
    end do
    first = 1 + m * m * (slab%own_k0 - slab%node_k0)
    last = m * m * (slab%own_k1 - slab%node_k0 + 1)
    slab%temperature(first:last) = slab%next(first:last)
  end subroutine update

end module heat_solver
