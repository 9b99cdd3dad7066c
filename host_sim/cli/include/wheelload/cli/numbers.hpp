#pragma once
/// The one rule for numbers on every tool's command line: plain decimal notation (optional
/// sign, digits, optional fraction and exponent; no hex, no "inf" or "nan"), the whole string
/// consumed, finite, and inside the option's range. Anything else is a one-line usage error
/// naming the option (CLI11 prefixes the option name to the validator's message).
#include <optional>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

namespace wheelload::cli {

/// The value of `text` under the rule, or std::nullopt with `why` saying what is wrong.
std::optional<double> parse_real(std::string_view text, double lo, double hi, std::string& why);
std::optional<long long> parse_integer(std::string_view text, long long lo, long long hi, std::string& why);

/// CLI11 validators applying the rule, for add_option(...)->check(Real(0, 10)).
CLI::Validator Real(double lo, double hi);
CLI::Validator Integer(long long lo, long long hi);

}  // namespace wheelload::cli
