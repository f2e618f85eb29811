// The GPU records of shaders/shared/records.h in C++, layouts pinned.
#pragma once

#include <cstddef>
#include <cstdint>

#include <glm/vec3.hpp>

namespace pbvr::gpu {

using uint = std::uint32_t;
using vec3 = glm::vec3;
#include "shaders/shared/records.h"

static_assert(sizeof(NodeRecord) == 32);
static_assert(sizeof(CornerRecord) == 12);
static_assert(sizeof(CellRecord) == 8);
static_assert(sizeof(RenderParams) == 44 * 4);
// std430 (as GLSL lays RenderParams out): a vec3 at a multiple of 16 bytes.
static_assert(sizeof(vec3) == 12 && offsetof(RenderParams, forward) == 16 && offsetof(RenderParams, right) == 32 &&
              offsetof(RenderParams, up) == 48 && offsetof(RenderParams, shading) == 116 &&
              offsetof(RenderParams, background) == 128);
static_assert(sizeof(CellParticleRecord) == 24);
static_assert(sizeof(CellCount) == 16);
static_assert(offsetof(PassConstants, arrays) == 24 && sizeof(PassConstants) == 24 + 8 * PBVR_ARRAY_SLOTS);
static_assert(offsetof(RenderCounters, large) == 40 && sizeof(RenderCounters) == 48);  // std430: 8-byte aligned
static_assert(sizeof(LargeParticle) == 32);

}  // namespace pbvr::gpu
