// Byte-level decoding shared by the readers: a byte stream over raw bytes or base64 text, zlib
// block inflation and byte-order swaps.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace pbvr::core::io {

// Reads bytes from raw data or from base64 text. Base64 is decoded group by group and padding
// may end any group, so data encoded as several separately padded base64 runs (VTK encodes a
// compressed array's header apart from its blocks) decode as one stream. Whitespace is skipped.
class ByteStream {
 public:
  static ByteStream raw(std::string_view bytes) { return ByteStream(bytes, false); }
  static ByteStream base64(std::string_view text) { return ByteStream(text, true); }

  // Reads n bytes; fails (ParseError naming `what`) when the input ends or is not base64.
  void read(std::byte* out, std::size_t n, std::string_view what);
  // An upper bound on the bytes still available (for size checks before allocating).
  std::size_t remaining_bound() const;

 private:
  ByteStream(std::string_view data, bool base64) : data_(data), base64_(base64) {}
  std::string_view data_;
  bool base64_;
  std::size_t pos_ = 0;
  std::uint8_t pending_[3] = {};
  int pending_count_ = 0;
  int pending_pos_ = 0;
};

// Inflates one zlib stream into exactly out_size bytes; fails naming `what` otherwise.
void inflate_exact(const std::byte* in, std::size_t in_size, std::byte* out, std::size_t out_size, std::string_view what);

// zlib (deflate) compression of a whole buffer, for writers.
std::size_t deflate_bound(std::size_t size);
std::size_t deflate_into(const std::byte* in, std::size_t in_size, std::byte* out, std::size_t out_capacity);

// Reverses the byte order of `count` values of `size` bytes each, in place.
void swap_bytes(std::byte* data, std::size_t count, std::size_t size);

// The largest expansion zlib can produce (its worst case is about 1032:1), used to reject
// declared sizes that no compressed input of the given size could hold.
inline constexpr std::size_t kMaxInflateRatio = 1040;

}  // namespace pbvr::core::io
