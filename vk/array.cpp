#include "vk/array.h"

#include <algorithm>
#include <bit>


namespace pbvr::vk {

using core::cat;
using core::Code;
using core::error;

std::uint32_t segment_shift(std::uint32_t segment_log2, std::uint32_t stride) {
  return segment_log2 - static_cast<std::uint32_t>(std::bit_width(stride - 1));
}

core::Result<DeviceArray> create_array(const Device& device, std::string_view what, std::uint64_t count, std::uint32_t stride) {
  const std::uint32_t log2 = device.caps.segment_log2;
  if (stride == 0 || log2 < 5 || log2 > 31 || std::bit_width(stride - 1) > 5) {
    return error(Code::internal, cat("array ", what, ": stride ", stride, ", segments of 2^", log2, " bytes"));
  }
  DeviceArray a;
  a.count = count;
  a.stride = stride;
  a.segment_elements_ = std::uint64_t{1} << segment_shift(log2, stride);
  if (count > (std::uint64_t{1} << 32)) {
    return error(Code::unsupported, cat(what, ": ", count, " elements, more than the 2^32 a pass indexes"));
  }
  const std::uint64_t segments = std::max<std::uint64_t>(1, (count + a.segment_elements_ - 1) / a.segment_elements_);
  for (std::uint64_t s = 0; s < segments; ++s) {
    const std::uint64_t elements = std::min(a.segment_elements_, count - std::min(count, s * a.segment_elements_));
    auto buffer = create_buffer(device, elements * stride, VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT, MemoryUse::device);
    if (!buffer.ok()) {
      const bool memory = buffer.status().code == Code::out_of_memory;
      return error(buffer.status().code, cat(what, " (", mib(a.bytes()), " on the device): ", buffer.status().message,
                                             memory ? "; split the mesh over ranks (mpirun -np N pbvr render) or use a "
                                                      "device with more memory"
                                                    : ""));
    }
    a.segments.push_back(std::move(*buffer));
  }
  return a;
}

namespace {

// Calls f(segment, byte offset in the data, bytes) for each segment's share of the array.
template <class F>
core::Status for_each_segment(const DeviceArray& a, std::size_t data_bytes, F&& f) {
  if (data_bytes != a.bytes()) {
    return error(Code::internal, cat("array of ", a.bytes(), " bytes given ", data_bytes));
  }
  const std::uint64_t segment_bytes = a.segment_elements() * a.stride;
  for (std::size_t s = 0; s < a.segments.size(); ++s) {
    const std::uint64_t begin = s * segment_bytes;
    PBVR_TRY(f(s, begin, std::min(segment_bytes, a.bytes() - begin)));
  }
  return core::Status::success();
}

}  // namespace

core::Status upload(const Device& device, DeviceArray& dst, std::span<const std::byte> data) {
  return for_each_segment(dst, data.size(), [&](std::size_t s, std::uint64_t begin, std::uint64_t bytes) {
    return upload(device, dst.segments[s], data.subspan(begin, bytes));
  });
}

core::Status download(const Device& device, const DeviceArray& src, std::span<std::byte> out) {
  return for_each_segment(src, out.size(), [&](std::size_t s, std::uint64_t begin, std::uint64_t bytes) {
    return download(device, src.segments[s], out.subspan(begin, bytes));
  });
}

core::Result<ArrayTable> ArrayTable::create(const Device& device, std::span<const DeviceArray* const> slots) {
  if (slots.size() > PBVR_ARRAY_SLOTS) return error(Code::internal, "more array slots than PBVR_ARRAY_SLOTS");
  ArrayTable t;
  t.segment_log2_ = device.caps.segment_log2;
  for (const DeviceArray* a : slots) t.segmented_ = t.segmented_ || (a != nullptr && a->segments.size() > 1);
  if (!t.segmented_) {
    for (std::size_t s = 0; s < slots.size(); ++s) t.addresses_[s] = slots[s] != nullptr ? slots[s]->segments.front().address : 0;
    return t;
  }
  // Every slot's list of segment addresses, one after the other.
  std::vector<std::uint64_t> lists;
  std::array<std::uint64_t, PBVR_ARRAY_SLOTS> offsets{};
  for (std::size_t s = 0; s < slots.size(); ++s) {
    if (slots[s] == nullptr) continue;
    offsets[s] = lists.size() * sizeof(std::uint64_t);
    for (const Buffer& b : slots[s]->segments) lists.push_back(b.address);
  }
  PBVR_ASSIGN_OR_RETURN(t.lists_, create_buffer(device, lists.size() * sizeof(std::uint64_t),
                                                VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT, MemoryUse::device));
  PBVR_TRY(upload(device, t.lists_, std::as_bytes(std::span(lists))));
  for (std::size_t s = 0; s < slots.size(); ++s) t.addresses_[s] = slots[s] != nullptr ? t.lists_.address + offsets[s] : 0;
  return t;
}

std::array<SpecializationConstant, 2> ArrayTable::constants() const {
  return {SpecializationConstant{PBVR_SPEC_SEGMENTED, segmented_ ? 1u : 0u}, SpecializationConstant{PBVR_SPEC_SEGMENT_LOG2, segment_log2_}};
}

void ArrayTable::fill(gpu::PassConstants& pass) const { std::copy(addresses_.begin(), addresses_.end(), pass.arrays); }

}  // namespace pbvr::vk
