#include "vk/cell_renderer.h"

#include <array>
#include <chrono>
#include <cmath>
#include <cstring>

#include "core/method.h"
#include "pbvr_shaders/embedded.h"
#include "shaders/shared/limits.h"

namespace pbvr::vk {

namespace {

using core::Code;
using core::cat;
using core::error;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

core::Result<std::unique_ptr<CellRenderer>> CellRenderer::create(Device& device, const core::CellParticles& particles) {
  std::unique_ptr<CellRenderer> r(new CellRenderer());
  PBVR_ASSIGN_OR_RETURN(r->projector_, Projector::create(device));
  r->cell_count_ = particles.cells.size();
  // Bounds that keep a repetition's particles below 2^32 (cell_scan_blocks.comp): at most
  // kMaxCellParticles expected, plus one for each cell by the randomised rounding.
  if (r->cell_count_ > kMaxCells) {
    return error(Code::unsupported, cat(r->cell_count_, " cells in one cell-mode renderer, more than ", kMaxCells,
                                        ": split the mesh over ranks (mpirun pbvr render) or use the node mode"));
  }
  const std::uint64_t runs = (r->cell_count_ + PBVR_CELL_RUN - 1) / PBVR_CELL_RUN;
  if (runs > std::uint64_t{device.caps.max_workgroup_count[0]} * PBVR_WORKGROUP_SIZE) {
    return error(Code::unsupported, cat(r->cell_count_, " cells exceed one count dispatch (", device.caps.max_workgroup_count[0], " x ",
                                        PBVR_WORKGROUP_SIZE, " x ", PBVR_CELL_RUN, ")"));
  }
  PBVR_ASSIGN_OR_RETURN(r->nodes_, device_array(device, "node records", std::span(particles.nodes)));
  PBVR_ASSIGN_OR_RETURN(r->cells_, device_array(device, "cell records", std::span(particles.cells)));
  PBVR_ASSIGN_OR_RETURN(r->connectivity_, device_array(device, "connectivity", std::span(particles.connectivity)));
  PBVR_ASSIGN_OR_RETURN(r->keys_, device_array(device, "cell keys", std::span(particles.keys)));
  PBVR_ASSIGN_OR_RETURN(r->counts_, create_array(device, "cell counts", r->cell_count_, sizeof(gpu::CellCount)));
  PBVR_ASSIGN_OR_RETURN(r->prefix_, create_array(device, "cell prefixes", r->cell_count_, sizeof(std::uint32_t)));
  PBVR_ASSIGN_OR_RETURN(r->blocks_, create_array(device, "run offsets", runs, sizeof(std::uint32_t)));
  std::array<const DeviceArray*, PBVR_ARRAY_SLOTS> slots{};
  slots[PBVR_ARRAY_NODES] = &r->nodes_;
  slots[PBVR_ARRAY_CELLS] = &r->cells_;
  slots[PBVR_ARRAY_CONNECTIVITY] = &r->connectivity_;
  slots[PBVR_ARRAY_KEYS] = &r->keys_;
  slots[PBVR_ARRAY_COUNTS] = &r->counts_;
  slots[PBVR_ARRAY_PREFIX] = &r->prefix_;
  slots[PBVR_ARRAY_BLOCKS] = &r->blocks_;
  PBVR_ASSIGN_OR_RETURN(r->arrays_, ArrayTable::create(device, slots));
  // Specialised for the mesh's cell type, if it has one (update_scalars keeps the cells), and
  // for the arrays.
  r->cell_type_ = common_cell_type(std::span(particles.cells));
  const auto [segmented, segment_log2] = r->arrays_.constants();
  const SpecializationConstant cell_type{PBVR_SPEC_CELL_TYPE, r->cell_type_};
  PBVR_ASSIGN_OR_RETURN(r->count_, create_compute_pipeline(device, shaders::cell_count, 3, sizeof(gpu::PassConstants),
                                                           std::array{cell_type, segmented, segment_log2}));
  PBVR_ASSIGN_OR_RETURN(r->rep_count_, create_compute_pipeline(device, shaders::cell_rep_count, 4, sizeof(gpu::PassConstants),
                                                               std::array{segmented, segment_log2}));
  PBVR_ASSIGN_OR_RETURN(r->scan_blocks_, create_compute_pipeline(device, shaders::cell_scan_blocks, 2, sizeof(gpu::PassConstants),
                                                                 std::array{segmented, segment_log2}));
  PBVR_ASSIGN_OR_RETURN(r->generate_, create_compute_pipeline(device, shaders::cell_generate, 8, sizeof(gpu::PassConstants),
                                                              std::array{depth_test_constant(device), cell_type, segmented, segment_log2}));
  PBVR_ASSIGN_OR_RETURN(r->dispatch_, create_buffer(device, 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT,
                                                    MemoryUse::device));
  r->cell_field_ = particles.cell_field;
  return r;
}

std::uint64_t CellRenderer::device_bytes() const {
  std::uint64_t total = projector_->device_bytes() + dispatch_.bytes + buckets_.bytes + sigma_table_.bytes;
  for (const DeviceArray* a : {&nodes_, &cells_, &connectivity_, &counts_, &prefix_, &blocks_, &keys_}) total += a->bytes();
  return total;
}

core::Status CellRenderer::update_scalars(const core::CellParticles& particles) {
  if (particles.cells.size() != cell_count_) {
    return error(Code::invalid_argument, cat("update with ", particles.cells.size(), " cells, the renderer has ", cell_count_));
  }
  if (common_cell_type(std::span(particles.cells)) != cell_type_) {
    return error(Code::invalid_argument, "update with other cell types than the renderer's (a new mesh needs a new renderer)");
  }
  PBVR_TRY(upload(projector_->device(), nodes_, as_bytes(particles.nodes)));
  PBVR_TRY(upload(projector_->device(), cells_, as_bytes(particles.cells)));
  cell_field_ = particles.cell_field;
  counts_valid_ = false;
  return core::Status::success();
}

core::Status CellRenderer::set_transfer_function(const core::TransferTable& table) {
  PBVR_TRY(projector_->set_table(table));
  counts_valid_ = false;
  return core::Status::success();
}

core::Status CellRenderer::count(const gpu::RenderParams& params, double* seconds) {
  const auto started = std::chrono::steady_clock::now();
  std::memcpy(projector_->params().mapped, &params, sizeof params);
  const auto& table = projector_->table();
  PBVR_ASSIGN_OR_RETURN(sigma_table_, device_buffer(projector_->device(), core::sigma_table(table.entries, table.lo, table.hi, params.dt)));
  const Buffer* buffers[] = {&projector_->params(), &projector_->table_buffer(), &sigma_table_};
  gpu::PassConstants pass{};
  arrays_.fill(pass);
  // In chunks of cells, so that no submission runs long (kSubmitTimeout): a hexahedron costs
  // lavapipe about 8 us here, 22M of them three minutes.
  for (std::uint64_t first = 0; first < cell_count_; first += kCellsPerSubmission) {
    PBVR_TRY(submit_and_wait(projector_->device(), [&](VkCommandBuffer cmd) {
      dispatch_items(projector_->device(), cmd, count_, buffers, pass, first, std::min(kCellsPerSubmission, cell_count_ - first));
      compute_barrier(cmd);
    }));
  }
  std::vector<gpu::CellCount> counts(cell_count_);
  PBVR_TRY(download(projector_->device(), counts_, std::as_writable_bytes(std::span(counts))));
  sigma_volume_ = 0.0;
  for (const auto& c : counts) sigma_volume_ += c.sigma_volume;
  counts_valid_ = true;
  counted_dt_ = params.dt;
  *seconds = seconds_since(started);
  return core::Status::success();
}

core::Result<core::Image> CellRenderer::render(const core::Camera& camera, const RenderOptions& options,
                                               const CellSettings& cells, CellRenderStats* stats) {
  if (options.shading) return error(Code::unsupported, "shading is available in the node mode only");
  if (!(cells.radius > 0.0) && !(cells.radius_pixels > 0.0)) {
    return error(Code::invalid_argument, "the cell mode needs a particle radius (--radius or --radius-pixels > 0)");
  }
  if (cells.max_per_cell < 1) return error(Code::invalid_argument, "max_per_cell must be at least 1");
  if (cells.max_particles > kMaxCellParticles) {
    return error(Code::invalid_argument, cat("--max-particles ", cells.max_particles, " is more than the ", kMaxCellParticles,
                                             " particles per repetition one renderer draws"));
  }
  PBVR_TRY(projector_->prepare(camera, options));
  gpu::RenderParams params = core::render_params(camera, projector_->table(), options);
  params.sampler_kind = static_cast<std::uint32_t>(cells.sampler);
  params.cell_field = cell_field_ ? 1u : 0u;
  params.max_per_cell = cells.max_per_cell;
  double count_s = 0.0;
  if (!counts_valid_ || counted_dt_ != params.dt) PBVR_TRY(count(params, &count_s));
  // The radius, then the budget: fewer, larger particles keep sigma = rho pi r^2.
  double radius = cells.radius > 0.0 ? cells.radius : cells.radius_pixels * camera.pixel_size_at_depth(camera.view_depth(camera.target));
  double sigma_volume = sigma_volume_;
  if (cells.sum_over_ranks) {  // the budget is global: every rank must take the same radius
    PBVR_ASSIGN_OR_RETURN(sigma_volume, cells.sum_over_ranks(sigma_volume_));
  }
  double expected = method::f64::expected_cell_particles(sigma_volume, radius);
  const double most = cells.max_particles > 0 ? static_cast<double>(cells.max_particles)
                                             : kAutoParticlesPerSample * static_cast<double>(params.sample_count);
  const bool budget = expected > most;
  if (budget) {
    radius *= std::sqrt(expected / most);
    expected = most;
  }
  params.cell_radius = static_cast<float>(radius);
  Device& device = projector_->device();
  // The bucket index: one entry per PBVR_WORKGROUP_SIZE particles of a repetition, for the
  // expected count with a margin (Poisson: beyond 8 standard deviations the last buckets are
  // missing, and the search over them is only longer).
  const double buckets = std::ceil((expected + 8.0 * std::sqrt(expected) + 1024.0) / PBVR_WORKGROUP_SIZE) + 2.0;
  const auto bucket_bytes = static_cast<VkDeviceSize>(
      std::min(buckets, static_cast<double>(device.caps.max_storage_buffer_range / sizeof(std::uint32_t)))) * sizeof(std::uint32_t);
  if (buckets_.bytes < bucket_bytes) {
    PBVR_ASSIGN_OR_RETURN(buckets_, create_buffer(device, bucket_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                                  MemoryUse::device));
  }
  const Buffer* count_buffers[] = {&projector_->params(), &projector_->table_buffer(), &projector_->counters(), &sigma_table_};
  const Buffer* scan_buffers[] = {&dispatch_, &buckets_};
  const Buffer* generate_buffers[] = {&projector_->params(), &projector_->table_buffer(), &dispatch_, &projector_->samples(),
                                      &projector_->counters(), &sigma_table_, &projector_->large_queue(), &buckets_};
  const auto cell_total = static_cast<std::uint32_t>(cell_count_);
  const auto runs = static_cast<std::uint32_t>((cell_count_ + PBVR_CELL_RUN - 1) / PBVR_CELL_RUN);
  // One repetition per submission: its count, scan and generation.
  const Splat splat{[](const gpu::PassConstants& pass) { return SplatWork{pass.reps_in_pass, 1}; },
                    [&](VkCommandBuffer cmd, const gpu::PassConstants& pass, std::uint64_t first, std::uint64_t count) {
    for (auto b = static_cast<std::uint32_t>(first); b < first + count; ++b) {
      gpu::PassConstants rep{pass.repetition_base + b, pass.reps_in_pass, 0, cell_total, b};
      arrays_.fill(rep);
      vkCmdFillBuffer(cmd, buckets_.handle, 0, VK_WHOLE_SIZE, PBVR_BUCKET_UNSET);
      rep_count_.dispatch(device, cmd, count_buffers, &rep, sizeof rep, groups_for(runs, PBVR_WORKGROUP_SIZE));
      compute_barrier(cmd);
      gpu::PassConstants scan{0, 0, 0, runs, 0};
      arrays_.fill(scan);
      scan_blocks_.dispatch(device, cmd, scan_buffers, &scan, sizeof scan, 1);
      compute_barrier(cmd);
      generate_.dispatch_indirect(device, cmd, generate_buffers, &rep, sizeof rep, dispatch_);
      compute_barrier(cmd);
    }
  }};
  auto image = projector_->run(camera, options, params, splat, stats);
  if (stats != nullptr) {
    stats->count_s = count_s;
    stats->expected_particles = expected;
    stats->radius = radius;
    stats->budget_applied = budget;
  }
  return image;
}

}  // namespace pbvr::vk
