// Headless Vulkan: instance and device without any window system or surface, device choice,
// validation messages, the capabilities passes size their work from.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "core/status.h"

namespace pbvr::vk {

// What pbvr needs of a device: 64-bit integers and 64-bit buffer atomics (the packed
// depth + payload sample, docs/method.md §2), buffer device addresses (the mesh arrays,
// vk/array.h), push descriptors, a compute queue.
struct PhysicalDeviceInfo {
  std::uint32_t index = 0;
  std::string name;
  VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;
  std::uint32_t api_version = 0;
  std::vector<std::string> missing;  // required features it lacks

  bool usable() const { return missing.empty(); }
  std::string type_name() const;
};

struct DeviceCaps {
  std::uint32_t max_storage_buffer_range = 0;
  // log2 of the bytes of one segment of a mesh array (vk/array.h): the largest power of two
  // within maxMemoryAllocationSize and maxBufferSize (at most 2^31). Tests lower it to split
  // small arrays; at least 5 (a segment holds one record of every kind).
  std::uint32_t segment_log2 = 0;
  // Bytes of sample buffers one pass uses at most (vk::pass_layout): 64 MiB, or less where the
  // storage range is smaller. Tests lower it to render small images in bands.
  std::uint64_t pass_sample_bytes = 0;
  std::uint32_t max_workgroup_count[3] = {0, 0, 0};
  std::uint32_t max_push_constants = 0;
  double timestamp_period_ns = 0.0;  // 0: no timestamps on the compute queue
  bool large_points = false;    // largePoints is enabled (when offered): graphics may write gl_PointSize > 1
};

struct DeviceRequest {
  // Index or case-insensitive name substring; empty: $PBVR_DEVICE, else the best usable device
  // (discrete GPU, integrated GPU, virtual GPU, then CPU implementations such as lavapipe).
  std::string selector;
  bool validation = false;  // enable VK_LAYER_KHRONOS_validation and record its messages
};

class Device {
 public:
  Device() = default;
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;
  ~Device();

  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  std::uint32_t queue_family = 0;
  VkCommandPool command_pool = VK_NULL_HANDLE;
  PhysicalDeviceInfo info;
  DeviceCaps caps;
  PFN_vkCmdPushDescriptorSetKHR push_descriptor_set = nullptr;

  // Memory type with all of `required` (and, when possible, all of `preferred`) among `bits`.
  core::Result<std::uint32_t> memory_type(std::uint32_t bits, VkMemoryPropertyFlags required,
                                          VkMemoryPropertyFlags preferred) const;

  // Validation-layer messages of severity warning or error since the device was created.
  int validation_messages() const { return validation_count_.load(); }
  std::vector<std::string> validation_log() const;

 private:
  friend core::Result<std::unique_ptr<Device>> create_device(const DeviceRequest& request);
  static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT types,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data, void* user);
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  std::atomic<int> validation_count_{0};
  mutable std::mutex log_mutex_;
  std::vector<std::string> log_;
};

// Every physical device with what it lacks; the index is what PBVR_DEVICE takes.
core::Result<std::vector<PhysicalDeviceInfo>> enumerate_devices();

// The device the request selects: the selector (or $PBVR_DEVICE) or the best usable one. An
// explicit selector that matches nothing, or only unusable devices, is an error listing them.
core::Result<std::unique_ptr<Device>> create_device(const DeviceRequest& request);

// Which device create_device would pick (index into the enumeration), and why.
core::Result<std::uint32_t> choose_device(const std::vector<PhysicalDeviceInfo>& devices, const std::string& selector);

}  // namespace pbvr::vk
