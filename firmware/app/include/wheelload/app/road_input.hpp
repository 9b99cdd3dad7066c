#pragma once
/// The road inputs of the observer at each step: the elevation and its rate under every wheel.
/// kPerWheel (a bench): the road under each wheel as received, its rate a backward difference.
/// kPreview: the road seen ahead of the front axle goes into the delay line (road_delay_line.hpp)
/// at the travelled distance, and each axle reads it when it gets there; the rate is a central
/// difference along the road times the speed.
#include <cstdint>

#include "wheelload/app/ecu_config.hpp"
#include "wheelload/app/input_decoder.hpp"
#include "wheelload/app/road_delay_line.hpp"
#include "wheelload/observer/pitch_estimator.hpp"
#include "wheelload/observer/truck_sensor_geometry.hpp"
#include "wheelload/observer/vehicle_model.hpp"
#include "wheelload/observer/vehicle_params.hpp"

namespace wheelload::app {

template <typename S>
class RoadInput {
 public:
  using Model = observer::VehicleModel<S, 1>;

  /// With `geometry`, the preview road under each lumped wheel station is the mean of the road
  /// under its group's real axles (what the model with pitch takes: a tandem's axles ride on
  /// different road); without, the road at the group's centre (the seed's model).
  explicit RoadInput(const observer::VehicleParams& params, const observer::TruckSensorGeometry* geometry = nullptr) {
    for (int j = 0; j < observer::kAxleCount; ++j) axle_behind_m_[j] = static_cast<S>(-params.axle[j].x_m);
    if (geometry != nullptr) {
      for (int a = 0; a < observer::kRealAxleCount; ++a) {
        const int j = observer::group_of_real_axle(*geometry, a);
        real_behind_m_[a] = static_cast<S>(-(params.axle[j].x_m + geometry->axle_offset_m[a]));
        real_group_[a] = static_cast<std::uint8_t>(j);
        real_weight_[a] = S(1) / S(geometry->axles_in_group[j]);
        real_offset_m_[a] = static_cast<S>(geometry->axle_offset_m[a]);
      }
      real_axles_ = true;
    }
  }

  /// Fills in.road_m and in.road_rate_mps for this instant; false when the road under some axle
  /// is unknown (an input timed out, or the delay line does not reach back to an axle yet).
  /// `periods` is how many observer periods of dt have passed since the last step (1 unless
  /// late, LoopSchedule): the travelled distance advances by them. `speed_fresh` is the
  /// decoder's speed freshness at now_us.
  /// `pending_periods`: periods beyond these that the caller will advance before now_us is
  /// reached (a sensor-synchronous step predicting tick by tick): a preview sample taken now is
  /// placed against the distance at now_us.
  bool inputs(const EcuConfig& config, InputDecoder<S>& decoder, bool speed_fresh, std::uint64_t now_us, S dt,
              std::uint32_t periods, typename Model::Inputs& in, std::uint32_t pending_periods = 0) {
    if (config.road_mode == RoadMode::kPerWheel) {
      const bool ok = decoder.wheel_road_fresh(now_us);
      for (int i = 0; i < observer::kWheelCount; ++i) {
        const S u = decoder.wheel_road_m(i);
        in.road_m[i] = u;
        // A bench gives no preview: the rate is a backward difference (docs/firmware.md).
        in.road_rate_mps[i] = have_previous_road_ ? (u - previous_road_m_[i]) / dt : S(0);
        previous_road_m_[i] = u;
      }
      have_previous_road_ = ok;
      return ok;
    }
    if (!speed_fresh || !decoder.preview_fresh(now_us)) {
      road_.clear();
      return false;
    }
    const S speed_mps = decoder.speed_mps();
    // Compensated (Kahan) sum: a plain float sum drifts by 0.1 mm in 18 m at 80 km/h (the
    // increment is rounded to the running total's ulp every tick), which moves the road under
    // the axles against a double build (docs/targets.md, "Float against double").
    const S increment_m = speed_mps * dt * static_cast<S>(periods) - distance_carry_m_;
    const S distance_m = distance_m_ + increment_m;
    distance_carry_m_ = (distance_m - distance_m_) - increment_m;
    distance_m_ = distance_m;
    while (distance_m_ > RoadDelayLine<S>::rebase_threshold_m()) {  // more than once only after a late tick
      distance_m_ -= RoadDelayLine<S>::rebase_step_m();
      road_.rebase();
    }
    S left_m, right_m;
    if (decoder.take_preview(left_m, right_m)) {
      // Where the preview point was at the sample's instant (its frame's receive time minus the
      // sensor's latency): behind where it is now by the distance travelled since. A 32-bit age
      // (a 64-bit division is a library call on a Cortex-M); a stale frame is not fresh anyway.
      const std::uint64_t rx_us = decoder.preview_rx_us();
      const std::uint64_t age64_us = (now_us > rx_us ? now_us - rx_us : 0u) + config.road_latency_us;
      const S age_s = static_cast<S>(static_cast<std::uint32_t>(age64_us > 1000000u ? 1000000u : age64_us)) * S(1e-6);
      const S ahead_m = speed_mps * dt * static_cast<S>(pending_periods);
      road_.write(distance_m_ + ahead_m + S(config.preview_distance_m) - speed_mps * age_s, left_m, right_m);
    }
    // Central difference over one bin each side: the road ahead of each axle is already known.
    const S h = RoadDelayLine<S>::kSpacing_m;
    if (real_axles_) {
      for (int i = 0; i < observer::kWheelCount; ++i) in.road_m[i] = in.road_rate_mps[i] = S(0);
      group_road_ = observer::AxleGroupRoad<S>{};
      for (int a = 0; a < observer::kRealAxleCount; ++a) {
        const S s = distance_m_ - real_behind_m_[a];
        const int j = real_group_[a];
        for (int side = 0; side < 2; ++side) {
          // A least-squares line through the road over the tyre's footprint (2 k + 1 samples
          // of the delay line): its value and slope. The profile sensor's own noise (1 mm a
          // sample) would otherwise go straight into the tyre force, and its difference
          // quotient into the tyre damper's; a tyre envelopes the road over its contact length
          // anyway (docs/model.md section 14).
          S footprint[2 * kFootprintHalfBins + 1];
          if (!road_.read_run(s - S(kFootprintHalfBins) * h, side, 2 * kFootprintHalfBins + 1, footprint)) return false;
          S sum = S(0), moment = S(0);
          for (int k = -kFootprintHalfBins; k <= kFootprintHalfBins; ++k) {
            const S v = footprint[k + kFootprintHalfBins];
            sum += v;
            moment += S(k) * v;
          }
          const S u = sum / S(2 * kFootprintHalfBins + 1);
          const S rate = speed_mps * moment / (kFootprintMoment * h);
          real_road_.road_m[2 * a + side] = u;
          real_road_.rate_mps[2 * a + side] = rate;
          in.road_m[2 * j + side] += real_weight_[a] * u;
          in.road_rate_mps[2 * j + side] += real_weight_[a] * rate;
          group_road_.moment_m2[j] += real_offset_m_[a] * u;
          group_road_.moment_rate_m2ps[j] += real_offset_m_[a] * rate;
        }
      }
      return true;
    }
    for (int j = 0; j < observer::kAxleCount; ++j) {
      const S s = distance_m_ - axle_behind_m_[j];
      for (int side = 0; side < 2; ++side) {
        S u, ua, ub;
        if (!road_.read(s, side, u) || !road_.read(s + h, side, ua) || !road_.read(s - h, side, ub)) return false;
        in.road_m[2 * j + side] = u;
        in.road_rate_mps[2 * j + side] = speed_mps * (ua - ub) / (S(2) * h);
      }
    }
    return true;
  }

  /// The road under each group's real axles beyond its mean (with a geometry, after inputs()).
  const observer::AxleGroupRoad<S>& group_road() const { return group_road_; }
  /// The road under each real axle's sides (with a geometry, after inputs()).
  const observer::RealAxleRoad<S>& real_axle_road() const { return real_road_; }

 private:
  // 11 samples of 2 cm: a 20 cm footprint (a truck tyre's contact patch is 15-25 cm long; 12 cm
  // and 34 cm windows gave 0.3 points more error on the default drive).
  static constexpr int kFootprintHalfBins = 5;
  static constexpr S kFootprintMoment = S(110);  // sum of k^2 over -5..5
  S axle_behind_m_[observer::kAxleCount] = {};
  S real_behind_m_[observer::kRealAxleCount] = {};
  S real_weight_[observer::kRealAxleCount] = {};
  S real_offset_m_[observer::kRealAxleCount] = {};
  observer::AxleGroupRoad<S> group_road_;
  observer::RealAxleRoad<S> real_road_;
  std::uint8_t real_group_[observer::kRealAxleCount] = {};
  bool real_axles_ = false;
  S previous_road_m_[observer::kWheelCount] = {};
  bool have_previous_road_ = false;
  RoadDelayLine<S> road_;
  S distance_m_ = S(0);
  S distance_carry_m_ = S(0);  ///< what the float sum distance_m_ has not absorbed yet
};

}  // namespace wheelload::app
