// Compute pipelines from embedded SPIR-V. Every pass binds storage buffers 0..n-1 through push
// descriptors and takes its parameters as push constants, so nothing else needs a pool.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <vulkan/vulkan.h>

#include "vk/buffer.h"
#include "vk/device.h"

namespace pbvr::vk {

struct SpecializationConstant {
  std::uint32_t id;
  std::uint32_t value;
};

// The VTK type all of `cells` have (their `type` field), else 0 (none, or several): the value of
// PBVR_SPEC_CELL_TYPE (shaders/include/cell_type.glsl).
template <typename Record>
std::uint32_t common_cell_type(std::span<const Record> cells) {
  if (cells.empty()) return 0;
  for (const Record& c : cells) {
    if (c.type != cells.front().type) return 0;
  }
  return cells.front().type;
}

class ComputePipeline {
 public:
  ComputePipeline() = default;
  ComputePipeline(ComputePipeline&& other) noexcept;
  ComputePipeline& operator=(ComputePipeline&& other) noexcept;
  ComputePipeline(const ComputePipeline&) = delete;
  ComputePipeline& operator=(const ComputePipeline&) = delete;
  ~ComputePipeline();

  // Binds the pipeline, pushes the buffers as bindings 0.. in order, pushes `constants`, and
  // dispatches enough workgroups of `local_size` threads for `threads` (x) by `rows` (y).
  void dispatch(const Device& device, VkCommandBuffer cmd, std::span<const Buffer* const> buffers,
                const void* constants, std::uint32_t constants_size, std::uint32_t groups_x, std::uint32_t groups_y = 1) const;

  // The same with the workgroup counts read by the device from `args` at `offset` (three uints).
  void dispatch_indirect(const Device& device, VkCommandBuffer cmd, std::span<const Buffer* const> buffers,
                         const void* constants, std::uint32_t constants_size, const Buffer& args, VkDeviceSize offset = 0) const;

  std::uint32_t buffer_count() const { return buffer_count_; }

 private:
  friend core::Result<ComputePipeline> create_compute_pipeline(const Device&, std::span<const std::uint32_t>, std::uint32_t,
                                                                std::uint32_t, std::span<const SpecializationConstant>);
  void release();
  // Binds the pipeline, the buffers and the constants.
  void bind(const Device& device, VkCommandBuffer cmd, std::span<const Buffer* const> buffers, const void* constants,
            std::uint32_t constants_size) const;
  VkDevice device_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  std::uint32_t buffer_count_ = 0;
  std::uint32_t push_bytes_ = 0;
};

core::Result<ComputePipeline> create_compute_pipeline(const Device& device, std::span<const std::uint32_t> spirv,
                                                      std::uint32_t buffer_count, std::uint32_t push_constant_bytes,
                                                      std::span<const SpecializationConstant> constants = {});

// Workgroups needed for `threads` threads of `local_size` each.
inline std::uint32_t groups_for(std::uint64_t threads, std::uint32_t local_size) {
  return static_cast<std::uint32_t>((threads + local_size - 1) / local_size);
}

}  // namespace pbvr::vk
