! pbvr_heat_fortran: examples/heat's solver loop in Fortran 2008, coupled through the pbvr module
! (ISO_C_BINDING over pbvr.h): the same lattice of (n+1)^3 nodes split into Kuhn tetrahedra, the
! same explicit heat equation with a circling Gaussian source (heat_solver.f90), pbvr_execute every
! step. heat_mpi.f90 is the same run split over MPI ranks.
!   pbvr_heat_fortran [OUTPUT_DIR [STEPS [CELLS]]]
! Exit status 1 when any pbvr call failed (the run goes on regardless).
program pbvr_heat_fortran
  use, intrinsic :: iso_c_binding
  use pbvr
  use heat_solver
  implicit none
  type(heat_slab), target :: slab
  type(pbvr_options) :: options
  type(pbvr_mesh) :: mesh
  type(pbvr_field), target :: field
  type(c_ptr) :: handle
  integer :: steps, n, failures
  integer(c_int) :: status

  call heat_setup("out/heat_fortran", options, steps, n)
  call heat_slab_build(slab, n, 0, n, 0, n)
  status = pbvr_initialize(options, handle)
  if (status /= PBVR_OK) then
    write(*, '(a, a)') "pbvr_heat_fortran: pbvr_initialize: ", pbvr_last_error(handle)
    status = pbvr_finalize(handle)
    stop 1
  end if
  call heat_couple(slab, mesh, field)
  failures = heat_run(slab, steps, handle, mesh, field, "pbvr_heat_fortran", .true.)
  write(*, '(a, i0, a, a)') "pbvr_heat_fortran: ", steps, " steps; pbvr: ", pbvr_about(handle)
  status = pbvr_finalize(handle)
  if (failures > 0) stop 1
end program pbvr_heat_fortran
