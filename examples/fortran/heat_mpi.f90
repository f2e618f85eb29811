! pbvr_heat_fortran_mpi: pbvr_heat_fortran's run split over MPI ranks and rendered collectively
! (options%use_communicator over MPI_COMM_WORLD), one image per step, written by rank 0.
!   mpirun -np N pbvr_heat_fortran_mpi [OUTPUT_DIR [STEPS [CELLS]]]
! Slabs along z: rank r owns the hexahedron layers k0 <= k < k1, k0 = n r / N, k1 = n (r+1) / N,
! and holds one more layer on each side as ghost cells (ghost_cells = 1), with the node layers
! max(k0-1, 0) .. min(k1+1, n). Node layer k is drawn and updated by the owner of hexahedron
! layer min(k, n-1) (node_owner); after every update each rank receives the node layers it holds
! but does not own from their owners. The values are those of the serial program, bit for bit,
! and the global node and cell ids are its node and cell indices, so N ranks render its image.
! A rank that owns no layer (N > n) passes an empty mesh to every call. Only rank 0 prints.
! Exit status 1 when any pbvr call failed (the run goes on regardless).

! The slab decomposition of n hexahedron layers over N ranks, and the halo exchange.
module heat_slabs
  use, intrinsic :: iso_c_binding
  use mpi_f08
  implicit none
  private
  public :: hex_layers, layer_owner, owned_node_layers, held_node_layers, halo_plan, halo_exchange

  ! The halo exchange of this rank: peer, first slab index and count of each message.
  integer, allocatable :: send_peer(:), send_first(:), send_count(:), recv_peer(:), recv_first(:), recv_count(:)

contains

  ! The hexahedron layers k0 <= k < k1 that rank r owns.
  pure subroutine hex_layers(n, ranks, r, k0, k1)
    integer, intent(in) :: n, ranks, r
    integer, intent(out) :: k0, k1
    k0 = n * r / ranks
    k1 = n * (r + 1) / ranks
  end subroutine hex_layers

  ! The rank that owns hexahedron layer k: the last r with n r / N <= k, that is r < (k+1) N / n.
  pure integer function layer_owner(n, ranks, k)
    integer, intent(in) :: n, ranks, k
    layer_owner = ((k + 1) * ranks - 1) / n
  end function layer_owner

  ! The node layers first..last that rank r owns (none: last < first): those of its hexahedron
  ! layers, and layer n on the last rank.
  pure subroutine owned_node_layers(n, ranks, r, first, last)
    integer, intent(in) :: n, ranks, r
    integer, intent(out) :: first, last
    call hex_layers(n, ranks, r, first, last)
    last = last - 1
    if (r == ranks - 1) last = n
  end subroutine owned_node_layers

  ! The node layers first..last that rank r holds (none: last < first).
  pure subroutine held_node_layers(n, ranks, r, first, last)
    integer, intent(in) :: n, ranks, r
    integer, intent(out) :: first, last
    integer :: k0, k1
    call hex_layers(n, ranks, r, k0, k1)
    first = 0
    last = -1
    if (k0 < k1) then
      first = max(k0 - 1, 0)
      last = min(k1 + 1, n)
    end if
  end subroutine held_node_layers

  ! One message per ordered pair of ranks whose sender owns node layers the receiver holds; the
  ! slab of `rank` starts at node layer node_k0, with layer_nodes nodes per layer.
  subroutine halo_plan(n, ranks, rank, node_k0, layer_nodes)
    integer, intent(in) :: n, ranks, rank, node_k0, layer_nodes
    integer :: q, own_first, own_last, held_first, held_last, other_first, other_last, first, last, count
    call owned_node_layers(n, ranks, rank, own_first, own_last)
    call held_node_layers(n, ranks, rank, held_first, held_last)
    allocate(send_peer(0), send_first(0), send_count(0), recv_peer(0), recv_first(0), recv_count(0))
    do q = 0, ranks - 1
      if (q == rank) cycle
      call held_node_layers(n, ranks, q, other_first, other_last)
      first = max(own_first, other_first)
      last = min(own_last, other_last)
      count = layer_nodes * (last - first + 1)
      if (count > 0) then
        send_peer = [send_peer, q]
        send_first = [send_first, 1 + layer_nodes * (first - node_k0)]
        send_count = [send_count, count]
      end if
      call owned_node_layers(n, ranks, q, other_first, other_last)
      first = max(other_first, held_first)
      last = min(other_last, held_last)
      count = layer_nodes * (last - first + 1)
      if (count > 0) then
        recv_peer = [recv_peer, q]
        recv_first = [recv_first, 1 + layer_nodes * (first - node_k0)]
        recv_count = [recv_count, count]
      end if
    end do
  end subroutine halo_plan

  ! The heat_exchange of heat_solver over MPI_COMM_WORLD, as halo_plan planned it.
  subroutine halo_exchange(values)
    real(c_double), intent(inout), contiguous, asynchronous :: values(:)
    type(MPI_Request) :: requests(size(send_peer) + size(recv_peer))
    integer :: i
    do i = 1, size(recv_peer)
      call MPI_Irecv(values(recv_first(i):recv_first(i) + recv_count(i) - 1), recv_count(i), MPI_DOUBLE_PRECISION, &
                     recv_peer(i), 0, MPI_COMM_WORLD, requests(i))
    end do
    do i = 1, size(send_peer)
      call MPI_Isend(values(send_first(i):send_first(i) + send_count(i) - 1), send_count(i), MPI_DOUBLE_PRECISION, &
                     send_peer(i), 0, MPI_COMM_WORLD, requests(size(recv_peer) + i))
    end do
    call MPI_Waitall(size(requests), requests, MPI_STATUSES_IGNORE)
  end subroutine halo_exchange

end module heat_slabs

program pbvr_heat_fortran_mpi
  use, intrinsic :: iso_c_binding
  use mpi_f08
  use pbvr
  use pbvr_mpi
  use heat_solver
  use heat_slabs
  implicit none
  type(heat_slab), target :: slab
  type(pbvr_options) :: options
  type(pbvr_mesh) :: mesh
  type(pbvr_field), target :: field
  type(c_ptr) :: handle
  integer :: steps, n, failures, rank, ranks, k0, k1, held_first, held_last, own_first, own_last, l, layer_nodes
  integer(c_int) :: status
  integer(c_int64_t), allocatable, target :: node_ids(:), cell_ids(:)
  integer(c_int32_t), allocatable, target :: node_owner(:)
  integer(c_int8_t), allocatable, target :: ghost_cells(:)

  call MPI_Init()
  call MPI_Comm_rank(MPI_COMM_WORLD, rank)
  call MPI_Comm_size(MPI_COMM_WORLD, ranks)
  call heat_setup("out/heat_fortran_mpi", options, steps, n)
  call pbvr_use_communicator(options, MPI_COMM_WORLD)

  call hex_layers(n, ranks, rank, k0, k1)
  call held_node_layers(n, ranks, rank, held_first, held_last)
  call owned_node_layers(n, ranks, rank, own_first, own_last)
  call heat_slab_build(slab, n, held_first, held_last, own_first, own_last)
  layer_nodes = slab%m * slab%m
  node_ids = [(int(l, c_int64_t) + int(layer_nodes, c_int64_t) * held_first, l = 0, size(slab%x) - 1)]
  cell_ids = [(int(l, c_int64_t) + 6_c_int64_t * n * n * held_first, l = 0, size(slab%tets) / 4 - 1)]
  node_owner = [(int(layer_owner(n, ranks, min(held_first + l / layer_nodes, n - 1)), c_int32_t), &
                 l = 0, size(slab%x) - 1)]
  ghost_cells = [(merge(1_c_int8_t, 0_c_int8_t, held_first + l / (6 * n * n) < k0 .or. &
                                                held_first + l / (6 * n * n) >= k1), l = 0, size(slab%tets) / 4 - 1)]
  call halo_plan(n, ranks, rank, held_first, layer_nodes)

  status = pbvr_initialize(options, handle)
  if (status /= PBVR_OK) then
    if (rank == 0) write(*, '(a, a)') "pbvr_heat_fortran_mpi: pbvr_initialize: ", pbvr_last_error(handle)
    status = pbvr_finalize(handle)
    call MPI_Finalize()
    stop 1
  end if
  call heat_couple(slab, mesh, field)
  mesh%global_node_ids = pbvr_array_of(node_ids)
  mesh%global_cell_ids = pbvr_array_of(cell_ids)
  mesh%node_owner = pbvr_array_of(node_owner)
  mesh%ghost_cells = pbvr_array_of(ghost_cells)
  failures = heat_run(slab, steps, handle, mesh, field, "pbvr_heat_fortran_mpi", rank == 0, halo_exchange)
  if (rank == 0) write(*, '(a, i0, a, i0, a, a)') "pbvr_heat_fortran_mpi: ", steps, " steps on ", ranks, &
                                                 " ranks; pbvr: ", pbvr_about(handle)
  status = pbvr_finalize(handle)
  call MPI_Finalize()
  if (failures > 0) stop 1
end program pbvr_heat_fortran_mpi
