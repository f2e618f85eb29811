#include "core/color/transfer_function.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <new>
#include <numbers>
#include <optional>
#include <span>

#include <glm/common.hpp>
#include <nlohmann/json.hpp>

#include "core/io/parse.h"

namespace pbvr::core {

namespace {

using nlohmann::json;

constexpr double kPi = std::numbers::pi;

// Evaluation, as VTK 9.1's vtkPiecewiseFunction::GetTable and vtkColorTransferFunction::GetTable
// (clamping on, ParaView's AllowDuplicateScalars on).

// The first point with s >= x: 0 at or before the first point, size() after the last, otherwise x
// lies in (points[i - 1].s, points[i].s]. This is where VTK's walk stops, so at a run of equal s
// (a jump) the run's first value holds at that s and its last just above.
template <class Point>
std::size_t segment_end(const std::vector<Point>& points, double x) {
  const auto it =
      std::lower_bound(points.begin(), points.end(), x, [](const Point& p, double value) { return p.s < value; });
  return static_cast<std::size_t>(it - points.begin());
}

// The position of x in (p1.s, p2.s], remapped linearly on each side so that p1's midpoint goes
// to 0.5. VTK keeps the midpoint 1e-5 away from the ends so neither side divides by 0.
double remapped(double x, const OpacityPoint& p1, const OpacityPoint& p2) {
  const double m = std::clamp(p1.midpoint, 1e-5, 1.0 - 1e-5);
  const double s = (x - p1.s) / (p2.s - p1.s);
  return s < m ? 0.5 * s / m : 0.5 + 0.5 * (s - m) / (1.0 - m);
}

// The segment's curve is set by its left point's sharpness: above 0.99 a step at the midpoint,
// below 0.01 linear, otherwise a Hermite curve (both tangents (1 - sharpness)(y2 - y1)) of the
// position sharpened by the power 1 + 10 sharpness on each half, clamped to [y1, y2].
double opacity_between(const OpacityPoint& p1, const OpacityPoint& p2, double x) {
  double s = remapped(x, p1, p2);
  const double sharpness = p1.sharpness;
  if (sharpness > 0.99) return s < 0.5 ? p1.alpha : p2.alpha;
  if (sharpness < 0.01) return (1.0 - s) * p1.alpha + s * p2.alpha;
  const double power = 1.0 + 10.0 * sharpness;
  if (s < 0.5) {
    s = 0.5 * std::pow(2.0 * s, power);
  } else if (s > 0.5) {
    s = 1.0 - 0.5 * std::pow(2.0 * (1.0 - s), power);
  }
  const double s2 = s * s, s3 = s2 * s;
  const double tangent = (1.0 - sharpness) * (p2.alpha - p1.alpha);
  const double y = (2.0 * s3 - 3.0 * s2 + 1.0) * p1.alpha + (3.0 * s2 - 2.0 * s3) * p2.alpha +
                   (2.0 * s3 - 3.0 * s2 + s) * tangent;
  return std::clamp(y, std::min(p1.alpha, p2.alpha), std::max(p1.alpha, p2.alpha));
}

// Smallest angle between two hues, in [0, pi].
double hue_distance(double h1, double h2) {
  const double d = std::fmod(std::abs(h1 - h2), 2.0 * kPi);
  return d > kPi ? 2.0 * kPi - d : d;
}

// Moreland 2009: an unsaturated colour has no hue of its own; going to it from a saturated one,
// spin the hue so that the perceived change stays close to constant, away from 0 except in the
// purples. Unneeded when the saturated end is already as bright.
double adjusted_hue(const glm::dvec3& saturated_msh, double unsaturated_m) {
  const double m = saturated_msh.x, s = saturated_msh.y, h = saturated_msh.z;
  if (m >= unsaturated_m - 0.1) return h;
  const double spin = s * std::sqrt(unsaturated_m * unsaturated_m - m * m) / (m * std::sin(s));
  return h > -0.3 * kPi ? h + spin : h - spin;
}

// Moreland's diverging interpolation in Msh. Two saturated ends of distinct hue (VTK's test:
// more than 0.33 pi apart) get an unsaturated white of M = max(M1, M2, 88) inserted at s = 0.5.
glm::dvec3 diverging_mix(const glm::dvec3& srgb1, const glm::dvec3& srgb2, double s) {
  glm::dvec3 msh1 = lab_to_msh(srgb_to_lab(srgb1));
  glm::dvec3 msh2 = lab_to_msh(srgb_to_lab(srgb2));
  if (msh1.y > 0.05 && msh2.y > 0.05 && hue_distance(msh1.z, msh2.z) > 0.33 * kPi) {
    const glm::dvec3 white{std::max({msh1.x, msh2.x, 88.0}), 0.0, 0.0};
    if (s < 0.5) {
      msh2 = white;
      s = 2.0 * s;
    } else {
      msh1 = white;
      s = 2.0 * s - 1.0;
    }
  }
  if (msh1.y < 0.05 && msh2.y > 0.05) {
    msh1.z = adjusted_hue(msh2, msh1.x);
  } else if (msh2.y < 0.05 && msh1.y > 0.05) {
    msh2.z = adjusted_hue(msh1, msh2.x);
  }
  return lab_to_srgb(msh_to_lab(glm::mix(msh1, msh2, s)));
}

// HSV with VTK's HSVWrap (its default): hues more than half a turn apart go round through 0.
glm::dvec3 hsv_mix(const glm::dvec3& srgb1, const glm::dvec3& srgb2, double s) {
  glm::dvec3 hsv1 = rgb_to_hsv(srgb1);
  glm::dvec3 hsv2 = rgb_to_hsv(srgb2);
  if (hsv1.x - hsv2.x > 0.5) {
    hsv1.x -= 1.0;
  } else if (hsv2.x - hsv1.x > 0.5) {
    hsv2.x -= 1.0;
  }
  glm::dvec3 hsv = glm::mix(hsv1, hsv2, s);
  if (hsv.x < 0.0) hsv.x += 1.0;
  return hsv_to_rgb(hsv);
}

// Preset colour points carry no midpoint or sharpness, so VTK's defaults (0.5, 0) hold: its
// linear branch, in the colour space, of the plain position s.
glm::dvec3 color_between(ColorSpace space, const ColorPoint& c1, const ColorPoint& c2, double x) {
  const double s = (x - c1.s) / (c2.s - c1.s);
  switch (space) {
    case ColorSpace::rgb: return glm::mix(c1.srgb, c2.srgb, s);
    case ColorSpace::hsv: return hsv_mix(c1.srgb, c2.srgb, s);
    case ColorSpace::lab: return lab_to_srgb(glm::mix(srgb_to_lab(c1.srgb), srgb_to_lab(c2.srgb), s));
    case ColorSpace::diverging: return diverging_mix(c1.srgb, c2.srgb, s);
  }
  return c1.srgb;
}

glm::dvec3 srgb_at(const TransferFunction& tf, double s) {
  const auto& points = tf.colors;
  if (points.empty()) return glm::dvec3(0.0);
  const std::size_t i = segment_end(points, s);
  if (i == 0) return points.front().srgb;
  if (i == points.size()) return points.back().srgb;
  return color_between(tf.color_space, points[i - 1], points[i], s);
}

std::vector<OpacityPoint> ramp(double lo, double hi) { return {{.s = lo, .alpha = 0.0}, {.s = hi, .alpha = 1.0}}; }

template <class Point>
void rescale(std::vector<Point>& points, double lo, double hi) {
  if (points.empty()) return;
  const double first = points.front().s, span = points.back().s - first;
  for (auto& p : points) {
    const double t = span > 0.0 ? (p.s - first) / span : 0.0;
    // t == 1 lands exactly on hi; below it, lo + t (hi - lo) is monotonic in t, and the min keeps
    // its rounding from passing hi.
    p.s = t >= 1.0 ? hi : std::min(lo + t * (hi - lo), hi);
  }
}

// The table and its error bound.

// The interpolant of the table in double precision; lookup() is this rounded to float.
glm::dvec4 interpolate(const TransferTable& table, double s) {
  const auto& entries = table.entries;
  if (entries.empty()) return glm::dvec4(0.0);
  if (entries.size() == 1 || !(table.hi > table.lo)) return glm::dvec4(entries.front());
  const double last = static_cast<double>(entries.size() - 1);
  const double t = (s - table.lo) / (table.hi - table.lo) * last;
  const double u = t > 0.0 ? std::min(t, last) : 0.0;  // clamps, and sends NaN to the first entry
  const double k = std::min(std::floor(u), last - 1.0);
  const auto i = static_cast<std::size_t>(k);
  return glm::mix(glm::dvec4(entries[i]), glm::dvec4(entries[i + 1]), u - k);
}

glm::dvec4 exact(const TransferFunction& tf, double s) { return glm::dvec4(tf.color(s), tf.alpha(s)); }

double largest(const glm::dvec4& v) { return std::max({v.x, v.y, v.z, v.w}); }

// Where a segment's remapped position reaches 0.5: the jump of a step, the kink of a linear
// segment. p1.s + m (p2.s - p1.s) can miss VTK's switch by many ulps where the scalars are near 0,
// so bisect for the first double past it, so that no piece of the error scan below straddles the
// jump. The position is monotonic in x; bisection on values ends within ~1100 halvings, the
// double exponent range.
double opacity_switch(const OpacityPoint& p1, const OpacityPoint& p2) {
  double below = p1.s, reached = p2.s;
  while (true) {
    const double mid = 0.5 * below + 0.5 * reached;
    if (!(mid > below && mid < reached)) return reached;
    (remapped(mid, p1, p2) >= 0.5 ? reached : below) = mid;
  }
}

// Every scalar where the table or the function may have a kink or a jump: the table nodes, the
// control points, and each segment's midpoint (the step or kink of an opacity segment, the white
// point of a diverging colour segment).
std::vector<double> events(const TransferFunction& tf, std::vector<double> nodes) {
  std::vector<double> out = std::move(nodes);
  const std::vector<double> points = tf.breakpoints();
  out.insert(out.end(), points.begin(), points.end());
  for (std::size_t i = 1; i < tf.opacity.size(); ++i) {
    if (tf.opacity[i - 1].s < tf.opacity[i].s) out.push_back(opacity_switch(tf.opacity[i - 1], tf.opacity[i]));
  }
  for (std::size_t i = 1; i < tf.colors.size(); ++i) {
    out.push_back(tf.colors[i - 1].s + 0.5 * (tf.colors[i].s - tf.colors[i - 1].s));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// Sub-intervals per piece of the scan.
constexpr int kPieceSamples = 8;

// Bound of |error| over the doubles strictly between two consecutive events a < b. There the
// table is linear and the function f smooth, or kinked where the colour space has edges inside a
// segment (HSV sextants, the Lab gamut clip). The error is sampled at the first and last double
// inside and evenly between; on a sub-interval of width h it stays within the larger end value
// plus the sub-interval's deviation from its chord, at most h^2/8 max|f''| (the table part is
// linear). The margin added for that is the larger |second difference| touching the
// sub-interval, each being h^2 f'' somewhere within one sample of it:
// - smooth f: 8x the chord bound for constant f'', so f'' may vary 8x across three samples;
// - a kink of slope change d inside: the deviation is at most d h/4, and one of the two second
//   differences is at least d h/2. A sub-interval is at most 1/8 of a segment, so it holds at
//   most one sextant edge (the hue moves at most 1/16 turn in it, an edge is 1/6 from the next);
// - the ends of a sharpened Hermite segment, c x^p with 1 < p < 2, where f'' is unbounded: the
//   deviation on [0, h] is c h^p (t - t^p), t = p^(-1/(p-1)), below 0.37 (p - 1) c h^p, and the
//   second difference there is c h^p (2^p - 2), above 1.38 (p - 1) c h^p.
// For smooth f the margin is about 1/8 of the interpolation error it accompanies (the table's
// spacing is 8 sub-intervals, and that error is (8h)^2/8 f''); a kink can double its own share.
template <class ErrorAt>
double piece_bound(const ErrorAt& error_at, double a, double b) {
  const double first = std::nextafter(a, b);
  if (!(first < b)) return 0.0;
  const double last = std::nextafter(b, a);
  std::array<glm::dvec4, kPieceSamples + 1> e;
  for (int j = 0; j <= kPieceSamples; ++j) {
    const double x = j == kPieceSamples ? last : first + (last - first) * j / kPieceSamples;
    e[j] = error_at(std::clamp(x, first, last));
  }
  std::array<glm::dvec4, kPieceSamples + 1> curvature{};
  for (int j = 1; j < kPieceSamples; ++j) curvature[j] = glm::abs(e[j - 1] - 2.0 * e[j] + e[j + 1]);
  double bound = 0.0;
  for (int j = 0; j < kPieceSamples; ++j) {
    const glm::dvec4 sub = glm::max(glm::abs(e[j]), glm::abs(e[j + 1])) + glm::max(curvature[j], curvature[j + 1]);
    bound = std::max(bound, largest(sub));
  }
  return bound;
}

// lookup() rounds the double interpolant to float, at most 2^-25 for values in [0, 1], and the
// double arithmetic of the interpolation and of the exact evaluation adds ~1e-15; 2^-24 covers
// both. The rounding of the entries themselves is in the scanned errors, which use them.
constexpr double kLookupRounding = 0x1p-24;

double error_bound(const TransferFunction& tf, const TransferTable& table, std::vector<double> nodes) {
  const auto error_at = [&](double x) { return interpolate(table, x) - exact(tf, x); };
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Beyond the range both the function and the table are constant.
  double bound = std::max(largest(glm::abs(error_at(std::nextafter(table.lo, -kInf)))),
                          largest(glm::abs(error_at(std::nextafter(table.hi, kInf)))));
  const std::vector<double> at = events(tf, std::move(nodes));
  for (std::size_t i = 0; i < at.size(); ++i) {
    bound = std::max(bound, largest(glm::abs(error_at(at[i]))));
    if (i + 1 < at.size()) bound = std::max(bound, piece_bound(error_at, at[i], at[i + 1]));
  }
  return bound + kLookupRounding;
}

// Parsing.

std::string lowercase(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool same_name(std::string_view a, std::string_view b) { return lowercase(a) == lowercase(b); }

std::string quoted_list(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& name : names) out += cat(out.empty() ? "" : ", ", "'", name, "'");
  return out;
}

std::optional<ColorSpace> color_space_named(std::string_view name) {
  const std::string key = lowercase(name);
  if (key == "rgb") return ColorSpace::rgb;
  if (key == "hsv") return ColorSpace::hsv;
  if (key == "lab" || key == "cielab") return ColorSpace::lab;
  if (key == "diverging") return ColorSpace::diverging;
  return std::nullopt;
}

std::string name_of(const json& preset) {
  const auto it = preset.find("Name");
  return it != preset.end() && it->is_string() ? it->get<std::string>() : std::string();
}

// nlohmann's messages start with "[json.exception.parse_error.101] "; the rest names the place.
std::string_view without_exception_id(std::string_view what) {
  const auto end = what.find("] ");
  return end == std::string_view::npos ? what : what.substr(end + 2);
}

// A flat list of groups of four: s, then three values in [0, 1] called `names` (VTK's AddPoint
// refuses a midpoint or sharpness outside it; colours and opacity have no meaning outside it).
template <class Fail>
Result<std::vector<std::array<double, 4>>> read_quads(const json& list, std::string_view key,
                                                      const std::array<std::string_view, 3>& names, const Fail& fail) {
  if (!list.is_array()) return fail(cat(key, " is not a list of numbers"));
  if (list.empty()) return fail(cat(key, " is empty"));
  if (list.size() % 4 != 0) return fail(cat(key, " has ", list.size(), " values, not a multiple of 4"));
  std::vector<std::array<double, 4>> quads(list.size() / 4);
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (!list[i].is_number()) return fail(cat(key, "[", i, "] is not a number: ", list[i].dump()));
    quads[i / 4][i % 4] = list[i].get<double>();
  }
  for (std::size_t p = 0; p < quads.size(); ++p) {
    if (p > 0 && quads[p][0] < quads[p - 1][0]) {
      return fail(cat(key, ": s decreases at point ", p, " (", quads[p][0], " after ", quads[p - 1][0], ")"));
    }
    for (std::size_t c = 0; c < 3; ++c) {
      const double v = quads[p][c + 1];
      if (!(v >= 0.0 && v <= 1.0)) return fail(cat(key, ": point ", p, ": ", names[c], " = ", v, " outside [0, 1]"));
    }
  }
  return quads;
}

Result<TransferFunction> from_preset(const json& preset, const std::string& source, std::vector<std::string>* notes) {
  TransferFunction tf;
  tf.name = name_of(preset);
  const std::string who = tf.name.empty() ? std::string() : cat("preset '", tf.name, "': ");
  const auto fail = [&](std::string_view text) {
    return error(Code::invalid_argument, DataLoc{.file = source}, cat(who, text));
  };
  const auto note = [&](std::string_view text) {
    if (notes) notes->push_back(cat(source, ": ", who, text));
  };
  for (const char* key : {"IndexedColors", "Annotations"}) {
    if (preset.contains(key)) return fail(cat("has ", key, ": categorical colour maps are not supported"));
  }

  const auto space = preset.find("ColorSpace");
  if (space == preset.end()) {
    note("no ColorSpace, interpolating in RGB (VTK's default)");
  } else {
    if (!space->is_string()) return fail(cat("ColorSpace is not a string: ", space->dump()));
    const auto parsed = color_space_named(space->get<std::string>());
    if (!parsed) {
      return fail(cat("unsupported ColorSpace '", space->get<std::string>(),
                      "' (supported: RGB, HSV, Lab, CIELAB, Diverging)"));
    }
    tf.color_space = *parsed;
  }

  const auto rgb = preset.find("RGBPoints");
  if (rgb == preset.end()) return fail("has no RGBPoints");
  constexpr std::array<std::string_view, 3> kColorNames{"r", "g", "b"};
  PBVR_ASSIGN_OR_RETURN(const auto colors, read_quads(*rgb, "RGBPoints", kColorNames, fail));
  for (const auto& q : colors) tf.colors.push_back({.s = q[0], .srgb = {q[1], q[2], q[3]}});

  const auto points = preset.find("Points");
  if (points == preset.end()) {
    tf.opacity = ramp(tf.colors.front().s, tf.colors.back().s);
    note(cat("no Points, opacity ramps linearly from 0 to 1 over [", tf.colors.front().s, ", ", tf.colors.back().s,
             "]"));
  } else {
    constexpr std::array<std::string_view, 3> kOpacityNames{"alpha", "midpoint", "sharpness"};
    PBVR_ASSIGN_OR_RETURN(const auto opacity, read_quads(*points, "Points", kOpacityNames, fail));
    for (const auto& q : opacity) tf.opacity.push_back({.s = q[0], .alpha = q[1], .midpoint = q[2], .sharpness = q[3]});
  }
  return tf;
}

// Built-in presets: RGBPoints (s, then sRGB r, g, b) and the colour space.
using RgbPoint = std::array<double, 4>;

// matplotlib's viridis and inferno (Nathaniel J. Smith, Stefan van der Walt; viridis with Eric
// Firing), released under CC0 (github.com/BIDS/colormap): entries round(255 k / 32), k = 0..32,
// of the 256 in _viridis_data and _inferno_data, matplotlib/_cm_listed.py of Debian's
// python3-matplotlib 3.6.3, at s = entry / 255. Interpolated in RGB, they stay within 1.7/255 of
// every one of the 256 entries.
constexpr std::array<RgbPoint, 33> kViridis{{
    {0 / 255.0, 0.267004, 0.004874, 0.329415},   {8 / 255.0, 0.277018, 0.050344, 0.375715},
    {16 / 255.0, 0.282327, 0.094955, 0.417331},  {24 / 255.0, 0.282884, 0.13592, 0.453427},
    {32 / 255.0, 0.278826, 0.17549, 0.483397},   {40 / 255.0, 0.270595, 0.214069, 0.507052},
    {48 / 255.0, 0.258965, 0.251537, 0.524736},  {56 / 255.0, 0.244972, 0.287675, 0.53726},
    {64 / 255.0, 0.229739, 0.322361, 0.545706},  {72 / 255.0, 0.214298, 0.355619, 0.551184},
    {80 / 255.0, 0.19943, 0.387607, 0.554642},   {88 / 255.0, 0.185556, 0.41857, 0.556753},
    {96 / 255.0, 0.172719, 0.448791, 0.557885},  {104 / 255.0, 0.160665, 0.47854, 0.558115},
    {112 / 255.0, 0.149039, 0.508051, 0.55725},  {120 / 255.0, 0.13777, 0.537492, 0.554906},
    {128 / 255.0, 0.127568, 0.566949, 0.550556}, {135 / 255.0, 0.121148, 0.592739, 0.544641},
    {143 / 255.0, 0.120081, 0.622161, 0.534946}, {151 / 255.0, 0.130067, 0.651384, 0.521608},
    {159 / 255.0, 0.153894, 0.680203, 0.504172}, {167 / 255.0, 0.19109, 0.708366, 0.482284},
    {175 / 255.0, 0.239374, 0.735588, 0.455688}, {183 / 255.0, 0.296479, 0.761561, 0.424223},
    {191 / 255.0, 0.360741, 0.785964, 0.387814}, {199 / 255.0, 0.430983, 0.808473, 0.346476},
    {207 / 255.0, 0.506271, 0.828786, 0.300362}, {215 / 255.0, 0.585678, 0.846661, 0.249897},
    {223 / 255.0, 0.668054, 0.861999, 0.196293}, {231 / 255.0, 0.751884, 0.874951, 0.143228},
    {239 / 255.0, 0.83527, 0.886029, 0.102646},  {247 / 255.0, 0.916242, 0.896091, 0.100717},
    {255 / 255.0, 0.993248, 0.906157, 0.143936},
}};

constexpr std::array<RgbPoint, 33> kInferno{{
    {0 / 255.0, 0.001462, 0.000466, 0.013866},   {8 / 255.0, 0.013995, 0.011225, 0.071862},
    {16 / 255.0, 0.042253, 0.028139, 0.141141},  {24 / 255.0, 0.081962, 0.043328, 0.215289},
    {32 / 255.0, 0.129285, 0.047293, 0.290788},  {40 / 255.0, 0.183429, 0.040329, 0.354971},
    {48 / 255.0, 0.238273, 0.036621, 0.396353},  {56 / 255.0, 0.290763, 0.045644, 0.418637},
    {64 / 255.0, 0.3415, 0.062325, 0.429425},    {72 / 255.0, 0.391453, 0.080927, 0.433109},
    {80 / 255.0, 0.441207, 0.099338, 0.431594},  {88 / 255.0, 0.491022, 0.117179, 0.425552},
    {96 / 255.0, 0.54092, 0.134729, 0.415123},   {104 / 255.0, 0.590734, 0.152563, 0.40029},
    {112 / 255.0, 0.640135, 0.171438, 0.381065}, {120 / 255.0, 0.688653, 0.192239, 0.357603},
    {128 / 255.0, 0.735683, 0.215906, 0.330245}, {135 / 255.0, 0.775059, 0.239667, 0.303526},
    {143 / 255.0, 0.817341, 0.270954, 0.27039},  {151 / 255.0, 0.855992, 0.307038, 0.235133},
    {159 / 255.0, 0.890341, 0.347957, 0.198286}, {167 / 255.0, 0.919879, 0.393389, 0.16007},
    {175 / 255.0, 0.944285, 0.442772, 0.120354}, {183 / 255.0, 0.963387, 0.495462, 0.079073},
    {191 / 255.0, 0.977092, 0.55085, 0.03905},   {199 / 255.0, 0.985315, 0.608422, 0.024202},
    {207 / 255.0, 0.987945, 0.667748, 0.058329}, {215 / 255.0, 0.984865, 0.728427, 0.120785},
    {223 / 255.0, 0.976108, 0.789974, 0.196018}, {231 / 255.0, 0.962517, 0.851476, 0.285546},
    {239 / 255.0, 0.948683, 0.910473, 0.395289}, {247 / 255.0, 0.95174, 0.960587, 0.524203},
    {255 / 255.0, 0.988362, 0.998364, 0.644924},
}};

// ParaView's "Cool to Warm" preset: Moreland's (59, 76, 192) / 255 to (180, 4, 38) / 255 through
// the grey 0.865, in Diverging space.
constexpr std::array<RgbPoint, 3> kCoolToWarm{{
    {0.0, 0.23137254902, 0.298039215686, 0.752941176471},
    {0.5, 0.865, 0.865, 0.865},
    {1.0, 0.705882352941, 0.0156862745098, 0.149019607843},
}};

// ParaView's "Grayscale".
constexpr std::array<RgbPoint, 2> kGrayscale{{{0.0, 0.0, 0.0, 0.0}, {1.0, 1.0, 1.0, 1.0}}};

struct Builtin {
  std::string_view name;
  ColorSpace color_space;
  std::span<const RgbPoint> points;
};

constexpr std::array<Builtin, 4> kBuiltins{{
    {"viridis", ColorSpace::rgb, kViridis},
    {"inferno", ColorSpace::rgb, kInferno},
    {"cool to warm", ColorSpace::diverging, kCoolToWarm},
    {"grayscale", ColorSpace::rgb, kGrayscale},
}};

}  // namespace

glm::dvec3 TransferFunction::color(double s) const {
  const glm::dvec3 c = srgb_at(*this, s);
  return convention == ColorConvention::linear ? srgb_to_linear(c) : c;
}

double TransferFunction::alpha(double s) const {
  if (opacity.empty()) return 0.0;
  const std::size_t i = segment_end(opacity, s);
  if (i == 0) return opacity.front().alpha;
  if (i == opacity.size()) return opacity.back().alpha;
  return opacity_between(opacity[i - 1], opacity[i], s);
}

std::array<double, 2> TransferFunction::range() const {
  if (colors.empty() && opacity.empty()) return {0.0, 0.0};
  if (colors.empty()) return {opacity.front().s, opacity.back().s};
  if (opacity.empty()) return {colors.front().s, colors.back().s};
  return {std::min(colors.front().s, opacity.front().s), std::max(colors.back().s, opacity.back().s)};
}

TransferFunction TransferFunction::rescaled(double lo, double hi) const {
  TransferFunction out = *this;
  rescale(out.colors, lo, hi);
  rescale(out.opacity, lo, hi);
  return out;
}

std::vector<double> TransferFunction::breakpoints() const {
  std::vector<double> out;
  out.reserve(colors.size() + opacity.size());
  for (const auto& p : colors) out.push_back(p.s);
  for (const auto& p : opacity) out.push_back(p.s);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::string preset_json(const TransferFunction& tf) {
  constexpr std::array<const char*, 4> kSpaceNames{"RGB", "HSV", "Lab", "Diverging"};  // ColorSpace order
  json rgb = json::array(), points = json::array();
  for (const ColorPoint& c : tf.colors) rgb.insert(rgb.end(), {c.s, c.srgb.r, c.srgb.g, c.srgb.b});
  for (const OpacityPoint& o : tf.opacity) points.insert(points.end(), {o.s, o.alpha, o.midpoint, o.sharpness});
  const json preset = {{"Name", tf.name}, {"ColorSpace", kSpaceNames[static_cast<std::size_t>(tf.color_space)]},
                       {"RGBPoints", std::move(rgb)}, {"Points", std::move(points)}};
  return json::array({preset}).dump(1) + "\n";
}

Result<TransferFunction> parse_transfer_function(std::string_view json_text, std::string_view source,
                                                 std::string_view preset, std::vector<std::string>* notes) {
  const std::string file(source);
  const DataLoc loc{.file = file};
  json root;
  try {
    root = json::parse(json_text);
  } catch (const json::exception& e) {
    return error(Code::invalid_argument, loc, cat("not valid JSON: ", without_exception_id(e.what())));
  } catch (const std::bad_alloc&) {
    return error(Code::out_of_memory, loc, "out of memory while parsing JSON");
  }
  std::vector<const json*> presets;
  if (root.is_array()) {
    for (const auto& p : root) presets.push_back(&p);
  } else if (root.is_object()) {
    presets.push_back(&root);
  } else {
    return error(Code::invalid_argument, loc,
                 cat("expected a preset object or a list of them, not ", root.type_name()));
  }
  if (presets.empty()) return error(Code::invalid_argument, loc, "holds no presets");

  std::size_t chosen = 0;
  if (!preset.empty()) {
    chosen = presets.size();
    std::vector<std::string> names;
    for (std::size_t i = 0; i < presets.size() && chosen == presets.size(); ++i) {
      names.push_back(name_of(*presets[i]));
      if (same_name(names.back(), preset)) chosen = i;
    }
    if (chosen == presets.size()) {
      return error(Code::invalid_argument, loc, cat("no preset named '", preset, "'; available: ", quoted_list(names)));
    }
  }
  if (!presets[chosen]->is_object()) {
    return error(Code::invalid_argument, loc,
                 cat("entry ", chosen, " is not a preset object but ", presets[chosen]->type_name()));
  }
  return from_preset(*presets[chosen], file, notes);
}

Result<TransferFunction> load_transfer_function(const std::string& spec, std::vector<std::string>* notes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::string path = spec, preset;
  if (!fs::exists(path, ec)) {
    const auto hash = spec.find('#');
    if (hash != std::string::npos && fs::exists(spec.substr(0, hash), ec)) {
      path = spec.substr(0, hash);
      preset = spec.substr(hash + 1);
    } else {
      auto builtin = builtin_preset(spec);
      if (builtin.ok()) return builtin;
      return error(Code::invalid_argument, DataLoc{.file = spec.substr(0, hash)},
                   cat("no such file, and '", spec, "' is not a built-in preset (", quoted_list(builtin_preset_names()),
                       ")"));
    }
  }
  PBVR_ASSIGN_OR_RETURN(const std::string text, io::read_file(path, kMaxTransferFunctionFileBytes));
  return parse_transfer_function(text, path, preset, notes);
}

const std::vector<std::string>& builtin_preset_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& b : kBuiltins) out.emplace_back(b.name);
    return out;
  }();
  return names;
}

Result<TransferFunction> builtin_preset(std::string_view name) {
  for (const auto& b : kBuiltins) {
    if (!same_name(b.name, name)) continue;
    TransferFunction tf;
    tf.name = std::string(b.name);
    tf.color_space = b.color_space;
    for (const auto& p : b.points) tf.colors.push_back({.s = p[0], .srgb = {p[1], p[2], p[3]}});
    tf.opacity = ramp(0.0, 1.0);
    return tf;
  }
  return error(Code::invalid_argument,
               cat("no built-in preset '", name, "' (built-ins: ", quoted_list(builtin_preset_names()), ")"));
}

glm::vec4 TransferTable::lookup(double s) const { return glm::vec4(interpolate(*this, s)); }

TransferTable tabulate(const TransferFunction& tf, int size) {
  TransferTable table;
  const auto [lo, hi] = tf.range();
  table.lo = lo;
  table.hi = hi;
  const int n = std::max(size, 2);
  std::vector<double> nodes(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) nodes[static_cast<std::size_t>(k)] = k == n - 1 ? hi : lo + k * (hi - lo) / (n - 1);
  table.entries.reserve(nodes.size());
  for (const double s : nodes) table.entries.emplace_back(glm::vec3(tf.color(s)), static_cast<float>(tf.alpha(s)));
  table.max_error = error_bound(tf, table, std::move(nodes));
  return table;
}

}  // namespace pbvr::core
