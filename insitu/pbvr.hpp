// Header-only C++ wrapper of pbvr.h: a move-only handle that finalizes itself, and a builder that
// describes a solver's arrays (borrowed: they must stay valid until each execute returns). No
// exceptions: calls return pbvr_status, last_error() says why. Include mpi.h first for
// use_communicator(options, MPI_Comm).
//
//   pbvr_options options = PBVR_OPTIONS_INIT;
//   options.output_dir = "out";
//   pbvr::Adaptor adaptor(options);
//   pbvr::Mesh mesh;
//   mesh.coords(x, y, z, n).cells(PBVR_SHAPE_TET, tets, cell_count).node_field("T", t);
//   if (adaptor.execute(mesh, step, time) != PBVR_OK) std::cerr << adaptor.last_error() << "\n";
#ifndef PBVR_HPP
#define PBVR_HPP

#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "pbvr.h"

namespace pbvr {

template <class T>
constexpr std::int32_t type_of() {
  if constexpr (std::is_same_v<T, float>) return PBVR_FLOAT32;
  else if constexpr (std::is_same_v<T, double>) return PBVR_FLOAT64;
  else if constexpr (std::is_same_v<T, std::int32_t>) return PBVR_INT32;
  else if constexpr (std::is_same_v<T, std::int64_t>) return PBVR_INT64;
  else {
    static_assert(std::is_same_v<T, std::uint8_t>, "pbvr arrays hold float, double, int32_t, int64_t or uint8_t");
    return PBVR_UINT8;
  }
}

// `count` values of T: the first `offset_bytes` after `data`, then `stride_bytes` apart (0: packed).
template <class T>
pbvr_array array(const T* data, std::int64_t count, std::int64_t stride_bytes = 0, std::int64_t offset_bytes = 0) {
  pbvr_array a{};
  a.data = data;
  a.count = count;
  a.offset = offset_bytes;
  a.stride = stride_bytes;
  a.type = type_of<T>();
  return a;
}

// A mesh description over the solver's arrays; get() is what pbvr_execute takes.
class Mesh {
 public:
  Mesh() { mesh_.struct_size = static_cast<std::uint32_t>(sizeof(pbvr_mesh)); }

  template <class T>
  Mesh& coords(const T* x, const T* y, const T* z, std::int64_t node_count) {
    mesh_.node_count = node_count;
    mesh_.coords[0] = array(x, node_count);
    mesh_.coords[1] = array(y, node_count);
    mesh_.coords[2] = z != nullptr ? array(z, node_count) : pbvr_array{};
    return *this;
  }
  // x0 y0 z0 x1 y1 z1 ...
  template <class T>
  Mesh& interleaved_coords(const T* xyz, std::int64_t node_count) {
    mesh_.node_count = node_count;
    for (int c = 0; c < 3; ++c) mesh_.coords[c] = array(xyz, node_count, 3 * sizeof(T), c * sizeof(T));
    return *this;
  }
  // Every cell of one shape, its nodes in VTK order.
  template <class I>
  Mesh& cells(pbvr_shape shape, const I* connectivity, std::int64_t cell_count, int nodes_per_cell) {
    mesh_.shape = shape;
    mesh_.cell_count = cell_count;
    mesh_.connectivity = array(connectivity, cell_count * nodes_per_cell);
    return *this;
  }
  // Mixed cells: a VTK id per cell, and where each cell starts (cell_count + 1 offsets).
  template <class S, class I>
  Mesh& mixed_cells(const S* shapes, const I* offsets, const I* connectivity, std::int64_t cell_count) {
    mesh_.shape = PBVR_SHAPE_MIXED;
    mesh_.cell_count = cell_count;
    mesh_.shapes = array(shapes, cell_count);
    mesh_.offsets = array(offsets, cell_count + 1);
    mesh_.connectivity = array(connectivity, static_cast<std::int64_t>(offsets[cell_count]));
    return *this;
  }
  // A field of `components` interleaved values per node (or cell).
  template <class T>
  Mesh& field(const char* name, pbvr_association association, const T* values, int components = 1) {
    pbvr_field f{};
    f.struct_size = static_cast<std::uint32_t>(sizeof(pbvr_field));
    f.association = association;
    f.name = name;
    f.component_count = components;
    const std::int64_t n = association == PBVR_ASSOCIATION_VERTEX ? mesh_.node_count : mesh_.cell_count;
    for (int c = 0; c < components && c < PBVR_MAX_COMPONENTS; ++c) {
      f.components[c] = array(values, n, components * static_cast<std::int64_t>(sizeof(T)), c * static_cast<std::int64_t>(sizeof(T)));
    }
    fields_.push_back(f);
    return *this;
  }
  template <class T>
  Mesh& node_field(const char* name, const T* values, int components = 1) { return field(name, PBVR_ASSOCIATION_VERTEX, values, components); }
  template <class T>
  Mesh& cell_field(const char* name, const T* values, int components = 1) { return field(name, PBVR_ASSOCIATION_ELEMENT, values, components); }
  // vtkGhostType per cell.
  Mesh& ghost_cells(const std::uint8_t* ghosts) {
    mesh_.ghost_cells = array(ghosts, mesh_.cell_count);
    return *this;
  }
  Mesh& node_owner(const std::int32_t* ranks) {
    mesh_.node_owner = array(ranks, mesh_.node_count);
    return *this;
  }
  // Global ids (int32_t or int64_t) per node and per cell: the particles' random keys.
  template <class I>
  Mesh& global_ids(const I* node_ids, const I* cell_ids) {
    mesh_.global_node_ids = array(node_ids, mesh_.node_count);
    mesh_.global_cell_ids = array(cell_ids, mesh_.cell_count);
    return *this;
  }
  // Change it whenever coordinates or cells change (pbvr_mesh.topology_version).
  Mesh& topology_version(std::int64_t version) {
    mesh_.topology_version = version;
    return *this;
  }
  void clear_fields() { fields_.clear(); }

  const pbvr_mesh* get() {
    mesh_.fields = fields_.data();
    mesh_.field_count = static_cast<std::int32_t>(fields_.size());
    return &mesh_;
  }

 private:
  pbvr_mesh mesh_{};
  std::vector<pbvr_field> fields_;
};

#ifdef MPI_VERSION
// Render collectively over `comm` (mpi.h included before this header): pbvr_options takes its
// Fortran handle, so that pbvr.h needs no mpi.h.
inline void use_communicator(pbvr_options& options, MPI_Comm comm) {
  options.use_communicator = 1;
  options.communicator = static_cast<std::int32_t>(MPI_Comm_c2f(comm));
}
#endif

class Adaptor {
 public:
  Adaptor() = default;
  explicit Adaptor(const pbvr_options& options) { status_ = pbvr_initialize(&options, &handle_); }
  ~Adaptor() { (void)pbvr_finalize(handle_); }
  Adaptor(Adaptor&& other) noexcept : handle_(std::exchange(other.handle_, nullptr)), status_(other.status_) {}
  Adaptor& operator=(Adaptor&& other) noexcept {
    std::swap(handle_, other.handle_);
    std::swap(status_, other.status_);
    return *this;
  }
  Adaptor(const Adaptor&) = delete;
  Adaptor& operator=(const Adaptor&) = delete;

  // pbvr_initialize's status.
  pbvr_status status() const { return status_; }
  pbvr_status execute(Mesh& mesh, std::int64_t cycle, double time, double solver_step_s = 0.0) {
    pbvr_state state{};
    state.struct_size = static_cast<std::uint32_t>(sizeof(pbvr_state));
    state.cycle = cycle;
    state.time = time;
    state.solver_step_s = solver_step_s;
    return pbvr_execute(handle_, mesh.get(), &state);
  }
  pbvr_status steer() { return pbvr_steer(handle_); }
  std::string last_error() const { return pbvr_last_error(handle_); }
  std::string about() const { return pbvr_about(handle_); }
  pbvr_handle* get() const { return handle_; }

 private:
  pbvr_handle* handle_ = nullptr;
  pbvr_status status_ = PBVR_INVALID_ARGUMENT;
};

}  // namespace pbvr

#endif  // PBVR_HPP
