// The Vulkan test fixture: one validated device per test suite; a test fails when the
// validation layer reported anything while it ran.
#pragma once

#include <gtest/gtest.h>

#include <memory>

#include "vk/device.h"

namespace pbvr::test {

class VulkanTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite();
  static void TearDownTestSuite();
  void SetUp() override;
  void TearDown() override;

  static vk::Device& device() { return *device_; }

 private:
  static std::unique_ptr<vk::Device> device_;
  static std::string failure_;
  int messages_before_ = 0;
};

// Lowers the device's segment size (vk/array.h) while it lives, so that small test arrays are
// split as a mesh beyond one allocation would be.
class LoweredSegments {
 public:
  LoweredSegments(vk::Device& device, std::uint32_t segment_log2) : device_(device), saved_(device.caps.segment_log2) {
    device.caps.segment_log2 = segment_log2;
  }
  ~LoweredSegments() { device_.caps.segment_log2 = saved_; }
  LoweredSegments(const LoweredSegments&) = delete;
  LoweredSegments& operator=(const LoweredSegments&) = delete;

 private:
  vk::Device& device_;
  std::uint32_t saved_;
};

// Lowers the device's per-pass budget of samples while it lives, so that small images render in
// bands of rows as large ones do (vk::pass_layout).
class LoweredPassBudget {
 public:
  LoweredPassBudget(vk::Device& device, std::uint64_t bytes) : device_(device), saved_(device.caps.pass_sample_bytes) {
    device.caps.pass_sample_bytes = bytes;
  }
  ~LoweredPassBudget() { device_.caps.pass_sample_bytes = saved_; }
  LoweredPassBudget(const LoweredPassBudget&) = delete;
  LoweredPassBudget& operator=(const LoweredPassBudget&) = delete;

 private:
  vk::Device& device_;
  std::uint64_t saved_;
};

}  // namespace pbvr::test
