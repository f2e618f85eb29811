#include "vk/commands.h"

#include <vector>

#include "vk/status.h"

namespace pbvr::vk {

core::Status submit_and_wait(const Device& device, const std::function<void(VkCommandBuffer)>& record) {
  VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = device.command_pool;
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  PBVR_VK_TRY(vkAllocateCommandBuffers(device.device, &alloc, &cmd));
  struct Cleanup {
    const Device& d;
    VkCommandBuffer c;
    VkFence f = VK_NULL_HANDLE;
    bool pending = false;  // still executing: freeing would be invalid, so both are left to the device
    ~Cleanup() {
      if (pending) return;
      if (f != VK_NULL_HANDLE) vkDestroyFence(d.device, f, nullptr);
      vkFreeCommandBuffers(d.device, d.command_pool, 1, &c);
    }
  } cleanup{device, cmd};
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  PBVR_VK_TRY(vkBeginCommandBuffer(cmd, &begin));
  record(cmd);
  PBVR_VK_TRY(vkEndCommandBuffer(cmd));
  VkFenceCreateInfo fence_info{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  PBVR_VK_TRY(vkCreateFence(device.device, &fence_info, nullptr, &cleanup.f));
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd;
  PBVR_VK_TRY(vkQueueSubmit(device.queue, 1, &submit, cleanup.f));
  const auto timeout = static_cast<std::uint64_t>(std::chrono::nanoseconds(kSubmitTimeout).count());
  const VkResult waited = vkWaitForFences(device.device, 1, &cleanup.f, VK_TRUE, timeout);
  if (waited == VK_TIMEOUT) {
    cleanup.pending = true;
    return core::error(core::Code::device_error, core::cat("the device did not finish within ", kSubmitTimeout.count(), " s"));
  }
  return vk_status(waited, "vkWaitForFences");
}

void compute_barrier(VkCommandBuffer cmd) {
  VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                          VK_ACCESS_INDIRECT_COMMAND_READ_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                       VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT,
                       0, 1, &barrier, 0, nullptr, 0, nullptr);
}

Timestamps::Timestamps(const Device& device, std::uint32_t count) : device_(device), count_(count) {
  if (device.caps.timestamp_period_ns <= 0.0) return;
  VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
  info.queryType = VK_QUERY_TYPE_TIMESTAMP;
  info.queryCount = count;
  if (vkCreateQueryPool(device.device, &info, nullptr, &pool_) != VK_SUCCESS) pool_ = VK_NULL_HANDLE;
}

Timestamps::~Timestamps() {
  if (pool_ != VK_NULL_HANDLE) vkDestroyQueryPool(device_.device, pool_, nullptr);
}

void Timestamps::reset(VkCommandBuffer cmd) {
  if (pool_ != VK_NULL_HANDLE) vkCmdResetQueryPool(cmd, pool_, 0, count_);
}

void Timestamps::write(VkCommandBuffer cmd, std::uint32_t index) {
  if (pool_ != VK_NULL_HANDLE) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, pool_, index);
}

double Timestamps::seconds(std::uint32_t from, std::uint32_t to) const {
  if (pool_ == VK_NULL_HANDLE) return 0.0;
  std::vector<std::uint64_t> ticks(count_);
  if (vkGetQueryPoolResults(device_.device, pool_, 0, count_, ticks.size() * 8, ticks.data(), 8,
                            VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT) != VK_SUCCESS) {
    return 0.0;
  }
  return static_cast<double>(ticks[to] - ticks[from]) * device_.caps.timestamp_period_ns * 1e-9;
}

}  // namespace pbvr::vk
