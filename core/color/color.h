// Colour conversions. The sRGB transfer curve is IEC 61966-2-1's. The HSV, CIELAB and Msh
// conversions reproduce VTK's (vtkMath::RGBToHSV/HSVToRGB/RGBToLab/LabToRGB in
// Common/Core/vtkMath.cxx, the Msh helpers of Rendering/Core/vtkColorTransferFunction.cxx,
// VTK 9.1) including their rounded constants, so ParaView presets interpolate here as they do in
// ParaView; they are not the most exact colorimetry.
#pragma once

#include <string_view>

#include <glm/vec3.hpp>

#include "core/status.h"

namespace pbvr::core {

// What a TF's colours, and so an image's values, stand for (docs/method.md §1, "Colours"):
// - preset (the default): the preset's colours are composited as they are given, as VTK, ParaView
//   and KVS do; an image holds display values, and PNG writes them as they are (8-bit).
// - linear: the colours are decoded from sRGB (IEC 61966-2-1) and composited in linear light; an
//   image holds linear RGB, and PNG encodes it back to sRGB.
// EXR holds the values either way.
enum class ColorConvention { preset, linear };
// "preset" or "linear"; anything else is invalid_argument naming it.
Result<ColorConvention> parse_color_convention(std::string_view name);
const char* color_convention_name(ColorConvention c);

// sRGB transfer curve (IEC 61966-2-1), per channel: encoded sRGB value <-> linear intensity.
double srgb_to_linear(double c);
double linear_to_srgb(double c);
glm::dvec3 srgb_to_linear(const glm::dvec3& srgb);

// Hue, saturation, value, each in [0, 1] (hue 1 = 360 degrees); grey has hue 0.
glm::dvec3 rgb_to_hsv(const glm::dvec3& rgb);
glm::dvec3 hsv_to_rgb(const glm::dvec3& hsv);

// CIELAB (L in [0, 100]) of an sRGB colour: IEC 61966-2-1 decoding, the sRGB-to-XYZ matrix
// rounded to 4 digits, white point D65 (0.9505, 1, 1.089) and 7.787 x + 16/116 below the
// 0.008856 knee, all as VTK has them.
glm::dvec3 srgb_to_lab(const glm::dvec3& srgb);
// The inverse (VTK's own rounded inverse matrix, so not an exact round trip), then VTK's gamut
// clip: a colour brighter than 1 in some channel is scaled down by its largest channel, and
// negative channels become 0. The result is sRGB in [0, 1].
glm::dvec3 lab_to_srgb(const glm::dvec3& lab);

// Moreland's polar CIELAB ("Diverging Color Maps for Scientific Visualization", 2009): M is the
// magnitude of (L, a, b), s the angle from the L axis, h the hue angle; VTK sets s = 0 below
// M = 0.001 and h = 0 below s = 0.001.
glm::dvec3 lab_to_msh(const glm::dvec3& lab);
glm::dvec3 msh_to_lab(const glm::dvec3& msh);

}  // namespace pbvr::core
