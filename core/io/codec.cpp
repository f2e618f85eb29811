#include "core/io/codec.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>

#include <zlib.h>

#include "core/io/parse.h"

namespace pbvr::core::io {

namespace {

constexpr std::array<std::int8_t, 256> make_base64_table() {
  std::array<std::int8_t, 256> t{};
  for (auto& v : t) v = -1;
  const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(alphabet[i])] = static_cast<std::int8_t>(i);
  return t;
}
constexpr auto kBase64 = make_base64_table();

bool is_space(char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t'; }

}  // namespace

void ByteStream::read(std::byte* out, std::size_t n, std::string_view what) {
  if (!base64_) {
    if (n > data_.size() - pos_) fail(cat(what, ": data ends after ", data_.size() - pos_, " of ", n, " bytes"));
    std::memcpy(out, data_.data() + pos_, n);
    pos_ += n;
    return;
  }
  std::size_t done = 0;
  while (done < n) {
    if (pending_pos_ < pending_count_) {
      out[done++] = static_cast<std::byte>(pending_[pending_pos_++]);
      continue;
    }
    // Decode the next group of four symbols.
    int symbols[4];
    int count = 0, padding = 0;
    while (count < 4) {
      while (pos_ < data_.size() && is_space(data_[pos_])) ++pos_;
      if (pos_ >= data_.size()) fail(cat(what, ": base64 data ends after ", done, " of ", n, " bytes"));
      const char c = data_[pos_++];
      if (c == '=') {
        if (count < 2) fail(cat(what, ": misplaced base64 padding"));
        symbols[count++] = 0;
        ++padding;
        continue;
      }
      const int v = kBase64[static_cast<unsigned char>(c)];
      if (v < 0 || padding > 0) fail(cat(what, ": invalid base64 character 0x", std::hex, static_cast<int>(static_cast<unsigned char>(c))));
      symbols[count++] = v;
    }
    const std::uint32_t bits = (static_cast<std::uint32_t>(symbols[0]) << 18) | (static_cast<std::uint32_t>(symbols[1]) << 12) |
                               (static_cast<std::uint32_t>(symbols[2]) << 6) | static_cast<std::uint32_t>(symbols[3]);
    pending_[0] = static_cast<std::uint8_t>(bits >> 16);
    pending_[1] = static_cast<std::uint8_t>(bits >> 8);
    pending_[2] = static_cast<std::uint8_t>(bits);
    pending_count_ = 3 - padding;
    pending_pos_ = 0;
  }
}

std::size_t ByteStream::remaining_bound() const {
  if (!base64_) return data_.size() - pos_;
  return (data_.size() - pos_) / 4 * 3 + 3 + static_cast<std::size_t>(pending_count_ - pending_pos_);
}

void inflate_exact(const std::byte* in, std::size_t in_size, std::byte* out, std::size_t out_size, std::string_view what) {
  if (in_size > std::numeric_limits<uLong>::max() || out_size > std::numeric_limits<uLongf>::max()) {
    fail(cat(what, ": zlib block too large"));
  }
  uLongf produced = static_cast<uLongf>(out_size);
  const int rc = uncompress(reinterpret_cast<Bytef*>(out), &produced, reinterpret_cast<const Bytef*>(in),
                            static_cast<uLong>(in_size));
  if (rc == Z_BUF_ERROR) fail(cat(what, ": zlib block inflates to more than the ", out_size, " bytes its header declares (or is truncated)"));
  if (rc != Z_OK) fail(cat(what, ": corrupt zlib block (", rc == Z_DATA_ERROR ? "data error" : "zlib error", ")"));
  if (produced != out_size) fail(cat(what, ": zlib block inflates to ", produced, " bytes, its header declares ", out_size));
}

std::size_t deflate_bound(std::size_t size) { return compressBound(static_cast<uLong>(size)); }

std::size_t deflate_into(const std::byte* in, std::size_t in_size, std::byte* out, std::size_t out_capacity) {
  uLongf produced = static_cast<uLongf>(out_capacity);
  if (compress2(reinterpret_cast<Bytef*>(out), &produced, reinterpret_cast<const Bytef*>(in), static_cast<uLong>(in_size),
                Z_DEFAULT_COMPRESSION) != Z_OK) {
    return 0;
  }
  return produced;
}

void swap_bytes(std::byte* data, std::size_t count, std::size_t size) {
  if (size <= 1) return;
  for (std::size_t i = 0; i < count; ++i) std::reverse(data + i * size, data + (i + 1) * size);
}

}  // namespace pbvr::core::io
