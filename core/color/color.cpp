#include "core/color/color.h"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

namespace pbvr::core {

namespace {

// CIE 1976 companding with VTK's constants: the cube root above the knee, the linear segment
// 7.787 t + 16/116 below it.
constexpr double kLabKnee = 0.008856;
constexpr double kLabSlope = 7.787;
constexpr double kLabOffset = 16.0 / 116.0;

// D65 white, 2-degree observer, as VTK rounds it.
constexpr glm::dvec3 kWhiteD65{0.9505, 1.0, 1.089};

double lab_f(double t) { return t > kLabKnee ? std::cbrt(t) : kLabSlope * t + kLabOffset; }
double lab_f_inverse(double f) {
  const double cube = f * f * f;
  return cube > kLabKnee ? cube : (f - kLabOffset) / kLabSlope;
}

}  // namespace

Result<ColorConvention> parse_color_convention(std::string_view name) {
  if (name == "preset") return ColorConvention::preset;
  if (name == "linear") return ColorConvention::linear;
  return error(Code::invalid_argument, cat("colour space '", name, "' is neither preset nor linear"));
}

const char* color_convention_name(ColorConvention c) { return c == ColorConvention::linear ? "linear" : "preset"; }

double srgb_to_linear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

double linear_to_srgb(double c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055; }

glm::dvec3 srgb_to_linear(const glm::dvec3& srgb) {
  return {srgb_to_linear(srgb.r), srgb_to_linear(srgb.g), srgb_to_linear(srgb.b)};
}

glm::dvec3 rgb_to_hsv(const glm::dvec3& rgb) {
  const double hi = std::max({rgb.r, rgb.g, rgb.b});
  const double lo = std::min({rgb.r, rgb.g, rgb.b});
  const double saturation = hi > 0.0 ? (hi - lo) / hi : 0.0;
  if (!(saturation > 0.0)) return {0.0, saturation, hi};
  // Hue in sixths of a turn from the largest channel's primary, towards the next one.
  const double spread = 6.0 * (hi - lo);
  double hue = 0.0;
  if (rgb.r == hi) {
    hue = (rgb.g - rgb.b) / spread;
  } else if (rgb.g == hi) {
    hue = 1.0 / 3.0 + (rgb.b - rgb.r) / spread;
  } else {
    hue = 2.0 / 3.0 + (rgb.r - rgb.g) / spread;
  }
  if (hue < 0.0) hue += 1.0;
  return {hue, saturation, hi};
}

glm::dvec3 hsv_to_rgb(const glm::dvec3& hsv) {
  // The fully saturated colour of the hue: each channel is a trapezoid over the six sextants
  // (red is 1 from 300 to 60 degrees, ramps to 0 by 120 and back up from 240, and so on).
  const double h6 = 6.0 * hsv.x;
  const glm::dvec3 pure = glm::clamp(
      glm::dvec3(std::abs(h6 - 3.0) - 1.0, 2.0 - std::abs(h6 - 2.0), 2.0 - std::abs(h6 - 4.0)), 0.0, 1.0);
  return (hsv.y * pure + (1.0 - hsv.y)) * hsv.z;
}

glm::dvec3 srgb_to_lab(const glm::dvec3& srgb) {
  const glm::dvec3 lin = srgb_to_linear(srgb);
  const glm::dvec3 xyz{0.4124 * lin.r + 0.3576 * lin.g + 0.1805 * lin.b,
                       0.2126 * lin.r + 0.7152 * lin.g + 0.0722 * lin.b,
                       0.0193 * lin.r + 0.1192 * lin.g + 0.9505 * lin.b};
  const glm::dvec3 f{lab_f(xyz.x / kWhiteD65.x), lab_f(xyz.y / kWhiteD65.y), lab_f(xyz.z / kWhiteD65.z)};
  return {116.0 * f.y - 16.0, 500.0 * (f.x - f.y), 200.0 * (f.y - f.z)};
}

glm::dvec3 lab_to_srgb(const glm::dvec3& lab) {
  const double fy = (lab.x + 16.0) / 116.0;
  const glm::dvec3 xyz = kWhiteD65 * glm::dvec3(lab_f_inverse(lab.y / 500.0 + fy), lab_f_inverse(fy),
                                                lab_f_inverse(fy - lab.z / 200.0));
  const glm::dvec3 lin{3.2406 * xyz.x - 1.5372 * xyz.y - 0.4986 * xyz.z,
                       -0.9689 * xyz.x + 1.8758 * xyz.y + 0.0415 * xyz.z,
                       0.0557 * xyz.x - 0.2040 * xyz.y + 1.0570 * xyz.z};
  glm::dvec3 srgb{linear_to_srgb(lin.r), linear_to_srgb(lin.g), linear_to_srgb(lin.b)};
  const double brightest = std::max({srgb.r, srgb.g, srgb.b});
  if (brightest > 1.0) srgb /= brightest;
  return glm::max(srgb, 0.0);
}

glm::dvec3 lab_to_msh(const glm::dvec3& lab) {
  const double magnitude = glm::length(lab);
  const double saturation = magnitude > 0.001 ? std::acos(lab.x / magnitude) : 0.0;
  const double hue = saturation > 0.001 ? std::atan2(lab.z, lab.y) : 0.0;
  return {magnitude, saturation, hue};
}

glm::dvec3 msh_to_lab(const glm::dvec3& msh) {
  const double chroma = msh.x * std::sin(msh.y);
  return {msh.x * std::cos(msh.y), chroma * std::cos(msh.z), chroma * std::sin(msh.z)};
}

}  // namespace pbvr::core
