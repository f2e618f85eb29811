// The C++ home of the shared shader sources (shaders/shared/*_body.h): the same text compiled in
// float (pbvr::method::f32, bit-compatible with the device) and double (pbvr::method::f64, for
// the reference integrator and geometry).
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include <glm/vec3.hpp>

namespace pbvr::method {

#define PBVR_SHARED inline
#define PBVR_CONST inline constexpr
using uint = std::uint32_t;
// GLSL's findMSB: the index of the highest set bit, -1 for 0.
inline int findMSB(uint x) { return std::bit_width(x) - 1; }

namespace f32 {
using pbvr_real = float;
using pbvr_vec3 = glm::vec<3, float>;
using std::clamp;
using std::log;
using std::pow;
using std::sqrt;
#include "shaders/shared/method_body.h"
#include "shaders/shared/random_body.h"
#include "shaders/shared/sampling_body.h"
}  // namespace f32

namespace f64 {
using pbvr_real = double;
using pbvr_vec3 = glm::vec<3, double>;
using std::clamp;
using std::log;
using std::pow;
using std::sqrt;
#include "shaders/shared/method_body.h"
#include "shaders/shared/random_body.h"
#include "shaders/shared/sampling_body.h"
}  // namespace f64

#undef PBVR_SHARED
#undef PBVR_CONST

}  // namespace pbvr::method
