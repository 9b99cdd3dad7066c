#pragma once
/// Number formatting without printf: newlib's printf family can reach malloc (stdio buffers,
/// _dtoa's Bigints), which the MCU images refuse at link time (heap_guard.cpp).

#include <cstddef>
#include <cstdint>

namespace wheelload::hal::mcu {

/// A line of text in a fixed buffer. Appends never write past the buffer: what does not fit is
/// dropped and truncated() turns true. The buffer is always NUL-terminated.
class TextBuffer {
 public:
  /// Characters the buffer holds, not counting the terminating NUL.
  static constexpr std::size_t kCapacity = 159;

  TextBuffer& append(const char* text) noexcept;
  TextBuffer& append(char c) noexcept;
  /// Decimal, no leading zeros.
  TextBuffer& append_uint(std::uint64_t value) noexcept;
  /// Decimal with a leading '-' for negative values.
  TextBuffer& append_int(std::int64_t value) noexcept;
  /// "0x" and eight hex digits.
  TextBuffer& append_hex(std::uint32_t value) noexcept;
  /// Fixed-point decimal with `decimals` digits after the point (at most 9), rounded half away
  /// from zero: append_fixed(-1.23456f, 3) gives "-1.235". Prints "nan", "inf", "-inf", and
  /// "out-of-range" for magnitudes at or above 1e9.
  TextBuffer& append_fixed(float value, unsigned decimals) noexcept;

  const char* c_str() const noexcept { return text_; }
  std::size_t size() const noexcept { return size_; }
  bool truncated() const noexcept { return truncated_; }
  void clear() noexcept;

 private:
  char text_[kCapacity + 1] = {};
  std::size_t size_ = 0;
  bool truncated_ = false;
};

}  // namespace wheelload::hal::mcu
