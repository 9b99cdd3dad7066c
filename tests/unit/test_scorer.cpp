// harness::Scorer's times: the first estimate, the settling time (the initial error gone) and
// the strict "inside the band until the end" time, each empty when it never happened. And the
// reported load bands' coverage (share of the scored instants with |error| <= 2 sigma), in the
// Summary, summary.json and timeseries.csv.
#include <algorithm>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "wheelload/harness/scorer.hpp"
#include "wheelload/harness/simulation.hpp"
#include "wheelload/harness/summary_json.hpp"

namespace wh = wheelload::harness;

namespace {

constexpr double kStep_s = 0.01;
constexpr double kBand_m = 1e-3;

// One scorer fed estimates whose q1 error (truth minus estimate) at step k is errors_m[k]
// (NaN: no valid estimate at that step), over a run of errors_m.size() - 1 steps.
wh::Summary score(const std::vector<double>& errors_m) {
  const wh::Vec8 band = wh::Vec8::Constant(kBand_m);
  wh::Scorer scorer(band, /*metrics_start_s=*/0.0, kStep_s);
  for (std::size_t k = 0; k < errors_m.size(); ++k) {
    wh::Estimate est;
    est.valid = !std::isnan(errors_m[k]);
    wh::ScoringTruth truth;
    truth.q[0] = est.valid ? errors_m[k] : 0.0;  // the estimate is 0: the error is the truth
    scorer.add(static_cast<double>(k) * kStep_s, est, truth);
  }
  wh::Summary s;
  s.duration_s = static_cast<double>(errors_m.size() - 1) * kStep_s;
  s.static_load_N.fill(1.0);
  scorer.finish(s);
  return s;
}

constexpr double kOut = 5 * kBand_m;  // outside the band
constexpr double kIn = 0.1 * kBand_m;  // inside
const double kNone = std::nan("");

}  // namespace

TEST(ScorerTimes, SettlingIsTheFirstEstimateInsideTheBandCountedFromTheFirstEstimate) {
  // GIVEN no estimate for 2 steps, then 3 outside, then inside, one late excursion, inside again
  const auto s = score({kNone, kNone, kOut, kOut, kOut, kIn, kIn, kOut, kIn, kIn, kIn});
  // THEN the first estimate is at step 2, it settles 3 steps later, and it stays inside from the
  // step after the late excursion (step 8): 6 steps after the first estimate
  ASSERT_TRUE(s.first_estimate_s.has_value());
  EXPECT_NEAR(*s.first_estimate_s, 2 * kStep_s, 1e-12);
  ASSERT_TRUE(s.settling_time_s.has_value());
  EXPECT_NEAR(*s.settling_time_s, 3 * kStep_s, 1e-12);
  ASSERT_TRUE(s.stays_in_band_after_s.has_value());
  EXPECT_NEAR(*s.stays_in_band_after_s, 6 * kStep_s, 1e-12);
}

TEST(ScorerTimes, AnEstimateInsideFromTheStartSettlesAtZero) {
  const auto s = score({kIn, kIn, kIn});
  ASSERT_TRUE(s.settling_time_s.has_value());
  EXPECT_EQ(*s.settling_time_s, 0.0);
  ASSERT_TRUE(s.stays_in_band_after_s.has_value());
  EXPECT_EQ(*s.stays_in_band_after_s, 0.0);
}

TEST(ScorerTimes, OutsideAtTheEndHasASettlingTimeButNoStrictTime) {
  const auto s = score({kOut, kIn, kIn, kOut});
  ASSERT_TRUE(s.settling_time_s.has_value());
  EXPECT_NEAR(*s.settling_time_s, kStep_s, 1e-12);
  EXPECT_FALSE(s.stays_in_band_after_s.has_value());
}

TEST(ScorerTimes, NeverInsideHasNeitherTime) {
  const auto s = score({kOut, kOut, kOut});
  ASSERT_TRUE(s.first_estimate_s.has_value());
  EXPECT_FALSE(s.settling_time_s.has_value());
  EXPECT_FALSE(s.stays_in_band_after_s.has_value());
}

TEST(ScorerTimes, WithoutAnyEstimateEveryTimeIsEmptyNotZero) {
  const auto s = score({kNone, kNone, kNone});
  EXPECT_FALSE(s.first_estimate_s.has_value());
  EXPECT_FALSE(s.settling_time_s.has_value());
  EXPECT_FALSE(s.stays_in_band_after_s.has_value());
}

TEST(ScorerTimes, FinishClearsTimesASummaryAlreadyHeld) {
  // a Summary reused for a run without estimates must not keep the previous run's times
  wh::Summary s;
  s.first_estimate_s = 1.0;
  s.settling_time_s = 0.1;
  s.stays_in_band_after_s = 2.0;
  s.duration_s = 0.02;
  s.static_load_N.fill(1.0);
  wh::Scorer scorer(wh::Vec8::Constant(kBand_m), 0.0, kStep_s);
  scorer.finish(s);
  EXPECT_FALSE(s.first_estimate_s || s.settling_time_s || s.stays_in_band_after_s);
}

// ---------------------------------------------------------------------------------------------
// The load bands' coverage

namespace {

constexpr double kStatic_N = 40000.0;

/// One instant of every wheel: the load error (estimate minus truth, N) and the reported band
/// (N; 0 = none); `valid` false: a flagged estimate; the instant at time `t_s`.
struct BandInstant {
  double error_N;
  double sigma_N;
  bool valid = true;
  double t_s = -1.0;  ///< < 0: the instant's index times kStep_s
};

/// A scorer fed per-wheel instants (wheel i gets instants[i]; every wheel as many) with scores
/// from `metrics_start_s` on.
wh::Summary score_bands(const std::vector<std::vector<BandInstant>>& per_wheel, double metrics_start_s = 0.0) {
  wh::Scorer scorer(wh::Vec8::Constant(kBand_m), metrics_start_s, kStep_s);
  const std::size_t n = per_wheel[0].size();
  for (std::size_t k = 0; k < n; ++k) {
    wh::Estimate est;
    wh::ScoringTruth truth;
    double t = static_cast<double>(k) * kStep_s;
    for (std::size_t i = 0; i < 6; ++i) {
      const BandInstant& b = per_wheel[i < per_wheel.size() ? i : 0][k];
      truth.load_N[i] = kStatic_N + 100.0 * static_cast<double>(k);
      est.loads.load_N[static_cast<int>(i)] = truth.load_N[i] + b.error_N;
      est.loads.load_sigma_N[static_cast<int>(i)] = b.sigma_N;
      est.valid = b.valid;
      if (b.t_s >= 0.0) t = b.t_s;
    }
    scorer.add(t, est, truth);
  }
  wh::Summary s;
  s.duration_s = static_cast<double>(n) * kStep_s;
  s.static_load_N.fill(kStatic_N);
  scorer.finish(s);
  return s;
}

std::vector<std::vector<BandInstant>> every_wheel(const std::vector<BandInstant>& instants) { return {instants}; }

}  // namespace

TEST(ScorerLoadBands, AnErrorAlwaysInsideTwoSigmaCoversFully) {
  // GIVEN errors of up to 2 sigma (exactly 2 sigma is inside), either sign, with a 1000 N band
  // THEN coverage 1 on every wheel, the worst wheel 1, the mean band 1000 N = 2.5 % of static
  const auto s = score_bands(
      every_wheel({{1900.0, 1000.0}, {-1900.0, 1000.0}, {0.0, 1000.0}, {2000.0, 1000.0}, {-2000.0, 1000.0}}));
  for (std::size_t i = 0; i < 6; ++i) {
    ASSERT_TRUE(s.load_sigma_coverage[i].has_value()) << i;
    EXPECT_EQ(*s.load_sigma_coverage[i], 1.0);
    ASSERT_TRUE(s.load_sigma_mean_pct[i].has_value()) << i;
    EXPECT_NEAR(*s.load_sigma_mean_pct[i], 2.5, 1e-12);
  }
  ASSERT_TRUE(s.load_sigma_coverage_min.has_value());
  EXPECT_EQ(*s.load_sigma_coverage_min, 1.0);
}

TEST(ScorerLoadBands, HalfTheInstantsOutsideCoverHalf) {
  // GIVEN four instants, two with the error at 2.5 sigma (outside), two at 1 sigma THEN 0.5
  const auto s = score_bands(every_wheel({{2500.0, 1000.0}, {1000.0, 1000.0}, {-2500.0, 1000.0}, {-1000.0, 1000.0}}));
  for (std::size_t i = 0; i < 6; ++i) {
    ASSERT_TRUE(s.load_sigma_coverage[i].has_value()) << i;
    EXPECT_EQ(*s.load_sigma_coverage[i], 0.5);
  }
  EXPECT_EQ(*s.load_sigma_coverage_min, 0.5);
}

TEST(ScorerLoadBands, WithoutAnyBandTheCoverageIsAbsentNotZero) {
  // GIVEN an estimator that reports no band (0), even with large errors THEN no coverage at all,
  // and summary.json says null, never a made-up 0 or 1
  const auto s = score_bands(every_wheel({{5000.0, 0.0}, {0.0, 0.0}, {-5000.0, 0.0}}));
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_FALSE(s.load_sigma_coverage[i].has_value()) << i;
    EXPECT_FALSE(s.load_sigma_mean_pct[i].has_value()) << i;
  }
  EXPECT_FALSE(s.load_sigma_coverage_min.has_value());
  const auto j = nlohmann::json::parse(wh::summary_to_json(s));
  ASSERT_TRUE(j.contains("load_sigma_coverage"));
  EXPECT_TRUE(j["load_sigma_coverage"].is_null());
  EXPECT_TRUE(j["load_sigma_coverage_min"].is_null());
  EXPECT_TRUE(j["load_sigma_mean_pct"].is_null());
}

TEST(ScorerLoadBands, OnlyInstantsWithABandAreCounted) {
  // GIVEN two instants without a band and far off, two with one and inside THEN coverage 1, the
  // mean band over the two with one
  const auto s = score_bands(every_wheel({{9000.0, 0.0}, {100.0, 400.0}, {-9000.0, 0.0}, {100.0, 800.0}}));
  EXPECT_EQ(*s.load_sigma_coverage[0], 1.0);
  EXPECT_NEAR(*s.load_sigma_mean_pct[0], 100.0 * 600.0 / kStatic_N, 1e-12);
}

TEST(ScorerLoadBands, FlaggedAndEarlyInstantsAreNotScored) {
  // GIVEN metrics from 0.02 s: two early instants outside, one flagged outside, then two inside
  // THEN only the last two count: coverage 1
  std::vector<BandInstant> v{{5000.0, 1000.0}, {5000.0, 1000.0}, {5000.0, 1000.0, false}, {100.0, 1000.0}, {100.0, 1000.0}};
  const auto s = score_bands(every_wheel(v), /*metrics_start_s=*/2 * kStep_s);
  EXPECT_EQ(s.scored_samples, 2);
  EXPECT_EQ(*s.load_sigma_coverage[0], 1.0);
}

TEST(ScorerLoadBands, TheMinimumIsTheWorstWheelAndAWheelWithoutABandIsNull) {
  // GIVEN wheel 1 covered fully, wheel 2 half, wheels 3-6 with no band THEN the minimum is 0.5 and
  // summary.json holds [1, 0.5, null, null, null, null]
  const std::vector<BandInstant> full{{100.0, 1000.0}, {100.0, 1000.0}};
  const std::vector<BandInstant> half{{100.0, 1000.0}, {3000.0, 1000.0}};
  const std::vector<BandInstant> none{{100.0, 0.0}, {100.0, 0.0}};
  const auto s = score_bands({full, half, none, none, none, none});
  EXPECT_EQ(*s.load_sigma_coverage[0], 1.0);
  EXPECT_EQ(*s.load_sigma_coverage[1], 0.5);
  EXPECT_FALSE(s.load_sigma_coverage[2].has_value());
  EXPECT_EQ(*s.load_sigma_coverage_min, 0.5);
  const auto j = nlohmann::json::parse(wh::summary_to_json(s));
  ASSERT_TRUE(j["load_sigma_coverage"].is_array());
  ASSERT_EQ(j["load_sigma_coverage"].size(), 6u);
  EXPECT_EQ(j["load_sigma_coverage"][0].get<double>(), 1.0);
  EXPECT_EQ(j["load_sigma_coverage"][1].get<double>(), 0.5);
  for (int i = 2; i < 6; ++i) EXPECT_TRUE(j["load_sigma_coverage"][i].is_null()) << i;
  EXPECT_EQ(j["load_sigma_coverage_min"].get<double>(), 0.5);
  EXPECT_NEAR(j["load_sigma_mean_pct"][1].get<double>(), 2.5, 1e-12);
}

TEST(TimeseriesCsv, BandColumnsHoldReportedBandsOnly) {
  // GIVEN a row with bands on wheels 1-3 and none on 4-6, and the same row flagged THEN the six
  // est_loadN_sigma_N columns follow each other in the header; a band is a number only where one
  // was reported with valid loads, else an empty cell; AND the rollover columns after them hold a
  // prediction that was made (flagged loads or not) and are empty where none was (NaN, -1)
  wh::Row r{};
  r.est_valid = true;
  r.road_m.setZero();
  for (Eigen::Matrix<double, 8, 1>* v : {&r.q_true, &r.q_est, &r.qd_true, &r.qd_est, &r.y_meas}) v->setZero();
  for (wh::WheelVector<double>* v : {&r.wheel_disp_true_m, &r.wheel_disp_est_m, &r.load_true_N, &r.load_est_N,
                                     &r.load_direct_N, &r.load_sigma_N}) {
    v->setZero();
  }
  r.load_sigma_N << 1250.0, 300.0, 51000.0, 0.0, 0.0, 0.0;
  r.ltr_predicted = 0.25;  // the rest of the rollover fields keep their "not available" defaults
  std::ostringstream out;
  wh::write_timeseries_csv_header(out);
  wh::write_timeseries_csv_row(out, r);
  r.est_valid = false;
  wh::write_timeseries_csv_row(out, r);
  std::istringstream in(out.str());
  std::string header, valid_row, flagged_row;
  std::getline(in, header);
  std::getline(in, valid_row);
  std::getline(in, flagged_row);
  const auto cells = [](const std::string& line) {
    std::vector<std::string> c;
    std::string cell;
    std::istringstream ss(line);
    while (std::getline(ss, cell, ',')) c.push_back(cell);
    if (!line.empty() && line.back() == ',') c.emplace_back();
    return c;
  };
  const auto h = cells(header), v = cells(valid_row), f = cells(flagged_row);
  ASSERT_EQ(v.size(), h.size());
  ASSERT_EQ(f.size(), h.size());
  const auto column = [&h](const std::string& name) {
    const auto it = std::find(h.begin(), h.end(), name);
    EXPECT_NE(it, h.end()) << name;
    return static_cast<std::size_t>(it - h.begin());
  };
  const std::size_t first = column("est_load1_sigma_N");
  ASSERT_LE(first + 6, h.size());
  for (int i = 0; i < 6; ++i) EXPECT_EQ(h[first + static_cast<std::size_t>(i)], "est_load" + std::to_string(i + 1) + "_sigma_N");
  EXPECT_EQ(std::stod(v[first]), 1250.0);
  EXPECT_EQ(std::stod(v[first + 1]), 300.0);
  EXPECT_EQ(std::stod(v[first + 2]), 51000.0);
  for (std::size_t i = 3; i < 6; ++i) EXPECT_EQ(v[first + i], "") << "no band: an empty cell, not 0";
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(f[first + i], "") << "a flagged estimate has no band";
  for (const auto* row : {&v, &f}) {
    EXPECT_EQ(std::stod((*row)[column("pred_ltr")]), 0.25);
    for (const char* n : {"time_to_rollover_s", "warning_level", "recommended_speed_mps", "baseline_trigger"}) {
      EXPECT_EQ((*row)[column(n)], "") << n << ": not available is an empty cell";
    }
  }
}
