// Behaviour of the road library: ISO 8608 synthesis (spectrum, class scaling, determinism,
// left/right coherence), interpolation, events, CSV import and the PSD estimate itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "wheelload/road/road_profile.hpp"

namespace wr = wheelload::road;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// ISO 8608 displacement PSD of a class at n (cycles/m), w = 2, from the standard's numbers.
double iso_gd_m3(double gd_n0_m3, double n_cpm) { return gd_n0_m3 * std::pow(n_cpm / 0.1, -2.0); }

double mean(const std::vector<double>& v) {
  double sum = 0.0;
  for (const double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

double variance(const std::vector<double>& v) {
  const double m = mean(v);
  double sum = 0.0;
  for (const double x : v) sum += (x - m) * (x - m);
  return sum / static_cast<double>(v.size());
}

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const double ma = mean(a), mb = mean(b);
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

/// Centred moving average over `window` samples; only the fully covered part is returned
/// (size - window + 1 values), so there is no edge effect.
std::vector<double> moving_average(const std::vector<double>& v, std::size_t window) {
  std::vector<double> out;
  out.reserve(v.size() - window + 1);
  double sum = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    sum += v[i];
    if (i >= window) sum -= v[i - window];
    if (i + 1 >= window) out.push_back(sum / static_cast<double>(window));
  }
  return out;
}

/// v minus its centred moving average, aligned with moving_average's output.
std::vector<double> minus_moving_average(const std::vector<double>& v, std::size_t window) {
  const std::vector<double> smooth = moving_average(v, window);
  std::vector<double> out(smooth.size());
  for (std::size_t i = 0; i < smooth.size(); ++i) out[i] = v[i + window / 2] - smooth[i];
  return out;
}

/// A fresh directory for one test's files, removed afterwards.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("wheelload_road_" + std::string(info->name()) + "_" +
             std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()) + "_" +
             std::to_string(counter++));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string write(const std::string& name, const std::string& content) const {
    const std::string file = (path_ / name).string();
    std::ofstream out(file, std::ios::binary);
    out << content;
    return file;
  }

 private:
  std::filesystem::path path_;
};

/// The message of the ProfileError thrown by reading `path`, or "" if none was thrown.
std::string csv_error(const std::string& path) {
  try {
    wr::read_profile_csv(path);
  } catch (const wr::ProfileError& e) {
    return e.what();
  }
  return "";
}

void expect_contains(const std::string& text, std::initializer_list<std::string> parts) {
  EXPECT_FALSE(text.empty()) << "expected a ProfileError";
  for (const auto& part : parts) {
    EXPECT_NE(text.find(part), std::string::npos) << "'" << part << "' not in: " << text;
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------
// ISO 8608 classes

TEST(Iso8608Class, GeometricMeansOfTheStandard) {
  // GIVEN the class geometric means of ISO 8608 in 1e-6 m^3 (not the upper class limits)
  const double expected_1e6[] = {16, 64, 256, 1024, 4096, 16384, 65536, 262144};
  const char* names[] = {"A", "B", "C", "D", "E", "F", "G", "H"};
  for (int i = 0; i < 8; ++i) {
    // WHEN a class is parsed from its letter and looked up
    const wr::Iso8608Class cls = wr::parse_iso8608_class(names[i]);
    // THEN the value is the geometric mean
    EXPECT_DOUBLE_EQ(wr::iso8608_gd_n0_m3(cls), expected_1e6[i] * 1e-6) << names[i];
  }
}

TEST(Iso8608Class, ParseIsCaseInsensitiveAndRejectsOtherText) {
  // GIVEN lower-case letters THEN they parse like upper case
  EXPECT_EQ(wr::parse_iso8608_class("c"), wr::Iso8608Class::C);
  EXPECT_EQ(wr::parse_iso8608_class("h"), wr::Iso8608Class::H);
  // GIVEN text that is no class THEN the error names it
  for (const std::string bad : {"I", "", "AB", " C", "3"}) {
    try {
      wr::parse_iso8608_class(bad);
      ADD_FAILURE() << "no error for '" << bad << "'";
    } catch (const wr::ProfileError& e) {
      EXPECT_NE(std::string(e.what()).find("'" + bad + "'"), std::string::npos) << e.what();
    }
  }
}

// ---------------------------------------------------------------------------------------
// Synthesis

class Iso8608Spectrum : public ::testing::TestWithParam<wr::Iso8608Class> {};

TEST_P(Iso8608Spectrum, BandPsdMatchesGdWithin35Percent) {
  // GIVEN default profiles of one class from three seeds (the estimate of a 1 km profile
  // scatters by about 15 % at 0.05 cycles/m; three seeds bring that well inside the band)
  wr::Iso8608Settings settings;
  settings.road_class = GetParam();
  const double gd_n0_m3 = wr::iso8608_gd_n0_m3(settings.road_class);
  const double n_cpm[] = {0.05, 0.1, 0.5, 1.0};
  const int seeds = 3;
  double sum_left[4] = {}, sum_right[4] = {};
  for (int s = 0; s < seeds; ++s) {
    settings.seed =
        100 + 10 * static_cast<std::uint64_t>(settings.road_class) + static_cast<std::uint64_t>(s);
    const wr::RoadProfile profile = wr::make_iso8608_profile(settings);
    // WHEN the PSD is estimated in bands a factor sqrt(2) either side of n
    for (int b = 0; b < 4; ++b) {
      const double lo = n_cpm[b] / std::sqrt(2.0), hi = n_cpm[b] * std::sqrt(2.0);
      sum_left[b] += wr::band_psd_m3(profile.left(), profile.spacing_m(), lo, hi);
      sum_right[b] += wr::band_psd_m3(profile.right(), profile.spacing_m(), lo, hi);
    }
  }
  // THEN each track, alone, has the class PSD at every band centre
  for (int b = 0; b < 4; ++b) {
    const double gd = iso_gd_m3(gd_n0_m3, n_cpm[b]);
    EXPECT_NEAR(sum_left[b] / seeds / gd, 1.0, 0.35) << "left, n = " << n_cpm[b];
    EXPECT_NEAR(sum_right[b] / seeds / gd, 1.0, 0.35) << "right, n = " << n_cpm[b];
  }
}

INSTANTIATE_TEST_SUITE_P(Classes, Iso8608Spectrum,
                         ::testing::Values(wr::Iso8608Class::A, wr::Iso8608Class::C,
                                           wr::Iso8608Class::E),
                         [](const ::testing::TestParamInfo<wr::Iso8608Class>& param_info) {
                           return std::string(
                               1, static_cast<char>('A' + static_cast<int>(param_info.param)));
                         });

TEST(Iso8608Synthesis, ClassDHasSixteenTimesTheVarianceOfClassB) {
  // GIVEN class B and class D profiles with otherwise equal settings
  wr::Iso8608Settings settings;
  settings.length_m = 500.0;
  settings.seed = 42;
  settings.road_class = wr::Iso8608Class::B;
  const wr::RoadProfile b = wr::make_iso8608_profile(settings);
  settings.road_class = wr::Iso8608Class::D;
  const wr::RoadProfile d = wr::make_iso8608_profile(settings);
  // WHEN their variances are compared THEN D is 16 times B (two classes of x4 in PSD)
  EXPECT_NEAR(variance(d.left()) / variance(b.left()), 16.0, 16.0 * 0.2);
  EXPECT_NEAR(variance(d.right()) / variance(b.right()), 16.0, 16.0 * 0.2);
}

TEST(Iso8608Synthesis, GridFollowsTheSettings) {
  // GIVEN settings with a start before the origin
  wr::Iso8608Settings settings;
  settings.start_m = -5.0;
  settings.length_m = 50.0;
  settings.spacing_m = 0.01;
  // WHEN a profile is made
  const wr::RoadProfile p = wr::make_iso8608_profile(settings);
  // THEN it covers [start, start + length] at the spacing
  EXPECT_DOUBLE_EQ(p.start_m(), -5.0);
  EXPECT_DOUBLE_EQ(p.spacing_m(), 0.01);
  EXPECT_NEAR(p.end_m(), 45.0, 1e-9);
  EXPECT_EQ(p.left().size(), 5001u);
  EXPECT_EQ(p.right().size(), 5001u);
}

TEST(Iso8608Synthesis, SameSeedSameProfileOtherSeedOtherProfile) {
  // GIVEN two profiles from seed 7 and one from seed 8
  wr::Iso8608Settings settings;
  settings.length_m = 200.0;
  settings.seed = 7;
  const wr::RoadProfile first = wr::make_iso8608_profile(settings);
  const wr::RoadProfile again = wr::make_iso8608_profile(settings);
  settings.seed = 8;
  const wr::RoadProfile other = wr::make_iso8608_profile(settings);
  // THEN the same seed repeats bit for bit
  EXPECT_EQ(first.left(), again.left());
  EXPECT_EQ(first.right(), again.right());
  // AND another seed differs by about the profile's own size, not by rounding
  double max_diff_m = 0.0;
  for (std::size_t i = 0; i < first.left().size(); ++i) {
    max_diff_m = std::max(max_diff_m, std::fabs(first.left()[i] - other.left()[i]));
  }
  EXPECT_GT(max_diff_m, std::sqrt(variance(first.left())));
}

TEST(Iso8608Synthesis, TracksAreCoherentAtLongWavelengthsOnly) {
  // GIVEN a default class C profile (track width 1.9 m)
  wr::Iso8608Settings settings;
  settings.seed = 3;
  const wr::RoadProfile p = wr::make_iso8608_profile(settings);
  const auto per_m = static_cast<std::size_t>(std::lround(1.0 / p.spacing_m()));
  // WHEN the tracks are low-passed by a 20 m moving average
  const double r_long =
      correlation(moving_average(p.left(), 20 * per_m), moving_average(p.right(), 20 * per_m));
  // AND high-passed by subtracting a 0.5 m moving average (which keeps mostly wavelengths
  // below 1 m: its response at 1 m wavelength is already down to a third)
  const double r_short = correlation(minus_moving_average(p.left(), per_m / 2),
                                     minus_moving_average(p.right(), per_m / 2));
  // THEN long waves lift both wheels together and short ones are unrelated
  EXPECT_GT(r_long, 0.7);
  EXPECT_LT(std::fabs(r_short), 0.3);
}

TEST(Iso8608Synthesis, BadSettingsAreRejectedByName) {
  // GIVEN settings with one bad field each THEN the error names that field
  auto error_for = [](wr::Iso8608Settings s) -> std::string {
    try {
      wr::make_iso8608_profile(s);
    } catch (const wr::ProfileError& e) {
      return e.what();
    }
    return "";
  };
  wr::Iso8608Settings s;
  s.spacing_m = 0.0;
  expect_contains(error_for(s), {"spacing_m"});
  s = {};
  s.length_m = -1.0;
  expect_contains(error_for(s), {"length_m"});
  s = {};
  s.n_max_cpm = s.n_min_cpm;
  expect_contains(error_for(s), {"n_max_cpm"});
  s = {};
  s.spacing_m = 0.2;  // Nyquist 2.5 cycles/m, below the default n_max of 4
  expect_contains(error_for(s), {"n_max_cpm", "Nyquist"});
  s = {};
  s.components = 0;
  expect_contains(error_for(s), {"components"});
}

// ---------------------------------------------------------------------------------------
// RoadProfile

TEST(RoadProfile, InterpolatesExactlyOnALinearRamp) {
  // GIVEN a ramp rising 0.02 m per m on the left and falling 0.01 m per m on the right
  const double start_m = 3.0, spacing_m = 0.25;
  std::vector<double> left, right;
  for (int i = 0; i < 41; ++i) {
    left.push_back(0.02 * spacing_m * i);
    right.push_back(1.0 - 0.01 * spacing_m * i);
  }
  const wr::RoadProfile p(start_m, spacing_m, left, right);
  EXPECT_DOUBLE_EQ(p.end_m(), 13.0);
  // WHEN read between and on grid points THEN elevation and slope are those of the ramp
  for (double d = 3.0; d <= 13.0; d += 0.37) {
    const wr::TrackSample s = p.at(d);
    EXPECT_NEAR(s.left_m, 0.02 * (d - start_m), 1e-12) << d;
    EXPECT_NEAR(s.right_m, 1.0 - 0.01 * (d - start_m), 1e-12) << d;
    EXPECT_NEAR(s.left_slope, 0.02, 1e-12) << d;
    EXPECT_NEAR(s.right_slope, -0.01, 1e-12) << d;
  }
  const wr::TrackSample at_end = p.at(13.0);
  EXPECT_NEAR(at_end.left_m, 0.2, 1e-12);
  EXPECT_NEAR(at_end.left_slope, 0.02, 1e-12);
}

TEST(RoadProfile, OutsideTheGridItIsFlatAtTheEndValue) {
  // GIVEN a ramp from 3 m to 13 m
  const wr::RoadProfile p(3.0, 5.0, {0.1, 0.2, 0.3}, {-0.1, -0.2, -0.3});
  // WHEN read before the start THEN the first value with zero slope
  const wr::TrackSample before = p.at(-100.0);
  EXPECT_DOUBLE_EQ(before.left_m, 0.1);
  EXPECT_DOUBLE_EQ(before.right_m, -0.1);
  EXPECT_DOUBLE_EQ(before.left_slope, 0.0);
  EXPECT_DOUBLE_EQ(before.right_slope, 0.0);
  // WHEN read past the end THEN the last value with zero slope
  const wr::TrackSample after = p.at(13.5);
  EXPECT_DOUBLE_EQ(after.left_m, 0.3);
  EXPECT_DOUBLE_EQ(after.right_m, -0.3);
  EXPECT_DOUBLE_EQ(after.left_slope, 0.0);
  EXPECT_DOUBLE_EQ(after.right_slope, 0.0);
}

TEST(RoadProfile, RejectsInconsistentGrids) {
  EXPECT_THROW(wr::RoadProfile(0.0, 0.1, {0.0, 0.0}, {0.0}), wr::ProfileError);
  EXPECT_THROW(wr::RoadProfile(0.0, 0.1, {0.0}, {0.0}), wr::ProfileError);
  EXPECT_THROW(wr::RoadProfile(0.0, 0.0, {0.0, 0.0}, {0.0, 0.0}), wr::ProfileError);
  EXPECT_THROW(wr::RoadProfile(0.0, -1.0, {0.0, 0.0}, {0.0, 0.0}), wr::ProfileError);
}

TEST(RoadProfile, FlatProfileCoversTheRequestedRange) {
  const wr::RoadProfile p = wr::make_flat_profile(-20.0, 100.0, 0.01);
  EXPECT_DOUBLE_EQ(p.start_m(), -20.0);
  EXPECT_NEAR(p.end_m(), 80.0, 1e-9);
  EXPECT_DOUBLE_EQ(p.spacing_m(), 0.01);
  for (const double h : p.left()) ASSERT_EQ(h, 0.0);
  for (const double h : p.right()) ASSERT_EQ(h, 0.0);
}

// ---------------------------------------------------------------------------------------
// Events

namespace {

/// First and last distance where a track differs from zero.
std::pair<double, double> support_m(const wr::RoadProfile& p, const std::vector<double>& track) {
  double first = NAN, last = NAN;
  for (std::size_t i = 0; i < track.size(); ++i) {
    if (track[i] != 0.0) {
      const double x = p.start_m() + static_cast<double>(i) * p.spacing_m();
      if (std::isnan(first)) first = x;
      last = x;
    }
  }
  return {first, last};
}

}  // namespace

TEST(RoadEvents, BumpHasItsHeightAndLength) {
  // GIVEN a flat road and a 0.5 m long, 40 mm bump at 2 m on both tracks
  wr::RoadProfile p = wr::make_flat_profile(0.0, 10.0, 0.01);
  wr::RoadEvent bump;
  bump.kind = wr::RoadEvent::Kind::Bump;
  bump.position_m = 2.0;
  bump.length_m = 0.5;
  bump.height_m = 0.04;
  // WHEN it is added
  wr::add_event(p, bump);
  // THEN the peak is 40 mm in the middle and the bump occupies [2, 2.5] m
  EXPECT_NEAR(*std::max_element(p.left().begin(), p.left().end()), 0.04, 1e-12);
  EXPECT_NEAR(p.at(2.25).left_m, 0.04, 1e-12);
  EXPECT_NEAR(p.at(2.25).right_m, 0.04, 1e-12);
  const auto [first, last] = support_m(p, p.left());
  EXPECT_GE(first, 2.0 - 1e-9);
  EXPECT_LE(last, 2.5 + 1e-9);
  // (the shape is zero at both ends, so the first and last nonzero samples are one cell in)
  EXPECT_LE(first, 2.0 + 1.5 * p.spacing_m());
  EXPECT_GE(last, 2.5 - 1.5 * p.spacing_m());
  // AND it is smooth: half height at a quarter of the length
  EXPECT_NEAR(p.at(2.125).left_m, 0.02, 1e-12);
  EXPECT_EQ(p.at(1.0).left_m, 0.0);
  EXPECT_EQ(p.at(3.0).left_m, 0.0);
}

TEST(RoadEvents, PotholeGoesDownByItsDepth) {
  // GIVEN a flat road and a 30 mm deep, 0.4 m pothole at 5 m
  wr::RoadProfile p = wr::make_flat_profile(0.0, 10.0, 0.01);
  wr::RoadEvent hole;
  hole.kind = wr::RoadEvent::Kind::Pothole;
  hole.position_m = 5.0;
  hole.length_m = 0.4;
  hole.height_m = 0.03;
  // WHEN it is added THEN the lowest point is 30 mm down, in the middle
  wr::add_event(p, hole);
  EXPECT_NEAR(*std::min_element(p.right().begin(), p.right().end()), -0.03, 1e-12);
  EXPECT_NEAR(p.at(5.2).right_m, -0.03, 1e-12);
  EXPECT_LE(*std::max_element(p.right().begin(), p.right().end()), 0.0);
  EXPECT_EQ(p.at(5.5).right_m, 0.0);
}

TEST(RoadEvents, StepRampsToItsRiseAndStays) {
  // GIVEN a flat road and a 25 mm step ramping over 0.2 m from 4 m
  wr::RoadProfile p = wr::make_flat_profile(0.0, 10.0, 0.01);
  wr::RoadEvent step;
  step.kind = wr::RoadEvent::Kind::Step;
  step.position_m = 4.0;
  step.length_m = 0.2;
  step.height_m = 0.025;
  // WHEN it is added
  wr::add_event(p, step);
  // THEN the road is unchanged before, half way up mid-ramp, and at the rise to the end
  EXPECT_EQ(p.at(3.9).left_m, 0.0);
  EXPECT_NEAR(p.at(4.1).left_m, 0.0125, 1e-12);
  EXPECT_NEAR(p.at(4.2).left_m, 0.025, 1e-12);
  EXPECT_NEAR(p.left().back(), 0.025, 1e-12);
  EXPECT_NEAR(p.at(50.0).right_m, 0.025, 1e-12);
  // AND the ramp never overshoots
  EXPECT_LE(*std::max_element(p.left().begin(), p.left().end()), 0.025 + 1e-15);
}

TEST(RoadEvents, OneTrackEventLeavesTheOtherTrackUntouched) {
  // GIVEN a rough road
  wr::Iso8608Settings settings;
  settings.start_m = 0.0;
  settings.length_m = 30.0;
  const wr::RoadProfile original = wr::make_iso8608_profile(settings);
  // WHEN a bump is put on the left only and a step on the right only
  wr::RoadProfile left_bump = original;
  wr::RoadEvent bump;
  bump.track = wr::RoadEvent::Track::Left;
  bump.position_m = 10.0;
  wr::add_event(left_bump, bump);
  wr::RoadProfile right_step = original;
  wr::RoadEvent step;
  step.kind = wr::RoadEvent::Kind::Step;
  step.track = wr::RoadEvent::Track::Right;
  step.position_m = 10.0;
  wr::add_event(right_step, step);
  // THEN the other track is bit for bit the original and the chosen one changed
  EXPECT_EQ(left_bump.right(), original.right());
  EXPECT_NE(left_bump.left(), original.left());
  EXPECT_EQ(right_step.left(), original.left());
  EXPECT_NE(right_step.right(), original.right());
}

TEST(RoadEvents, EventsOutsideTheProfileOrWithoutLengthAreErrors) {
  // GIVEN a 10 m profile from 0 m
  wr::RoadProfile p = wr::make_flat_profile(0.0, 10.0, 0.01);
  auto error_for = [&](double position_m, double length_m) -> std::string {
    wr::RoadEvent e;
    e.position_m = position_m;
    e.length_m = length_m;
    try {
      wr::add_event(p, e);
    } catch (const wr::ProfileError& err) {
      return err.what();
    }
    return "";
  };
  // THEN events starting before, ending after, or of no length are refused by position
  expect_contains(error_for(-0.1, 0.5), {"position_m"});
  expect_contains(error_for(9.8, 0.5), {"position_m"});
  expect_contains(error_for(20.0, 0.5), {"position_m"});
  expect_contains(error_for(5.0, 0.0), {"position_m", "length_m"});
  expect_contains(error_for(5.0, -1.0), {"position_m", "length_m"});
  // AND the profile was left as it was
  for (const double h : p.left()) ASSERT_EQ(h, 0.0);
  // AND an event ending exactly at the end is fine
  EXPECT_EQ(error_for(9.5, 0.5), "");
}

// ---------------------------------------------------------------------------------------
// CSV import

TEST(ProfileCsv, RoundTripOfAWrittenProfile) {
  // GIVEN a rough profile written as CSV at full precision
  TempDir dir;
  wr::Iso8608Settings settings;
  settings.length_m = 20.0;
  settings.spacing_m = 0.01;
  const wr::RoadProfile original = wr::make_iso8608_profile(settings);
  std::string text = "distance_m,left_m,right_m\n";
  char line[128];
  for (std::size_t i = 0; i < original.left().size(); ++i) {
    std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g\n",
                  original.start_m() + static_cast<double>(i) * original.spacing_m(),
                  original.left()[i], original.right()[i]);
    text += line;
  }
  const std::string path = dir.write("round_trip.csv", text);
  // WHEN it is read back
  const wr::RoadProfile read = wr::read_profile_csv(path);
  // THEN grid and elevations are those written
  EXPECT_NEAR(read.start_m(), original.start_m(), 1e-12);
  EXPECT_NEAR(read.spacing_m(), original.spacing_m(), 1e-12);
  EXPECT_EQ(read.left(), original.left());
  EXPECT_EQ(read.right(), original.right());
}

TEST(ProfileCsv, AcceptsCommentsBlankLinesCrlfAnyColumnOrderAndExtraColumns) {
  // GIVEN a file with comments, blank lines, CRLF, padded fields, reordered and extra columns
  TempDir dir;
  const std::string path = dir.write("messy.csv",
                                     "# exported by a profilometer\r\n"
                                     "\r\n"
                                     " right_m , speed_kmh,distance_m ,left_m\r\n"
                                     "0.003, 50, 10.0, 0.001\r\n"
                                     "   # a comment between rows\r\n"
                                     "+0.004,50,10.5,-0.002\r\n"
                                     "\r\n"
                                     "0.005 ,51,11.0, 1e-3\r\n");
  // WHEN it is read
  const wr::RoadProfile p = wr::read_profile_csv(path);
  // THEN the three rows are on a 0.5 m grid from 10 m, columns matched by name
  EXPECT_DOUBLE_EQ(p.start_m(), 10.0);
  EXPECT_DOUBLE_EQ(p.spacing_m(), 0.5);
  EXPECT_EQ(p.left(), (std::vector<double>{0.001, -0.002, 0.001}));
  EXPECT_EQ(p.right(), (std::vector<double>{0.003, 0.004, 0.005}));
}

TEST(ProfileCsv, NonUniformGridIsResampledLinearly) {
  // GIVEN samples of a parabola at uneven distances, the closest 0.02 m apart
  TempDir dir;
  const std::vector<double> x = {1.0, 1.05, 1.07, 1.2, 1.5, 2.0};
  auto left_of = [](double d) { return 0.1 * (d - 1.0) * (d - 1.0); };
  auto right_of = [](double d) { return 0.02 - 0.01 * d; };
  std::string text = "distance_m,left_m,right_m\n";
  char line[128];
  for (const double d : x) {
    std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g\n", d, left_of(d), right_of(d));
    text += line;
  }
  const std::string path = dir.write("uneven.csv", text);
  // WHEN it is read
  const wr::RoadProfile p = wr::read_profile_csv(path);
  // THEN the grid spans the same distances at no more than min(0.02, 0.01) = 0.01 m
  EXPECT_DOUBLE_EQ(p.start_m(), 1.0);
  EXPECT_NEAR(p.end_m(), 2.0, 1e-12);
  EXPECT_LE(p.spacing_m(), 0.01 + 1e-15);
  EXPECT_GT(p.spacing_m(), 0.005);
  // AND each grid value is the straight-line interpolation between the two input samples
  for (std::size_t j = 0; j < p.left().size(); ++j) {
    const double d = p.start_m() + static_cast<double>(j) * p.spacing_m();
    std::size_t i = 0;
    while (i + 2 < x.size() && x[i + 1] < d) ++i;
    const double t = (d - x[i]) / (x[i + 1] - x[i]);
    const double expected_left = left_of(x[i]) + t * (left_of(x[i + 1]) - left_of(x[i]));
    ASSERT_NEAR(p.left()[j], expected_left, 1e-12) << "d = " << d;
    ASSERT_NEAR(p.right()[j], right_of(d), 1e-12) << "d = " << d;
  }
  // AND the input samples themselves are kept (they fall on the 0.01 m grid)
  for (const double d : x) EXPECT_NEAR(p.at(d).left_m, left_of(d), 1e-12) << d;
}

TEST(ProfileCsv, FineNonUniformGridKeepsItsSmallestSpacing) {
  // GIVEN uneven samples whose closest pair is 4 mm apart
  TempDir dir;
  const std::string path = dir.write("fine.csv",
                                     "distance_m,left_m,right_m\n"
                                     "0,0,0\n0.004,0.001,0\n0.1,0.002,0\n0.3,0,0\n");
  // WHEN read THEN the resampled grid is no coarser than 4 mm
  const wr::RoadProfile p = wr::read_profile_csv(path);
  EXPECT_LE(p.spacing_m(), 0.004 + 1e-15);
  EXPECT_NEAR(p.end_m(), 0.3, 1e-12);
  EXPECT_NEAR(p.at(0.004).left_m, 0.001, 1e-12);
}

TEST(ProfileCsv, MissingColumnNamesFileLineAndColumn) {
  // GIVEN a header without right_m after a comment line
  TempDir dir;
  const std::string path =
      dir.write("missing.csv", "# no right track\ndistance_m,left_m\n0,0\n1,0\n");
  // THEN the error names the file, the header's line and the missing column
  expect_contains(csv_error(path), {path + ":2:", "right_m"});
}

TEST(ProfileCsv, DuplicateColumnIsAnError) {
  TempDir dir;
  const std::string path =
      dir.write("dup.csv", "distance_m,left_m,right_m,left_m\n0,0,0,0\n1,0,0,0\n");
  expect_contains(csv_error(path), {path + ":1:", "left_m"});
}

TEST(ProfileCsv, WrongFieldCountNamesFileLineAndColumns) {
  // GIVEN a row with one field too few on line 3
  TempDir dir;
  const std::string path =
      dir.write("short_row.csv", "distance_m,left_m,right_m\n0,0,0\n1,0\n2,0,0\n");
  // THEN the error names the file, line 3 and the expected columns
  expect_contains(csv_error(path), {path + ":3:", "distance_m,left_m,right_m", "got 2"});
}

TEST(ProfileCsv, NonNumericValueNamesFileLineColumnAndText) {
  // GIVEN 'abc' in the left column on line 5 (after a comment and a blank line)
  TempDir dir;
  const std::string path =
      dir.write("text.csv", "# c\n\ndistance_m,left_m,right_m\n0,0,0\n0.01,abc,0\n0.02,0,0\n");
  expect_contains(csv_error(path), {path + ":5:", "'left_m'", "'abc'"});
}

TEST(ProfileCsv, TrailingGarbageAndDecimalCommaAreNotNumbers) {
  TempDir dir;
  const std::string garbage =
      dir.write("garbage.csv", "distance_m,left_m,right_m\n0,0,0\n1,0,0.5mm\n");
  expect_contains(csv_error(garbage), {garbage + ":3:", "'right_m'", "'0.5mm'"});
  const std::string empty = dir.write("empty.csv", "distance_m,left_m,right_m\n0,0,0\n1,,0\n");
  expect_contains(csv_error(empty), {empty + ":3:", "'left_m'"});
}

TEST(ProfileCsv, NonFiniteValueNamesFileLineAndColumn) {
  TempDir dir;
  const std::string inf = dir.write("inf.csv", "distance_m,left_m,right_m\n0,0,0\n1,0,inf\n");
  expect_contains(csv_error(inf), {inf + ":3:", "'right_m'", "'inf'"});
  const std::string nan = dir.write("nan.csv", "distance_m,left_m,right_m\n0,nan,0\n1,0,0\n");
  expect_contains(csv_error(nan), {nan + ":2:", "'left_m'", "'nan'"});
  const std::string huge = dir.write("huge.csv", "distance_m,left_m,right_m\n0,1e999,0\n1,0,0\n");
  expect_contains(csv_error(huge), {huge + ":2:", "'left_m'", "'1e999'"});
}

TEST(ProfileCsv, DistanceNotIncreasingNamesFileLineAndColumn) {
  TempDir dir;
  const std::string equal =
      dir.write("equal.csv", "distance_m,left_m,right_m\n0,0,0\n1,0,0\n1,0,0\n");
  expect_contains(csv_error(equal), {equal + ":4:", "'distance_m'"});
  const std::string back =
      dir.write("back.csv", "distance_m,left_m,right_m\n0,0,0\n2,0,0\n1.5,0,0\n");
  expect_contains(csv_error(back), {back + ":4:", "'distance_m'", "1.5"});
}

TEST(ProfileCsv, FewerThanTwoRowsIsAnError) {
  TempDir dir;
  const std::string one = dir.write("one.csv", "distance_m,left_m,right_m\n0,0,0\n");
  expect_contains(csv_error(one), {one + ":2:", "2 data rows"});
  const std::string none = dir.write("none.csv", "# nothing here\n");
  expect_contains(csv_error(none), {none + ":1:", "header"});
}

TEST(ProfileCsv, UnreadableFileNamesThePath) {
  TempDir dir;
  const std::string path = dir.write("exists.csv", "") + ".not_there";
  expect_contains(csv_error(path), {path});
}

// ---------------------------------------------------------------------------------------
// PSD estimate

TEST(BandPsd, SineCarriesItsVarianceInTheBand) {
  // GIVEN a 2 mm cosine at 0.5 cycles/m over 400 m (variance A^2 / 2)
  const double spacing_m = 0.01, amplitude_m = 0.002;
  std::vector<double> track(40000);
  for (std::size_t i = 0; i < track.size(); ++i) {
    track[i] = amplitude_m * std::cos(2.0 * kPi * 0.5 * spacing_m * static_cast<double>(i));
  }
  // WHEN the one-sided PSD is averaged over a band around the line
  const double in_band = wr::band_psd_m3(track, spacing_m, 0.4, 0.6);
  const double off_band = wr::band_psd_m3(track, spacing_m, 1.0, 2.0);
  // THEN band mean times band width is the sine's variance, and nothing is elsewhere
  EXPECT_NEAR(in_band * 0.2 / (0.5 * amplitude_m * amplitude_m), 1.0, 0.1);
  EXPECT_LT(off_band, 1e-6 * in_band);
}

TEST(BandPsd, RejectsBandsOutsideTheGrid) {
  const std::vector<double> track(1000, 0.0);
  EXPECT_THROW(wr::band_psd_m3(track, 0.01, 10.0, 60.0), wr::ProfileError);  // Nyquist 50
  EXPECT_THROW(wr::band_psd_m3(track, 0.01, 0.5, 0.4), wr::ProfileError);
  EXPECT_THROW(wr::band_psd_m3(track, 0.01, 0.0, 0.4), wr::ProfileError);
  EXPECT_THROW(wr::band_psd_m3(track, 0.01, 0.0001, 0.0002), wr::ProfileError);  // < 1 bin
}

TEST(ProfileCsv, AnElevationBeyondAnyRoadNamesFileLineAndColumn) {
  // A road profile is in metres: 1e200 (finite) drove the plant to NaN; 1500 is kilometres off.
  TempDir dir;
  const std::string bump = dir.write("bump.csv", "distance_m,left_m,right_m\n0,0,0\n1,1e200,0\n2,0,0\n");
  expect_contains(csv_error(bump), {bump + ":3:", "'left_m'", "1e200", "outside"});
  const std::string high = dir.write("high.csv", "distance_m,left_m,right_m\n0,0,0\n1,0,-1500\n2,0,0\n");
  expect_contains(csv_error(high), {high + ":3:", "'right_m'", "-1500"});
  // while a long climb's grade is fine
  const std::string climb = dir.write("climb.csv", "distance_m,left_m,right_m\n0,0,0\n5000,250,250\n");
  EXPECT_EQ(csv_error(climb), "");
}

TEST(ProfileCsv, AMistypedDistanceFarBeyondTheOthersNamesItsLine) {
  // GIVEN a 1 cm profile with 3.833329 typed as 333329 (a 333 km jump: 33 million points)
  TempDir dir;
  std::string text = "distance_m,left_m,right_m\n";
  for (int i = 0; i < 300; ++i) text += std::to_string(i * 0.01 + (i >= 200 ? 333325.0 : 0.0)) + ",0,0\n";
  const std::string typo = dir.write("typo.csv", text);
  // THEN the reader refuses it, naming the row where the distance jumps
  expect_contains(csv_error(typo), {typo + ":202:", "'distance_m'", "median step", "mistyped"});
  // AND a profile whose spacing merely changes (1 cm, then 1 m) is read
  std::string coarse = "distance_m,left_m,right_m\n";
  for (int i = 0; i < 100; ++i) coarse += std::to_string(i * 0.01) + ",0,0\n";
  for (int i = 1; i <= 100; ++i) coarse += std::to_string(0.99 + i * 1.0) + ",0,0\n";
  EXPECT_EQ(csv_error(dir.write("coarse.csv", coarse)), "");
}
