#include "tests/vk/vk_test_util.h"

namespace pbvr::test {

std::unique_ptr<vk::Device> VulkanTest::device_;
std::string VulkanTest::failure_;

void VulkanTest::SetUpTestSuite() {
  if (device_) return;
  auto created = vk::create_device({.selector = {}, .validation = true});
  if (created.ok()) device_ = std::move(created).value();
  else failure_ = created.status().message;
}

void VulkanTest::TearDownTestSuite() { device_.reset(); }

void VulkanTest::SetUp() {
  // No device at all (no Vulkan driver) is a skip with the reason; the project's setup installs
  // lavapipe, so CI always has one.
  if (!device_) GTEST_SKIP() << "no Vulkan device: " << failure_;
  messages_before_ = device_->validation_messages();
}

void VulkanTest::TearDown() {
  if (!device_) return;
  const int new_messages = device_->validation_messages() - messages_before_;
  if (new_messages > 0) {
    std::string log;
    for (const auto& m : device_->validation_log()) log += "\n  " + m;
    ADD_FAILURE() << new_messages << " validation message(s):" << log;
  }
}

}  // namespace pbvr::test
