#include "core/image/image.h"

#include "core/color/color.h"

#include <ImfChannelList.h>
#include <ImfCompression.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStdIO.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <new>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/io/codec.h"
#include "core/io/writers.h"

namespace pbvr::core {

namespace {

constexpr std::array<const char*, 4> kRgbaChannels = {"R", "G", "B", "A"};
constexpr const char* kDepthChannel = "Z";  // the EXR standard name for depth

DataLoc file_loc(const std::filesystem::path& path) { return DataLoc{.file = path.string()}; }

std::string pixel_name(int i, int j, int channel) { return cat("pixel (", i, ", ", j, ") ", kRgbaChannels[channel]); }

// Why the buffers do not fit width x height, or empty when they do.
std::string layout_problem(const Image& image) {
  if (image.width < 0 || image.height < 0) return cat("size ", image.width, "x", image.height, " is negative");
  const std::size_t pixels = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  const std::string size = cat(image.width, "x", image.height, " pixels need ");
  if (image.rgba.size() != 4 * pixels) return cat("rgba holds ", image.rgba.size(), " floats; ", size, 4 * pixels);
  if (!image.depth.empty() && image.depth.size() != pixels) {
    return cat("depth holds ", image.depth.size(), " floats; ", size, pixels);
  }
  return {};
}

// Neither file format stores an image without pixels.
Status check_writable(const Image& image, const std::filesystem::path& path) {
  if (const std::string problem = layout_problem(image); !problem.empty()) {
    return error(Code::invalid_argument, file_loc(path), problem);
  }
  if (image.width == 0 || image.height == 0) {
    return error(Code::invalid_argument, file_loc(path),
                 cat("image ", image.width, "x", image.height, " has no pixels"));
  }
  return Status::success();
}

// The 8-bit code of a value clamped to [0, 1]: sRGB-encoded (core/color/color.h) when it is linear
// light, as it is otherwise; rounded to the nearest code.
std::uint8_t png_code(float value, ColorConvention colors) {
  const double v = std::clamp(static_cast<double>(value), 0.0, 1.0);
  return static_cast<std::uint8_t>(std::lround(255.0 * (colors == ColorConvention::linear ? linear_to_srgb(v) : v)));
}

// PNG (ISO/IEC 15948) filter types, §9.2, for 3 bytes per pixel.
enum class PngFilter : std::uint8_t { none = 0, sub, up, average, paeth };
constexpr int kPngBytesPerPixel = 3;

std::uint8_t paeth_predictor(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return static_cast<std::uint8_t>(pa <= pb && pa <= pc ? a : pb <= pc ? b : c);
}

// Filters `row` with `filter` into `out`; `above` is the previous row (zeros for the first).
void filter_row(PngFilter filter, std::span<const std::uint8_t> row, std::span<const std::uint8_t> above,
                std::span<std::uint8_t> out) {
  for (std::size_t x = 0; x < row.size(); ++x) {
    const int a = x >= kPngBytesPerPixel ? row[x - kPngBytesPerPixel] : 0;    // left
    const int b = above[x];                                                   // up
    const int c = x >= kPngBytesPerPixel ? above[x - kPngBytesPerPixel] : 0;  // up-left
    int prediction = 0;
    switch (filter) {
      case PngFilter::none: prediction = 0; break;
      case PngFilter::sub: prediction = a; break;
      case PngFilter::up: prediction = b; break;
      case PngFilter::average: prediction = (a + b) / 2; break;
      case PngFilter::paeth: prediction = paeth_predictor(a, b, c); break;
    }
    out[x] = static_cast<std::uint8_t>(row[x] - prediction);
  }
}

// Appends the filter byte and the filtered row, choosing per row the filter whose output has the
// smallest sum of absolute values read as signed bytes (the heuristic of PNG §12.8).
void append_filtered_row(std::span<const std::uint8_t> row, std::span<const std::uint8_t> above, std::string& out) {
  std::vector<std::uint8_t> candidate(row.size()), best(row.size());
  PngFilter best_filter = PngFilter::none;
  long best_cost = -1;
  for (PngFilter filter : {PngFilter::none, PngFilter::sub, PngFilter::up, PngFilter::average, PngFilter::paeth}) {
    filter_row(filter, row, above, candidate);
    long cost = 0;
    for (std::uint8_t v : candidate) cost += std::abs(static_cast<int>(static_cast<std::int8_t>(v)));
    if (best_cost < 0 || cost < best_cost) {
      best_cost = cost;
      best_filter = filter;
      best.swap(candidate);
    }
  }
  out.push_back(static_cast<char>(best_filter));
  out.append(reinterpret_cast<const char*>(best.data()), best.size());
}

void append_be32(std::string& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<char>((v >> shift) & 0xffu));
}

// A chunk (PNG §5.3): length, type, data, and the CRC-32 of type and data.
void append_chunk(std::string& png, std::string_view type, std::string_view data) {
  append_be32(png, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = png.size();
  png += type;
  png += data;
  const auto crc = crc32_z(0, reinterpret_cast<const Bytef*>(png.data() + start), png.size() - start);
  append_be32(png, static_cast<std::uint32_t>(crc));
}

// Compressed data is split into IDAT chunks of at most this many bytes.
constexpr std::size_t kIdatBytes = std::size_t{1} << 16;

// The Z channel is optional, R, G, B and A are required; each must be a full-resolution FLOAT
// or HALF channel (OpenEXR converts HALF to our floats).
Status check_exr_channel(const Imf::ChannelList& channels, const char* name, const DataLoc& loc) {
  const Imf::Channel* channel = channels.findChannel(name);
  if (channel == nullptr) {
    std::string present;
    for (auto it = channels.begin(); it != channels.end(); ++it) present += cat(present.empty() ? "" : ", ", it.name());
    return error(Code::io_error, loc,
                 cat("missing channel ", name, " (channels: ", present.empty() ? "none" : present, ")"));
  }
  if (channel->type != Imf::FLOAT && channel->type != Imf::HALF) {
    return error(Code::unsupported, loc, cat("channel ", name, " holds UINT samples; only FLOAT and HALF are read"));
  }
  if (channel->xSampling != 1 || channel->ySampling != 1) {
    return error(Code::unsupported, loc,
                 cat("channel ", name, " is subsampled ", channel->xSampling, "x", channel->ySampling,
                     "; only 1x1 is read"));
  }
  return Status::success();
}

}  // namespace

Image Image::make(int width, int height, bool with_depth) {
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  Image image;
  image.width = width;
  image.height = height;
  image.rgba.assign(4 * pixels, 0.0f);
  if (with_depth) image.depth.assign(pixels, std::numeric_limits<float>::infinity());
  return image;
}

glm::vec4 Image::pixel(int i, int j) const {
  const float* p = rgba.data() + 4 * index(i, j);
  return {p[0], p[1], p[2], p[3]};
}

void Image::set_pixel(int i, int j, const glm::vec4& value) {
  float* p = rgba.data() + 4 * index(i, j);
  for (int c = 0; c < 4; ++c) p[c] = value[c];
}

Status write_image(const Image& image, const std::filesystem::path& path, bool overwrite, ColorConvention colors) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  if (extension == ".exr") return write_exr(image, path, overwrite);
  if (extension == ".png") return write_png(image, path, overwrite, colors);
  const std::string problem =
      extension.empty() ? "no image extension" : cat("unsupported image extension ", path.extension().string());
  return error(Code::invalid_argument, file_loc(path), cat(problem, "; supported: .exr, .png"));
}

Status write_exr(const Image& image, const std::filesystem::path& path, bool overwrite) {
  PBVR_TRY(check_writable(image, path));
  std::string bytes;
  try {
    Imf::Header header(image.width, image.height);
    // The default INCREASING_Y line order stores the top row (our j = 0) first.
    header.compression() = Imf::ZIP_COMPRESSION;
    const Imath::Box2i& window = header.dataWindow();
    Imf::FrameBuffer frame;
    for (std::size_t c = 0; c < kRgbaChannels.size(); ++c) {
      header.channels().insert(kRgbaChannels[c], Imf::Channel(Imf::FLOAT));
      frame.insert(kRgbaChannels[c], Imf::Slice::Make(Imf::FLOAT, image.rgba.data() + c, window, 4 * sizeof(float)));
    }
    if (!image.depth.empty()) {
      header.channels().insert(kDepthChannel, Imf::Channel(Imf::FLOAT));
      frame.insert(kDepthChannel, Imf::Slice::Make(Imf::FLOAT, image.depth.data(), window, sizeof(float)));
    }
    // Encoded in memory so the file itself goes through write_file_atomically's temporary
    // name and rename like every other file pbvr writes.
    Imf::StdOSStream stream;
    {
      Imf::OutputFile file(stream, header);
      file.setFrameBuffer(frame);
      file.writePixels(image.height);
    }  // the destructor writes the scan-line offset table
    bytes = stream.str();
  } catch (const std::bad_alloc&) {
    return error(Code::out_of_memory, file_loc(path), "out of memory while encoding EXR");
  } catch (const std::exception& e) {  // Iex::BaseExc derives from std::exception
    return error(Code::io_error, file_loc(path), cat("cannot encode EXR: ", e.what()));
  }
  return io::write_file_atomically(path, bytes, overwrite);
}

Status write_png(const Image& image, const std::filesystem::path& path, bool overwrite, ColorConvention colors) {
  PBVR_TRY(check_writable(image, path));
  const std::size_t row_bytes = static_cast<std::size_t>(image.width) * kPngBytesPerPixel;
  std::string filtered;
  std::string bytes;
  try {
    filtered.reserve((1 + row_bytes) * static_cast<std::size_t>(image.height));
    std::vector<std::uint8_t> row(row_bytes), above(row_bytes, 0);
    for (int j = 0; j < image.height; ++j) {
      for (int i = 0; i < image.width; ++i) {
        for (int c = 0; c < kPngBytesPerPixel; ++c) {
          const float v = image.rgba[4 * image.index(i, j) + c];
          if (std::isnan(v)) return error(Code::invalid_argument, file_loc(path), cat(pixel_name(i, j, c), " is nan"));
          row[static_cast<std::size_t>(i) * kPngBytesPerPixel + c] = png_code(v, colors);
        }
      }
      append_filtered_row(row, above, filtered);
      row.swap(above);
    }

    std::string compressed(io::deflate_bound(filtered.size()), '\0');
    compressed.resize(io::deflate_into(reinterpret_cast<const std::byte*>(filtered.data()), filtered.size(),
                                       reinterpret_cast<std::byte*>(compressed.data()), compressed.size()));
    if (compressed.empty()) return error(Code::internal, file_loc(path), "zlib compression failed");

    bytes = "\x89PNG\r\n\x1a\n";
    std::string ihdr;
    append_be32(ihdr, static_cast<std::uint32_t>(image.width));
    append_be32(ihdr, static_cast<std::uint32_t>(image.height));
    // Bit depth 8, colour type 2 (RGB), deflate compression, filtering method 0, no interlace.
    ihdr += std::string_view("\x08\x02\x00\x00\x00", 5);
    append_chunk(bytes, "IHDR", ihdr);
    // The samples are sRGB display values (rendering intent 0, perceptual): encoded from linear
    // light, or a preset's colours composited as given, which ParaView shows as sRGB too.
    // PNG §11.3.3.5 asks writers of sRGB to add the matching gAMA (1/2.2 as 45455) for decoders
    // that ignore sRGB.
    append_chunk(bytes, "sRGB", std::string_view("\0", 1));
    std::string gama;
    append_be32(gama, 45455);
    append_chunk(bytes, "gAMA", gama);
    for (std::size_t offset = 0; offset < compressed.size(); offset += kIdatBytes) {
      append_chunk(bytes, "IDAT", std::string_view(compressed).substr(offset, kIdatBytes));
    }
    append_chunk(bytes, "IEND", {});
  } catch (const std::bad_alloc&) {
    return error(Code::out_of_memory, file_loc(path), "out of memory while encoding PNG");
  }
  return io::write_file_atomically(path, bytes, overwrite);
}

Result<Image> read_exr(const std::filesystem::path& path) {
  const DataLoc loc = file_loc(path);
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i window = file.header().dataWindow();
    const Imf::ChannelList& channels = file.header().channels();
    for (const char* name : kRgbaChannels) PBVR_TRY(check_exr_channel(channels, name, loc));
    const bool with_depth = channels.findChannel(kDepthChannel) != nullptr;
    if (with_depth) PBVR_TRY(check_exr_channel(channels, kDepthChannel, loc));

    const std::int64_t width = std::int64_t{window.max.x} - window.min.x + 1;
    const std::int64_t height = std::int64_t{window.max.y} - window.min.y + 1;
    if (width > std::numeric_limits<int>::max() || height > std::numeric_limits<int>::max()) {
      return error(Code::unsupported, loc, cat("data window ", width, "x", height, " is too large"));
    }
    Image image = Image::make(static_cast<int>(width), static_cast<int>(height), with_depth);
    Imf::FrameBuffer frame;
    for (std::size_t c = 0; c < kRgbaChannels.size(); ++c) {
      frame.insert(kRgbaChannels[c], Imf::Slice::Make(Imf::FLOAT, image.rgba.data() + c, window, 4 * sizeof(float)));
    }
    if (with_depth) {
      frame.insert(kDepthChannel, Imf::Slice::Make(Imf::FLOAT, image.depth.data(), window, sizeof(float)));
    }
    file.setFrameBuffer(frame);
    file.readPixels(window.min.y, window.max.y);
    return image;
  } catch (const std::bad_alloc&) {
    return error(Code::out_of_memory, loc, "out of memory while reading EXR");
  } catch (const std::exception& e) {  // Iex::BaseExc derives from std::exception
    return error(Code::io_error, loc, cat("cannot read EXR: ", e.what()));
  }
}

Result<ImageDistance> compare_rgb(const Image& a, const Image& b) {
  if (const std::string problem = layout_problem(a); !problem.empty()) {
    return error(Code::invalid_argument, cat("first image: ", problem));
  }
  if (const std::string problem = layout_problem(b); !problem.empty()) {
    return error(Code::invalid_argument, cat("second image: ", problem));
  }
  if (a.width != b.width || a.height != b.height) {
    return error(Code::invalid_argument,
                 cat("image sizes differ: ", a.width, "x", a.height, " vs ", b.width, "x", b.height));
  }
  ImageDistance distance;
  double sum_squares = 0.0;
  for (int j = 0; j < a.height; ++j) {
    for (int i = 0; i < a.width; ++i) {
      for (int c = 0; c < 3; ++c) {
        const std::size_t k = 4 * a.index(i, j) + c;
        const float va = a.rgba[k], vb = b.rgba[k];
        if (!std::isfinite(va) || !std::isfinite(vb)) {
          return error(Code::invalid_argument, cat(pixel_name(i, j, c), " is not finite: ", va, " vs ", vb));
        }
        const double d = static_cast<double>(va) - static_cast<double>(vb);
        sum_squares += d * d;
        distance.max_abs = std::max(distance.max_abs, std::abs(d));
      }
    }
  }
  const std::size_t samples = 3 * a.rgba.size() / 4;
  if (samples == 0 || sum_squares == 0.0) return distance;
  distance.rmse = std::sqrt(sum_squares / static_cast<double>(samples));
  distance.psnr = 20.0 * std::log10(1.0 / distance.rmse);
  return distance;
}

}  // namespace pbvr::core
