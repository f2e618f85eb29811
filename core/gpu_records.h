// The GPU records of shaders/shared/records.h in C++, layout pinned (std430, 4-byte scalars).
#pragma once

#include <cstdint>

namespace pbvr::gpu {

using uint = std::uint32_t;
#include "shaders/shared/records.h"

static_assert(sizeof(NodeRecord) == 32);
static_assert(sizeof(CornerRecord) == 12);
static_assert(sizeof(CellRecord) == 8);
static_assert(sizeof(RenderParams) == 40 * 4);
static_assert(sizeof(CellParticleRecord) == 24);
static_assert(sizeof(CellCount) == 16);
static_assert(sizeof(PassConstants) == 20);
static_assert(sizeof(RenderCounters) == 20);
static_assert(sizeof(LargeParticle) == 32);

}  // namespace pbvr::gpu
