#include "wheelload/hal/mcu/text.hpp"

namespace wheelload::hal::mcu {

TextBuffer& TextBuffer::append(char c) noexcept {
  if (size_ < kCapacity) {
    text_[size_++] = c;
    text_[size_] = '\0';
  } else {
    truncated_ = true;
  }
  return *this;
}

TextBuffer& TextBuffer::append(const char* text) noexcept {
  while (*text != '\0') {
    append(*text++);
  }
  return *this;
}

TextBuffer& TextBuffer::append_uint(std::uint64_t value) noexcept {
  char digits[20];  // 2^64 - 1 has 20 decimal digits
  std::size_t n = 0;
  do {
    digits[n++] = static_cast<char>('0' + value % 10u);
    value /= 10u;
  } while (value != 0);
  while (n > 0) {
    append(digits[--n]);
  }
  return *this;
}

TextBuffer& TextBuffer::append_int(std::int64_t value) noexcept {
  if (value < 0) {
    append('-');
    // Negate in unsigned arithmetic so that INT64_MIN does not overflow.
    return append_uint(0u - static_cast<std::uint64_t>(value));
  }
  return append_uint(static_cast<std::uint64_t>(value));
}

TextBuffer& TextBuffer::append_hex(std::uint32_t value) noexcept {
  static constexpr char kDigits[] = "0123456789abcdef";
  append("0x");
  for (int shift = 28; shift >= 0; shift -= 4) {
    append(kDigits[(value >> shift) & 0xFu]);
  }
  return *this;
}

TextBuffer& TextBuffer::append_fixed(float value, unsigned decimals) noexcept {
  if (value != value) {
    return append("nan");
  }
  if (value < 0.0f) {
    append('-');
    value = -value;
  }
  if (value > 3.4e38f) {
    return append("inf");
  }
  if (value >= 1e9f) {
    return append("out-of-range");
  }
  if (decimals > 9) {
    decimals = 9;
  }
  std::uint64_t scale = 1;
  for (unsigned i = 0; i < decimals; ++i) {
    scale *= 10u;
  }
  // The integer and fractional parts are scaled separately so that the rounding happens on the
  // fraction only; float has ~7 significant digits, extra decimals just show float's own error.
  const auto whole = static_cast<std::uint64_t>(value);
  const float fraction = value - static_cast<float>(whole);
  auto scaled = static_cast<std::uint64_t>(fraction * static_cast<float>(scale) + 0.5f);
  std::uint64_t integer_part = whole;
  if (scaled >= scale) {  // the fraction rounded up to the next integer
    scaled -= scale;
    ++integer_part;
  }
  append_uint(integer_part);
  if (decimals > 0) {
    append('.');
    for (std::uint64_t digit = scale / 10u; digit > 0; digit /= 10u) {
      append(static_cast<char>('0' + (scaled / digit) % 10u));
    }
  }
  return *this;
}

void TextBuffer::clear() noexcept {
  size_ = 0;
  truncated_ = false;
  text_[0] = '\0';
}

}  // namespace wheelload::hal::mcu
