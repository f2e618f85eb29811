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

// Sets a device limit to `lowered` while it lives (restoring it after), so that small test data
// take the paths large data take: DeviceCaps::segment_log2 (arrays split into segments, vk/array.h)
// or DeviceCaps::pass_sample_bytes (images in bands of rows, vk::pass_layout).
template <class T>
class Lowered {
 public:
  Lowered(T& limit, T lowered) : limit_(limit), saved_(limit) { limit = lowered; }
  ~Lowered() { limit_ = saved_; }
  Lowered(const Lowered&) = delete;
  Lowered& operator=(const Lowered&) = delete;

 private:
  T& limit_;
  T saved_;
};

}  // namespace pbvr::test
