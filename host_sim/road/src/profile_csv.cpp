// CSV import of measured or externally generated two-track profiles.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "road_internal.hpp"
#include "wheelload/common/text.hpp"
#include "wheelload/road/road_profile.hpp"

namespace wheelload::road {

namespace {

using detail::fmt;

// Coarsest grid a non-uniform file is resampled on: finer than the tyre contact length, so
// linear interpolation of the resampled grid does not smooth away what the tyre would feel.
constexpr double kMaxResampleSpacingM = 0.01;
// Relative deviation of a sample position from the uniform grid that still counts as
// uniform: absorbs the rounding of distances printed with a finite number of decimals.
constexpr double kUniformTolerance = 1e-6;

// Largest elevation accepted: a relative road profile with the grade of a long climb stays far
// below it; 1e200 m (found by hand against the fuzz target's checks) drove the plant to NaN.
constexpr double kMaxElevation_m = 1000.0;

// A step between two rows larger than this many median steps, and than kMinSuspectStep_m, is
// taken for a mistyped distance (a real profile with a gap that long is not a road profile).
constexpr double kMaxStepOverMedian = 1000.0;
constexpr double kMinSuspectStep_m = 10.0;

constexpr const char* kColumnNames[3] = {"distance_m", "left_m", "right_m"};

std::string_view trim(std::string_view text) {
  const auto is_blank = [](char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
  };
  while (!text.empty() && is_blank(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_blank(text.back())) text.remove_suffix(1);
  return text;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t comma = line.find(',', begin);
    if (comma == std::string_view::npos) {
      fields.push_back(trim(line.substr(begin)));
      return fields;
    }
    fields.push_back(trim(line.substr(begin, comma - begin)));
    begin = comma + 1;
  }
}

class CsvContext {
 public:
  explicit CsvContext(const std::string& path) : path_(path) {}

  [[noreturn]] void fail(std::size_t line, const std::string& what) const {
    throw ProfileError(path_ + ":" + std::to_string(line) + ": " + what);
  }

  /// Whole-field number: from_chars is locale-independent and reports how much it consumed,
  /// so "1.5abc" or "1,5" is an error rather than a silent 1.5 (as with atof).
  double parse_number(std::size_t line, const char* column, std::string_view text) const {
    // Cut and escaped: a field of a corrupt file may be megabytes of binary.
    const std::string quoted = "'" + common::printable_excerpt(text) + "'";
    const std::string where = std::string("column '") + column + "': ";
    if (text.empty()) fail(line, where + "empty value");
    std::string_view digits = text;
    // from_chars does not take a leading '+', which spreadsheets sometimes write.
    if (digits.size() > 1 && digits.front() == '+' && digits[1] != '-' && digits[1] != '+') {
      digits.remove_prefix(1);
    }
    double value = 0.0;
    const char* first = digits.data();
    const char* last = digits.data() + digits.size();
    const auto [ptr, ec] = std::from_chars(first, last, value);
    if (ec == std::errc::result_out_of_range) fail(line, where + "number out of range: " + quoted);
    if (ec != std::errc() || ptr != last) fail(line, where + "not a number: " + quoted);
    if (!std::isfinite(value)) fail(line, where + "not a finite number: " + quoted);
    return value;
  }

 private:
  std::string path_;
};

}  // namespace

RoadProfile read_profile_csv(const std::string& path) {
  const CsvContext ctx(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ProfileError(path + ": cannot open the profile file for reading");
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw ProfileError(path + ": read error");
  // Spreadsheet exports often start with a UTF-8 byte order mark; it is not part of the name.
  if (content.compare(0, 3, "\xEF\xBB\xBF") == 0) content.erase(0, 3);

  std::vector<double> distance_m, left_m, right_m;
  std::size_t header_fields = 0;
  std::string header_text;
  std::size_t column_index[3] = {0, 0, 0};
  bool have_header = false;
  std::size_t line_no = 0;
  std::size_t previous_row_line = 0;
  std::vector<std::size_t> row_line;  // the file line of each data row, for messages

  std::string_view rest(content);
  while (!rest.empty()) {
    const std::size_t newline = rest.find('\n');
    std::string_view line = rest.substr(0, newline);
    rest = newline == std::string_view::npos ? std::string_view() : rest.substr(newline + 1);
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);  // CRLF files
    const std::string_view content_view = trim(line);
    if (content_view.empty() || content_view.front() == '#') continue;

    const std::vector<std::string_view> fields = split_fields(line);
    if (!have_header) {
      header_fields = fields.size();
      header_text = std::string(content_view);
      for (std::size_t c = 0; c < 3; ++c) {
        std::size_t found = 0;
        for (std::size_t f = 0; f < fields.size(); ++f) {
          if (fields[f] == kColumnNames[c]) {
            if (found++ > 0) {
              ctx.fail(line_no, std::string("header: column '") + kColumnNames[c] +
                                    "' appears more than once");
            }
            column_index[c] = f;
          }
        }
        if (found == 0) {
          ctx.fail(line_no, std::string("header: missing column '") + kColumnNames[c] +
                                "' (header is '" + header_text +
                                "'; need distance_m,left_m,right_m in any order)");
        }
      }
      have_header = true;
      continue;
    }

    if (fields.size() != header_fields) {
      ctx.fail(line_no, "expected " + std::to_string(header_fields) + " fields as in the header '" +
                            header_text + "', got " + std::to_string(fields.size()));
    }
    const double d = ctx.parse_number(line_no, kColumnNames[0], fields[column_index[0]]);
    const double l = ctx.parse_number(line_no, kColumnNames[1], fields[column_index[1]]);
    const double r = ctx.parse_number(line_no, kColumnNames[2], fields[column_index[2]]);
    // A road profile is elevations in metres: a value beyond any road on earth is a unit or a
    // typing error, and drives the plant to numbers that are no longer finite.
    for (int c = 1; c <= 2; ++c) {
      const double z = c == 1 ? l : r;
      if (std::fabs(z) > kMaxElevation_m) {
        ctx.fail(line_no, std::string("column '") + kColumnNames[c] + "': elevation " +
                              std::string(fields[column_index[static_cast<std::size_t>(c)]]) + " m is outside +-" +
                              fmt(kMaxElevation_m) + " m (a road profile is in metres)");
      }
    }
    if (!distance_m.empty() && !(d > distance_m.back())) {
      ctx.fail(line_no, "column 'distance_m': " + std::string(fields[column_index[0]]) +
                            " is not greater than the previous distance " + fmt(distance_m.back()) +
                            " (line " + std::to_string(previous_row_line) +
                            "); distances must increase strictly");
    }
    // The profile's slope must be a number too: two huge elevations of opposite sign, or a
    // huge step over a tiny distance, would give an infinite slope (and a NaN downstream).
    if (!distance_m.empty()) {
      const double run_m = d - distance_m.back();
      if (!std::isfinite(run_m)) {
        ctx.fail(line_no, "column 'distance_m': the step from the previous distance is too large to represent");
      }
      const char* steep = !std::isfinite((l - left_m.back()) / run_m)    ? kColumnNames[1]
                          : !std::isfinite((r - right_m.back()) / run_m) ? kColumnNames[2]
                                                                         : nullptr;
      if (steep != nullptr) {
        ctx.fail(line_no, std::string("column '") + steep + "': the slope from the previous row is too large to represent");
      }
    }
    distance_m.push_back(d);
    left_m.push_back(l);
    right_m.push_back(r);
    row_line.push_back(line_no);
    previous_row_line = line_no;
  }

  if (!have_header) {
    ctx.fail(line_no == 0 ? 1 : line_no, "no header row; need columns distance_m,left_m,right_m");
  }
  if (distance_m.size() < 2) {
    ctx.fail(line_no, "need at least 2 data rows, found " + std::to_string(distance_m.size()));
  }

  const std::size_t n = distance_m.size();
  const double first_m = distance_m.front();
  const double span_m = distance_m.back() - first_m;
  if (!std::isfinite(span_m)) ctx.fail(line_no, "column 'distance_m': the distances span more than a double can hold");
  const double uniform_spacing_m = span_m / static_cast<double>(n - 1);
  bool uniform = true;
  double min_spacing_m = span_m;
  for (std::size_t i = 1; i < n; ++i) {
    min_spacing_m = std::min(min_spacing_m, distance_m[i] - distance_m[i - 1]);
    const double expected_m = first_m + static_cast<double>(i) * uniform_spacing_m;
    if (std::fabs(distance_m[i] - expected_m) > kUniformTolerance * uniform_spacing_m) {
      uniform = false;
    }
  }
  if (uniform) {
    return RoadProfile(first_m, uniform_spacing_m, std::move(left_m), std::move(right_m));
  }

  // One distance mistyped (333329 for 3.833329) makes a single step far larger than all the
  // others: a profile hundreds of kilometres long, linearly interpolated over the gap and
  // resampled at 1 cm (gigabytes) that the simulator would drive without complaint. A step of
  // more than kMaxStepOverMedian median steps (and more than kMinSuspectStep_m) is refused.
  if (n >= 3) {
    std::vector<double> steps(n - 1);
    for (std::size_t i = 1; i < n; ++i) steps[i - 1] = distance_m[i] - distance_m[i - 1];
    std::vector<double> sorted = steps;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const double median_m = sorted[sorted.size() / 2];
    for (std::size_t i = 0; i < steps.size(); ++i) {
      if (steps[i] > kMinSuspectStep_m && steps[i] > kMaxStepOverMedian * median_m) {
        ctx.fail(row_line[i + 1], "column 'distance_m': " + fmt(distance_m[i + 1]) + " is " + fmt(steps[i]) +
                                      " m after the previous distance, more than " + fmt(kMaxStepOverMedian) +
                                      " times the median step " + fmt(median_m) + " m (a mistyped distance?)");
      }
    }
  }

  // Non-uniform: resample by linear interpolation on a grid no coarser than the finest input
  // spacing (so no input detail is lost) and than kMaxResampleSpacingM. The spacing is then
  // shrunk slightly so that the grid ends exactly on the last input distance.
  const double target_m = std::min(min_spacing_m, kMaxResampleSpacingM);
  if (span_m / target_m + 1.0 > detail::kMaxGridPoints) {
    ctx.fail(line_no, "column 'distance_m': resampling " + fmt(span_m) +
                          " m at the smallest spacing " + fmt(target_m) +
                          " m would need more than " + fmt(detail::kMaxGridPoints) + " points");
  }
  const std::size_t points = detail::grid_points("read_profile_csv", span_m, target_m);
  const double spacing_m = span_m / static_cast<double>(points - 1);
  std::vector<double> left_grid(points), right_grid(points);
  std::size_t cell = 0;
  for (std::size_t j = 0; j < points; ++j) {
    const double x_m =
        j + 1 == points ? distance_m.back() : first_m + static_cast<double>(j) * spacing_m;
    while (cell + 2 < n && distance_m[cell + 1] < x_m) ++cell;
    const double t = (x_m - distance_m[cell]) / (distance_m[cell + 1] - distance_m[cell]);
    left_grid[j] = left_m[cell] + t * (left_m[cell + 1] - left_m[cell]);
    right_grid[j] = right_m[cell] + t * (right_m[cell + 1] - right_m[cell]);
  }
  return RoadProfile(first_m, spacing_m, std::move(left_grid), std::move(right_grid));
}

}  // namespace wheelload::road
