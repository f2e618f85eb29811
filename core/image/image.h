// Images: linear float RGBA (+ optional depth), top row first, and their files.
//
// RGB is the pixel value I of docs/method.md §1, the background term included; A is 1 minus the
// transmittance of the whole ray (how much the volume covers the pixel). Depth is the view depth
// (distance along the camera's viewing direction) of the expected first hit, +inf where the ray
// hits nothing.
#pragma once

#include <filesystem>
#include <limits>
#include <vector>

#include <glm/vec4.hpp>

#include "core/color/color.h"
#include "core/status.h"

namespace pbvr::core {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<float> rgba;   // 4 floats per pixel, row j = 0 at the top, pixel i = 0 at the left
  std::vector<float> depth;  // empty, or one float per pixel

  // width, height >= 0; RGBA starts at 0 (black, uncovered) and depth, when asked for, at +inf.
  static Image make(int width, int height, bool with_depth);
  // Pixel (i, j) with 0 <= i < width, 0 <= j < height (not checked).
  std::size_t index(int i, int j) const { return static_cast<std::size_t>(j) * width + i; }
  glm::vec4 pixel(int i, int j) const;
  void set_pixel(int i, int j, const glm::vec4& value);
};

// By extension, ignoring case: .exr (float RGBA, plus a Z channel when the image has depth; ZIP
// compressed) or .png (8-bit RGB: each channel clamped to [0, 1], sRGB-encoded when `colors` is
// linear and written as it is otherwise (core/color/color.h), alpha dropped since RGB already
// includes the background; NaN is invalid_argument naming the pixel). Any other
// extension, buffers that do not match width x height, or an image without pixels is
// invalid_argument. Files are written to a temporary name and renamed into place
// (io::write_file_atomically); an existing file is replaced only with overwrite, else io_error.
Status write_image(const Image& image, const std::filesystem::path& path, bool overwrite, ColorConvention colors);
Status write_exr(const Image& image, const std::filesystem::path& path, bool overwrite);
Status write_png(const Image& image, const std::filesystem::path& path, bool overwrite, ColorConvention colors);

// Reads an EXR written by write_exr (R, G, B, A and optional Z float or half channels, over the
// file's data window). A missing channel or an unreadable file is io_error naming the file (and
// the channel); UINT or subsampled channels are unsupported.
Result<Image> read_exr(const std::filesystem::path& path);

// docs/method.md §6: distances over RGB as the images hold it (alpha and depth are not compared).
// Images of different sizes, or a non-finite RGB value in either (named by pixel), are
// invalid_argument.
struct ImageDistance {
  double rmse = 0.0;
  double psnr = std::numeric_limits<double>::infinity();  // 20 log10(1 / rmse), +inf when equal
  double max_abs = 0.0;
};
Result<ImageDistance> compare_rgb(const Image& a, const Image& b);

}  // namespace pbvr::core
