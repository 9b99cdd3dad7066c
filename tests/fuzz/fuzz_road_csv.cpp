// Fuzz target: read_profile_csv (host_sim/road) on an arbitrary file.
//
// Checked (abort on failure; an uncaught exception is reported by libFuzzer):
// - it either returns a profile or throws road::ProfileError whose message starts with the
//   file name (its contract: "file:line: ..." for malformed content), never anything else;
// - a profile it returns is usable: at least 2 samples per track, equal lengths, a finite
//   start, a positive finite spacing, a finite end after the start, finite elevations, and
//   reading it anywhere (before, inside, after, at the ends) gives finite values.
// Inputs that would make the reader resample onto more than 2 million points are skipped
// (returned -1: not kept): the reader accepts grids of up to 1e8 points (1.6 GB, its documented
// limit), which a three-line file can ask for; one mistyped distance (333329 for 3.833329) asks
// for 33 million points, 17 s under the sanitizers, past the 5 s timeout. The sanitizers'
// operator new cannot fail softly, so a cap on allocation would be a crash, not an error.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "wheelload/road/road_profile.hpp"

namespace wr = wheelload::road;

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

const std::string& scratch_path() {
  static const std::string path = [] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/wheelload-fuzz-road-" +
           std::to_string(static_cast<long>(getpid())) + ".csv";
  }();
  return path;
}

// A conservative estimate of the grid the reader would resample onto: the span of the
// distance column over its smallest step (at most 1 cm), from a quick parse of the text.
double grid_points_asked(const std::string& text) {
  std::size_t column = std::string::npos;
  double lo = HUGE_VAL, hi = -HUGE_VAL, last = NAN, step = 0.01;
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(begin, end - begin);
    begin = end + 1;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::vector<std::string> fields;
    for (std::size_t a = 0;;) {
      const std::size_t comma = line.find(',', a);
      fields.push_back(line.substr(a, comma == std::string::npos ? std::string::npos : comma - a));
      if (comma == std::string::npos) break;
      a = comma + 1;
    }
    if (column == std::string::npos) {
      for (std::size_t f = 0; f < fields.size(); ++f) {
        if (fields[f].find("distance_m") != std::string::npos) column = f;
      }
      if (column == std::string::npos) return 0.0;
      continue;
    }
    if (column >= fields.size()) continue;
    const double d = std::strtod(fields[column].c_str(), nullptr);
    if (!std::isfinite(d)) continue;
    lo = std::fmin(lo, d);
    hi = std::fmax(hi, d);
    if (std::isfinite(last) && d > last) step = std::fmin(step, d - last);
    last = d;
  }
  return hi > lo ? (hi - lo) / step : 0.0;
}

void check_finite(const wr::TrackSample& s) {
  check(std::isfinite(s.left_m) && std::isfinite(s.right_m) && std::isfinite(s.left_slope) &&
        std::isfinite(s.right_slope));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // (a span too large for a double is an error the reader reports before allocating anything)
  const double points = grid_points_asked(std::string(reinterpret_cast<const char*>(data), size));
  if (std::isfinite(points) && points > 2e6) return -1;
  const std::string& path = scratch_path();
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    check(f != nullptr);
    check(size == 0 || std::fwrite(data, 1, size, f) == size);
    check(std::fclose(f) == 0);
  }
  try {
    const wr::RoadProfile p = wr::read_profile_csv(path);
    check(p.left().size() >= 2 && p.left().size() == p.right().size());
    check(std::isfinite(p.start_m()));
    check(p.spacing_m() > 0.0 && std::isfinite(p.spacing_m()));
    check(std::isfinite(p.end_m()) && p.end_m() > p.start_m());
    for (std::size_t i = 0; i < p.left().size(); ++i) check(std::isfinite(p.left()[i]) && std::isfinite(p.right()[i]));
    const double span = p.end_m() - p.start_m();
    for (double x : {p.start_m() - 1.0, p.start_m(), p.start_m() + 0.37 * span, p.start_m() + 0.5 * p.spacing_m(),
                     p.end_m(), p.end_m() + 1.0}) {
      check_finite(p.at(x));
    }
  } catch (const wr::ProfileError& e) {
    const std::string what = e.what();
    check(what.rfind(path, 0) == 0);  // names the file
  }
  return 0;
}
