// Little-endian encoding helpers of the MCAP records (spec: "Serialization": integers
// little-endian, String = uint32 length + UTF-8 bytes, Bytes = uint32 length + bytes, Map/Array =
// uint32 byte length
// + entries).
#pragma once

#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>
#include <vector>

namespace pendant::mcap::detail {

// GCC 12 at -O3 reports growing an empty std::vector (resize/insert after inlining) as writing
// into "a region of size 0" (a false positive, GCC bug 107852): silenced for this class only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-overflow"
#endif
class Out {
 public:
  explicit Out(std::vector<std::uint8_t>& b) : b_(b) {}
  void u8(std::uint8_t v) { b_.push_back(v); }
  void u16(std::uint16_t v) { le(v, 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void raw(std::span<const std::uint8_t> s) {
    if (s.empty()) return;
    const std::size_t at = b_.size();
    b_.resize(at + s.size());
    std::memcpy(b_.data() + at, s.data(), s.size());
  }
  void str(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    raw({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()});
  }
  void bytes32(std::span<const std::uint8_t> s) {
    u32(static_cast<std::uint32_t>(s.size()));
    raw(s);
  }
  /// Reserves a uint32 length and returns where it is; end_len32 fills it with the bytes since.
  std::size_t begin_len32() {
    const std::size_t at = b_.size();
    u32(0);
    return at;
  }
  void end_len32(std::size_t at) {
    const auto n = static_cast<std::uint32_t>(b_.size() - at - 4);
    for (int i = 0; i < 4; ++i)
      b_[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(n >> (8 * i));
  }

 private:
  void le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  std::vector<std::uint8_t>& b_;
};
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

/// Bounds-checked reader; ok() turns false on the first read past the end (values read then are 0).
class In {
 public:
  explicit In(std::span<const std::uint8_t> s) : s_(s) {}
  std::uint8_t u8() { return static_cast<std::uint8_t>(le(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(le(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(le(4)); }
  std::uint64_t u64() { return le(8); }
  std::span<const std::uint8_t> take(std::uint64_t n) {
    if (!ok_ || n > s_.size() - pos_) {
      ok_ = false;
      return {};
    }
    auto r = s_.subspan(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return r;
  }
  std::string_view str() {
    auto b = take(u32());
    return {reinterpret_cast<const char*>(b.data()), b.size()};
  }
  std::span<const std::uint8_t> rest() { return take(s_.size() - pos_); }
  bool ok() const noexcept { return ok_; }
  std::size_t pos() const noexcept { return pos_; }
  std::size_t left() const noexcept { return s_.size() - pos_; }

 private:
  std::uint64_t le(int n) {
    auto b = take(static_cast<std::uint64_t>(n));
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < b.size(); ++i) v |= static_cast<std::uint64_t>(b[i]) << (8 * i);
    return v;
  }
  std::span<const std::uint8_t> s_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace pendant::mcap::detail
