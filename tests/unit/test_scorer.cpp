// harness::Scorer's times: the first estimate, the settling time (the initial error gone) and
// the strict "inside the band until the end" time, each empty when it never happened.
#include <gtest/gtest.h>

#include "wheelload/harness/scorer.hpp"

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
