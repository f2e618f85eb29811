// Command submission: record into a one-shot command buffer, submit, wait on a fence with a
// time limit; device loss and time-outs come back as errors.
#pragma once

#include <chrono>
#include <functional>

#include <vulkan/vulkan.h>

#include "vk/device.h"

namespace pbvr::vk {

// A bound on how long one submission may take before pbvr reports the device as hung.
inline constexpr std::chrono::seconds kSubmitTimeout{120};

core::Status submit_and_wait(const Device& device, const std::function<void(VkCommandBuffer)>& record);

// A barrier making compute-shader writes visible to the next compute or transfer command, and
// to indirect dispatches reading their arguments.
void compute_barrier(VkCommandBuffer cmd);

// GPU timestamps around recorded work; seconds() is 0 when the queue has none.
class Timestamps {
 public:
  Timestamps(const Device& device, std::uint32_t count);
  Timestamps(const Timestamps&) = delete;
  Timestamps& operator=(const Timestamps&) = delete;
  ~Timestamps();
  void reset(VkCommandBuffer cmd);
  void write(VkCommandBuffer cmd, std::uint32_t index);
  // Elapsed seconds between two written queries (after the submission finished).
  double seconds(std::uint32_t from, std::uint32_t to) const;

 private:
  const Device& device_;
  VkQueryPool pool_ = VK_NULL_HANDLE;
  std::uint32_t count_;
};

}  // namespace pbvr::vk
