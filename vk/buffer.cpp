#include "vk/buffer.h"

#include <cstring>
#include <utility>

#include "vk/commands.h"
#include "vk/status.h"

namespace pbvr::vk {

std::string mib(std::uint64_t bytes) {
  return bytes >= (std::uint64_t{1} << 20) ? core::cat(bytes >> 20, " MiB") : core::cat(bytes, " bytes");
}
Buffer::Buffer(Buffer&& other) noexcept { *this = std::move(other); }

Buffer& Buffer::operator=(Buffer&& other) noexcept {
  if (this != &other) {
    release();
    handle = std::exchange(other.handle, VK_NULL_HANDLE);
    memory = std::exchange(other.memory, VK_NULL_HANDLE);
    mapped = std::exchange(other.mapped, nullptr);
    bytes = std::exchange(other.bytes, 0);
    address = std::exchange(other.address, 0);
    device_ = std::exchange(other.device_, VK_NULL_HANDLE);
  }
  return *this;
}

Buffer::~Buffer() { release(); }

void Buffer::release() {
  if (device_ == VK_NULL_HANDLE) return;
  if (mapped != nullptr) vkUnmapMemory(device_, memory);
  if (handle != VK_NULL_HANDLE) vkDestroyBuffer(device_, handle, nullptr);
  if (memory != VK_NULL_HANDLE) vkFreeMemory(device_, memory, nullptr);
  handle = VK_NULL_HANDLE;
  memory = VK_NULL_HANDLE;
  mapped = nullptr;
  device_ = VK_NULL_HANDLE;
}

core::Result<Buffer> create_buffer(const Device& device, VkDeviceSize bytes, VkBufferUsageFlags usage, MemoryUse use) {
  if (bytes == 0) bytes = 16;  // Vulkan forbids empty buffers; an empty mesh still binds one
  if ((usage & VK_BUFFER_USAGE_STORAGE_BUFFER_BIT) && bytes > device.caps.max_storage_buffer_range) {
    return core::error(core::Code::unsupported,
                       core::cat("storage buffer of ", mib(bytes), " > maxStorageBufferRange ",
                                 mib(device.caps.max_storage_buffer_range), " of ", device.info.name));
  }
  Buffer buffer;
  buffer.device_ = device.device;
  buffer.bytes = bytes;
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.size = bytes;
  info.usage = usage | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  PBVR_VK_TRY(vkCreateBuffer(device.device, &info, nullptr, &buffer.handle));
  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(device.device, buffer.handle, &req);
  VkMemoryPropertyFlags required = 0, preferred = 0;
  switch (use) {
    case MemoryUse::device: preferred = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT; break;
    case MemoryUse::upload:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
      preferred = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
      break;
    case MemoryUse::readback:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
      preferred = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
      break;
  }
  PBVR_ASSIGN_OR_RETURN(const std::uint32_t type, device.memory_type(req.memoryTypeBits, required, preferred));
  VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  alloc.allocationSize = req.size;
  alloc.memoryTypeIndex = type;
  VkMemoryAllocateFlagsInfo flags{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_FLAGS_INFO};
  flags.flags = VK_MEMORY_ALLOCATE_DEVICE_ADDRESS_BIT;
  if (usage & VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT) alloc.pNext = &flags;
  if (const VkResult r = vkAllocateMemory(device.device, &alloc, nullptr, &buffer.memory); r != VK_SUCCESS) {
    return core::error(r == VK_ERROR_OUT_OF_HOST_MEMORY || r == VK_ERROR_OUT_OF_DEVICE_MEMORY ? core::Code::out_of_memory
                                                                                             : core::Code::device_error,
                       core::cat("allocating ", mib(req.size), " of memory on ", device.info.name, ": ", result_name(r)));
  }
  PBVR_VK_TRY(vkBindBufferMemory(device.device, buffer.handle, buffer.memory, 0));
  if (usage & VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT) {
    VkBufferDeviceAddressInfo address{VK_STRUCTURE_TYPE_BUFFER_DEVICE_ADDRESS_INFO};
    address.buffer = buffer.handle;
    buffer.address = vkGetBufferDeviceAddress(device.device, &address);
  }
  VkPhysicalDeviceMemoryProperties props{};
  vkGetPhysicalDeviceMemoryProperties(device.physical, &props);
  if (props.memoryTypes[type].propertyFlags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) {
    void* p = nullptr;
    PBVR_VK_TRY(vkMapMemory(device.device, buffer.memory, 0, VK_WHOLE_SIZE, 0, &p));
    buffer.mapped = static_cast<std::byte*>(p);
  }
  return buffer;
}

core::Status upload(const Device& device, Buffer& dst, std::span<const std::byte> data, VkDeviceSize offset) {
  if (offset + data.size() > dst.bytes) {
    return core::error(core::Code::internal, core::cat("upload of ", data.size(), " bytes at ", offset, " into a ", dst.bytes, "-byte buffer"));
  }
  if (data.empty()) return core::Status::success();
  if (dst.mapped != nullptr) {
    std::memcpy(dst.mapped + offset, data.data(), data.size());
    return core::Status::success();
  }
  PBVR_ASSIGN_OR_RETURN(Buffer staging, create_buffer(device, data.size(), 0, MemoryUse::upload));
  std::memcpy(staging.mapped, data.data(), data.size());
  return submit_and_wait(device, [&](VkCommandBuffer cmd) {
    const VkBufferCopy region{0, offset, data.size()};
    vkCmdCopyBuffer(cmd, staging.handle, dst.handle, 1, &region);
  });
}

core::Status download(const Device& device, const Buffer& src, std::span<std::byte> out) {
  if (out.size() > src.bytes) return core::error(core::Code::internal, "download larger than the buffer");
  if (out.empty()) return core::Status::success();
  if (src.mapped != nullptr) {
    std::memcpy(out.data(), src.mapped, out.size());
    return core::Status::success();
  }
  PBVR_ASSIGN_OR_RETURN(Buffer staging, create_buffer(device, out.size(), 0, MemoryUse::readback));
  PBVR_TRY(submit_and_wait(device, [&](VkCommandBuffer cmd) {
    const VkBufferCopy region{0, 0, out.size()};
    vkCmdCopyBuffer(cmd, src.handle, staging.handle, 1, &region);
  }));
  std::memcpy(out.data(), staging.mapped, out.size());
  return core::Status::success();
}

}  // namespace pbvr::vk
