// Images (core/image/image.h): EXR files round-trip bit-exact and carry the channels, compression and
// line order we promise (their header parsed here, not by OpenEXR); read_exr takes HALF and
// FLOAT channels from a file written here by hand and names what a file lacks. PNG files are
// decoded here independently of the writer (chunk CRCs, inflate, all five row filters) and their
// samples checked against the IEC 61966-2-1 sRGB curve, and against VTK's PNG reader where
// python3-vtk is installed. Both writers keep the no-overwrite contract and leave no temporary
// file; compare_rgb gives the analytic distances.
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/image/image.h"
#include "tests/core/test_util.h"

namespace pbvr::core {
namespace {

using test::TempDir;

constexpr float kInf = std::numeric_limits<float>::infinity();

std::set<std::string> listing(const std::filesystem::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) names.insert(entry.path().filename().string());
  return names;
}

// Fixed-seed values over a wide range plus the floats a lossy path would change: -0, the
// smallest subnormal, the largest float; depth holds +inf where "the ray hits nothing".
Image varied_image(int width, int height, bool with_depth) {
  Image image = Image::make(width, height, with_depth);
  std::mt19937 rng(20240611);
  std::uniform_real_distribution<float> value(-4.0f, 4.0f);
  for (float& v : image.rgba) v = value(rng);
  image.rgba[0] = -0.0f;
  image.rgba[1] = std::numeric_limits<float>::denorm_min();
  image.rgba[2] = std::numeric_limits<float>::max();
  image.rgba[3] = -1e30f;
  for (std::size_t k = 0; k < image.depth.size(); ++k) image.depth[k] = k % 3 == 0 ? kInf : 10.0f * value(rng);
  return image;
}

void expect_bit_exact(const std::vector<float>& expected, const std::vector<float>& actual, const char* what) {
  ASSERT_EQ(actual.size(), expected.size()) << what;
  for (std::size_t k = 0; k < expected.size(); ++k) {
    ASSERT_EQ(std::bit_cast<std::uint32_t>(actual[k]), std::bit_cast<std::uint32_t>(expected[k]))
        << what << "[" << k << "]: wrote " << expected[k] << ", read " << actual[k];
  }
}

TEST(ImageTest, MakeAllocatesTopRowFirstPixels) {
  const Image image = Image::make(3, 2, true);
  EXPECT_EQ(image.rgba, std::vector<float>(24, 0.0f));
  EXPECT_EQ(image.depth, std::vector<float>(6, kInf));  // nothing hit yet
  EXPECT_TRUE(Image::make(3, 2, false).depth.empty());

  Image edited = image;
  edited.set_pixel(2, 1, {0.1f, 0.2f, 0.3f, 0.4f});
  EXPECT_EQ(edited.index(2, 1), 5u);  // row j = 1 follows the 3 pixels of row 0
  EXPECT_EQ(std::vector<float>(edited.rgba.begin() + 20, edited.rgba.end()),
            (std::vector<float>{0.1f, 0.2f, 0.3f, 0.4f}));
  EXPECT_EQ(std::count(edited.rgba.begin(), edited.rgba.end(), 0.0f), 20);
  EXPECT_EQ(edited.pixel(2, 1), glm::vec4(0.1f, 0.2f, 0.3f, 0.4f));
  EXPECT_EQ(edited.pixel(1, 1), glm::vec4(0.0f));
}

// --- EXR -------------------------------------------------------------------------------------

void put_le32(std::string& out, std::uint32_t v) {
  for (int shift = 0; shift < 32; shift += 8) out.push_back(static_cast<char>((v >> shift) & 0xffu));
}
void put_le64(std::string& out, std::uint64_t v) {
  for (int shift = 0; shift < 64; shift += 8) out.push_back(static_cast<char>((v >> shift) & 0xffu));
}
std::uint32_t le32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int b = 3; b >= 0; --b) v = (v << 8) | static_cast<unsigned char>(s[at + b]);
  return v;
}

constexpr std::uint32_t kExrMagic = 20000630;
constexpr int kExrHalf = 1, kExrFloat = 2;  // OpenEXR PixelType values in the file

struct ExrChannel {
  std::string name;
  int type = 0;
  int x_sampling = 0, y_sampling = 0;
};
struct ExrHeader {
  std::map<std::string, std::string> attribute_type;
  std::map<std::string, std::string> attribute_value;
  std::vector<ExrChannel> channels;
};

// The header of a single-part scan-line EXR, as the OpenEXR file layout document describes it:
// magic, version 2 with no flags, then (name, type, size, value) attributes up to an empty name.
void parse_exr_header(const std::string& file, ExrHeader& header) {
  ASSERT_GE(file.size(), 8u);
  ASSERT_EQ(le32(file, 0), kExrMagic);
  ASSERT_EQ(le32(file, 4), 2u) << "version 2, single-part scan lines";
  std::size_t pos = 8;
  const auto cstring = [&](std::string& out) {
    const std::size_t end = file.find('\0', pos);
    ASSERT_NE(end, std::string::npos) << "unterminated name at byte " << pos;
    out = file.substr(pos, end - pos);
    pos = end + 1;
  };
  for (;;) {
    std::string name, type;
    ASSERT_NO_FATAL_FAILURE(cstring(name));
    if (name.empty()) break;
    ASSERT_NO_FATAL_FAILURE(cstring(type));
    ASSERT_LE(pos + 4, file.size());
    const std::uint32_t size = le32(file, pos);
    ASSERT_LE(pos + 4 + size, file.size());
    header.attribute_type[name] = type;
    header.attribute_value[name] = file.substr(pos + 4, size);
    pos += 4 + size;
  }
  ASSERT_EQ(header.attribute_type["channels"], "chlist");
  const std::string list = header.attribute_value["channels"];
  for (std::size_t at = 0; at < list.size() && list[at] != '\0';) {
    ExrChannel channel;
    const std::size_t end = list.find('\0', at);
    ASSERT_NE(end, std::string::npos);
    channel.name = list.substr(at, end - at);
    ASSERT_LE(end + 17, list.size());
    channel.type = static_cast<int>(le32(list, end + 1));  // then pLinear and 3 reserved bytes
    channel.x_sampling = static_cast<int>(le32(list, end + 9));
    channel.y_sampling = static_cast<int>(le32(list, end + 13));
    header.channels.push_back(channel);
    at = end + 17;
  }
}

// A channel of a hand-written file: per pixel, top row first, the bits of a HALF (low 16 bits)
// or FLOAT sample.
struct RawChannel {
  std::string name;
  int type = kExrFloat;
  std::vector<std::uint32_t> samples;
};

// An uncompressed single-part scan-line EXR (OpenEXR's file layout: header, offset table, one
// block per line holding each channel's samples in name order), written without OpenEXR.
std::string uncompressed_exr(int width, int height, std::vector<RawChannel> channels) {
  std::sort(channels.begin(), channels.end(), [](const RawChannel& a, const RawChannel& b) { return a.name < b.name; });
  std::string out;
  put_le32(out, kExrMagic);
  put_le32(out, 2);
  const auto attribute = [&](const char* name, const char* type, const std::string& value) {
    out += name;
    out += '\0';
    out += type;
    out += '\0';
    put_le32(out, static_cast<std::uint32_t>(value.size()));
    out += value;
  };
  std::string list;
  std::size_t line_bytes = 0;
  for (const RawChannel& c : channels) {
    list += c.name;
    list += '\0';
    put_le32(list, static_cast<std::uint32_t>(c.type));
    list += std::string(4, '\0');  // pLinear, reserved
    put_le32(list, 1);
    put_le32(list, 1);
    line_bytes += static_cast<std::size_t>(width) * (c.type == kExrHalf ? 2 : 4);
  }
  list += '\0';
  attribute("channels", "chlist", list);
  attribute("compression", "compression", std::string(1, '\0'));
  std::string box;
  for (int v : {0, 0, width - 1, height - 1}) put_le32(box, static_cast<std::uint32_t>(v));
  attribute("dataWindow", "box2i", box);
  attribute("displayWindow", "box2i", box);
  attribute("lineOrder", "lineOrder", std::string(1, '\0'));
  std::string one;
  put_le32(one, std::bit_cast<std::uint32_t>(1.0f));
  attribute("pixelAspectRatio", "float", one);
  attribute("screenWindowCenter", "v2f", std::string(8, '\0'));
  attribute("screenWindowWidth", "float", one);
  out += '\0';
  const std::size_t first_block = out.size() + 8 * static_cast<std::size_t>(height);
  for (int y = 0; y < height; ++y) put_le64(out, first_block + static_cast<std::size_t>(y) * (8 + line_bytes));
  for (int y = 0; y < height; ++y) {
    put_le32(out, static_cast<std::uint32_t>(y));
    put_le32(out, static_cast<std::uint32_t>(line_bytes));
    for (const RawChannel& c : channels) {
      for (int x = 0; x < width; ++x) {
        const std::uint32_t bits = c.samples[static_cast<std::size_t>(y) * width + x];
        if (c.type == kExrHalf) {
          out.push_back(static_cast<char>(bits & 0xffu));
          out.push_back(static_cast<char>((bits >> 8) & 0xffu));
        } else {
          put_le32(out, bits);
        }
      }
    }
  }
  return out;
}

TEST(ExrTest, RoundTripWithDepthIsBitExact) {
  TempDir dir;
  const Image image = varied_image(7, 5, true);
  ASSERT_TRUE(write_exr(image, dir / "a.exr", false).ok());
  const Result<Image> read = read_exr(dir / "a.exr");
  ASSERT_TRUE(read.ok()) << read.status().message;
  EXPECT_EQ(read->width, 7);
  EXPECT_EQ(read->height, 5);
  expect_bit_exact(image.rgba, read->rgba, "rgba");
  expect_bit_exact(image.depth, read->depth, "depth");
}

TEST(ExrTest, RoundTripWithoutDepthIsBitExact) {
  TempDir dir;
  const Image image = varied_image(4, 9, false);
  ASSERT_TRUE(write_exr(image, dir / "a.exr", false).ok());
  const Result<Image> read = read_exr(dir / "a.exr");
  ASSERT_TRUE(read.ok()) << read.status().message;
  EXPECT_EQ(read->width, 4);
  EXPECT_EQ(read->height, 9);
  expect_bit_exact(image.rgba, read->rgba, "rgba");
  EXPECT_TRUE(read->depth.empty());
}

TEST(ExrTest, HeaderHasFloatChannelsZipCompressionAndTopDownLines) {
  TempDir dir;
  for (bool with_depth : {true, false}) {
    SCOPED_TRACE(with_depth ? "with depth" : "without depth");
    const auto path = dir / (with_depth ? "z.exr" : "rgba.exr");
    ASSERT_TRUE(write_exr(varied_image(6, 3, with_depth), path, false).ok());
    ExrHeader header;
    ASSERT_NO_FATAL_FAILURE(parse_exr_header(test::read_text(path), header));
    std::vector<std::string> names;
    for (const ExrChannel& c : header.channels) {
      names.push_back(c.name);
      EXPECT_EQ(c.type, kExrFloat) << c.name;
      EXPECT_EQ(c.x_sampling, 1) << c.name;
      EXPECT_EQ(c.y_sampling, 1) << c.name;
    }
    EXPECT_EQ(names, with_depth ? (std::vector<std::string>{"A", "B", "G", "R", "Z"})
                                : (std::vector<std::string>{"A", "B", "G", "R"}));
    EXPECT_EQ(header.attribute_value["compression"], std::string(1, '\3'));  // ZIP_COMPRESSION
    EXPECT_EQ(header.attribute_value["lineOrder"], std::string(1, '\0'));    // INCREASING_Y
    std::string window;
    for (std::uint32_t v : {0u, 0u, 5u, 2u}) put_le32(window, v);
    EXPECT_EQ(header.attribute_value["dataWindow"], window);
  }
}

TEST(ExrTest, ReadsHalfAndFloatChannels) {
  // Half bits: 1.0, 0.5, -0.25, 2.0, +inf and 2^-24 (the smallest subnormal); each is a float
  // exactly. Pixel k of channel c holds value (k + c) % 6; Z is FLOAT with +inf at pixel 1.
  constexpr std::array<std::uint32_t, 6> kHalfBits = {0x3c00, 0x3800, 0xb400, 0x4000, 0x7c00, 0x0001};
  const std::array<float, 6> kValues = {1.0f, 0.5f, -0.25f, 2.0f, kInf, std::ldexp(1.0f, -24)};
  constexpr int kWidth = 3, kHeight = 2;
  std::vector<RawChannel> channels;
  for (int c = 0; c < 4; ++c) {
    RawChannel channel{std::string(1, "RGBA"[c]), kExrHalf, {}};
    for (int k = 0; k < kWidth * kHeight; ++k) channel.samples.push_back(kHalfBits[(k + c) % 6]);
    channels.push_back(channel);
  }
  const std::vector<float> depth = {0.0f, kInf, 1.5f, 3.25f, -0.0f, 1e9f};
  RawChannel z{"Z", kExrFloat, {}};
  for (float d : depth) z.samples.push_back(std::bit_cast<std::uint32_t>(d));
  channels.push_back(z);

  TempDir dir;
  test::write_text(dir / "half.exr", uncompressed_exr(kWidth, kHeight, channels));
  const Result<Image> read = read_exr(dir / "half.exr");
  ASSERT_TRUE(read.ok()) << read.status().message;
  ASSERT_EQ(read->width, kWidth);
  ASSERT_EQ(read->height, kHeight);
  std::vector<float> expected_rgba;
  for (int k = 0; k < kWidth * kHeight; ++k) {
    for (int c = 0; c < 4; ++c) expected_rgba.push_back(kValues[(k + c) % 6]);
  }
  expect_bit_exact(expected_rgba, read->rgba, "rgba");
  expect_bit_exact(depth, read->depth, "depth");
}

TEST(ExrTest, MissingChannelIsNamedWithTheFile) {
  std::vector<RawChannel> channels;
  for (const char* name : {"R", "G", "B"}) channels.push_back({name, kExrFloat, std::vector<std::uint32_t>(4, 0)});
  TempDir dir;
  const auto path = dir / "rgb.exr";
  test::write_text(path, uncompressed_exr(2, 2, channels));
  const Result<Image> read = read_exr(path);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code, Code::io_error);
  EXPECT_NE(read.status().message.find(path.string()), std::string::npos) << read.status().message;
  EXPECT_NE(read.status().message.find("missing channel A (channels: B, G, R)"), std::string::npos)
      << read.status().message;
}

TEST(ExrTest, UnreadableFilesAreIoErrorsNamingTheFile) {
  TempDir dir;
  test::write_text(dir / "text.exr", "not an OpenEXR file");
  ASSERT_TRUE(write_exr(varied_image(8, 8, true), dir / "whole.exr", false).ok());
  const std::string whole = test::read_text(dir / "whole.exr");
  test::write_text(dir / "truncated.exr", whole.substr(0, whole.size() / 2));
  for (const char* name : {"text.exr", "truncated.exr", "absent.exr"}) {
    SCOPED_TRACE(name);
    const Result<Image> read = read_exr(dir / name);
    ASSERT_FALSE(read.ok());
    EXPECT_EQ(read.status().code, Code::io_error);
    EXPECT_NE(read.status().message.find((dir / name).string()), std::string::npos) << read.status().message;
  }
}

// --- PNG -------------------------------------------------------------------------------------

std::uint32_t be32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int b = 0; b < 4; ++b) v = (v << 8) | static_cast<unsigned char>(s[at + b]);
  return v;
}

struct Png {
  std::vector<std::string> chunks;  // types, in file order
  std::uint32_t width = 0, height = 0;
  std::string ihdr_rest;   // bit depth, colour type, compression, filter method, interlace
  std::string srgb, gama;  // chunk data
  int idat_chunks = 0;
  std::set<int> filters;          // the filter types the rows use
  std::vector<std::uint8_t> rgb;  // 3 per pixel, top row first (PNG §7.2)
  std::uint8_t at(std::uint32_t i, std::uint32_t j, int c) const {
    return rgb[(static_cast<std::size_t>(j) * width + i) * 3 + c];
  }
};

int paeth(int a, int b, int c) {  // PNG §9.4
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

// Decodes what write_png may produce (8-bit RGB, not interlaced), written from the PNG
// specification: signature, every chunk's CRC, chunk order, the inflated IDAT stream, and each
// row's filter undone (§9).
void decode_png(const std::string& file, Png& png) {
  ASSERT_GE(file.size(), 8u);
  ASSERT_EQ(file.substr(0, 8), std::string("\x89PNG\r\n\x1a\n"));
  std::string idat;
  for (std::size_t pos = 8; pos < file.size();) {
    ASSERT_LE(pos + 12, file.size()) << "truncated chunk at byte " << pos;
    const std::uint32_t length = be32(file, pos);
    ASSERT_LE(pos + 12 + length, file.size()) << "chunk at byte " << pos << " runs past the end";
    const std::string type = file.substr(pos + 4, 4), data = file.substr(pos + 8, length);
    const auto crc = crc32_z(0, reinterpret_cast<const Bytef*>(file.data() + pos + 4), 4 + length);
    EXPECT_EQ(be32(file, pos + 8 + length), static_cast<std::uint32_t>(crc)) << type << " CRC";
    png.chunks.push_back(type);
    if (type == "IHDR") {
      ASSERT_EQ(length, 13u);
      png.width = be32(data, 0);
      png.height = be32(data, 4);
      png.ihdr_rest = data.substr(8);
    } else if (type == "sRGB") {
      png.srgb = data;
    } else if (type == "gAMA") {
      png.gama = data;
    } else if (type == "IDAT") {
      idat += data;
      ++png.idat_chunks;
    }
    pos += 12 + length;
  }
  ASSERT_FALSE(png.chunks.empty());
  EXPECT_EQ(png.chunks.front(), "IHDR");
  EXPECT_EQ(png.chunks.back(), "IEND");
  const auto first_idat = std::find(png.chunks.begin(), png.chunks.end(), "IDAT");
  ASSERT_NE(first_idat, png.chunks.end());
  EXPECT_TRUE(std::all_of(first_idat, first_idat + png.idat_chunks, [](const std::string& t) { return t == "IDAT"; }))
      << "IDAT chunks must be consecutive (PNG §5.6)";
  ASSERT_EQ(png.ihdr_rest, std::string("\x08\x02\x00\x00\x00", 5))
      << "8-bit RGB, deflate, filter method 0, no interlace";

  const std::size_t row_bytes = 3 * static_cast<std::size_t>(png.width);
  std::vector<std::uint8_t> raw(png.height * (1 + row_bytes));
  uLongf raw_size = raw.size();
  ASSERT_EQ(uncompress(raw.data(), &raw_size, reinterpret_cast<const Bytef*>(idat.data()), idat.size()), Z_OK);
  ASSERT_EQ(raw_size, raw.size());
  png.rgb.assign(png.height * row_bytes, 0);
  for (std::size_t y = 0; y < png.height; ++y) {
    const int filter = raw[y * (1 + row_bytes)];
    ASSERT_LE(filter, 4) << "row " << y;
    png.filters.insert(filter);
    const std::uint8_t* in = raw.data() + y * (1 + row_bytes) + 1;
    std::uint8_t* out = png.rgb.data() + y * row_bytes;
    const std::uint8_t* up = y == 0 ? nullptr : out - row_bytes;
    for (std::size_t x = 0; x < row_bytes; ++x) {
      const int a = x >= 3 ? out[x - 3] : 0, b = up ? up[x] : 0, c = up && x >= 3 ? up[x - 3] : 0;
      const int prediction = filter == 0   ? 0
                             : filter == 1 ? a
                             : filter == 2 ? b
                             : filter == 3 ? (a + b) / 2
                                           : paeth(a, b, c);
      out[x] = static_cast<std::uint8_t>(in[x] + prediction);
    }
  }
}

// Written as linear light (sRGB-encoded) unless `colors` says otherwise.
void write_and_decode_png(const Image& image, const std::filesystem::path& path, Png& png,
                          ColorConvention colors = ColorConvention::linear) {
  const Status status = write_png(image, path, false, colors);
  ASSERT_TRUE(status.ok()) << status.message;
  ASSERT_NO_FATAL_FAILURE(decode_png(test::read_text(path), png));
  ASSERT_EQ(png.width, static_cast<std::uint32_t>(image.width));
  ASSERT_EQ(png.height, static_cast<std::uint32_t>(image.height));
}

// IEC 61966-2-1, as an 8-bit code before rounding.
double srgb_code_exact(double linear) {
  const double c = std::min(std::max(linear, 0.0), 1.0);
  return 255.0 * (c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055);
}

TEST(PngTest, HeaderDeclaresSrgb) {
  TempDir dir;
  Png png;
  ASSERT_NO_FATAL_FAILURE(write_and_decode_png(varied_image(5, 4, false), dir / "a.png", png));
  EXPECT_EQ(png.srgb, std::string(1, '\0'));  // rendering intent 0, perceptual
  std::string gama;
  for (int shift = 24; shift >= 0; shift -= 8) gama.push_back(static_cast<char>((45455 >> shift) & 0xff));
  EXPECT_EQ(png.gama, gama);  // 1/2.2, the sRGB fallback PNG §11.3.3.5 asks for
  const auto before_idat = [&](const char* type) {
    const auto position = [&](const char* t) { return std::find(png.chunks.begin(), png.chunks.end(), t); };
    return position(type) < position("IDAT");
  };
  EXPECT_TRUE(before_idat("sRGB"));
  EXPECT_TRUE(before_idat("gAMA"));
}

TEST(PngTest, SamplesAreClampedSrgbCodes) {
  // Linear value -> 8-bit sRGB code, worked by hand from IEC 61966-2-1: 12.92 c at and below
  // 0.0031308 (255 * 0.0404499 = 10.31), 1.055 c^(1/2.4) - 0.055 above (0.5 -> 187.52);
  // values outside [0, 1], infinities included, clamp.
  const std::vector<std::pair<float, int>> kCodes = {
      {0.0f, 0},    {0.001f, 3}, {0.0031308f, 10}, {0.01f, 25},  {0.18f, 118}, {0.5f, 188},
      {0.75f, 225}, {1.0f, 255}, {1.5f, 255},      {kInf, 255}, {-0.5f, 0},   {-kInf, 0}};
  const int n = static_cast<int>(kCodes.size());
  // Pixel (i, j) channel c holds value (i + j + c) % n, so channels and rows differ; alpha is
  // 0.25 and must not matter (RGB is already over the background).
  Image image = Image::make(n, 2, false);
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < n; ++i) {
      const auto v = [&](int c) { return kCodes[(i + j + c) % n].first; };
      image.set_pixel(i, j, {v(0), v(1), v(2), 0.25f});
    }
  }
  TempDir dir;
  Png png;
  ASSERT_NO_FATAL_FAILURE(write_and_decode_png(image, dir / "codes.png", png));
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) {
        const auto [linear, code] = kCodes[(i + j + c) % n];
        EXPECT_EQ(png.at(i, j, c), code) << "pixel (" << i << ", " << j << ") channel " << c << ": linear " << linear;
      }
    }
  }
}

// A smooth ramp over [0, 1.25] (the top quarter clamps), different per channel and row.
Image ramp_image(int width, int height) {
  Image image = Image::make(width, height, false);
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      const auto v = [&](int c) { return static_cast<float>((i + 2 * j + 5 * c) % 160) / 128.0f; };
      image.set_pixel(i, j, {v(0), v(1), v(2), 1.0f});
    }
  }
  return image;
}

TEST(PngTest, RampFollowsTheSrgbCurve) {
  // Every sample is the nearest code to the curve: within half a code of the exact value.
  const Image image = ramp_image(64, 48);
  TempDir dir;
  Png png;
  ASSERT_NO_FATAL_FAILURE(write_and_decode_png(image, dir / "ramp.png", png));
  for (int j = 0; j < image.height; ++j) {
    for (int i = 0; i < image.width; ++i) {
      for (int c = 0; c < 3; ++c) {
        const double exact = srgb_code_exact(image.pixel(i, j)[c]);
        ASSERT_LE(std::abs(png.at(i, j, c) - exact), 0.5) << "pixel (" << i << ", " << j << ") channel " << c;
      }
    }
  }
}

// A preset's colours composited as given: the values are display values, written as they are
// (the nearest code to 255 v, clamped), not through the sRGB curve.
TEST(PngTest, PresetValuesAreWrittenAsTheyAre) {
  const Image image = ramp_image(64, 48);
  TempDir dir;
  Png png;
  ASSERT_NO_FATAL_FAILURE(write_and_decode_png(image, dir / "ramp.png", png, ColorConvention::preset));
  for (int j = 0; j < image.height; ++j) {
    for (int i = 0; i < image.width; ++i) {
      for (int c = 0; c < 3; ++c) {
        const double exact = 255.0 * std::min(std::max(static_cast<double>(image.pixel(i, j)[c]), 0.0), 1.0);
        ASSERT_LE(std::abs(png.at(i, j, c) - exact), 0.5) << "pixel (" << i << ", " << j << ") channel " << c;
      }
    }
  }
}

// An image whose pixel k channel c encodes to codes[3 k + c]: each linear value is the one the
// code stands for (the curve's inverse), so rounding has one answer.
Image image_of_codes(int width, int height, const std::vector<int>& codes) {
  Image image = Image::make(width, height, false);
  for (std::size_t k = 0; k < codes.size(); ++k) {
    const double s = codes[k] / 255.0;
    image.rgba[4 * (k / 3) + k % 3] = static_cast<float>(s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4));
  }
  return image;
}

void expect_codes(const Png& png, const std::vector<int>& codes) {
  ASSERT_EQ(png.rgb.size(), codes.size());
  for (std::size_t k = 0; k < codes.size(); ++k) {
    ASSERT_EQ(png.rgb[k], codes[k]) << "pixel (" << k / 3 % png.width << ", " << k / 3 / png.width << ") channel "
                                    << k % 3;
  }
}

TEST(PngTest, EveryFilterTypeDecodes) {
  // Rows of codes built so that one filter type leaves the smallest residuals (the writer's
  // minimum-sum-of-absolute-values choice), each filter checked by decoding it here:
  //   row 0, constant 200:              Sub  (zero after the first pixel; nothing above yet)
  //   row 1, the same:                  Up   (all zero)
  //   row 2, x = (left + 200) / 2:      Average (all zero; Sub and Up leave up to 100)
  //   row 3, zeros with a few 20s:      None (Sub doubles the spikes, the others see row 2)
  //   rows 4, 5: the same scattered codes on the left half, then 50 (row 4) and 150 (row 5):
  //                                     Paeth on row 5 (it predicts from above on the left, from
  //                                     the left on the right; Sub misses the left, Up the right)
  constexpr int kWidth = 32;
  std::vector<int> codes;
  for (int row = 0; row < 2; ++row) codes.insert(codes.end(), 3 * kWidth, 200);
  std::array<int, 3> left = {0, 0, 0};
  for (int i = 0; i < kWidth; ++i) {
    for (int& l : left) codes.push_back(l = (l + 200) / 2);
  }
  for (int i = 0; i < 3 * kWidth; ++i) codes.push_back(i % 17 == 5 ? 20 : 0);
  for (int right : {50, 150}) {
    for (int x = 0; x < 3 * kWidth; ++x) codes.push_back(x < 3 * kWidth / 2 ? (37 * x * x + 11) % 256 : right);
  }
  TempDir dir;
  Png png;
  ASSERT_NO_FATAL_FAILURE(write_and_decode_png(image_of_codes(kWidth, 6, codes), dir / "filters.png", png));
  EXPECT_EQ(png.filters, (std::set<int>{0, 1, 2, 3, 4}));
  expect_codes(png, codes);
}

TEST(PngTest, NoiseSpansSeveralIdatChunks) {
  // 256x128 random codes barely compress (~98 KiB), more than one of the writer's 64 KiB IDAT
  // chunks; the decoder must reassemble them in order.
  constexpr int kWidth = 256, kHeight = 128;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> code(0, 255);
  std::vector<int> codes(3 * kWidth * kHeight);
  for (int& c : codes) c = code(rng);
  TempDir dir;
  Png png;
  ASSERT_NO_FATAL_FAILURE(write_and_decode_png(image_of_codes(kWidth, kHeight, codes), dir / "noise.png", png));
  EXPECT_GE(png.idat_chunks, 2);
  expect_codes(png, codes);
}

TEST(PngTest, NanIsRejectedNamingThePixel) {
  TempDir dir;
  Image image = Image::make(4, 3, false);
  image.rgba[4 * image.index(2, 1) + 1] = std::numeric_limits<float>::quiet_NaN();
  const Status status = write_png(image, dir / "nan.png", false, ColorConvention::linear);
  EXPECT_EQ(status.code, Code::invalid_argument);
  EXPECT_NE(status.message.find("pixel (2, 1) G is nan"), std::string::npos) << status.message;
  EXPECT_TRUE(listing(dir.path()).empty());
}

// vtkPNGReader, run by /usr/bin/python3: the size, the components and every sample, in VTK's
// order (the bottom row first).
constexpr const char* kVtkPngDump = R"(import sys
import vtk
reader = vtk.vtkPNGReader()
reader.SetFileName(sys.argv[1])
reader.Update()
image = reader.GetOutput()
scalars = image.GetPointData().GetScalars()
dims = image.GetDimensions()
print(dims[0], dims[1], scalars.GetNumberOfComponents())
print(" ".join(str(int(scalars.GetValue(k))) for k in range(scalars.GetNumberOfValues())))
)";

TEST(PngTest, VtkReadsTheSameSamples) {
  if (test::run_command("/usr/bin/python3 -c 'import vtk'").status != 0) {
    GTEST_SKIP() << "/usr/bin/python3 has no vtk module";
  }
  TempDir dir;
  Png png;
  ASSERT_NO_FATAL_FAILURE(write_and_decode_png(ramp_image(9, 6), dir / "a.png", png));
  test::write_text(dir / "dump.py", kVtkPngDump);
  const test::CommandResult run =
      test::run_command(cat("/usr/bin/python3 ", (dir / "dump.py").string(), " ", (dir / "a.png").string()));
  ASSERT_EQ(run.status, 0) << run.err;
  std::istringstream out(run.out);
  int width = 0, height = 0, components = 0;
  out >> width >> height >> components;
  ASSERT_EQ(width, 9);
  ASSERT_EQ(height, 6);
  ASSERT_EQ(components, 3);
  for (int y = 0; y < height; ++y) {
    for (int i = 0; i < width; ++i) {
      for (int c = 0; c < 3; ++c) {
        int vtk_value = -1;
        ASSERT_TRUE(out >> vtk_value);
        const int j = height - 1 - y;  // VTK row y counts from the bottom
        EXPECT_EQ(vtk_value, png.at(i, j, c)) << "pixel (" << i << ", " << j << ") channel " << c;
      }
    }
  }
}

// --- Writing files -------------------------------------------------------------------------

TEST(ImageFileTest, ExistingFilesAreReplacedOnlyWithOverwrite) {
  for (const char* name : {"out.png", "out.exr"}) {
    SCOPED_TRACE(name);
    TempDir dir;
    const auto path = dir / name;
    Image first = Image::make(3, 2, true), second = Image::make(3, 2, true);
    second.set_pixel(1, 1, {0.5f, 0.25f, 1.0f, 1.0f});
    ASSERT_TRUE(write_image(first, path, false, ColorConvention::preset).ok());
    const std::string first_bytes = test::read_text(path);

    const Status refused = write_image(second, path, false, ColorConvention::preset);
    EXPECT_EQ(refused.code, Code::io_error);
    EXPECT_NE(refused.message.find(path.string()), std::string::npos) << refused.message;
    EXPECT_EQ(test::read_text(path), first_bytes);

    ASSERT_TRUE(write_image(second, path, true, ColorConvention::preset).ok());
    EXPECT_NE(test::read_text(path), first_bytes);
    EXPECT_EQ(listing(dir.path()), std::set<std::string>{name}) << "a temporary file was left behind";
  }
}

TEST(ImageFileTest, ExtensionChoosesTheFormatIgnoringCase) {
  TempDir dir;
  const Image image = varied_image(2, 2, true);
  ASSERT_TRUE(write_image(image, dir / "a.PNG", false, ColorConvention::preset).ok());
  ASSERT_TRUE(write_image(image, dir / "b.Exr", false, ColorConvention::preset).ok());
  EXPECT_EQ(test::read_text(dir / "a.PNG").substr(0, 8), std::string("\x89PNG\r\n\x1a\n"));
  EXPECT_EQ(le32(test::read_text(dir / "b.Exr"), 0), kExrMagic);
  const Result<Image> read = read_exr(dir / "b.Exr");
  ASSERT_TRUE(read.ok()) << read.status().message;
  expect_bit_exact(image.rgba, read->rgba, "rgba");
}

TEST(ImageFileTest, UnknownExtensionNamesTheFileAndTheSupportedOnes) {
  TempDir dir;
  for (const char* name : {"a.tif", "a"}) {
    SCOPED_TRACE(name);
    const Status status = write_image(Image::make(2, 2, false), dir / name, false, ColorConvention::preset);
    EXPECT_EQ(status.code, Code::invalid_argument);
    EXPECT_NE(status.message.find((dir / name).string()), std::string::npos) << status.message;
    EXPECT_NE(status.message.find(".exr, .png"), std::string::npos) << status.message;
  }
  EXPECT_TRUE(listing(dir.path()).empty());
}

TEST(ImageFileTest, InconsistentOrEmptyImagesAreNotWritten) {
  TempDir dir;
  Image short_rgba = Image::make(3, 2, false);
  short_rgba.rgba.pop_back();
  Image short_depth = Image::make(3, 2, true);
  short_depth.depth.pop_back();
  const std::vector<std::pair<Image, std::string>> cases = {
      {short_rgba, "rgba holds 23 floats; 3x2 pixels need 24"},
      {short_depth, "depth holds 5 floats; 3x2 pixels need 6"},
      {Image::make(0, 4, false), "image 0x4 has no pixels"}};
  for (const auto& [image, message] : cases) {
    for (const char* name : {"a.png", "a.exr"}) {
      SCOPED_TRACE(cat(name, ": ", message));
      const Status status = write_image(image, dir / name, false, ColorConvention::preset);
      EXPECT_EQ(status.code, Code::invalid_argument);
      EXPECT_NE(status.message.find(message), std::string::npos) << status.message;
    }
  }
  EXPECT_TRUE(listing(dir.path()).empty());
}

// --- compare_rgb -----------------------------------------------------------------------------

TEST(ImageCompareTest, IdenticalImagesHaveZeroDistance) {
  const Image image = varied_image(5, 3, true);
  const Result<ImageDistance> d = compare_rgb(image, image);
  ASSERT_TRUE(d.ok()) << d.status().message;
  EXPECT_EQ(d->rmse, 0.0);
  EXPECT_EQ(d->max_abs, 0.0);
  EXPECT_EQ(d->psnr, std::numeric_limits<double>::infinity());
}

TEST(ImageCompareTest, OnePixelOffGivesAnalyticRmse) {
  // One of the 3N RGB samples differs by d: rmse = sqrt(d^2 / 3N) = d / sqrt(3N), psnr =
  // 20 log10(1 / rmse). Alpha and depth differences do not count.
  constexpr int kWidth = 6, kHeight = 4, kPixels = kWidth * kHeight;
  constexpr double kD = 0.25;  // exact in float
  Image a = Image::make(kWidth, kHeight, true);
  for (std::size_t k = 0; k < a.rgba.size(); ++k) a.rgba[k] = static_cast<float>(k % 7) / 8.0f;
  Image b = a;
  b.rgba[4 * b.index(4, 2) + 1] += static_cast<float>(kD);
  b.rgba[4 * b.index(0, 0) + 3] = 0.0f;
  b.depth[3] = 1.0f;
  const Result<ImageDistance> d = compare_rgb(a, b);
  ASSERT_TRUE(d.ok()) << d.status().message;
  const double rmse = kD / std::sqrt(3.0 * kPixels);
  EXPECT_NEAR(d->rmse, rmse, 1e-15);
  EXPECT_NEAR(d->psnr, 20.0 * std::log10(1.0 / rmse), 1e-12);
  EXPECT_EQ(d->max_abs, kD);
}

TEST(ImageCompareTest, SizeMismatchNamesBothSizes) {
  const Result<ImageDistance> d = compare_rgb(Image::make(4, 3, false), Image::make(3, 4, false));
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code, Code::invalid_argument);
  EXPECT_NE(d.status().message.find("4x3 vs 3x4"), std::string::npos) << d.status().message;
}

TEST(ImageCompareTest, NonFiniteValuesNameThePixel) {
  const Image a = Image::make(3, 2, false);
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), kInf, -kInf}) {
    SCOPED_TRACE(bad);
    Image b = a;
    b.rgba[4 * b.index(1, 0) + 2] = bad;
    for (bool swapped : {false, true}) {
      const Result<ImageDistance> d = swapped ? compare_rgb(b, a) : compare_rgb(a, b);
      ASSERT_FALSE(d.ok());
      EXPECT_EQ(d.status().code, Code::invalid_argument);
      EXPECT_NE(d.status().message.find("pixel (1, 0) B is not finite"), std::string::npos) << d.status().message;
    }
  }
}

}  // namespace
}  // namespace pbvr::core
