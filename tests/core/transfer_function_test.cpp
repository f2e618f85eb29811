// Transfer functions: preset parsing and its errors, opacity and colour evaluation against
// hand-computed values and against VTK 9.1 (numbers from Debian's python3-vtk9 9.1.0,
// vtkPiecewiseFunction / vtkColorTransferFunction with AllowDuplicateScalars on, as ParaView sets
// it), rescaling, the table and its error bound, colour conversions and the built-in presets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <glm/common.hpp>

#include "core/color/color.h"
#include "core/color/transfer_function.h"
#include "core/particles/splat_cpu.h"
#include "tests/core/test_util.h"

namespace pbvr::core {
namespace {

using glm::dvec3;

constexpr double kInf = std::numeric_limits<double>::infinity();

TransferFunction parsed(const std::string& json, std::string_view preset = {},
                        std::vector<std::string>* notes = nullptr) {
  auto tf = parse_transfer_function(json, "check.json", preset, notes);
  EXPECT_TRUE(tf.ok()) << tf.status().message;
  return tf.ok() ? *tf : TransferFunction{};
}

// The message of a parse that must fail with invalid_argument.
std::string parse_error(const std::string& json, std::string_view preset = {}) {
  auto tf = parse_transfer_function(json, "check.json", preset);
  EXPECT_FALSE(tf.ok()) << json;
  EXPECT_EQ(tf.status().code, Code::invalid_argument) << tf.status().message;
  return tf.status().message;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TransferFunction with_opacity(std::vector<OpacityPoint> opacity) {
  TransferFunction tf;
  tf.colors = {{.s = 0.0, .srgb = dvec3(1.0)}};
  tf.opacity = std::move(opacity);
  return tf;
}

TransferFunction with_colors(ColorSpace space, std::vector<ColorPoint> colors) {
  TransferFunction tf;
  tf.color_space = space;
  tf.colors = std::move(colors);
  tf.opacity = {{.s = 0.0, .alpha = 1.0}};
  return tf;
}

// The colour in the preset's terms (sRGB), to compare with VTK: decoded back from linear light
// when the TF linearises.
dvec3 srgb(const TransferFunction& tf, double s) {
  const dvec3 c = tf.color(s);
  if (tf.convention == ColorConvention::preset) return c;
  return {linear_to_srgb(c.r), linear_to_srgb(c.g), linear_to_srgb(c.b)};
}

void expect_near(const dvec3& actual, const dvec3& expected, double tolerance, const std::string& what) {
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(actual[c], expected[c], tolerance) << what << ", channel " << c;
}

// Parsing.

const std::string kTwoPresets = R"([
  {"Name": "Warm", "Creator": "test", "NanColor": [1, 1, 0], "ColorSpace": "Lab",
   "RGBPoints": [0, 1, 0, 0, 0.5, 1, 0.5, 0, 1, 1, 1, 1],
   "Points": [0, 0, 0.5, 0, 0.4, 0.3, 0.25, 0.5, 1, 1, 0.5, 0]},
  {"Name": "Cold", "ColorSpace": "Diverging", "RGBPoints": [-1, 0, 0, 1, 2, 0, 1, 1],
   "Points": [-1, 0.2, 0.5, 1, 2, 0.6, 0.5, 0]}
])";

TEST(TransferFunctionParse, ReadsParaViewPresets) {
  std::vector<std::string> notes;
  const auto warm = parsed(kTwoPresets, {}, &notes);
  EXPECT_TRUE(notes.empty());
  EXPECT_EQ(warm.name, "Warm");
  EXPECT_EQ(warm.color_space, ColorSpace::lab);
  ASSERT_EQ(warm.colors.size(), 3u);
  EXPECT_EQ(warm.colors[1].s, 0.5);
  EXPECT_EQ(warm.colors[1].srgb, dvec3(1.0, 0.5, 0.0));
  ASSERT_EQ(warm.opacity.size(), 3u);
  EXPECT_EQ(warm.opacity[1].s, 0.4);
  EXPECT_EQ(warm.opacity[1].alpha, 0.3);
  EXPECT_EQ(warm.opacity[1].midpoint, 0.25);
  EXPECT_EQ(warm.opacity[1].sharpness, 0.5);

  const auto cold = parsed(kTwoPresets, "cOLD");  // names match case-insensitively
  EXPECT_EQ(cold.name, "Cold");
  EXPECT_EQ(cold.color_space, ColorSpace::diverging);
  EXPECT_EQ(cold.range(), (std::array<double, 2>{-1.0, 2.0}));
  EXPECT_EQ(cold.opacity[0].sharpness, 1.0);
}

// What preset_json writes reads back to the same function, bit for bit, in every colour space.
TEST(TransferFunctionParse, WrittenPresetsReadBack) {
  TransferFunction tf;
  tf.name = "a \"quoted\" name";
  tf.colors = {{2.5e-7, dvec3(1.0)}, {0.1, dvec3(0.3, 1.0 / 3.0, 0.7)}, {0.1, dvec3(0.0, 1.0, 0.5)}};
  tf.opacity = {{-1.0 / 7.0, 0.25, 0.3, 0.9}, {0.1, 1.0 / 3.0, 0.5, 0.0}, {3.0, 0.0, 0.5, 1.0}};
  for (const ColorSpace space : {ColorSpace::rgb, ColorSpace::hsv, ColorSpace::lab, ColorSpace::diverging}) {
    tf.color_space = space;
    const auto back = parsed(preset_json(tf));
    EXPECT_EQ(back.name, tf.name);
    EXPECT_EQ(back.color_space, space);
    ASSERT_EQ(back.colors.size(), tf.colors.size());
    for (std::size_t i = 0; i < tf.colors.size(); ++i) {
      EXPECT_EQ(back.colors[i].s, tf.colors[i].s);
      EXPECT_EQ(back.colors[i].srgb, tf.colors[i].srgb);
    }
    ASSERT_EQ(back.opacity.size(), tf.opacity.size());
    for (std::size_t i = 0; i < tf.opacity.size(); ++i) {
      EXPECT_EQ(back.opacity[i].s, tf.opacity[i].s);
      EXPECT_EQ(back.opacity[i].alpha, tf.opacity[i].alpha);
      EXPECT_EQ(back.opacity[i].midpoint, tf.opacity[i].midpoint);
      EXPECT_EQ(back.opacity[i].sharpness, tf.opacity[i].sharpness);
    }
  }
}

TEST(TransferFunctionParse, ColorSpaceNames) {
  const std::vector<std::pair<std::string, ColorSpace>> cases = {
      {"RGB", ColorSpace::rgb}, {"HSV", ColorSpace::hsv},       {"Lab", ColorSpace::lab},
      {"CIELAB", ColorSpace::lab}, {"Diverging", ColorSpace::diverging}, {"diverging", ColorSpace::diverging}};
  for (const auto& [name, space] : cases) {
    EXPECT_EQ(parsed(R"({"ColorSpace": ")" + name + R"(", "RGBPoints": [0, 0, 0, 0]})").color_space, space) << name;
  }
}

TEST(TransferFunctionParse, MissingPointsGiveARampAndANote) {
  std::vector<std::string> notes;
  const auto tf = parsed(R"({"Name": "Bare", "ColorSpace": "RGB", "RGBPoints": [2, 0, 0, 0, 6, 1, 1, 1]})", {}, &notes);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_TRUE(contains(notes[0], "check.json: preset 'Bare': no Points")) << notes[0];
  ASSERT_EQ(tf.opacity.size(), 2u);
  EXPECT_EQ(tf.alpha(2.0), 0.0);
  EXPECT_EQ(tf.alpha(3.0), 0.25);
  EXPECT_EQ(tf.alpha(6.0), 1.0);

  notes.clear();
  const auto bare = parsed(R"({"RGBPoints": [0, 0, 0, 0], "Points": [0, 1, 0.5, 0]})", {}, &notes);
  EXPECT_EQ(bare.color_space, ColorSpace::rgb);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_TRUE(contains(notes[0], "no ColorSpace")) << notes[0];
}

TEST(TransferFunctionParse, Errors) {
  const std::string rgb = R"("RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1])";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"Name": "A", "ColorSpace": "Step", )" + rgb + "}", "check.json: preset 'A': unsupported ColorSpace 'Step'"},
      {R"({"ColorSpace": "Lab/CIEDE2000", )" + rgb + "}", "unsupported ColorSpace 'Lab/CIEDE2000'"},
      {R"({"ColorSpace": 2, )" + rgb + "}", "ColorSpace is not a string: 2"},
      {R"({"Name": "A", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1, 2, 0]})",
       "check.json: preset 'A': RGBPoints has 10 values, not a multiple of 4"},
      {R"({"RGBPoints": [0, 0, 0, 0, 0.7, 0, 0, 0, 0.5, 0, 0, 0]})",
       "RGBPoints: s decreases at point 2 (0.5 after 0.7)"},
      {R"({"RGBPoints": [0, 0, 0, 0, 1, 0, 1.5, 0]})", "RGBPoints: point 1: g = 1.5 outside [0, 1]"},
      {R"({"RGBPoints": [0, 0, "x", 0]})", R"(RGBPoints[2] is not a number: "x")"},
      {R"({"RGBPoints": 3})", "RGBPoints is not a list of numbers"},
      {R"({"RGBPoints": []})", "RGBPoints is empty"},
      {R"({"Name": "A"})", "check.json: preset 'A': has no RGBPoints"},
      {"{" + rgb + R"(, "Points": [0, 0, 0.5, 0, 0.7, 1, 0.5, 0, 0.5, 1, 0.5, 0]})",
       "Points: s decreases at point 2 (0.5 after 0.7)"},
      {"{" + rgb + R"(, "Points": [0, 0, 1.2, 0]})", "Points: point 0: midpoint = 1.2 outside [0, 1]"},
      {"{" + rgb + R"(, "Points": [0, 0, 0.5, -0.1]})", "Points: point 0: sharpness = -0.1 outside [0, 1]"},
      {"{" + rgb + R"(, "Points": [0, 2, 0.5, 0]})", "Points: point 0: alpha = 2 outside [0, 1]"},
      {"{" + rgb + R"(, "Points": [0, 1, 0.5]})", "Points has 3 values, not a multiple of 4"},
      {"{" + rgb + R"(, "IndexedColors": [1, 0, 0]})", "has IndexedColors: categorical colour maps are not supported"},
      {"{" + rgb + R"(, "Annotations": ["1", "one"]})", "has Annotations: categorical colour maps are not supported"},
      {R"({"RGBPoints": [0, 0, 0, 0)", "check.json: not valid JSON: parse error at line 1"},
      {"42", "check.json: expected a preset object or a list of them, not number"},
      {"[]", "check.json: holds no presets"},
      {"[7]", "check.json: entry 0 is not a preset object but number"},
  };
  for (const auto& [json, message] : cases) {
    const std::string actual = parse_error(json);
    EXPECT_TRUE(contains(actual, message)) << "expected '" << message << "' in '" << actual << "'";
  }
}

TEST(TransferFunctionParse, UnknownPresetListsTheAvailableOnes) {
  EXPECT_EQ(parse_error(kTwoPresets, "Lukewarm"), "check.json: no preset named 'Lukewarm'; available: 'Warm', 'Cold'");
}

// Opacity (vtkPiecewiseFunction), between x1 and x2 with the left point's midpoint m and
// sharpness: s = (x - x1) / (x2 - x1), remapped to s/(2m) below m and 0.5 + (s - m)/(2(1 - m))
// above.

TEST(TransferFunctionOpacity, LinearAndClamped) {
  const auto tf = with_opacity({{.s = 0.0, .alpha = 0.2}, {.s = 2.0, .alpha = 0.6}, {.s = 3.0, .alpha = 0.1}});
  EXPECT_NEAR(tf.alpha(0.5), 0.3, 1e-15);   // 0.2 + 0.25 * 0.4
  EXPECT_NEAR(tf.alpha(2.5), 0.35, 1e-15);  // 0.6 - 0.5 * 0.5
  EXPECT_EQ(tf.alpha(0.0), 0.2);
  EXPECT_EQ(tf.alpha(2.0), 0.6);
  EXPECT_EQ(tf.alpha(3.0), 0.1);
  EXPECT_EQ(tf.alpha(-1.0), 0.2);  // outside the points: the end values
  EXPECT_EQ(tf.alpha(4.0), 0.1);
  EXPECT_EQ(tf.alpha(-kInf), 0.2);
  EXPECT_EQ(tf.alpha(kInf), 0.1);
}

TEST(TransferFunctionOpacity, Midpoint) {
  // m = 0.25: s = 0.125 -> 0.25, s = 0.25 -> 0.5, s = 0.625 -> 0.5 + 0.375 / 1.5 = 0.75.
  const auto tf = with_opacity({{.s = 0.0, .alpha = 0.0, .midpoint = 0.25}, {.s = 1.0, .alpha = 1.0}});
  EXPECT_NEAR(tf.alpha(0.125), 0.25, 1e-15);
  EXPECT_NEAR(tf.alpha(0.25), 0.5, 1e-15);
  EXPECT_NEAR(tf.alpha(0.625), 0.75, 1e-15);
}

TEST(TransferFunctionOpacity, SharpnessOneIsAStepAtTheMidpoint) {
  const auto half = with_opacity({{.s = 0.0, .alpha = 0.2, .sharpness = 1.0}, {.s = 1.0, .alpha = 0.8}});
  EXPECT_EQ(half.alpha(0.49), 0.2);
  EXPECT_EQ(half.alpha(0.5), 0.8);  // at the midpoint the right value holds
  EXPECT_EQ(half.alpha(0.51), 0.8);
  const auto early =
      with_opacity({{.s = 0.0, .alpha = 0.2, .midpoint = 0.3, .sharpness = 1.0}, {.s = 1.0, .alpha = 0.8}});
  EXPECT_EQ(early.alpha(0.29), 0.2);
  EXPECT_EQ(early.alpha(0.31), 0.8);
}

TEST(TransferFunctionOpacity, SharpnessHalf) {
  // Sharpness 0.5: u = (2s)^6 / 2 below s = 0.5 (1 - (2(1 - s))^6 / 2 above), then the Hermite
  // curve with tangents 0.5 (y2 - y1): y1 + (y2 - y1) (3u^2 - 2u^3 + 0.5 (u^3 - 2u^2 + u + u^3 - u^2))
  // = y1 + (y2 - y1) (u/2 + 3u^2/2 - u^3).
  const auto curve = [](double u) { return 0.2 + 0.6 * (u / 2 + 1.5 * u * u - u * u * u); };
  const auto tf = with_opacity({{.s = 0.0, .alpha = 0.2, .sharpness = 0.5}, {.s = 1.0, .alpha = 0.8}});
  EXPECT_NEAR(tf.alpha(0.25), curve(std::pow(0.5, 6) / 2), 1e-15);
  EXPECT_NEAR(tf.alpha(0.1), curve(std::pow(0.2, 6) / 2), 1e-15);
  EXPECT_NEAR(tf.alpha(0.75), curve(1 - std::pow(0.5, 6) / 2), 1e-15);
  EXPECT_NEAR(tf.alpha(0.5), 0.5, 1e-15);
  // VTK 9.1 GetValue of the same function.
  EXPECT_NEAR(tf.alpha(0.25), 0.20239839553833008, 1e-15);
  EXPECT_NEAR(tf.alpha(0.75), 0.7976016044616699, 1e-15);
  EXPECT_NEAR(tf.alpha(0.1), 0.20000960092158035, 1e-15);
  // With midpoint 0.3, x = 0.15 remaps to s = 0.25 and x = 0.65 to 0.75.
  const auto moved =
      with_opacity({{.s = 0.0, .alpha = 0.2, .midpoint = 0.3, .sharpness = 0.5}, {.s = 1.0, .alpha = 0.8}});
  EXPECT_NEAR(moved.alpha(0.15), 0.20239839553833008, 1e-15);
  EXPECT_NEAR(moved.alpha(0.65), 0.7976016044616699, 1e-15);
}

TEST(TransferFunctionOpacity, EqualPositionsMakeAJump) {
  // VTK 9.1 with AllowDuplicateScalars: 0.1, 0.2, 0.90000002, 0.95 at 0.25, 0.5, 0.5000001, 0.75.
  const auto tf = with_opacity(
      {{.s = 0.0, .alpha = 0.0}, {.s = 0.5, .alpha = 0.2}, {.s = 0.5, .alpha = 0.9}, {.s = 1.0, .alpha = 1.0}});
  EXPECT_NEAR(tf.alpha(0.25), 0.1, 1e-15);
  EXPECT_EQ(tf.alpha(0.5), 0.2);
  EXPECT_NEAR(tf.alpha(0.5000001), 0.90000002, 1e-15);
  EXPECT_NEAR(tf.alpha(0.75), 0.95, 1e-15);
}

TEST(TransferFunctionOpacity, NanTakesTheFirstValue) {
  const auto tf = with_opacity({{.s = 0.0, .alpha = 0.2}, {.s = 1.0, .alpha = 0.6}});
  EXPECT_EQ(tf.alpha(std::nan("")), 0.2);
}

// Colour.

// The preset's values by default (as VTK composites them); linearised on request.
TEST(TransferFunctionColor, RgbIsInterpolatedInSrgbAndLinearisedOnRequest) {
  auto tf = with_colors(ColorSpace::rgb, {{.s = 0.0, .srgb = {1.0, 0.0, 0.0}}, {.s = 1.0, .srgb = {0.0, 0.5, 1.0}}});
  expect_near(tf.color(0.25), {0.75, 0.125, 0.25}, 1e-15, "s = 0.25, as given");
  expect_near(tf.color(7.0), {0.0, 0.5, 1.0}, 0.0, "above the range, as given");
  tf.convention = ColorConvention::linear;
  // s = 0.25: sRGB (0.75, 0.125, 0.25); linear ((c + 0.055) / 1.055)^2.4 each.
  expect_near(tf.color(0.25), {0.5225215539683921, 0.014349874706802563, 0.05087608817155679}, 1e-15, "s = 0.25");
  expect_near(tf.color(-3.0), {1.0, 0.0, 0.0}, 0.0, "below the range");
  // 0.5 in sRGB is 0.21404114048223255 linear.
  expect_near(tf.color(7.0), {0.0, 0.21404114048223255, 1.0}, 1e-15, "above the range");
}

TEST(TransferFunctionColor, LabMatchesVtk) {
  const auto red_blue = with_colors(ColorSpace::lab, {{.s = 0.0, .srgb = {1, 0, 0}}, {.s = 1.0, .srgb = {0, 0, 1}}});
  expect_near(srgb(red_blue, 0.5), {0.7903131310123636, 0.0, 0.535187945487686}, 1e-12, "red-blue 0.5");
  expect_near(srgb(red_blue, 0.25), {0.9096556584503215, 0.0, 0.3117675016435844}, 1e-12, "red-blue 0.25");
  const auto yellow_blue = with_colors(ColorSpace::lab, {{.s = 0.0, .srgb = {1, 1, 0}}, {.s = 1.0, .srgb = {0, 0, 1}}});
  expect_near(srgb(yellow_blue, 0.5), {0.7912780760873875, 0.5426009022220484, 0.6654658630851458}, 1e-12,
              "yellow-blue");
}

TEST(TransferFunctionColor, DivergingMatchesVtk) {
  // ParaView's Cool to Warm. At s = 0.5, its grey control point (0.865, 0.865, 0.865) comes back
  // through VTK's Lab round trip, which is not exact (its matrices are rounded to 4 digits).
  const auto cool_warm = *builtin_preset("cool to warm");
  expect_near(srgb(cool_warm, 0.0), {0.23137254902, 0.298039215686, 0.752941176471}, 1e-15, "0");
  expect_near(srgb(cool_warm, 0.25), {0.5535242812881254, 0.6884073924766466, 0.9949151135935986}, 1e-12, "0.25");
  expect_near(srgb(cool_warm, 0.5), {0.865005711641845, 0.8650207188400469, 0.8650060758052455}, 1e-12, "0.5");
  expect_near(srgb(cool_warm, 0.5), dvec3(0.865), 1e-4, "0.5 is the preset's grey");
  expect_near(srgb(cool_warm, 0.75), {0.958278756669391, 0.6029209175597244, 0.4817269474055517}, 1e-12, "0.75");
  expect_near(srgb(cool_warm, 1.0), {0.705880046046505, 0.01581270295995763, 0.14902073375592256}, 1e-12, "1");
  // The two ends alone: Moreland's white midpoint, M = max(M1, M2, 88), is inserted at 0.5.
  const auto ends = with_colors(ColorSpace::diverging, {{.s = 0.0, .srgb = cool_warm.colors.front().srgb},
                                                       {.s = 1.0, .srgb = cool_warm.colors.back().srgb}});
  expect_near(srgb(ends, 0.5), {0.8653951965183807, 0.8654102100698873, 0.8653955608359496}, 1e-12, "ends 0.5");
  expect_near(srgb(ends, 0.25), {0.5533179442004074, 0.6886346049931388, 0.9951879290548299}, 1e-12, "ends 0.25");
  expect_near(srgb(ends, 0.75), {0.958417630893129, 0.6031164030378465, 0.48168531157809574}, 1e-12, "ends 0.75");
}

TEST(TransferFunctionColor, HsvWrapsTheShorterWay) {
  // Red (hue 0) to blue (2/3) goes through magenta (5/6), not green.
  const auto red_blue = with_colors(ColorSpace::hsv, {{.s = 0.0, .srgb = {1, 0, 0}}, {.s = 1.0, .srgb = {0, 0, 1}}});
  expect_near(srgb(red_blue, 0.5), {1.0, 0.0, 1.0}, 1e-12, "red-blue 0.5");
  expect_near(srgb(red_blue, 0.25), {1.0, 0.0, 0.5}, 1e-12, "red-blue 0.25");
  const auto red_green = with_colors(ColorSpace::hsv, {{.s = 0.0, .srgb = {1, 0, 0}}, {.s = 1.0, .srgb = {0, 1, 0}}});
  expect_near(srgb(red_green, 0.5), {1.0, 1.0, 0.0}, 1e-12, "red-green 0.5");
  // VTK 9.1.
  const auto mixed =
      with_colors(ColorSpace::hsv, {{.s = 0.0, .srgb = {0.9, 0.2, 0.1}}, {.s = 1.0, .srgb = {0.1, 0.4, 0.8}}});
  expect_near(srgb(mixed, 0.3), {0.87, 0.1002916666666667, 0.5937296874999999}, 1e-12, "mixed 0.3");
}

// Range, rescaling, breakpoints.

TEST(TransferFunctionRescale, MapsEachListOntoTheRange) {
  TransferFunction tf;
  tf.colors = {{.s = 0.0, .srgb = dvec3(0.0)}, {.s = 0.5, .srgb = {1.0, 0.0, 0.0}}, {.s = 1.0, .srgb = dvec3(1.0)}};
  tf.opacity = {{.s = 0.2, .alpha = 0.0, .midpoint = 0.3, .sharpness = 0.4},
                {.s = 0.5, .alpha = 0.7},
                {.s = 0.8, .alpha = 1.0}};
  EXPECT_EQ(tf.range(), (std::array<double, 2>{0.0, 1.0}));
  EXPECT_EQ(tf.breakpoints(), (std::vector<double>{0.0, 0.2, 0.5, 0.8, 1.0}));

  const auto r = tf.rescaled(10.0, 20.0);
  EXPECT_EQ(r.range(), (std::array<double, 2>{10.0, 20.0}));
  EXPECT_EQ(r.colors.front().s, 10.0);
  EXPECT_EQ(r.colors[1].s, 15.0);
  EXPECT_EQ(r.colors.back().s, 20.0);
  EXPECT_EQ(r.opacity.front().s, 10.0);
  EXPECT_EQ(r.opacity[1].s, 15.0);
  EXPECT_EQ(r.opacity.back().s, 20.0);
  EXPECT_EQ(r.opacity.front().midpoint, 0.3);
  EXPECT_EQ(r.opacity.front().sharpness, 0.4);
  // Corresponding positions give the same values: colour 0.25 -> 12.5, opacity 0.35 -> 12.5.
  expect_near(r.color(12.5), tf.color(0.25), 1e-15, "colour");
  EXPECT_NEAR(r.alpha(12.5), tf.alpha(0.35), 1e-15);
}

TEST(TransferFunctionRescale, KeepsEqualPositionsAtTheEnd) {
  const auto tf = with_opacity({{.s = -0.1, .alpha = 0.0}, {.s = 0.3, .alpha = 0.5}, {.s = 0.3, .alpha = 1.0}});
  const auto r = tf.rescaled(-0.1, 0.3);
  EXPECT_EQ(r.opacity[1].s, 0.3);
  EXPECT_EQ(r.opacity[2].s, 0.3);
  // A single point has no extent: it goes to lo.
  EXPECT_EQ(r.colors.front().s, -0.1);
}

// The table.

// |lookup - exact| over every channel at 10^6 evenly spaced scalars beyond the range on both
// sides, plus every control point and segment midpoint and the doubles next to them.
double observed_error(const TransferFunction& tf, const TransferTable& table) {
  const auto [lo, hi] = tf.range();
  const double pad = 0.05 * (hi - lo) + 1e-3;
  std::vector<double> at;
  constexpr int kSamples = 1'000'000;
  for (int i = 0; i < kSamples; ++i) at.push_back(lo - pad + (hi - lo + 2 * pad) * i / (kSamples - 1));
  for (double b : tf.breakpoints()) at.insert(at.end(), {b, std::nextafter(b, -kInf), std::nextafter(b, kInf)});
  for (std::size_t i = 1; i < tf.opacity.size(); ++i) {
    const auto& p = tf.opacity[i - 1];
    const double m = p.s + p.midpoint * (tf.opacity[i].s - p.s);
    at.insert(at.end(), {m, std::nextafter(m, -kInf), std::nextafter(m, kInf)});
  }
  double worst = 0.0;
  for (double s : at) {
    const glm::dvec4 exact(tf.color(s), tf.alpha(s));
    const glm::dvec4 error = glm::abs(glm::dvec4(table.lookup(s)) - exact);
    worst = std::max({worst, error.x, error.y, error.z, error.w});
  }
  return worst;
}

TEST(TransferTable, EntriesAreTheFunctionAtEvenlySpacedScalars) {
  const auto tf = parsed(R"({"ColorSpace": "RGB", "RGBPoints": [-1, 0, 0, 0, 3, 1, 0.5, 0.25],
                             "Points": [-1, 0, 0.5, 0, 1, 0.8, 0.5, 0, 3, 1, 0.5, 0]})");
  const auto table = tabulate(tf, 5);
  EXPECT_EQ(table.lo, -1.0);
  EXPECT_EQ(table.hi, 3.0);
  ASSERT_EQ(table.entries.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    const double s = -1.0 + k * 4.0 / 4;
    const glm::vec4 expected(glm::vec3(tf.color(s)), static_cast<float>(tf.alpha(s)));
    EXPECT_EQ(table.entries[static_cast<std::size_t>(k)], expected) << "k = " << k;
    EXPECT_EQ(table.lookup(s), expected) << "k = " << k;
  }
  EXPECT_EQ(table.lookup(-7.0), table.entries.front());
  EXPECT_EQ(table.lookup(std::nan("")), table.entries.front());
  EXPECT_EQ(table.lookup(9.0), table.entries.back());
  // Halfway between entries 1 and 2 (s = 0.5): their mean.
  const glm::vec4 mean = 0.5f * (table.entries[1] + table.entries[2]);
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(table.lookup(0.5)[c], mean[c], 1e-7) << "channel " << c;
  // Alpha is stored as the function gives it, not clamped to kAlphaMax.
  EXPECT_EQ(table.entries[2].w, 0.8f);
  EXPECT_EQ(table.entries[4].w, 1.0f);
}

TEST(TransferTable, SinglePointIsConstant) {
  TransferFunction tf;
  tf.colors = {{.s = 0.3, .srgb = {0.2, 0.4, 0.6}}};
  tf.opacity = {{.s = 0.3, .alpha = 0.5}};
  const auto table = tabulate(tf, 16);
  ASSERT_EQ(table.entries.size(), 16u);
  for (const auto& e : table.entries) EXPECT_EQ(e, table.entries.front());
  EXPECT_EQ(table.lookup(-5.0), table.entries.front());
  EXPECT_EQ(table.lookup(5.0), table.entries.front());
  EXPECT_EQ(table.entries.front().w, 0.5f);
  EXPECT_LE(table.max_error, 1e-7);
  EXPECT_LE(observed_error(tf, table), table.max_error);
}

struct BoundCase {
  std::string name;
  TransferFunction tf;
  int size;
};

std::vector<BoundCase> bound_cases() {
  std::vector<BoundCase> cases;
  // Piecewise linear opacity, kinks between table nodes; RGB colours (curved once linearised).
  cases.push_back({"piecewise linear",
                   parsed(R"({"ColorSpace": "RGB", "RGBPoints": [0, 0, 0, 0.3, 0.37, 1, 0.2, 0, 1, 0.9, 1, 1],
                   "Points": [0, 0, 0.5, 0, 0.31, 0.9, 0.5, 0, 0.55, 0.2, 0.5, 0, 0.8, 0.2, 0.5, 0, 1, 1, 0.5, 0]})"),
                   64});
  // Steps at midpoints 0.5 and 0.3, a jump at equal positions, a step onto a table node.
  cases.push_back({"steps", with_opacity({{.s = 0.0, .alpha = 0.1, .sharpness = 1.0},
                                          {.s = 0.4, .alpha = 0.9, .midpoint = 0.3, .sharpness = 1.0},
                                          {.s = 0.6, .alpha = 0.3},
                                          {.s = 0.6, .alpha = 0.7},
                                          {.s = 1.0, .alpha = 0.0}}),
                   101});
  // Midpoint and sharpness curves, including sharpness 0.05, whose power 1.5 has an unbounded
  // second derivative at the segment ends.
  cases.push_back({"curves", with_opacity({{.s = 0.0, .alpha = 0.0, .midpoint = 0.2, .sharpness = 0.5},
                                           {.s = 0.3, .alpha = 1.0, .midpoint = 0.8, .sharpness = 0.05},
                                           {.s = 0.5, .alpha = 0.1, .midpoint = 0.5, .sharpness = 0.9},
                                           {.s = 0.9, .alpha = 0.6, .midpoint = 0.35, .sharpness = 0.3},
                                           {.s = 1.0, .alpha = 0.0}}),
                   128});
  cases.push_back({"cool to warm", builtin_preset("cool to warm")->rescaled(-2.0, 5.0), 32});
  const auto ends =
      with_colors(ColorSpace::diverging, {{.s = 0.0, .srgb = {0.1, 0.2, 0.9}}, {.s = 1.0, .srgb = {0.9, 0.6, 0.0}}});
  cases.push_back({"diverging ends", ends, 40});
  cases.push_back({"hsv", with_colors(ColorSpace::hsv, {{.s = 0.0, .srgb = {1, 0, 0}}, {.s = 0.6, .srgb = {0, 0, 1}},
                                                        {.s = 1.0, .srgb = {0.2, 0.9, 0.1}}}),
                   50});
  const auto yellow_blue = with_colors(ColorSpace::lab, {{.s = 0.0, .srgb = {1, 1, 0}}, {.s = 1.0, .srgb = {0, 0, 1}}});
  cases.push_back({"lab gamut clip", yellow_blue, 50});
  cases.push_back({"viridis", *builtin_preset("viridis"), TransferTable::kDefaultSize});
  return cases;
}

TEST(TransferTable, MaxErrorBoundsEveryLookup) {
  for (const auto& c : bound_cases()) {
    const auto table = tabulate(c.tf, c.size);
    const double observed = observed_error(c.tf, table);
    EXPECT_LE(observed, table.max_error) << c.name;
    // Not much above what it bounds: the scan's margin for a kink inside a sub-interval (HSV
    // sextant edges, gamut clips) can double that kink's share, and nothing else is large.
    EXPECT_LE(table.max_error, 2.0 * observed + 1e-6) << c.name << ": observed " << observed;
  }
}

// The passes' lookup (table_body.h in float, through the CPU twin) against TransferTable::lookup
// (double, rounded): the same clamping and NaN rule exactly, and within the float error of the
// table coordinate inside the range: u = (s - lo) / (hi - lo) and its scaling by size - 1 round
// to a few ulps of t, each moving the result by at most the largest step between entries.
TEST(TransferTable, DeviceLookupAgreesWithTheHost) {
  for (const auto& c : bound_cases()) {
    const auto table = tabulate(c.tf, c.size);
    gpu::RenderParams params{};  // the table's fields, as core::render_params sets them
    params.table_lo = static_cast<float>(table.lo);
    params.table_hi = static_cast<float>(table.hi);
    params.table_size = static_cast<std::uint32_t>(table.entries.size());
    const auto device = [&](float s) { return device_tf_lookup(table.entries, params, s); };
    EXPECT_EQ(device(std::nanf("")), table.entries.front()) << c.name;
    EXPECT_EQ(device(static_cast<float>(-kInf)), table.entries.front()) << c.name;
    EXPECT_EQ(device(static_cast<float>(kInf)), table.entries.back()) << c.name;
    const double span = table.hi - table.lo;
    EXPECT_EQ(device(static_cast<float>(table.lo - span)), table.entries.front()) << c.name;
    EXPECT_EQ(device(static_cast<float>(table.hi + span)), table.entries.back()) << c.name;
    float step = 0.0f;
    for (std::size_t k = 0; k + 1 < table.entries.size(); ++k) {
      const glm::vec4 d = glm::abs(table.entries[k + 1] - table.entries[k]);
      step = std::max({step, d.x, d.y, d.z, d.w});
    }
    const double ulps = 8.0 * (1.0 + (std::abs(table.lo) + std::abs(table.hi)) / span);
    const double tolerance = (ulps * 0x1p-24 * static_cast<double>(table.entries.size())) * step + 4 * 0x1p-24;
    double worst = 0.0;
    for (int i = 0; i <= 4000; ++i) {
      const auto s = static_cast<float>(table.lo + span * i / 4000.0);
      const glm::dvec4 d = glm::abs(glm::dvec4(device(s)) - glm::dvec4(table.lookup(s)));
      worst = std::max({worst, d.x, d.y, d.z, d.w});
    }
    EXPECT_LE(worst, tolerance) << c.name;
  }
}

TEST(TransferTable, MaxErrorIsTightForPiecewiseLinear) {
  // Opacity and colours linear in s on each segment (grey levels linearise to curves, so all
  // colours are 0 or 1 here), kinks between the table nodes: the error is exactly piecewise linear.
  const auto tf = parsed(R"({"ColorSpace": "RGB", "RGBPoints": [0, 0, 0, 0, 1, 0, 0, 0],
                             "Points": [0, 0, 0.5, 0, 0.123, 0.8, 0.5, 0, 0.5, 0.3, 0.5, 0, 1, 1, 0.5, 0]})");
  const auto table = tabulate(tf, 20);
  const double observed = observed_error(tf, table);
  EXPECT_GT(observed, 1e-3);  // the kinks do cost something
  EXPECT_LE(observed, table.max_error);
  EXPECT_LE(table.max_error, 4.0 * observed + 1e-6);
}

// Colour conversions.

TEST(Color, SrgbCurve) {
  EXPECT_EQ(srgb_to_linear(0.0), 0.0);
  EXPECT_NEAR(srgb_to_linear(1.0), 1.0, 1e-15);
  EXPECT_NEAR(srgb_to_linear(0.5), 0.21404114048223255, 1e-15);  // ((0.5 + 0.055) / 1.055)^2.4
  EXPECT_NEAR(srgb_to_linear(0.02), 0.02 / 12.92, 1e-18);          // the linear toe
  EXPECT_NEAR(linear_to_srgb(0.001), 0.01292, 1e-15);
  // The two pieces meet at the knee (IEC 61966-2-1 rounds it to 0.04045 / 0.0031308).
  EXPECT_NEAR(srgb_to_linear(0.04045), 0.0031308, 1e-7);
  for (int i = 0; i <= 1000; ++i) {
    const double c = i / 1000.0;
    EXPECT_NEAR(linear_to_srgb(srgb_to_linear(c)), c, 1e-12) << c;
    EXPECT_NEAR(srgb_to_linear(linear_to_srgb(c)), c, 1e-12) << c;
  }
}

TEST(Color, HsvMatchesVtkAndRoundTrips) {
  expect_near(rgb_to_hsv({1.0, 0.5, 0.0}), {1.0 / 12.0, 1.0, 1.0}, 1e-15, "orange");
  expect_near(rgb_to_hsv({0.2, 0.5, 0.7}), {0.5666666666666667, 0.7142857142857143, 0.7}, 1e-15, "VTK 9.1");
  expect_near(rgb_to_hsv(dvec3(0.4)), {0.0, 0.0, 0.4}, 0.0, "grey");
  for (int r = 0; r <= 4; ++r) {
    for (int g = 0; g <= 4; ++g) {
      for (int b = 0; b <= 4; ++b) {
        const dvec3 rgb{r / 4.0, g / 4.0, b / 4.0};
        expect_near(hsv_to_rgb(rgb_to_hsv(rgb)), rgb, 1e-15, "round trip");
      }
    }
  }
}

TEST(Color, LabMatchesVtk) {
  expect_near(srgb_to_lab(dvec3(1.0)), {100.0, 0.0, 0.0}, 1e-12, "white");
  expect_near(srgb_to_lab({1, 0, 0}), {53.23288178584245, 80.1053270902018, 67.22278194543621}, 1e-12, "red");
  expect_near(srgb_to_lab({0.2, 0.5, 0.7}), {50.9743677815063, -6.390828884957234, -33.711038811030235}, 1e-12, "blue");
  expect_near(lab_to_srgb({60, 20, -30}), {0.6004347060632866, 0.5288641298746917, 0.7743551537509359}, 1e-12,
              "in gamut");
  // Out of gamut: green above 1 scales every channel down.
  expect_near(lab_to_srgb({90, -80, 80}), {0.2934142128921626, 1.0, 0.1616376561596211}, 1e-12, "clipped");
  // VTK's rounded matrices are inverse to about 1e-4, not exactly.
  for (const dvec3& c : {dvec3(0.2, 0.5, 0.7), dvec3(0.9, 0.1, 0.3), dvec3(0.05)}) {
    expect_near(lab_to_srgb(srgb_to_lab(c)), c, 1e-3, "round trip");
  }
}

TEST(Color, MshRoundTrips) {
  for (const dvec3& lab : {dvec3(50, 20, -30), dvec3(90, -5, 60), dvec3(30, 0.5, 0.2)}) {
    const dvec3 msh = lab_to_msh(lab);
    EXPECT_NEAR(msh.x, std::sqrt(lab.x * lab.x + lab.y * lab.y + lab.z * lab.z), 1e-12);
    expect_near(msh_to_lab(msh), lab, 1e-12, "round trip");
  }
  expect_near(lab_to_msh({70, 0, 0}), {70, 0, 0}, 1e-15, "grey has no saturation or hue");
}

// Built-in presets.

TEST(TransferFunctionBuiltin, AllLoadWithARampOverZeroToOne) {
  ASSERT_GE(builtin_preset_names().size(), 4u);
  for (const auto& name : builtin_preset_names()) {
    auto tf = builtin_preset(name);
    ASSERT_TRUE(tf.ok()) << tf.status().message;
    EXPECT_EQ(tf->name, name);
    EXPECT_EQ(tf->range(), (std::array<double, 2>{0.0, 1.0})) << name;
    EXPECT_EQ(tf->alpha(0.0), 0.0) << name;
    EXPECT_NEAR(tf->alpha(0.3), 0.3, 1e-15) << name;
    EXPECT_EQ(tf->alpha(1.0), 1.0) << name;
  }
  EXPECT_EQ(builtin_preset("VIRIDIS")->name, "viridis");
  EXPECT_EQ(builtin_preset("Cool To Warm")->color_space, ColorSpace::diverging);
  const auto missing = builtin_preset("jet");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().message,
            "no built-in preset 'jet' (built-ins: 'viridis', 'inferno', 'cool to warm', 'grayscale')");
}

double lightness(const TransferFunction& tf, double s) { return srgb_to_lab(srgb(tf, s)).x; }

TEST(TransferFunctionBuiltin, SequentialMapsGrowInLightness) {
  for (const char* name : {"viridis", "inferno", "grayscale"}) {
    const auto tf = *builtin_preset(name);
    for (int i = 1; i <= 256; ++i) {
      EXPECT_GT(lightness(tf, i / 256.0), lightness(tf, (i - 1) / 256.0)) << name << " at " << i / 256.0;
    }
  }
  // Cool to Warm is diverging: lightest in the middle, ends of similar lightness.
  const auto cool_warm = *builtin_preset("cool to warm");
  EXPECT_GT(lightness(cool_warm, 0.5), lightness(cool_warm, 0.0) + 30.0);
  EXPECT_GT(lightness(cool_warm, 0.5), lightness(cool_warm, 1.0) + 30.0);
  EXPECT_NEAR(lightness(cool_warm, 0.0), lightness(cool_warm, 1.0), 5.0);
}

TEST(TransferFunctionBuiltin, MatplotlibDataBetweenTheControlPoints) {
  // matplotlib's _viridis_data[100], [200] and _inferno_data[60], [100], which the presets skip.
  const auto viridis = *builtin_preset("viridis");
  const auto inferno = *builtin_preset("inferno");
  expect_near(srgb(viridis, 100 / 255.0), {0.166617, 0.463708, 0.558119}, 2.0 / 255, "viridis 100");
  expect_near(srgb(viridis, 200 / 255.0), {0.440137, 0.811138, 0.340967}, 2.0 / 255, "viridis 200");
  expect_near(srgb(inferno, 60 / 255.0), {0.316282, 0.05349, 0.425116}, 2.0 / 255, "inferno 60");
  expect_near(srgb(inferno, 100 / 255.0), {0.565854, 0.143567, 0.408258}, 2.0 / 255, "inferno 100");
}

TEST(TransferFunctionLoad, FilesPresetsAndBuiltins) {
  test::TempDir dir;
  const auto path = dir / "maps.json";
  test::write_text(path, kTwoPresets);
  auto first = load_transfer_function(path.string());
  ASSERT_TRUE(first.ok()) << first.status().message;
  EXPECT_EQ(first->name, "Warm");
  auto cold = load_transfer_function(path.string() + "#Cold");
  ASSERT_TRUE(cold.ok()) << cold.status().message;
  EXPECT_EQ(cold->name, "Cold");
  auto builtin = load_transfer_function("Inferno");
  ASSERT_TRUE(builtin.ok()) << builtin.status().message;
  EXPECT_EQ(builtin->name, "inferno");

  const auto wrong_preset = load_transfer_function(path.string() + "#Tepid");
  ASSERT_FALSE(wrong_preset.ok());
  EXPECT_EQ(wrong_preset.status().message, path.string() + ": no preset named 'Tepid'; available: 'Warm', 'Cold'");

  const auto missing = (dir / "none.json").string();
  for (const std::string& spec : {missing, missing + "#Cold"}) {
    const auto result = load_transfer_function(spec);
    ASSERT_FALSE(result.ok());
    EXPECT_EQ(result.status().code, Code::invalid_argument);
    EXPECT_EQ(result.status().message, missing + ": no such file, and '" + spec +
                                           "' is not a built-in preset ('viridis', 'inferno', 'cool to warm', "
                                           "'grayscale')");
  }

  const auto bad = dir / "bad.json";
  test::write_text(bad, R"({"ColorSpace": "Step", "RGBPoints": [0, 0, 0, 0]})");
  const auto refused = load_transfer_function(bad.string());
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().message, bad.string() + ": unsupported ColorSpace 'Step' (supported: RGB, HSV, "
                                                     "Lab, CIELAB, Diverging)");
}

}  // namespace
}  // namespace pbvr::core
