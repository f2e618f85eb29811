#include "vk/node_renderer.h"

#include "pbvr_shaders/embedded.h"
#include "shaders/shared/limits.h"

namespace pbvr::vk {

using core::Code;
using core::cat;
using core::error;

namespace {

// The mesh's nodes per cell when all its cells have one type and cell e's nodes start at e times
// that count (then node_splat.comp reads no cell record), else 0.
std::uint32_t regular_cell_nodes(const core::NodeParticles& particles) {
  const std::uint32_t type = common_cell_type(std::span(particles.cells));
  const auto known = core::cell_type_from_vtk(static_cast<int>(type));
  auto n = static_cast<std::uint32_t>(type != 0 && known ? core::nodes_per_cell(*known) : 0);
  for (std::size_t e = 0; e < particles.cells.size() && n > 0; ++e) {
    if (particles.cells[e].first != e * n) n = 0;
  }
  return n;
}

template <class T>
core::Result<DeviceArray> array_of(const Device& device, std::string_view what, const std::vector<T>& data) {
  return device_array(device, what, std::span(data));
}

}  // namespace

core::Result<std::unique_ptr<NodeRenderer>> NodeRenderer::create(Device& device, const core::NodeParticles& particles) {
  std::unique_ptr<NodeRenderer> r(new NodeRenderer());
  PBVR_ASSIGN_OR_RETURN(r->projector_, Projector::create(device));
  const std::uint32_t cell_nodes = regular_cell_nodes(particles);
  PBVR_ASSIGN_OR_RETURN(r->nodes_, array_of(device, "node records", particles.nodes));
  PBVR_ASSIGN_OR_RETURN(r->corners_, array_of(device, "node corners", particles.corners));
  if (cell_nodes == 0) {
    PBVR_ASSIGN_OR_RETURN(r->cells_, array_of(device, "cell records", particles.cells));
  }
  PBVR_ASSIGN_OR_RETURN(r->connectivity_, array_of(device, "connectivity", particles.connectivity));
  PBVR_ASSIGN_OR_RETURN(r->keys_, array_of(device, "node keys", particles.keys));
  PBVR_ASSIGN_OR_RETURN(r->order_, array_of(device, "node order", particles.order));
  r->has_gradients_ = !particles.gradients.empty();
  if (r->has_gradients_) {
    PBVR_ASSIGN_OR_RETURN(r->gradients_, array_of(device, "node gradients", particles.gradients));
  }
  std::array<const DeviceArray*, PBVR_ARRAY_SLOTS> slots{};
  slots[PBVR_ARRAY_NODES] = &r->nodes_;
  slots[PBVR_ARRAY_CORNERS] = &r->corners_;
  slots[PBVR_ARRAY_CELLS] = cell_nodes == 0 ? &r->cells_ : nullptr;
  slots[PBVR_ARRAY_CONNECTIVITY] = &r->connectivity_;
  slots[PBVR_ARRAY_GRADIENTS] = r->has_gradients_ ? &r->gradients_ : nullptr;
  slots[PBVR_ARRAY_KEYS] = &r->keys_;
  slots[PBVR_ARRAY_ORDER] = &r->order_;
  PBVR_ASSIGN_OR_RETURN(r->arrays_, ArrayTable::create(device, slots));
  // The depth test's specialisation, the mesh's one cell type (if any), its nodes per cell, and
  // the arrays'.
  const auto segments = r->arrays_.constants();
  const SpecializationConstant constants[] = {depth_test_constant(device),
                                              {PBVR_SPEC_CELL_TYPE, common_cell_type(std::span(particles.cells))},
                                              {PBVR_SPEC_CELL_NODES, cell_nodes}, segments[0], segments[1]};
  PBVR_ASSIGN_OR_RETURN(r->splat_, create_compute_pipeline(device, shaders::node_splat, 5, sizeof(gpu::PassConstants), constants));
  r->node_count_ = particles.nodes.size();
  return r;
}

std::uint64_t NodeRenderer::device_bytes() const {
  std::uint64_t total = projector_->device_bytes();
  for (const DeviceArray* a : {&nodes_, &corners_, &cells_, &connectivity_, &gradients_, &keys_, &order_}) total += a->bytes();
  return total;
}

core::Status NodeRenderer::update_nodes(const core::NodeParticles& particles) {
  if (particles.nodes.size() != node_count_) {
    return error(Code::invalid_argument, cat("update with ", particles.nodes.size(), " nodes, the renderer has ", node_count_));
  }
  return upload(projector_->device(), nodes_, as_bytes(particles.nodes));
}

core::Result<core::Image> NodeRenderer::render(const core::Camera& camera, const RenderOptions& options, RenderStats* stats) {
  if (options.shading && !has_gradients_) return error(Code::invalid_argument, "shading needs node gradients in the mesh data");
  PBVR_TRY(projector_->prepare(camera, options));
  const gpu::RenderParams params = core::render_params(camera, projector_->table(), options);
  const Buffer* buffers[] = {&projector_->params(), &projector_->table_buffer(), &projector_->samples(), &projector_->counters(),
                             &projector_->large_queue()};
  const Splat splat{
      [this](const gpu::PassConstants& pass) {
        return SplatWork{node_count_, std::max<std::uint64_t>(1, kParticlesPerSubmission / pass.reps_in_pass)};
      },
      [&](VkCommandBuffer cmd, gpu::PassConstants pass, std::uint64_t first, std::uint64_t count) {
        arrays_.fill(pass);
        dispatch_items(projector_->device(), cmd, splat_, buffers, pass, first, count);
      }};
  return projector_->run(camera, options, params, splat, stats);
}

}  // namespace pbvr::vk
