// The count pass's sigma table (core::sigma_table; its layout in shared/method_body.h), bound at
// PBVR_SIGMA_BINDING and read both as vec4 slots and as int64 pairs (one buffer, two views).
#ifndef PBVR_SIGMA_TABLE_GLSL
#define PBVR_SIGMA_TABLE_GLSL
layout(std430, binding = PBVR_SIGMA_BINDING) readonly buffer SigmaTable { vec4 sigma_slots[]; };
layout(std430, binding = PBVR_SIGMA_BINDING) readonly buffer SigmaTableWide { i64vec2 sigma_wide_slots[]; };
vec4 sigma_slot(uint i) { return sigma_slots[i]; }
i64vec2 sigma_wide(uint i) { return sigma_wide_slots[i]; }
#endif
