! pbvr with MPI's Fortran 2008 bindings: pbvr_use_communicator(options, comm) for a type(MPI_Comm)
! of mpi_f08 or an integer handle. A module of its own, so that the pbvr module compiles without
! MPI; use both (use pbvr, use pbvr_mpi).
module pbvr_mpi
  use mpi_f08, only: MPI_Comm
  use pbvr, only: pbvr_options, pbvr_use_communicator_handle
  implicit none
  private
  public :: pbvr_use_communicator

  ! Sets options%use_communicator = 1 and options%communicator: pbvr_initialize, pbvr_execute,
  ! pbvr_steer and pbvr_finalize are then collective over that communicator (pbvr.h, MPI).
  interface pbvr_use_communicator
    procedure :: use_communicator_f08, pbvr_use_communicator_handle
  end interface pbvr_use_communicator

contains

  subroutine use_communicator_f08(options, comm)
    type(pbvr_options), intent(inout) :: options
    type(MPI_Comm), intent(in) :: comm
    call pbvr_use_communicator_handle(options, comm%MPI_VAL)
  end subroutine use_communicator_f08

end module pbvr_mpi
