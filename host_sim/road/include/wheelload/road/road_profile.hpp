#pragma once
/// Road profiles for the plant simulator: ISO 8608 synthetic tracks, CSV imports and single
/// events, sampled on a uniform distance grid and read back by interpolation.
///
/// Conventions: distance_m is measured along the path from the profile's origin, elevations
/// are in metres, positive up. "left" and "right" are the wheel paths facing forward.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace wheelload::road {

/// Error raised for a bad profile file or bad generator settings. what() names the file,
/// the line (1-based) and the field where that applies, e.g.
/// "profile.csv:17: column 'left_m': not a number: 'abc'".
class ProfileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Elevation of both tracks at one distance, and its slope (d elevation / d distance).
struct TrackSample {
  double left_m = 0.0;
  double right_m = 0.0;
  double left_slope = 0.0;   ///< m/m
  double right_slope = 0.0;  ///< m/m
};

/// A two-track profile on a uniform grid. Reading outside [start, end] returns the end
/// value (flat continuation) with zero slope, so a vehicle can start before the profile.
class RoadProfile {
 public:
  RoadProfile() = default;
  /// left and right must have the same size >= 2; spacing_m > 0.
  RoadProfile(double start_m, double spacing_m, std::vector<double> left_m,
              std::vector<double> right_m);

  /// Linear interpolation of elevation; slope is that of the grid cell holding distance_m.
  /// A NaN distance gives NaN in every field (rather than a plausible-looking elevation).
  TrackSample at(double distance_m) const;

  double start_m() const { return start_m_; }
  double end_m() const;
  double spacing_m() const { return spacing_m_; }
  const std::vector<double>& left() const { return left_; }
  const std::vector<double>& right() const { return right_; }

 private:
  double start_m_ = 0.0;
  double spacing_m_ = 1.0;
  std::vector<double> left_{0.0, 0.0};
  std::vector<double> right_{0.0, 0.0};
};

/// ISO 8608 road classes A..H with the class geometric-mean Gd(n0) (not the upper limit).
enum class Iso8608Class : std::uint8_t { A, B, C, D, E, F, G, H };

/// Parses "A".."H" (case-insensitive); throws ProfileError naming the bad text.
Iso8608Class parse_iso8608_class(const std::string& text);

/// Gd(n0) in m^3 at n0 = 0.1 cycles/m: A 16e-6, B 64e-6, ... H 262144e-6.
double iso8608_gd_n0_m3(Iso8608Class cls);

struct Iso8608Settings {
  Iso8608Class road_class = Iso8608Class::C;
  double length_m = 1000.0;     ///< profile length from start_m
  double start_m = -20.0;       ///< profile starts here (so trailing axles have road at t=0)
  double spacing_m = 0.005;     ///< grid spacing
  double n_min_cpm = 0.011;     ///< lowest spatial frequency, cycles/m
  double n_max_cpm = 4.0;       ///< highest spatial frequency, cycles/m
  int components = 400;         ///< cosines per track
  double waviness = 2.0;        ///< w in Gd(n) = Gd(n0) (n/n0)^-w
  double track_width_m = 1.9;   ///< lateral distance of the two wheel paths (coherence)
  std::uint64_t seed = 1;       ///< same seed, same profile, on every machine
};

/// Sum-of-cosines synthesis of both tracks; the right track is partly coherent with the left
/// (coherence falling with spatial frequency, see docs/model.md). Deterministic for a seed on
/// every platform (own PRNG, not std::uniform_real_distribution).
RoadProfile make_iso8608_profile(const Iso8608Settings& settings);

/// Reads a CSV with a header row naming the columns distance_m,left_m,right_m (any order,
/// extra columns ignored), '#' comment lines allowed. Distances must increase strictly;
/// a non-uniform grid is resampled at the smallest spacing found (at most 0.01 m), shrunk
/// slightly so that the grid ends exactly on the last distance. Throws ProfileError with
/// file:line and column on any malformed content ("PATH: ..." without a line if the file
/// cannot be opened).
RoadProfile read_profile_csv(const std::string& path);

/// A single event added on top of a profile.
struct RoadEvent {
  enum class Kind : std::uint8_t { Bump, Pothole, Step };
  enum class Track : std::uint8_t { Left, Right, Both };
  Kind kind = Kind::Bump;
  Track track = Track::Both;
  double position_m = 0.0;  ///< where the event starts
  double length_m = 0.5;    ///< bump/pothole: base length (half-cosine); step: ramp length
  double height_m = 0.05;   ///< bump: height; pothole: depth (positive number); step: rise (signed)
};

/// Adds the event in place (bump: +height half-cosine, pothole: -height, step: smooth
/// raised-cosine ramp to +height that stays). Events outside the profile are an error, as are
/// length_m <= 0, a bump/pothole shorter than two grid spacings or with height_m < 0; the
/// ProfileError names position_m. The profile is unchanged when it throws.
void add_event(RoadProfile& profile, const RoadEvent& event);

/// A flat profile covering [start_m, start_m + length_m].
RoadProfile make_flat_profile(double start_m, double length_m, double spacing_m = 0.01);

/// Spectral check used by tests and docs: estimated displacement PSD of a track in m^3
/// (one-sided, per cycle/m), averaged over the band [n_lo, n_hi] cycles/m.
double band_psd_m3(const std::vector<double>& track_m, double spacing_m, double n_lo_cpm,
                   double n_hi_cpm);

}  // namespace wheelload::road
