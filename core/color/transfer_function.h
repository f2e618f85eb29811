// Transfer functions: ParaView colour-map presets with opacity (docs/method.md §1), evaluated exactly
// for the reference integrator and tabulated for the device.
//
// Colours in presets are the sRGB values ParaView shows (VTK's own Lab/Diverging conversions
// treat them as sRGB too). They are interpolated in the preset's colour space exactly as VTK's
// vtkColorTransferFunction does; then, as `convention` says (core/color/color.h), composited as
// given, as VTK and ParaView do (the default), or linearised (IEC 61966-2-1) for compositing in
// linear light. Either way an opaque region shows the preset's colour.
//
// Opacity alpha is the opacity of a ray segment of length dt (docs/method.md §1); its points carry
// VTK's midpoint and sharpness, evaluated as vtkPiecewiseFunction does. Both agree with VTK 9.1
// to ~1e-14 (compared with python3-vtk9 on random presets in every colour space when written;
// the tests hold VTK's numbers for chosen cases).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "core/color/color.h"  // srgb_to_linear / linear_to_srgb
#include "core/status.h"

namespace pbvr::core {

enum class ColorSpace { rgb, hsv, lab, diverging };

struct ColorPoint {
  double s = 0.0;
  glm::dvec3 srgb{0.0};  // as in the preset, each channel in [0, 1]
};

struct OpacityPoint {
  double s = 0.0;
  double alpha = 0.0;
  double midpoint = 0.5;   // VTK: where between this point and the next the value is halfway
  double sharpness = 0.0;  // VTK: 0 linear ... 1 step
};

struct TransferFunction {
  std::string name;
  ColorSpace color_space = ColorSpace::rgb;
  // Each sorted by s, at least one. Equal s make a jump, as in VTK with AllowDuplicateScalars
  // (ParaView's setting): at that s the first of them holds, just above it the last.
  std::vector<ColorPoint> colors;
  std::vector<OpacityPoint> opacity;
  ColorConvention convention = ColorConvention::preset;

  // The colour at scalar s (the preset's value, or linearised: `convention`); values outside the points clamp to the end points, NaN takes the
  // first point's (the renderer counts NaN scalars itself, docs/method.md §5). An empty list gives 0.
  glm::dvec3 color(double s) const;
  // Opacity per segment of length dt at scalar s, in [0, 1] (callers clamp to kAlphaMax); the
  // same rules.
  double alpha(double s) const;
  // Lowest and highest control point of either list.
  std::array<double, 2> range() const;
  // Each list's first..last control points mapped linearly onto [lo, hi] (ParaView's "rescale
  // to custom range"); lo < hi. A list whose points all share one s goes to lo.
  TransferFunction rescaled(double lo, double hi) const;
  // Every control point position, sorted and unique: where the function may have kinks.
  std::vector<double> breakpoints() const;
};

// Parses ParaView preset JSON: a list of objects (or one object) with "Name", "ColorSpace"
// ("RGB", "HSV", "Lab" or "CIELAB", "Diverging"; any case), "RGBPoints" [s, r, g, b, ...] and
// "Points" [s, alpha, midpoint, sharpness, ...], s non-decreasing and the rest in [0, 1]. Other
// keys are ignored, except "IndexedColors" and "Annotations" (categorical maps), which are
// refused, as is any other colour space ("Step", "Lab/CIEDE2000"). `preset` selects one by name,
// case-insensitively (empty: the first); only the selected preset is checked. A preset without
// "Points" gets a linear opacity ramp from 0 to 1 over its colour range, one without
// "ColorSpace" RGB, and each says so in `notes`. Errors are invalid_argument naming `source`, the
// preset and the problem, e.g. "maps.json: preset 'Jet': RGBPoints has 10 values, not a multiple
// of 4"; points are counted from 0.
Result<TransferFunction> parse_transfer_function(std::string_view json_text, std::string_view source,
                                                 std::string_view preset = {}, std::vector<std::string>* notes = nullptr);

// `tf` as ParaView preset JSON (a list of one preset, as ParaView exports), which
// parse_transfer_function reads back to the same points, names and colour space; the
// convention is not a preset's (the reader sets it).
std::string preset_json(const TransferFunction& tf);

// The largest TF file pbvr reads (ParaView preset collections are a few MB): a file named by
// mistake, or a symlink to a device, is refused instead of read whole.
inline constexpr std::uintmax_t kMaxTransferFunctionFileBytes = std::uintmax_t{64} << 20;

// "FILE.json", "FILE.json#Preset Name", or the name of a built-in preset; an existing file wins.
// Neither: invalid_argument saying the file does not exist and listing the built-ins.
Result<TransferFunction> load_transfer_function(const std::string& spec, std::vector<std::string>* notes = nullptr);

// Built-in presets, so nothing needs a file: "viridis" and "inferno" (matplotlib's perceptually
// uniform maps), "cool to warm" (Moreland's diverging map, ParaView's default) and "grayscale",
// each with colours and a ramp opacity 0 -> 1 over [0, 1] (use rescaled() or --range to fit the
// data). Names match case-insensitively.
const std::vector<std::string>& builtin_preset_names();
Result<TransferFunction> builtin_preset(std::string_view name);

// The device form: `size` entries of linear RGB + alpha (not clamped to kAlphaMax; the formulas
// do that, shaders/shared/method_body.h) at s_k = lo + k (hi - lo) / (size - 1), [lo, hi] =
// range(), linearly interpolated; lookups outside [lo, hi] clamp, NaN takes the first entry (the
// passes' lookup in float, shaders/shared/table_body.h, follows the same rules).
struct TransferTable {
  static constexpr int kDefaultSize = 1024;

  double lo = 0.0, hi = 1.0;
  std::vector<glm::vec4> entries;
  // An upper bound over all s of |lookup(s) - exact(s)| for each of r, g, b and alpha, the float
  // rounding of the entries and of the lookup included (see tabulate()).
  double max_error = 0.0;

  glm::vec4 lookup(double s) const;
};

// Builds the table (size < 2 is taken as 2; a function whose points all share one s gives a
// constant table) and its max_error: the error is evaluated exactly at every table node, control
// point and segment midpoint and just beyond the range; between two of these the table is linear
// and the function smooth, and the error is sampled densely with a margin for the curvature
// between samples (transfer_function.cpp, piece_bound). 3-20 ms for 1024 entries (the most in
// Lab and Diverging space).
TransferTable tabulate(const TransferFunction& tf, int size = TransferTable::kDefaultSize);

}  // namespace pbvr::core
