#include "wheelload/cli/numbers.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>

namespace wheelload::cli {
namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// Plain decimal: [+-] digits [. digits] [e [+-] digits], at least one mantissa digit. Checked by
// hand because strtod also takes hex ("0x10"), "inf", "nan" and leading blanks.
bool is_plain_decimal(std::string_view s) {
  std::size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  std::size_t digits = 0;
  while (i < s.size() && is_digit(s[i])) ++i, ++digits;
  if (i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && is_digit(s[i])) ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    std::size_t exp_digits = 0;
    while (i < s.size() && is_digit(s[i])) ++i, ++exp_digits;
    if (exp_digits == 0) return false;
  }
  return i == s.size();
}

std::string quoted(std::string_view s) { return fmt::format("'{}'", s.size() > 40 ? std::string(s.substr(0, 40)) + "..." : std::string(s)); }

}  // namespace

std::optional<double> parse_real(std::string_view text, double lo, double hi, std::string& why) {
  if (!is_plain_decimal(text)) {
    why = fmt::format("{} is not a decimal number", quoted(text));
    return std::nullopt;
  }
  const std::string copy(text);
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(copy.c_str(), &end);
  if (end != copy.c_str() + copy.size() || !std::isfinite(v) || errno == ERANGE) {
    why = fmt::format("{} is out of the range of a number", quoted(text));
    return std::nullopt;
  }
  if (v < lo || v > hi) {
    why = fmt::format("{} is outside [{:g}, {:g}]", quoted(text), lo, hi);
    return std::nullopt;
  }
  return v;
}

std::optional<long long> parse_integer(std::string_view text, long long lo, long long hi, std::string& why) {
  std::string_view digits = text;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);  // from_chars takes '-' only
  long long v = 0;
  const auto res = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (digits.empty() || res.ec == std::errc::invalid_argument || res.ptr != digits.data() + digits.size() ||
      (!digits.empty() && digits.front() == '-' && digits.size() == 1)) {
    why = fmt::format("{} is not a whole number", quoted(text));
    return std::nullopt;
  }
  if (res.ec == std::errc::result_out_of_range || v < lo || v > hi) {
    why = fmt::format("{} is outside [{}, {}]", quoted(text), lo, hi);
    return std::nullopt;
  }
  return v;
}

CLI::Validator Real(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) {
        std::string why;
        return parse_real(s, lo, hi, why) ? std::string() : why;
      },
      fmt::format("NUMBER in [{:g}, {:g}]", lo, hi));
}

CLI::Validator Integer(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) {
        std::string why;
        return parse_integer(s, lo, hi, why) ? std::string() : why;
      },
      fmt::format("INTEGER in [{}, {}]", lo, hi));
}

}  // namespace wheelload::cli
