#include <gtest/gtest.h>
#include "core/geometry.h"
TEST(Geometry, UnitTet) {
  const glm::dvec3 p[] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  EXPECT_DOUBLE_EQ(pbvr::core::signed_volume(pbvr::core::CellType::tetra, p), 1.0 / 6.0);
}
