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

}  // namespace pbvr::test
