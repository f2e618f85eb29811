// Buffers and their memory: one allocation per buffer (pbvr allocates a handful per mesh), freed
// in the destructor because error paths return early.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vulkan/vulkan.h>

#include "vk/device.h"

namespace pbvr::vk {

enum class MemoryUse {
  device,    // device-local; host-visible too on unified-memory devices (lavapipe)
  upload,    // host-visible, coherent: written by the CPU
  readback,  // host-visible, cached when possible: read by the CPU
};

class Buffer {
 public:
  Buffer() = default;
  Buffer(Buffer&& other) noexcept;
  Buffer& operator=(Buffer&& other) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  ~Buffer();

  VkBuffer handle = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  std::byte* mapped = nullptr;  // when host-visible
  VkDeviceSize bytes = 0;
  VkDeviceAddress address = 0;  // with VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT
 private:
  friend core::Result<Buffer> create_buffer(const Device&, VkDeviceSize, VkBufferUsageFlags, MemoryUse);
  void release();
  VkDevice device_ = VK_NULL_HANDLE;
};

// Storage buffers larger than the device's maxStorageBufferRange are refused with both sizes
// (mesh-sized data goes in vk/array.h's arrays, read through device addresses). Out of device
// memory is an error saying how much was asked for.
core::Result<Buffer> create_buffer(const Device& device, VkDeviceSize bytes, VkBufferUsageFlags usage, MemoryUse use);

// Copies host data into a buffer (directly when mapped, through a staging buffer otherwise).
core::Status upload(const Device& device, Buffer& dst, std::span<const std::byte> data, VkDeviceSize offset = 0);
// Copies a buffer's first out.size() bytes to the host.
core::Status download(const Device& device, const Buffer& src, std::span<std::byte> out);

// "N MiB" (or "N bytes" below one MiB), for messages.
std::string mib(std::uint64_t bytes);

template <class T>
std::span<const std::byte> as_bytes(const std::vector<T>& v) {
  return std::as_bytes(std::span(v));
}

}  // namespace pbvr::vk
