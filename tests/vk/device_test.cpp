// The Vulkan layer on the machine's device (lavapipe in CI): enumeration and choice, a real
// compute pass, and validation messages reaching the test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "pbvr_shaders/embedded.h"
#include "shaders/shared/limits.h"
#include "tests/vk/vk_test_util.h"
#include "vk/array.h"
#include "vk/buffer.h"
#include "vk/commands.h"
#include "vk/pipeline.h"
#include "vk/projector.h"

namespace pbvr {
namespace {

using test::VulkanTest;

TEST(VulkanDevices, EnumerationAndChoice) {
  auto devices = vk::enumerate_devices();
  if (!devices.ok()) GTEST_SKIP() << devices.status().message;
  ASSERT_FALSE(devices->empty());
  auto chosen = vk::choose_device(*devices, "");
  ASSERT_TRUE(chosen.ok()) << chosen.status().message;
  EXPECT_TRUE((*devices)[*chosen].usable());
  // A GPU, when there is one, wins over CPU implementations.
  bool gpu = false;
  for (const auto& d : *devices) gpu = gpu || (d.usable() && d.type != VK_PHYSICAL_DEVICE_TYPE_CPU);
  if (gpu) {
    EXPECT_NE((*devices)[*chosen].type, VK_PHYSICAL_DEVICE_TYPE_CPU);
  }
  // Selection by index and by name substring, and errors that list what there is.
  EXPECT_EQ(*vk::choose_device(*devices, std::to_string(*chosen)), *chosen);
  const std::string name = (*devices)[*chosen].name;
  EXPECT_EQ(*vk::choose_device(*devices, name.substr(0, 4)), *chosen);
  auto none = vk::choose_device(*devices, "no-such-device-name");
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message.find(name), std::string::npos);
  EXPECT_FALSE(vk::choose_device(*devices, "999").ok());
}

TEST(VulkanDevices, EnvironmentSelects) {
  auto devices = vk::enumerate_devices();
  if (!devices.ok()) GTEST_SKIP() << devices.status().message;
  setenv("PBVR_DEVICE", "no-such-device-name", 1);
  EXPECT_FALSE(vk::choose_device(*devices, "").ok());
  EXPECT_TRUE(vk::choose_device(*devices, "0").ok() || !(*devices)[0].usable());  // an explicit selector wins
  // An index beyond any integer type is an error that lists the devices, not an exception.
  setenv("PBVR_DEVICE", "99999999999999999999999", 1);
  const auto huge = vk::choose_device(*devices, "");
  ASSERT_FALSE(huge.ok());
  EXPECT_NE(huge.status().message.find("no Vulkan device matches '99999999999999999999999'"), std::string::npos)
      << huge.status().message;
  unsetenv("PBVR_DEVICE");
}

using VulkanLayer = VulkanTest;

TEST_F(VulkanLayer, FillPassWritesEveryWord) {
  constexpr std::uint32_t kCount = 100003;  // not a multiple of the workgroup size
  auto buffer = vk::create_buffer(device(), kCount * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::device);
  ASSERT_TRUE(buffer.ok()) << buffer.status().message;
  auto fill = vk::create_compute_pipeline(device(), shaders::fill, 1, 8);
  ASSERT_TRUE(fill.ok()) << fill.status().message;
  const std::uint32_t push[2] = {kCount, 0xC0FFEEu};
  const vk::Buffer* bindings[] = {&*buffer};
  ASSERT_TRUE(vk::submit_and_wait(device(), [&](VkCommandBuffer cmd) {
                fill->dispatch(device(), cmd, bindings, push, sizeof push, vk::groups_for(kCount, PBVR_WORKGROUP_SIZE));
              }).ok());
  std::vector<std::uint32_t> words(kCount);
  ASSERT_TRUE(vk::download(device(), *buffer, std::as_writable_bytes(std::span(words))).ok());
  for (std::uint32_t i = 0; i < kCount; ++i) ASSERT_EQ(words[i], 0xC0FFEEu) << "word " << i;
}

TEST_F(VulkanLayer, UploadDownloadRoundTrip) {
  std::vector<std::uint32_t> data(4096);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint32_t>(i * 2654435761u);
  auto buffer = vk::create_buffer(device(), data.size() * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::device);
  ASSERT_TRUE(buffer.ok());
  ASSERT_TRUE(vk::upload(device(), *buffer, vk::as_bytes(data)).ok());
  std::vector<std::uint32_t> back(data.size());
  ASSERT_TRUE(vk::download(device(), *buffer, std::as_writable_bytes(std::span(back))).ok());
  EXPECT_EQ(back, data);
}

TEST_F(VulkanLayer, OversizedStorageBufferIsAnError) {
  auto huge = vk::create_buffer(device(), VkDeviceSize{device().caps.max_storage_buffer_range} + 4,
                                VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::device);
  ASSERT_FALSE(huge.ok());
  EXPECT_NE(huge.status().message.find("maxStorageBufferRange"), std::string::npos);
}

// A mesh array has no binding ceiling: one larger than maxStorageBufferRange is created (and
// read through its device address, vk/array.h); with the segment size lowered, an array is split
// into whole segments and what goes in comes back.
TEST_F(VulkanLayer, ArraysPassTheBindingLimitAndSplitIntoSegments) {
  const std::uint64_t beyond = std::uint64_t{device().caps.max_storage_buffer_range} / 4 + 1;
  auto big = vk::create_array(device(), "test", beyond, 4);
  ASSERT_TRUE(big.ok()) << big.status().message;
  EXPECT_GT(big->bytes(), device().caps.max_storage_buffer_range);
  EXPECT_NE(big->segments.front().address, 0u);

  EXPECT_EQ(vk::segment_shift(31, 4), 29u);
  EXPECT_EQ(vk::segment_shift(31, 12), 27u);  // a 12-byte record at a 16-byte pitch
  EXPECT_EQ(vk::segment_shift(31, 32), 26u);
  const test::Lowered lowered(device().caps.segment_log2, 8u);
  std::vector<gpu::CornerRecord> data(1000);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = {static_cast<std::uint32_t>(i), 0.5f, static_cast<std::uint32_t>(3 * i)};
  auto split = vk::device_array(device(), "corners", std::span<const gpu::CornerRecord>(data));
  ASSERT_TRUE(split.ok()) << split.status().message;
  EXPECT_EQ(split->segment_elements(), 16u);  // 256 bytes at a pitch of 16
  EXPECT_EQ(split->segments.size(), 63u);     // ceil(1000 / 16)
  std::vector<gpu::CornerRecord> back(data.size());
  ASSERT_TRUE(vk::download(device(), *split, std::as_writable_bytes(std::span(back))).ok());
  for (std::size_t i = 0; i < data.size(); ++i) ASSERT_EQ(back[i].alias_cell_corner, 3 * i) << i;
}

// Sizes that pass 2^32 are computed in 64 bits: a 65536^2 image at L = 8 is 2^41 bytes of
// samples per repetition, never wrapped into a small buffer: it renders in bands of rows.
TEST_F(VulkanLayer, SampleSizesBeyond32BitsAreNotWrapped) {
  EXPECT_EQ(vk::sample_buffer_bytes(65536, 65536, 8), std::uint64_t{1} << 41);
  const auto layout = vk::pass_layout(device(), 65536, 65536, 8, 1);
  ASSERT_TRUE(layout.ok()) << layout.status().message;
  EXPECT_EQ(layout->reps, 1u);
  EXPECT_EQ(vk::sample_buffer_bytes(65536, layout->band_rows, 8), device().caps.pass_sample_bytes);
}

// The per-pass budget of samples: K repetitions of a small image, one repetition in bands of
// rows of a large one (each band as many rows as fit), and a clear refusal only when not even one
// row fits.
TEST_F(VulkanLayer, LargeImagesRunInBandsOfRows) {
  const std::uint64_t budget = device().caps.pass_sample_bytes;
  const auto small = vk::pass_layout(device(), 512, 512, 1, 16);
  ASSERT_TRUE(small.ok());
  EXPECT_EQ(small->band_rows, 512u);
  EXPECT_EQ(small->reps, std::min<std::uint64_t>(16, budget / vk::sample_buffer_bytes(512, 512, 1)));
  const auto large = vk::pass_layout(device(), 3840, 2160, 2, 16);  // 4K UHD at L = 2: 253 MiB per repetition
  ASSERT_TRUE(large.ok()) << large.status().message;
  EXPECT_EQ(large->reps, 1u);
  EXPECT_LE(vk::sample_buffer_bytes(3840, large->band_rows, 2), budget);
  EXPECT_GT(vk::sample_buffer_bytes(3840, large->band_rows + 1, 2), budget);
  const std::uint32_t too_wide = static_cast<std::uint32_t>(budget / (8 * 64)) + 1;  // one row at L = 8 exceeds the budget
  const auto refused = vk::pass_layout(device(), too_wide, 4, 8, 1);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message.find(core::cat("one row of ", too_wide, " pixels at subpixel level 8")), std::string::npos)
      << refused.status().message;
  EXPECT_NE(refused.status().message.find("lower --size or --subpixel"), std::string::npos);
}

// largePoints is switched on exactly where the device offers it.
TEST_F(VulkanLayer, LargePointsFollowTheDevice) {
  VkPhysicalDeviceFeatures offered{};
  vkGetPhysicalDeviceFeatures(device().physical, &offered);
  EXPECT_EQ(device().caps.large_points, offered.largePoints == VK_TRUE);
}

// The messenger really reports: a dispatch recorded with no pipeline bound is a validation
// error (recorded only, never submitted).
TEST(VulkanValidation, MessagesAreCaught) {
  auto created = vk::create_device({.selector = {}, .validation = true});
  if (!created.ok()) GTEST_SKIP() << created.status().message;
  vk::Device& dev = **created;
  VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = dev.command_pool;
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  ASSERT_EQ(vkAllocateCommandBuffers(dev.device, &alloc, &cmd), VK_SUCCESS);
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  vkBeginCommandBuffer(cmd, &begin);
  vkCmdDispatch(cmd, 1, 1, 1);
  vkEndCommandBuffer(cmd);
  vkFreeCommandBuffers(dev.device, dev.command_pool, 1, &cmd);
  EXPECT_GT(dev.validation_messages(), 0);
}

}  // namespace
}  // namespace pbvr
