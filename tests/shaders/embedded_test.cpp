#include <gtest/gtest.h>

#include "pbvr_shaders/embedded.h"

namespace {

// SPIR-V module header (SPIR-V spec 2.3): magic, version, generator, bound, schema 0.
TEST(EmbeddedShaders, FillIsValidSpirv) {
  const auto words = pbvr::shaders::fill;
  ASSERT_GT(words.size(), 5u);
  EXPECT_EQ(words[0], 0x07230203u);
  const std::uint32_t version = words[1];
  EXPECT_GE(version, 0x00010000u);  // SPIR-V 1.x
  EXPECT_LE(version, 0x00010600u);
  EXPECT_GT(words[3], 0u);  // id bound
  EXPECT_EQ(words[4], 0u);
}

}  // namespace
