// Mesh-sized arrays on the device. The passes read them through buffer device addresses
// (shaders/include/arrays.glsl), so none is bound to a descriptor and none is limited by
// maxStorageBufferRange (128 MiB on lavapipe: a million nodes). An array larger than one
// allocation may be (DeviceCaps::segment_log2) is split into segments of 2^segment_log2 bytes, and
// the shaders then find an element through the list of its segments.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/particles/gpu_records.h"
#include "vk/buffer.h"
#include "vk/device.h"
#include "vk/pipeline.h"
namespace pbvr::vk {

// log2 of the elements one segment of 2^segment_log2 bytes holds: elements of `stride` bytes
// are placed at a power-of-two pitch ceil(log2(stride)) for the index split, at their own
// stride within the segment (arrays.glsl element_address).
std::uint32_t segment_shift(std::uint32_t segment_log2, std::uint32_t stride);

class DeviceArray {
 public:
  std::uint64_t count = 0;   // elements
  std::uint32_t stride = 0;  // bytes per element
  std::vector<Buffer> segments;

  std::uint64_t bytes() const { return count * stride; }
  std::uint64_t segment_elements() const { return segment_elements_; }

 private:
  friend core::Result<DeviceArray> create_array(const Device&, std::string_view, std::uint64_t, std::uint32_t);
  std::uint64_t segment_elements_ = 0;
};

// An array of `count` elements of `stride` bytes, undefined contents. `what` names it in errors
// (out of memory says how much was asked for).
core::Result<DeviceArray> create_array(const Device& device, std::string_view what, std::uint64_t count, std::uint32_t stride);

// Writes `data` (count x stride bytes) into the array / reads the array into `out`.
core::Status upload(const Device& device, DeviceArray& dst, std::span<const std::byte> data);
core::Status download(const Device& device, const DeviceArray& src, std::span<std::byte> out);

// An array holding `data`.
template <class T>
core::Result<DeviceArray> device_array(const Device& device, std::string_view what, std::span<const T> data) {
  PBVR_ASSIGN_OR_RETURN(DeviceArray a, create_array(device, what, data.size(), sizeof(T)));
  PBVR_TRY(upload(device, a, std::as_bytes(data)));
  return a;
}

// What a renderer's passes get for their arrays: the addresses in PassConstants::arrays, and
// whether any array is split (the PBVR_SPEC_SEGMENTED constant). With a split array, each slot
// holds the address of its list of segments, kept in a buffer here.
class ArrayTable {
 public:
  // The slots, PBVR_ARRAY_* -> array (null: the passes read no such array).
  static core::Result<ArrayTable> create(const Device& device, std::span<const DeviceArray* const> slots);

  bool segmented() const { return segmented_; }
  // The specialisation constants of a pass that reads arrays.
  std::array<SpecializationConstant, 2> constants() const;
  // Sets pass.arrays.
  void fill(gpu::PassConstants& pass) const;

 private:
  bool segmented_ = false;
  std::uint32_t segment_log2_ = 0;
  std::array<std::uint64_t, PBVR_ARRAY_SLOTS> addresses_{};
  Buffer lists_;
};

}  // namespace pbvr::vk
