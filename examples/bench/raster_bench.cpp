// Issue 4: point rasterisation against the compute splat for process 1 (node particles). The same
// particles are drawn by vk::NodeRenderer (64-bit atomicMin splat, shaders/node_splat.comp) and by
// a graphics pipeline (raster_particle.vert/.frag): one point per node and repetition, the exact
// coverage test per fragment, a depth test instead of the atomic, one render pass per repetition
// into a layer of a colour image whose (payload, depth) texels are copied into the sample buffers
// the production accumulate and resolve passes read. Both images must agree (PSNR > 45 dB) before
// any time is reported; per-pixel hit counts against the C++ twin of the splat (core::NodeKernel)
// say which path is right where they differ. Scenes: the 384,000-tet box and bluntfin at 512 x 512, R = 16, L = 1, 2
// and 4 (the raster cost grows more slowly with the footprint than the compute splat's).
// A short run of the raster path on a device with validation comes first and must stay silent.
//   pbvr_bench_raster [REPORT.json|-] [--force]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <utility>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/geometry/geometry.h"
#include "core/io/readers.h"
#include "core/mesh/merge.h"
#include "core/method.h"
#include "core/particles/node_particles.h"
#include "core/particles/render_params.h"
#include "core/particles/splat_cpu.h"
#include "examples/bench/bench_util.h"
#include "pbvr_bench_raster_shaders/embedded.h"
#include "pbvr_shaders/embedded.h"
#include "shaders/shared/limits.h"
#include "vk/image.h"
#include "vk/node_renderer.h"
#include "vk/status.h"

namespace pbvr::bench {

using uint = std::uint32_t;
#include "examples/bench/raster_records.h"

static_assert(sizeof(RasterConstants) == 20);

}  // namespace pbvr::bench

namespace {

using namespace pbvr;
using bench::RasterConstants;
using core::Code;
using core::cat;
using core::error;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr int kRuns = 5;
constexpr double kMinPsnr = 45.0;
constexpr VkFormat kSampleFormat = VK_FORMAT_R32G32_UINT;
constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

// The C++ twin of the footprint and the point size, to count what the device cannot draw.
namespace host {
using namespace method::f32;
using glm::dot;
using std::ceil;
using std::floor;
using std::max;
using std::min;

struct FootprintKernel {
  gpu::RenderParams params;
#define PBVR_SHARED
#define PBVR_CONST static constexpr
#include "shaders/shared/splat_body.h"

// After splat_body.h: point_size() takes its Footprint (keep this block apart from any include sort).
#include "examples/bench/raster_point_body.h"
#undef PBVR_SHARED
#undef PBVR_CONST
};
}  // namespace host

// One subpass: the sample layer (cleared to the empty sample, left for the copy) and a depth
// buffer (cleared to 1, discarded). The external dependencies order each pass after the previous
// copy out of its layer and the previous pass's depth writes, and the copy after the pass.
core::Result<vk::RenderPass> create_render_pass(const vk::Device& device) {
  VkAttachmentDescription attachments[2]{};
  attachments[0].format = kSampleFormat;
  attachments[0].samples = VK_SAMPLE_COUNT_1_BIT;
  attachments[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  attachments[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  attachments[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  attachments[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  attachments[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  attachments[0].finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  attachments[1] = attachments[0];
  attachments[1].format = kDepthFormat;
  attachments[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  attachments[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
  const VkAttachmentReference color_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  const VkAttachmentReference depth_ref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
  VkSubpassDescription subpass{};
  subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  subpass.colorAttachmentCount = 1;
  subpass.pColorAttachments = &color_ref;
  subpass.pDepthStencilAttachment = &depth_ref;
  VkSubpassDependency dependencies[2]{};
  dependencies[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  dependencies[0].dstSubpass = 0;
  dependencies[0].srcStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  dependencies[0].srcAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
  dependencies[0].dstStageMask = VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT |
                                 VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  dependencies[0].dstAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
                                  VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  dependencies[1].srcSubpass = 0;
  dependencies[1].dstSubpass = VK_SUBPASS_EXTERNAL;
  dependencies[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  dependencies[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  dependencies[1].dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
  dependencies[1].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  VkRenderPassCreateInfo info{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  info.attachmentCount = 2;
  info.pAttachments = attachments;
  info.subpassCount = 1;
  info.pSubpasses = &subpass;
  info.dependencyCount = 2;
  info.pDependencies = dependencies;
  VkRenderPass pass = VK_NULL_HANDLE;
  PBVR_VK_TRY(vkCreateRenderPass(device.device, &info, nullptr, &pass));
  return vk::RenderPass(device.device, pass);
}

// What the raster path needs beyond vk::NodeRenderer's requirements, listed together.
core::Status check_raster_support(const vk::Device& device) {
  std::string missing;
  auto lacks = [&](bool has, const char* what) {
    if (!has) missing += cat(missing.empty() ? "" : ", ", what);
  };
  std::uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(device.physical, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(device.physical, &count, families.data());
  lacks((families[device.queue_family].queueFlags & VK_QUEUE_GRAPHICS_BIT) != 0, "graphics on pbvr's queue");
  lacks(device.caps.large_points, "largePoints");
  VkFormatProperties sample{}, depth{};
  vkGetPhysicalDeviceFormatProperties(device.physical, kSampleFormat, &sample);
  vkGetPhysicalDeviceFormatProperties(device.physical, kDepthFormat, &depth);
  const VkFormatFeatureFlags sample_needs = VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT | VK_FORMAT_FEATURE_TRANSFER_SRC_BIT;
  lacks((sample.optimalTilingFeatures & sample_needs) == sample_needs, "R32G32_UINT colour attachments copied to buffers");
  lacks((depth.optimalTilingFeatures & VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT) != 0, "D32_SFLOAT depth attachments");
  if (missing.empty()) return core::Status::success();
  return error(Code::unsupported, cat(device.info.name, " lacks what the raster benchmark needs: ", missing));
}

struct RasterStats {
  double projection_s = 0.0;
  double raster_s = 0.0, copy_s = 0.0, accumulate_s = 0.0;  // with profile_phases
};

// The point-rasterisation twin of vk::NodeRenderer::render: same parameters, same sample buffers,
// the production accumulate and resolve passes.
class RasterRenderer {
 public:
  static core::Result<std::unique_ptr<RasterRenderer>> create(vk::Device& device, const core::NodeParticles& particles) {
    PBVR_TRY(check_raster_support(device));
    std::unique_ptr<RasterRenderer> r(new RasterRenderer(device));
    PBVR_ASSIGN_OR_RETURN(r->accumulate_, vk::create_compute_pipeline(device, shaders::accumulate, 4, sizeof(gpu::PassConstants)));
    PBVR_ASSIGN_OR_RETURN(r->resolve_, vk::create_compute_pipeline(device, shaders::resolve, 4, sizeof(gpu::PassConstants)));
    PBVR_ASSIGN_OR_RETURN(r->render_pass_, create_render_pass(device));
    PBVR_ASSIGN_OR_RETURN(r->pipeline_, vk::create_graphics_pipeline(device, {.vertex_spirv = bench::shaders::raster_particle_vert,
                                                                              .fragment_spirv = bench::shaders::raster_particle_frag,
                                                                              .buffer_count = kBufferCount,
                                                                              .push_constant_bytes = sizeof(RasterConstants),
                                                                              .render_pass = r->render_pass_.get(),
                                                                              .topology = VK_PRIMITIVE_TOPOLOGY_POINT_LIST,
                                                                              .color_write_mask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT}));
    PBVR_ASSIGN_OR_RETURN(r->params_, vk::create_buffer(device, sizeof(gpu::RenderParams), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::upload));
    PBVR_ASSIGN_OR_RETURN(r->nodes_, vk::device_buffer(device, particles.nodes));
    PBVR_ASSIGN_OR_RETURN(r->corners_, vk::device_buffer(device, particles.corners));
    PBVR_ASSIGN_OR_RETURN(r->cells_, vk::device_buffer(device, particles.cells));
    PBVR_ASSIGN_OR_RETURN(r->connectivity_, vk::device_buffer(device, particles.connectivity));
    r->node_count_ = static_cast<std::uint32_t>(particles.nodes.size());
    // Particles lie in the cells, inside the box of the nodes: it bounds their view depth.
    for (const gpu::NodeRecord& n : particles.nodes) {
      const glm::dvec3 p(n.x, n.y, n.z);
      r->node_lo_ = glm::min(r->node_lo_, p);
      r->node_hi_ = glm::max(r->node_hi_, p);
    }
    VkPhysicalDeviceProperties props{};
    vkGetPhysicalDeviceProperties(device.physical, &props);
    r->limits_ = props.limits;
    return r;
  }

  core::Status set_transfer_function(const core::TransferTable& table) {
    PBVR_ASSIGN_OR_RETURN(table_, vk::device_buffer(device_, table.entries));
    table_info_ = table;
    return core::Status::success();
  }

  // The largest point the device draws, in samples.
  float max_point_size() const { return limits_.pointSizeRange[1]; }

  core::Result<core::Image> render(const core::Camera& camera, const vk::RenderOptions& options, RasterStats* stats) {
    PBVR_TRY(camera.validate());
    if (table_.handle == VK_NULL_HANDLE) return error(Code::invalid_argument, "no transfer function set");
    if (options.shading) return error(Code::unsupported, "the raster benchmark draws unshaded particles only");
    if (!(options.dt > 0.0) || options.repetitions < 1 || options.subpixel_level < 1 || options.subpixel_level > 8) {
      return error(Code::invalid_argument, cat("dt ", options.dt, ", R ", options.repetitions, ", L ", options.subpixel_level));
    }
    const auto w = static_cast<std::uint32_t>(camera.width), h = static_cast<std::uint32_t>(camera.height);
    const auto l = static_cast<std::uint32_t>(options.subpixel_level);
    PBVR_TRY(ensure_targets(w, h, l, options.repetitions));
    const gpu::RenderParams p = core::render_params(camera, table_info_, options);
    std::memcpy(params_.mapped, &p, sizeof p);
    const RasterConstants base = constants(camera);

    const auto started = Clock::now();
    const auto [pgx, pgy] = vk::grid_for(vk::groups_for(std::uint64_t{w} * h, PBVR_WORKGROUP_SIZE), device_.caps.max_workgroup_count[0]);
    const vk::Buffer* accumulate_buffers[] = {&params_, &table_, &samples_, &sums_};
    double raster_s = 0.0, copy_s = 0.0, accumulate_s = 0.0;
    std::vector<std::function<void(VkCommandBuffer)>> phases;
    auto run = [&](double* elapsed) -> core::Status {
      const auto t = Clock::now();
      PBVR_TRY(vk::submit_and_wait(device_, [&](VkCommandBuffer cmd) {
        for (const auto& phase : phases) phase(cmd);
      }));
      if (elapsed != nullptr) *elapsed += since(t);
      phases.clear();
      return core::Status::success();
    };
    int done = 0;
    while (done < options.repetitions) {
      const auto k = static_cast<std::uint32_t>(std::min<int>(static_cast<int>(reps_per_pass_), options.repetitions - done));
      const auto first_rep = static_cast<std::uint32_t>(done);
      phases.push_back([&, k, first_rep](VkCommandBuffer cmd) {
        if (first_rep == 0) vkCmdFillBuffer(cmd, sums_.handle, 0, VK_WHOLE_SIZE, 0);
        record_draws(cmd, base, first_rep, k);
      });
      if (options.profile_phases) PBVR_TRY(run(&raster_s));
      // One layer at a time: a layer is one repetition's samples, and a buffer of one repetition
      // has the layout accumulate.comp reads (samples.glsl: repetitions interleave).
      for (std::uint32_t layer = 0; layer < k; ++layer) {
        phases.push_back([&, layer](VkCommandBuffer cmd) {
          const VkBufferImageCopy region{0, 0, 0, {VK_IMAGE_ASPECT_COLOR_BIT, 0, layer, 1}, {0, 0, 0}, {w * l, h * l, 1}};
          vkCmdCopyImageToBuffer(cmd, samples_image_.image.get(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, samples_.handle, 1, &region);
          vk::compute_barrier(cmd);
        });
        if (options.profile_phases) PBVR_TRY(run(&copy_s));
        const gpu::PassConstants pass{.repetition_base = first_rep + layer, .reps_in_pass = 1, .item_offset = 0, .item_count = w * h};
        phases.push_back([&, pass](VkCommandBuffer cmd) {
          accumulate_.dispatch(device_, cmd, accumulate_buffers, &pass, sizeof pass, pgx, pgy);
          vk::compute_barrier(cmd);
        });
        if (options.profile_phases) PBVR_TRY(run(&accumulate_s));
      }
      if (!phases.empty()) PBVR_TRY(run(nullptr));
      done += static_cast<int>(k);
    }
    const vk::Buffer* resolve_buffers[] = {&params_, &sums_, &rgba_, &depth_};
    PBVR_TRY(vk::submit_and_wait(device_, [&](VkCommandBuffer cmd) {
      const gpu::PassConstants all_pixels{.item_offset = 0, .item_count = w * h};
      resolve_.dispatch(device_, cmd, resolve_buffers, &all_pixels, sizeof all_pixels, pgx, pgy);
      vk::compute_barrier(cmd);
    }));
    const double projection_s = since(started);

    core::Image image = core::Image::make(camera.width, camera.height, true);
    PBVR_TRY(vk::download(device_, rgba_, std::as_writable_bytes(std::span(image.rgba))));
    PBVR_TRY(vk::download(device_, depth_, std::as_writable_bytes(std::span(image.depth))));
    if (stats != nullptr) *stats = {projection_s, raster_s, copy_s, accumulate_s};
    return image;
  }

 private:
  static constexpr std::uint32_t kBufferCount = 6;  // params, table, nodes, corners, cells, connectivity

  explicit RasterRenderer(vk::Device& device) : device_(device) {}

  // Half the largest point (and a sample) beyond the image on each side.
  float margin() const { return std::ceil(0.5f * max_point_size()) + 1.0f; }

  RasterConstants constants(const core::Camera& camera) const {
    double far = 0.0;
    for (int c = 0; c < 8; ++c) {
      const glm::dvec3 corner((c & 1) ? node_hi_.x : node_lo_.x, (c & 2) ? node_hi_.y : node_lo_.y, (c & 4) ? node_hi_.z : node_lo_.z);
      far = std::max(far, camera.view_depth(corner));
    }
    // A power of two that maps every view depth below 1/2, inside the depth range with headroom.
    int exponent = 0;
    std::frexp(std::max(far, 1e-30), &exponent);
    const float m = margin();
    return {0, std::ldexp(1.0f, -(exponent + 1)), m, 2.0f / (static_cast<float>(image_w_ * image_l_) + 2.0f * m),
            2.0f / (static_cast<float>(image_h_ * image_l_) + 2.0f * m)};
  }

  core::Status ensure_targets(std::uint32_t width, std::uint32_t height, std::uint32_t subpixel, int repetitions) {
    PBVR_ASSIGN_OR_RETURN(const vk::PassLayout layout, vk::pass_layout(device_, width, height, subpixel, repetitions));
    if (layout.band_rows < height) return core::error(core::Code::unsupported, "the raster benchmark renders whole images, not bands");
    const std::uint32_t k = layout.reps;
    if (width == image_w_ && height == image_h_ && subpixel == image_l_ && k <= reps_per_pass_) return core::Status::success();
    const VkExtent2D extent{width * subpixel, height * subpixel};
    const float m = margin();
    if (static_cast<float>(extent.width) + 2.0f * m > static_cast<float>(limits_.maxViewportDimensions[0]) ||
        static_cast<float>(extent.height) + 2.0f * m > static_cast<float>(limits_.maxViewportDimensions[1]) ||
        -m < limits_.viewportBoundsRange[0] || k > limits_.maxImageArrayLayers) {
      return error(Code::unsupported, cat(extent.width, "x", extent.height, " samples with a ", m, "-sample margin in ", k,
                                          " layers exceed the device's viewport or layer limits"));
    }
    framebuffers_.clear();
    sample_views_.clear();
    depth_view_ = vk::ImageView();
    PBVR_ASSIGN_OR_RETURN(samples_image_, vk::create_image(device_, kSampleFormat, extent, k,
                                                           VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT));
    PBVR_ASSIGN_OR_RETURN(depth_image_, vk::create_image(device_, kDepthFormat, extent, 1, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT));
    PBVR_ASSIGN_OR_RETURN(depth_view_, vk::create_image_view(device_, depth_image_.image.get(), kDepthFormat, VK_IMAGE_ASPECT_DEPTH_BIT, 0));
    for (std::uint32_t layer = 0; layer < k; ++layer) {
      PBVR_ASSIGN_OR_RETURN(vk::ImageView view, vk::create_image_view(device_, samples_image_.image.get(), kSampleFormat,
                                                                      VK_IMAGE_ASPECT_COLOR_BIT, layer));
      const VkImageView views[] = {view.get(), depth_view_.get()};
      PBVR_ASSIGN_OR_RETURN(vk::Framebuffer framebuffer, vk::create_framebuffer(device_, render_pass_.get(), views, extent));
      sample_views_.push_back(std::move(view));
      framebuffers_.push_back(std::move(framebuffer));
    }
    const std::uint64_t pixels = std::uint64_t{width} * height;
    PBVR_ASSIGN_OR_RETURN(samples_, vk::create_buffer(device_, vk::sample_buffer_bytes(width, height, subpixel) * k,
                                                      VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::device));
    PBVR_ASSIGN_OR_RETURN(sums_, vk::create_buffer(device_, pixels * 32, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::device));
    PBVR_ASSIGN_OR_RETURN(rgba_, vk::create_buffer(device_, pixels * 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::readback));
    PBVR_ASSIGN_OR_RETURN(depth_, vk::create_buffer(device_, pixels * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::readback));
    image_w_ = width;
    image_h_ = height;
    image_l_ = subpixel;
    reps_per_pass_ = k;
    return core::Status::success();
  }

  // Repetitions first_rep .. first_rep + count - 1, each a render pass into its layer.
  void record_draws(VkCommandBuffer cmd, RasterConstants constants, std::uint32_t first_rep, std::uint32_t count) const {
    const VkExtent2D extent{image_w_ * image_l_, image_h_ * image_l_};
    const vk::Buffer* buffers[kBufferCount] = {&params_, &table_, &nodes_, &corners_, &cells_, &connectivity_};
    const VkViewport viewport{-constants.margin, -constants.margin, static_cast<float>(extent.width) + 2.0f * constants.margin,
                              static_cast<float>(extent.height) + 2.0f * constants.margin, 0.0f, 1.0f};
    const VkRect2D scissor{{0, 0}, extent};
    VkClearValue clears[2]{};
    for (std::uint32_t& c : clears[0].color.uint32) c = 0xFFFFFFFFu;  // the empty sample
    clears[1].depthStencil = {1.0f, 0};
    for (std::uint32_t k = 0; k < count; ++k) {
      VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
      begin.renderPass = render_pass_.get();
      begin.framebuffer = framebuffers_[k].get();
      begin.renderArea = scissor;
      begin.clearValueCount = 2;
      begin.pClearValues = clears;
      vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
      vkCmdSetViewport(cmd, 0, 1, &viewport);
      vkCmdSetScissor(cmd, 0, 1, &scissor);
      constants.repetition = first_rep + k;
      pipeline_.draw(device_, cmd, buffers, &constants, sizeof constants, node_count_);
      vkCmdEndRenderPass(cmd);
    }
  }

  vk::Device& device_;
  VkPhysicalDeviceLimits limits_{};
  vk::ComputePipeline accumulate_, resolve_;
  vk::RenderPass render_pass_;
  vk::GraphicsPipeline pipeline_;
  vk::Buffer params_, table_, nodes_, corners_, cells_, connectivity_, samples_, sums_, rgba_, depth_;
  vk::Image samples_image_, depth_image_;
  vk::ImageView depth_view_;
  std::vector<vk::ImageView> sample_views_;
  std::vector<vk::Framebuffer> framebuffers_;
  core::TransferTable table_info_;
  std::uint32_t node_count_ = 0;
  glm::dvec3 node_lo_{std::numeric_limits<double>::max()}, node_hi_{std::numeric_limits<double>::lowest()};
  std::uint32_t image_w_ = 0, image_h_ = 0, image_l_ = 0, reps_per_pass_ = 0;
};

// One scene as node_bench prepares it: coincident nodes merged, dual density, viridis over the
// field's range, the default camera, dt = the mean edge length.
struct Scene {
  std::string name;
  std::int64_t cells = 0, nodes = 0;
  core::NodeParticles particles;
  core::TransferTable table;
  core::Camera camera;
  double dt = 0.0;
};

core::Result<Scene> prepare_scene(std::string name, core::Mesh mesh, const std::string& field, int size) {
  PBVR_ASSIGN_OR_RETURN(auto merged, core::merge_if_coincident(mesh.view(), core::default_merge_tolerance(mesh.view())));
  if (merged) mesh = std::move(merged->mesh);
  const core::MeshView view = mesh.view();
  PBVR_ASSIGN_OR_RETURN(const core::ScalarField scalar, core::select_scalar(view, {field, core::FieldSelector::kMagnitude}));
  PBVR_ASSIGN_OR_RETURN(const core::TransferFunction tf, core::builtin_preset("viridis"));
  Scene s;
  s.name = std::move(name);
  s.cells = mesh.cell_count();
  s.nodes = mesh.node_count();
  PBVR_ASSIGN_OR_RETURN(s.particles, core::build_node_particles(view, scalar, core::NodeVolume::dual, false));
  s.table = core::tabulate(tf.rescaled(scalar.min, scalar.max));
  s.camera = core::default_camera(core::bounds(view), size, size);
  s.dt = core::mean_edge_length(view);
  return s;
}

// Particles drawn (not culled), as the compute splat counts them; those whose point is larger
// than the device draws (the raster image loses their outer samples); the samples their
// footprints test (what the compute splat's thread loops over, serially).
struct ParticleCounts {
  std::uint64_t drawn = 0, oversize = 0, tested = 0, max_tested = 0;
};

ParticleCounts count_particles(const Scene& scene, const vk::RenderOptions& options, float max_point_size) {
  const gpu::RenderParams params = core::render_params(scene.camera, scene.table, options);
  const core::NodeKernel kernel(scene.particles, scene.table.entries, params);
  host::FootprintKernel footprints{params};
  const auto node_count = static_cast<std::uint32_t>(scene.particles.nodes.size());
  ParticleCounts counts;
  for (std::uint32_t rep = 0; rep < params.repetitions; ++rep) {
    for (std::uint32_t node = 0; node < node_count; ++node) {
      const auto p = kernel.particle(node, rep);
      if (!p) continue;
      const auto f = footprints.footprint(p->center, p->radius);
      if (f.culled) continue;
      ++counts.drawn;
      if (footprints.point_size(f) > max_point_size) ++counts.oversize;
      const auto tested = static_cast<std::uint64_t>(std::max(f.x1 - f.x0 + 1, 0) * std::max(f.y1 - f.y0 + 1, 0));
      counts.tested += tested;
      counts.max_tested = std::max(counts.max_tested, tested);
    }
  }
  return counts;
}

// Timings per named phase of a render.
using Phases = std::vector<std::pair<std::string, double>>;
using PhaseTimings = std::map<std::string, bench::Timing>;
using Render = std::function<core::Result<Phases>()>;

// One warm-up of every render, then kRuns rounds of all of them in turn: the machine is shared,
// and interleaving lets a change in its load hit every path alike.
core::Result<std::vector<PhaseTimings>> measure(const std::vector<Render>& renders) {
  for (const Render& render : renders) PBVR_TRY(render().status());
  std::vector<PhaseTimings> out(renders.size());
  for (int run = 0; run < kRuns; ++run) {
    for (std::size_t i = 0; i < renders.size(); ++i) {
      PBVR_ASSIGN_OR_RETURN(const Phases phases, renders[i]());
      for (const auto& [name, seconds] : phases) out[i][name].seconds.push_back(seconds);
    }
  }
  return out;
}

nlohmann::json to_json(const PhaseTimings& t) {
  nlohmann::json out;
  for (const auto& [name, timing] : t) out[name] = timing.to_json();
  return out;
}

// Per pixel, the samples of all repetitions that some particle covers, from the C++ twin of the
// compute splat (core::NodeKernel, the same shared sources): the arbiter where the two device
// images differ in coverage.
std::vector<std::uint32_t> twin_hits(const Scene& scene, const vk::RenderOptions& options) {
  const gpu::RenderParams params = core::render_params(scene.camera, scene.table, options);
  const core::NodeKernel kernel(scene.particles, scene.table.entries, params);
  const auto node_count = static_cast<std::uint32_t>(scene.particles.nodes.size());
  std::vector<std::atomic<std::uint64_t>> samples(params.sample_count);
  std::vector<std::uint32_t> hits(std::size_t{params.width} * params.height, 0);
  const std::uint32_t l = params.subpixel, row = params.width * l;
  for (std::uint32_t rep = 0; rep < params.repetitions; ++rep) {
    for (auto& sample : samples) sample.store(~std::uint64_t{0}, std::memory_order_relaxed);
    tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, node_count, 1024), [&](const auto& range) {
      for (std::uint32_t node = range.begin(); node != range.end(); ++node) {
        if (auto p = kernel.particle(node, rep)) kernel.splat(*p, 0u, samples.data());
      }
    });
    for (std::uint32_t y = 0; y < params.height * l; ++y) {
      for (std::uint32_t x = 0; x < row; ++x) {
        if (samples[std::size_t{y} * row + x].load(std::memory_order_relaxed) != ~std::uint64_t{0}) {
          ++hits[std::size_t{y / l} * params.width + x / l];
        }
      }
    }
  }
  return hits;
}

// Pixels whose hit count (alpha times R L^2) differs from the twin's.
std::int64_t hit_mismatches(const core::Image& image, const std::vector<std::uint32_t>& hits, const vk::RenderOptions& options) {
  const double total = options.repetitions * options.subpixel_level * options.subpixel_level;
  std::int64_t count = 0;
  for (std::size_t i = 0; i < hits.size(); ++i) {
    if (std::lround(image.rgba[4 * i + 3] * total) != static_cast<long>(hits[i])) ++count;
  }
  return count;
}

struct Comparison {
  double psnr = 0.0;
  std::int64_t differing_pixels = 0;  // RGBA or depth not bit-identical
  std::int64_t compute_hit_mismatches = 0, raster_hit_mismatches = 0;  // against the C++ twin
};

core::Result<Comparison> render_both(vk::NodeRenderer& compute, RasterRenderer& raster, const Scene& scene,
                                     const vk::RenderOptions& options) {
  PBVR_ASSIGN_OR_RETURN(const core::Image a, compute.render(scene.camera, options));
  PBVR_ASSIGN_OR_RETURN(const core::Image b, raster.render(scene.camera, options, nullptr));
  PBVR_ASSIGN_OR_RETURN(const core::ImageDistance d, core::compare_rgb(b, a));
  Comparison c;
  c.psnr = d.psnr;
  for (std::size_t i = 0; i < a.depth.size(); ++i) {
    const bool same = std::memcmp(&a.rgba[4 * i], &b.rgba[4 * i], 4 * sizeof(float)) == 0 &&
                      std::memcmp(&a.depth[i], &b.depth[i], sizeof(float)) == 0;
    if (!same) ++c.differing_pixels;
  }
  const std::vector<std::uint32_t> hits = twin_hits(scene, options);
  c.compute_hit_mismatches = hit_mismatches(a, hits, options);
  c.raster_hit_mismatches = hit_mismatches(b, hits, options);
  return c;
}

std::string db(double psnr) { return std::isfinite(psnr) ? cat(psnr, " dB") : "inf dB (identical)"; }

// One configuration: both paths, totals and phases, the PSNR between them (which must exceed
// kMinPsnr for the timings to count).
core::Result<nlohmann::json> run_config(vk::NodeRenderer& compute, RasterRenderer& raster, const Scene& scene, int subpixel) {
  vk::RenderOptions options;
  options.repetitions = 16;
  options.subpixel_level = subpixel;
  options.dt = scene.dt;
  std::cerr << "  L=" << subpixel << ":\n";
  PBVR_ASSIGN_OR_RETURN(const Comparison images, render_both(compute, raster, scene, options));
  std::cerr << "    PSNR raster vs compute: " << db(images.psnr) << ", " << images.differing_pixels << " pixels differ; "
            << "hit counts unlike the C++ twin's in " << images.compute_hit_mismatches << " pixels (compute), "
            << images.raster_hit_mismatches << " (raster)\n";
  if (!(images.psnr > kMinPsnr)) {
    return error(Code::internal, cat(scene.name, " L=", subpixel, ": the raster image differs from the compute image (PSNR ",
                                     images.psnr, " dB <= ", kMinPsnr, " dB); no timing is comparable"));
  }
  const ParticleCounts counts = count_particles(scene, options, raster.max_point_size());

  vk::RenderOptions profiled = options;
  profiled.profile_phases = true;
  vk::RenderStats compute_stats;
  RasterStats raster_stats;
  const std::vector<Render> renders = {
      [&]() -> core::Result<Phases> {
        PBVR_TRY(compute.render(scene.camera, options, &compute_stats).status());
        return Phases{{"projection", compute_stats.projection_s}};
      },
      [&]() -> core::Result<Phases> {
        PBVR_TRY(compute.render(scene.camera, profiled, &compute_stats).status());
        return Phases{{"clear", compute_stats.clear_s}, {"splat", compute_stats.splat_s}, {"accumulate", compute_stats.accumulate_s}};
      },
      [&]() -> core::Result<Phases> {
        PBVR_TRY(raster.render(scene.camera, options, &raster_stats).status());
        return Phases{{"projection", raster_stats.projection_s}};
      },
      [&]() -> core::Result<Phases> {
        PBVR_TRY(raster.render(scene.camera, profiled, &raster_stats).status());
        return Phases{{"raster", raster_stats.raster_s}, {"copy", raster_stats.copy_s}, {"accumulate", raster_stats.accumulate_s}};
      }};
  PBVR_ASSIGN_OR_RETURN(const std::vector<PhaseTimings> timings, measure(renders));
  const PhaseTimings& compute_total = timings[0];
  const PhaseTimings& compute_phases = timings[1];
  const PhaseTimings& raster_total = timings[2];
  const PhaseTimings& raster_phases = timings[3];

  const double drawn = static_cast<double>(compute_stats.drawn);
  const double mean_tested = static_cast<double>(counts.tested) / static_cast<double>(counts.drawn);
  const double splat_s = compute_phases.at("splat").median(), raster_s = raster_phases.at("raster").median();
  const double compute_projection_s = compute_total.at("projection").median();
  const double raster_projection_s = raster_total.at("projection").median();
  std::cerr << "    particles: " << compute_stats.drawn << " drawn by the compute splat, " << counts.drawn
            << " by the C++ twin; " << counts.oversize << " need a point larger than " << raster.max_point_size()
            << "; footprints test " << mean_tested << " samples on average, " << counts.max_tested << " at most\n"
            << "    compute: projection " << compute_projection_s << " s, splat " << splat_s << " s ("
            << drawn / splat_s * 1e-6 << " M particles/s)\n"
            << "    raster:  projection " << raster_projection_s << " s, raster " << raster_s << " s ("
            << drawn / raster_s * 1e-6 << " M particles/s), copy " << raster_phases.at("copy").median() << " s\n"
            << "    raster time / compute time: " << raster_s / splat_s << " (raster vs splat phase), "
            << raster_projection_s / compute_projection_s << " (projection)\n";
  nlohmann::json psnr = std::isfinite(images.psnr) ? nlohmann::json(images.psnr) : nlohmann::json("inf");
  return nlohmann::json{
      {"subpixel_level", subpixel},
      {"repetitions", options.repetitions},
      {"reps_per_pass", compute_stats.reps_per_pass},
      {"particles", compute_stats.drawn},
      {"particles_cpu_twin", counts.drawn},
      {"oversize_points", counts.oversize},
      {"psnr_raster_vs_compute_db", psnr},
      {"differing_pixels", images.differing_pixels},
      {"hit_mismatch_pixels_vs_cpu_twin", {{"compute", images.compute_hit_mismatches}, {"raster", images.raster_hit_mismatches}}},
      {"mean_samples_tested_per_particle", mean_tested},
      {"max_samples_tested", counts.max_tested},
      {"compute", {{"total", to_json(compute_total)}, {"phases", to_json(compute_phases)},
                   {"splat_particles_per_s", drawn / splat_s}, {"total_particles_per_s", drawn / compute_projection_s}}},
      {"raster", {{"total", to_json(raster_total)}, {"phases", to_json(raster_phases)},
                  {"raster_particles_per_s", drawn / raster_s}, {"total_particles_per_s", drawn / raster_projection_s}}},
      {"raster_over_compute", {{"phase", raster_s / splat_s}, {"total", raster_projection_s / compute_projection_s}}}};
}

core::Result<nlohmann::json> run_scene(vk::Device& device, const Scene& scene) {
  std::cerr << scene.name << ":\n";
  PBVR_ASSIGN_OR_RETURN(auto compute, vk::NodeRenderer::create(device, scene.particles));
  PBVR_ASSIGN_OR_RETURN(auto raster, RasterRenderer::create(device, scene.particles));
  PBVR_TRY(compute->set_transfer_function(scene.table));
  PBVR_TRY(raster->set_transfer_function(scene.table));
  nlohmann::json out = {{"scene", scene.name}, {"cells", scene.cells}, {"nodes", scene.nodes},
                        {"size", cat(scene.camera.width, "x", scene.camera.height)}};
  for (int subpixel : {1, 2, 4}) {
    PBVR_ASSIGN_OR_RETURN(nlohmann::json row, run_config(*compute, *raster, scene, subpixel));
    out["runs"].push_back(std::move(row));
  }
  return out;
}

// The raster path (and, for its PSNR, the compute path) once on a small scene with validation on:
// any validation message is a failure, with the log.
core::Result<nlohmann::json> validation_run() {
  PBVR_ASSIGN_OR_RETURN(auto device, vk::create_device({.selector = {}, .validation = true}));
  PBVR_ASSIGN_OR_RETURN(const Scene scene, prepare_scene("box 10^3 x 6 tets, blob", bench::benchmark_box(10), "blob", 128));
  PBVR_ASSIGN_OR_RETURN(auto compute, vk::NodeRenderer::create(*device, scene.particles));
  PBVR_ASSIGN_OR_RETURN(auto raster, RasterRenderer::create(*device, scene.particles));
  PBVR_TRY(compute->set_transfer_function(scene.table));
  PBVR_TRY(raster->set_transfer_function(scene.table));
  vk::RenderOptions options;
  options.repetitions = 3;
  options.subpixel_level = 2;
  options.dt = scene.dt;
  PBVR_ASSIGN_OR_RETURN(const Comparison images, render_both(*compute, *raster, scene, options));
  options.profile_phases = true;
  PBVR_TRY(raster->render(scene.camera, options, nullptr).status());
  const int messages = device->validation_messages();
  std::cerr << "validation run (" << scene.name << ", 128x128, R=3, L=2): " << messages << " validation messages, PSNR raster vs compute "
            << db(images.psnr) << "\n";
  if (messages != 0) {
    for (const std::string& m : device->validation_log()) std::cerr << "  " << m << "\n";
    return error(Code::internal, cat(messages, " validation messages from the raster path"));
  }
  if (!(images.psnr > kMinPsnr)) return error(Code::internal, cat("validation run: PSNR raster vs compute ", images.psnr, " dB"));
  nlohmann::json psnr = std::isfinite(images.psnr) ? nlohmann::json(images.psnr) : nlohmann::json("inf");
  return nlohmann::json{{"scene", scene.name}, {"size", "128x128"}, {"repetitions", 3}, {"subpixel_level", 2},
                        {"validation_messages", messages}, {"psnr_raster_vs_compute_db", psnr},
                        {"differing_pixels", images.differing_pixels},
                        {"hit_mismatch_pixels_vs_cpu_twin", {{"compute", images.compute_hit_mismatches}, {"raster", images.raster_hit_mismatches}}}};
}

// The machine is shared: its load during the run says how far to trust the medians.
std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return cat(one, " ", five, " ", fifteen);
}

core::Result<nlohmann::json> run() {
  const std::string load_before = load_average();
  PBVR_ASSIGN_OR_RETURN(nlohmann::json validation, validation_run());
  PBVR_ASSIGN_OR_RETURN(auto device, vk::create_device({}));
  VkPhysicalDeviceProperties props{};
  vkGetPhysicalDeviceProperties(device->physical, &props);
  nlohmann::json report = {{"benchmark", "node particles: point rasterisation vs compute splat (issue 4)"},
                           {"machine", bench::machine()},
                           {"device", device->info.name},
                           {"point_size_range", {props.limits.pointSizeRange[0], props.limits.pointSizeRange[1]}},
                           {"runs_per_median", kRuns},
                           {"validation", validation}};
  PBVR_ASSIGN_OR_RETURN(core::io::LoadedMesh bluntfin, core::io::read_mesh(std::string(PBVR_DATA_DIR) + "/vtk/bluntfin_tets.vtu"));
  {
    PBVR_ASSIGN_OR_RETURN(const Scene box, prepare_scene("box 40^3 x 6 tets, blob", bench::benchmark_box(), "blob", 512));
    PBVR_ASSIGN_OR_RETURN(nlohmann::json result, run_scene(*device, box));
    report["results"].push_back(std::move(result));
  }
  PBVR_ASSIGN_OR_RETURN(const Scene fin, prepare_scene("bluntfin_tets Density", std::move(bluntfin.mesh), "Density", 512));
  PBVR_ASSIGN_OR_RETURN(nlohmann::json result, run_scene(*device, fin));
  report["results"].push_back(std::move(result));
  report["load_average_1_5_15_min"] = {{"before", load_before}, {"after", load_average()}};
  return report;
}

}  // namespace

int main(int argc, char** argv) {
  const auto args = bench::parse_args(argc, argv, "pbvr_bench_raster [REPORT.json|-] [--force]");
  if (!args) return 2;
  auto report = run();
  if (!report.ok()) {
    std::cerr << "pbvr_bench_raster: " << report.status().message << "\n";
    return 1;
  }
  return bench::write_report(*report, args->out, args->force);
}
