// The C ABI (insitu/pbvr.h) over the C++ adaptor. The only file of libpbvr whose symbols are
// exported (the version script made from pbvr.symbols.txt hides the rest). Every extern "C" body
// catches all exceptions: nothing crosses into the solver.
#include "insitu/pbvr.h"

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <memory>
#include <mutex>
#include <new>
#include <string>
#include <unordered_set>

#include <nlohmann/json.hpp>

#include "core/mesh/cell_type.h"
#include "insitu/adaptor.h"
#include "insitu/build_info.h"
#include "insitu/distributed.h"

struct pbvr_handle {
  std::unique_ptr<pbvr::insitu::Ranks> ranks;  // with options.use_communicator; outlives the adaptor
  std::unique_ptr<pbvr::insitu::Adaptor> adaptor;
  pbvr_status init_status = PBVR_OK;  // of pbvr_initialize; a failed handle answers with it
  std::string init_error;
  mutable std::string error_text, about_text;  // what the last pbvr_last_error / pbvr_about returned
};

namespace {

using pbvr::core::cat;
using pbvr::core::Code;
using pbvr::core::error;
namespace core = pbvr::core;
namespace insitu = pbvr::insitu;

static_assert(static_cast<int>(Code::invalid_argument) == PBVR_INVALID_ARGUMENT && static_cast<int>(Code::io_error) == PBVR_IO_ERROR &&
              static_cast<int>(Code::unsupported) == PBVR_UNSUPPORTED && static_cast<int>(Code::out_of_memory) == PBVR_OUT_OF_MEMORY &&
              static_cast<int>(Code::device_error) == PBVR_DEVICE_ERROR && static_cast<int>(Code::internal) == PBVR_INTERNAL,
              "pbvr_status mirrors core::Code");

pbvr_status c_status(const core::Status& s) { return static_cast<pbvr_status>(s.code); }

// The handles pbvr_initialize gave out and pbvr_finalize has not taken back. Every call looks its
// handle up here before touching it, so a finalized (or never issued) handle is refused, not
// read: solvers finalize twice (an error path and a destructor). Never destroyed, so calls made
// during the solver's static destruction still find it.
class LiveHandles {
 public:
  void add(const pbvr_handle* h) {
    const std::lock_guard lock(mutex_);
    handles_.insert(h);
  }
  bool remove(const pbvr_handle* h) {
    const std::lock_guard lock(mutex_);
    return handles_.erase(h) == 1;
  }
  bool contains(const pbvr_handle* h) const {
    const std::lock_guard lock(mutex_);
    return h != nullptr && handles_.count(h) == 1;
  }

 private:
  mutable std::mutex mutex_;
  std::unordered_set<const pbvr_handle*> handles_;
};

LiveHandles& live_handles() {
  static LiveHandles* handles = new LiveHandles;
  return *handles;
}

constexpr const char* kNotAHandle = "pbvr: not a live handle (already given to pbvr_finalize, or not from pbvr_initialize)";

// The struct as this library knows it: the caller's first struct_size bytes over zeros. Sizes
// below ABI version 1's are refused; bytes past what this library knows must be zero (a newer
// header's fields that this library would otherwise ignore silently).
// The size of each struct in ABI version 1, the smallest accepted: later fields read as 0.
template <class T>
constexpr std::size_t kVersion1Size = sizeof(T);
template <>
constexpr std::size_t kVersion1Size<pbvr_options> = offsetof(pbvr_options, use_communicator);
template <>
constexpr std::size_t kVersion1Size<pbvr_mesh> = offsetof(pbvr_mesh, global_node_ids);

template <class T>
core::Result<T> read_struct(const T* in, const char* name) {
  if (in == nullptr) return error(Code::invalid_argument, cat(name, " is NULL"));
  std::uint32_t size = 0;
  std::memcpy(&size, in, sizeof size);
  if (size < kVersion1Size<T> || (size > kVersion1Size<T> && size < sizeof(T))) {
    return error(Code::invalid_argument, cat(name, ".struct_size is ", size, ", neither ", kVersion1Size<T>, " (ABI version 1) nor at least ", sizeof(T),
                                             ": initialize it with its PBVR_*_INIT macro"));
  }
  const auto* bytes = reinterpret_cast<const unsigned char*>(in);
  for (std::size_t i = sizeof(T); i < size; ++i) {
    if (bytes[i] != 0) return error(Code::unsupported, cat(name, " sets fields (byte ", i, ") this pbvr library does not know; it is older than the header"));
  }
  T out{};
  std::memcpy(&out, in, std::min<std::size_t>(size, sizeof(T)));
  return out;
}

std::optional<core::ScalarType> scalar_type(std::int32_t type) {
  switch (type) {
    case PBVR_FLOAT32: return core::ScalarType::float32;
    case PBVR_FLOAT64: return core::ScalarType::float64;
    case PBVR_INT32: return core::ScalarType::int32;
    case PBVR_INT64: return core::ScalarType::int64;
    case PBVR_UINT8: return core::ScalarType::uint8;
    default: return std::nullopt;
  }
}

enum class Kind { real, index, shape, ghost, owner };

bool allowed(Kind kind, core::ScalarType t) {
  using core::ScalarType;
  switch (kind) {
    case Kind::real: return t == ScalarType::float32 || t == ScalarType::float64;
    case Kind::index: return t == ScalarType::int32 || t == ScalarType::int64;
    case Kind::shape: return t == ScalarType::uint8 || t == ScalarType::int32 || t == ScalarType::int64;
    case Kind::ghost: return t == ScalarType::uint8;
    case Kind::owner: return t == ScalarType::int32;
  }
  return false;
}

core::Result<core::ArrayView> array_view(const pbvr_array& a, const std::string& name, Kind kind) {
  if (a.data == nullptr) {
    if (a.count != 0) return error(Code::invalid_argument, cat(name, ": data is NULL, count is ", a.count));
    return core::ArrayView{};
  }
  const auto type = scalar_type(a.type);
  if (!type || !allowed(kind, *type)) return error(Code::invalid_argument, cat(name, ": element type ", a.type, " is not allowed here"));
  if (a.count < 0 || a.offset < 0 || a.stride < 0) {
    return error(Code::invalid_argument, cat(name, ": negative count, offset or stride (", a.count, ", ", a.offset, ", ", a.stride, ")"));
  }
  return core::ArrayView{static_cast<const std::byte*>(a.data) + a.offset, *type, a.count, a.stride};
}

core::Result<insitu::StepInput> step_input(const pbvr_mesh* mesh_in, const pbvr_state* state_in) {
  PBVR_ASSIGN_OR_RETURN(const pbvr_mesh m, read_struct(mesh_in, "mesh"));
  PBVR_ASSIGN_OR_RETURN(const pbvr_state st, read_struct(state_in, "state"));
  insitu::StepInput step;
  core::MeshView& v = step.mesh;
  v.node_count = m.node_count;
  v.cell_count = m.cell_count;
  const char* axis[] = {"x", "y", "z"};
  for (int axis_index = 0; axis_index < 3; ++axis_index) {
    PBVR_ASSIGN_OR_RETURN(v.coords[axis_index], array_view(m.coords[axis_index], cat("mesh.coords[", axis_index, "] (", axis[axis_index], ")"), Kind::real));
  }
  if (m.shape != PBVR_SHAPE_MIXED) {
    v.shape = core::cell_type_from_vtk(m.shape);
    if (!v.shape) return error(Code::invalid_argument, cat("mesh.shape ", m.shape, " is not a VTK id pbvr knows (3, 5, 9, 10, 12, 13, 14) nor PBVR_SHAPE_MIXED"));
  } else {
    PBVR_ASSIGN_OR_RETURN(v.types, array_view(m.shapes, "mesh.shapes", Kind::shape));
    if (v.types.empty() && m.cell_count > 0) return error(Code::invalid_argument, "mesh.shape is PBVR_SHAPE_MIXED but mesh.shapes is empty");
  }
  PBVR_ASSIGN_OR_RETURN(v.offsets, array_view(m.offsets, "mesh.offsets", Kind::index));
  PBVR_ASSIGN_OR_RETURN(v.connectivity, array_view(m.connectivity, "mesh.connectivity", Kind::index));
  PBVR_ASSIGN_OR_RETURN(v.ghost_cells, array_view(m.ghost_cells, "mesh.ghost_cells", Kind::ghost));
  PBVR_ASSIGN_OR_RETURN(step.node_owner, array_view(m.node_owner, "mesh.node_owner", Kind::owner));
  PBVR_ASSIGN_OR_RETURN(step.global_node_ids, array_view(m.global_node_ids, "mesh.global_node_ids", Kind::index));
  PBVR_ASSIGN_OR_RETURN(step.global_cell_ids, array_view(m.global_cell_ids, "mesh.global_cell_ids", Kind::index));
  if (m.field_count < 0 || (m.field_count > 0 && m.fields == nullptr)) {
    return error(Code::invalid_argument, cat("mesh.fields: ", m.field_count, " fields at ", m.fields == nullptr ? "NULL" : "a pointer"));
  }
  // Fields lie struct_size apart: the size the caller's header gave them.
  const auto* base = reinterpret_cast<const unsigned char*>(m.fields);
  const std::uint32_t field_stride = m.field_count > 0 ? m.fields[0].struct_size : 0;
  for (std::int32_t i = 0; i < m.field_count; ++i) {
    const auto* in = reinterpret_cast<const pbvr_field*>(base + static_cast<std::size_t>(i) * field_stride);
    PBVR_ASSIGN_OR_RETURN(const pbvr_field f, read_struct(in, cat("mesh.fields[", i, "]").c_str()));
    if (f.name == nullptr) return error(Code::invalid_argument, cat("mesh.fields[", i, "].name is NULL"));
    core::FieldView field;
    field.name = f.name;
    if (f.association != PBVR_ASSOCIATION_VERTEX && f.association != PBVR_ASSOCIATION_ELEMENT) {
      return error(Code::invalid_argument, core::DataLoc{.field = field.name}, cat("association ", f.association, " is neither vertex (0) nor element (1)"));
    }
    field.association = f.association == PBVR_ASSOCIATION_VERTEX ? core::Association::node : core::Association::cell;
    if (f.component_count < 1 || f.component_count > PBVR_MAX_COMPONENTS) {
      return error(Code::invalid_argument, core::DataLoc{.field = field.name}, cat("component_count ", f.component_count, " is not in [1, ", PBVR_MAX_COMPONENTS, "]"));
    }
    for (int c = 0; c < f.component_count; ++c) {
      PBVR_ASSIGN_OR_RETURN(core::ArrayView component, array_view(f.components[c], cat("field '", field.name, "' component ", c), Kind::real));
      field.components.push_back(component);
    }
    v.fields.push_back(std::move(field));
  }
  step.topology_version = m.topology_version;
  step.cycle = st.cycle;
  step.time = st.time;
  step.solver_step_s = st.solver_step_s;
  return step;
}

static_assert(static_cast<int>(pbvr::vk::Sampler::uniform) == PBVR_SAMPLER_UNIFORM &&
              static_cast<int>(pbvr::vk::Sampler::metropolis) == PBVR_SAMPLER_METROPOLIS &&
              static_cast<int>(pbvr::vk::Sampler::rejection) == PBVR_SAMPLER_REJECTION);

core::Result<insitu::Options> adaptor_options(const pbvr_options* in) {
  PBVR_ASSIGN_OR_RETURN(const pbvr_options c, read_struct(in, "options"));
  insitu::Options o;
  if (c.mode != PBVR_MODE_NODE && c.mode != PBVR_MODE_CELL) return error(Code::invalid_argument, cat("options.mode ", c.mode, " is neither node (0) nor cell (1)"));
  o.mode = c.mode == PBVR_MODE_NODE ? insitu::Mode::node : insitu::Mode::cell;
  if (o.mode == insitu::Mode::node) {
    for (const auto& [name, set] : {std::pair{"sampler", c.sampler != 0}, std::pair{"cell_radius", c.cell_radius != 0.0},
                                    std::pair{"cell_radius_pixels", c.cell_radius_pixels != 0.0},
                                    std::pair{"max_particles", c.max_particles != 0}}) {
      if (set) return error(Code::invalid_argument, cat("options.", name, " applies to mode cell (PBVR_MODE_CELL) only"));
    }
  }
  if (c.sampler != PBVR_SAMPLER_UNIFORM && c.sampler != PBVR_SAMPLER_METROPOLIS && c.sampler != PBVR_SAMPLER_REJECTION) {
    return error(Code::invalid_argument, cat("options.sampler ", c.sampler, " is not uniform (0), metropolis (1) or rejection (2)"));
  }
  o.cells.sampler = static_cast<pbvr::vk::Sampler>(c.sampler);
  o.cells.radius = c.cell_radius;
  if (c.cell_radius_pixels != 0.0) o.cells.radius_pixels = c.cell_radius_pixels;
  if (c.max_particles < 0) return error(Code::invalid_argument, cat("options.max_particles ", c.max_particles, " is negative"));
  o.cells.max_particles = static_cast<std::uint64_t>(c.max_particles);
  if (c.output_dir == nullptr) return error(Code::invalid_argument, "options.output_dir is required");
  o.output_dir = c.output_dir;
  if (c.file_template != nullptr) o.file_template = c.file_template;
  if (c.field != nullptr) o.field = c.field;
  if (c.tf != nullptr) o.tf = c.tf;
  if (c.device != nullptr) o.device = c.device;
  auto or_default = [](std::int32_t value, int fallback) { return value != 0 ? static_cast<int>(value) : fallback; };
  o.width = or_default(c.width, o.width);
  o.height = or_default(c.height, o.height);
  o.repetitions = or_default(c.repetitions, o.repetitions);
  o.subpixel_level = or_default(c.subpixel_level, o.subpixel_level);
  o.max_failures = or_default(c.max_failures, o.max_failures);
  const std::int32_t outputs = c.outputs != 0 ? c.outputs : PBVR_OUTPUT_PNG;
  if ((outputs & ~(PBVR_OUTPUT_PNG | PBVR_OUTPUT_EXR)) != 0) return error(Code::invalid_argument, cat("options.outputs ", outputs, " has unknown bits"));
  o.png = (outputs & PBVR_OUTPUT_PNG) != 0;
  o.exr = (outputs & PBVR_OUTPUT_EXR) != 0;
  o.save_data = c.save_data != 0;
  o.overwrite = c.overwrite != 0;
  o.validation = c.validation != 0;
  o.seed = c.seed;
  constexpr std::int32_t kCameraBits = PBVR_CAMERA_EYE | PBVR_CAMERA_TARGET | PBVR_CAMERA_UP | PBVR_CAMERA_FOVY | PBVR_CAMERA_ORTHO;
  if ((c.camera_fields & ~kCameraBits) != 0) return error(Code::invalid_argument, cat("options.camera_fields ", c.camera_fields, " has unknown bits"));
  auto vec = [](const double* p) { return glm::dvec3(p[0], p[1], p[2]); };
  if (c.camera_fields & PBVR_CAMERA_EYE) o.camera.eye = vec(c.eye);
  if (c.camera_fields & PBVR_CAMERA_TARGET) o.camera.target = vec(c.target);
  if (c.camera_fields & PBVR_CAMERA_UP) o.camera.up = vec(c.up);
  if (c.camera_fields & PBVR_CAMERA_FOVY) o.camera.fovy = c.fovy_degrees;
  if (c.camera_fields & PBVR_CAMERA_ORTHO) o.camera.ortho = c.ortho_height;
  if (c.range[0] != 0.0 || c.range[1] != 0.0) o.range.range = std::array<double, 2>{c.range[0], c.range[1]};
  o.range.from_data = c.range_from_data != 0;
  o.time_budget_s = c.time_budget_s;
  if (c.dt != 0.0) o.dt = c.dt;
  o.background = vec(c.background);
  if (c.node_tf_at_node != 0 && c.node_tf_at_node != 1) {
    return error(Code::invalid_argument, cat("options.node_tf_at_node ", c.node_tf_at_node, " is neither 0 nor 1"));
  }
  o.node_tf_at_particle = c.node_tf_at_node == 0;
  if (c.linear_colors != 0 && c.linear_colors != 1) {
    return error(Code::invalid_argument, cat("options.linear_colors ", c.linear_colors, " is neither 0 nor 1"));
  }
  o.colors = c.linear_colors != 0 ? core::ColorConvention::linear : core::ColorConvention::preset;
  if (c.steering_interval_s < 0.0) o.steering_interval_s.reset();
  else if (c.steering_interval_s > 0.0) o.steering_interval_s = c.steering_interval_s;
  return o;
}

// The ranks of options.communicator when use_communicator is 1 (MPI_Comm_dup: collective).
core::Status communicator(const pbvr_options* in, std::unique_ptr<insitu::Ranks>& out) {
  PBVR_ASSIGN_OR_RETURN(const pbvr_options c, read_struct(in, "options"));
  if (c.use_communicator == 0) return core::Status::success();
  if (c.use_communicator != 1) return error(Code::invalid_argument, cat("options.use_communicator ", c.use_communicator, " is neither 0 nor 1"));
  PBVR_ASSIGN_OR_RETURN(out, insitu::Ranks::from_communicator(c.communicator));
  return core::Status::success();
}

std::string about_json(const pbvr_handle* handle) {
  nlohmann::json about = {{"version", insitu::version()},
                          {"abi_version", PBVR_ABI_VERSION},
                          {"mpi", insitu::built_with_mpi()},
                          {"shader_build_id", insitu::shader_build_id()}};
  if (handle != nullptr && handle->adaptor) {
    const insitu::Stats s = handle->adaptor->stats();
    about["device"] = handle->adaptor->device_name();
    about["ranks"] = handle->ranks ? handle->ranks->size() : 1;
    about["stats"] = {{"steps", s.steps},
                      {"failures", s.failures},
                      {"mesh_setups", s.mesh_setups},
                      {"scalar_updates", s.scalar_updates},
                      {"renders", s.renders},
                      {"steering_renders", s.steering_renders},
                      {"tf_changes", s.tf_changes},
                      {"validation_messages", s.validation_messages},
                      {"disabled", s.disabled}};
  }
  return about.dump();
}

constexpr const char* kNoMemory = "pbvr: out of memory";

// Runs `body` (returning Status) for a usable handle, and turns every exception into a status.
template <class F>
pbvr_status guarded(pbvr_handle* handle, F&& body) {
  if (!live_handles().contains(handle)) return PBVR_INVALID_ARGUMENT;
  if (!handle->adaptor) return handle->init_status;
  try {
    if (handle->adaptor->disabled()) return PBVR_DISABLED;
    return c_status(body(*handle->adaptor));
  } catch (const std::bad_alloc&) {
    return PBVR_OUT_OF_MEMORY;
  } catch (...) {
    return PBVR_INTERNAL;
  }
}

}  // namespace

// The one block built with default visibility (the library is built with hidden visibility).
#pragma GCC visibility push(default)
extern "C" {

pbvr_status pbvr_initialize(const pbvr_options* options, pbvr_handle** out) {
  if (out == nullptr) return PBVR_INVALID_ARGUMENT;
  *out = nullptr;
  try {
    auto owned = std::make_unique<pbvr_handle>();
    live_handles().add(owned.get());
    auto* handle = owned.release();
    *out = handle;
    core::Status status = communicator(options, handle->ranks);
    auto created = status.ok() ? adaptor_options(options) : core::Result<insitu::Options>(status);
    status = created.status();
    // Over a communicator, from here on collective: bad options on one rank fail every rank.
    if (handle->ranks) status = handle->ranks->agree(status);
    if (status.ok()) {
      auto adaptor = insitu::Adaptor::create(std::move(created).value(), handle->ranks.get());
      if (adaptor.ok()) handle->adaptor = std::move(adaptor).value();
      status = adaptor.status();
    }
    handle->init_status = c_status(status);
    handle->init_error = status.message;
    return handle->init_status;
  } catch (const std::bad_alloc&) {
    if (*out != nullptr) {
      (*out)->init_status = PBVR_OUT_OF_MEMORY;
    }
    return PBVR_OUT_OF_MEMORY;
  } catch (...) {
    if (*out != nullptr) (*out)->init_status = PBVR_INTERNAL;
    return PBVR_INTERNAL;
  }
}

pbvr_status pbvr_execute(pbvr_handle* handle, const pbvr_mesh* mesh, const pbvr_state* state) {
  return guarded(handle, [&](insitu::Adaptor& adaptor) -> core::Status {
    auto step = step_input(mesh, state);
    if (step.ok()) return adaptor.execute(*step);
    const std::int64_t cycle = state != nullptr && state->struct_size >= sizeof(pbvr_state) ? state->cycle : -1;
    return adaptor.fail_step(cycle, step.status());
  });
}

pbvr_status pbvr_steer(pbvr_handle* handle) {
  return guarded(handle, [](insitu::Adaptor& adaptor) { return adaptor.steer(); });
}

pbvr_status pbvr_finalize(pbvr_handle* handle) {
  if (handle == nullptr) return PBVR_OK;
  if (!live_handles().remove(handle)) return PBVR_INVALID_ARGUMENT;
  try {
    delete handle;
    return PBVR_OK;
  } catch (...) {
    return PBVR_INTERNAL;
  }
}

const char* pbvr_last_error(const pbvr_handle* handle) {
  if (handle == nullptr) return "pbvr: no handle (pbvr_initialize was given no place to put one, or ran out of memory)";
  if (!live_handles().contains(handle)) return kNotAHandle;
  try {
    handle->error_text = handle->adaptor ? handle->adaptor->last_error() : handle->init_error;
    return handle->error_text.c_str();
  } catch (...) {
    return kNoMemory;
  }
}

const char* pbvr_about(const pbvr_handle* handle) {
  try {
    if (!live_handles().contains(handle)) {  // NULL, or not a live handle: the library alone
      static const std::string library = about_json(nullptr);
      return library.c_str();
    }
    handle->about_text = about_json(handle);
    return handle->about_text.c_str();
  } catch (...) {
    return kNoMemory;
  }
}

}  // extern "C"
#pragma GCC visibility pop
