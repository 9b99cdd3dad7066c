#pragma once
// Helpers shared by the road library's translation units; not part of the public contract.
#include <cmath>
#include <cstddef>
#include <locale>
#include <sstream>
#include <string>

#include "wheelload/road/road_profile.hpp"

namespace wheelload::road::detail {

/// Shortest-enough text for a number in an error message, independent of the global locale.
inline std::string fmt(double value) {
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out.precision(10);
  out << value;
  return out.str();
}

/// Largest grid we agree to allocate: 1e8 points is 800 MB per track, far beyond any real
/// use; a bigger request is a unit mistake (mm for m) and should fail loudly, not swap.
constexpr double kMaxGridPoints = 1e8;

/// Number of points of a uniform grid covering [0, length_m] at spacing_m: the grid ends at
/// or just past length_m. A length that is a whole number of spacings up to rounding
/// (1000 / 0.005) does not get an extra point. Both arguments must be > 0 and finite.
inline std::size_t grid_points(const char* context, double length_m, double spacing_m) {
  const double ratio = length_m / spacing_m;
  if (!(ratio + 1.0 <= kMaxGridPoints)) {
    std::ostringstream out;
    out.imbue(std::locale::classic());
    out << context << ": length_m/spacing_m = " << ratio << " grid cells is more than the "
        << kMaxGridPoints << " points allowed";
    throw ProfileError(out.str());
  }
  const double nearest = std::round(ratio);
  const double cells =
      std::fabs(ratio - nearest) <= 1e-9 * std::fmax(1.0, ratio) ? nearest : std::ceil(ratio);
  return static_cast<std::size_t>(cells < 1.0 ? 1.0 : cells) + 1;
}

}  // namespace wheelload::road::detail
