#pragma once
/// The sensors a real truck has, simulated on the truck plant's truth (plant/truck_plant.hpp):
/// a ride-height sensor at each wheel station's spring, an IMU on the tractor frame (roll,
/// pitch and yaw rate; specific force along x, y, z), a slope sensor (roll and pitch against
/// gravity), optionally an IMU on the semitrailer, the road-profile sensor ahead of the front
/// axle, the wheel-based vehicle speed and the steering-wheel angle. Each channel is built as real
/// sensors are: it samples internally at 1 kHz (the truth of latency_s before each internal
/// instant plus Gaussian noise of its configured sigma, the 1 kHz one), and at its own output
/// rate sends the mean of its internal samples over the output period (a boxcar filter), plus
/// its bias, quantised; it holds that value until the next output. So a slower sensor keeps its
/// noise density (its per-sample sigma falls as sqrt(rate / 1 kHz)) and its average adds half a
/// period of delay (scenario.hpp, TruckChannelSpec; the defaults and their sources:
/// docs/sensors.md). No sensor reports a body's absolute heave.
///
///   TruckSensorSuite suite(scenario.sensors, scenario.seed, 1.0 / plant_rate_hz);
///   every step:  sample.truck = suite.update(t_s, plant.outputs(in), kinematics);
///                sample.has_truck = true;
#include <array>
#include <cstdint>
#include <vector>

#include "wheelload/common/rng.hpp"
#include "wheelload/harness/truck_readings.hpp"
#include "wheelload/plant/truck_plant.hpp"
#include "wheelload/scenario/scenario.hpp"

namespace wheelload::harness {

/// One measured quantity: internal samples every 1 ms (or at its rate when that is faster), each
/// the truth latency_s before it plus noise; at each output instant k / rate_hz the mean of the
/// internal samples since the last output, plus bias, quantised, held until the next output.
/// update() is called once per simulation step; the truth history is a ring sized once at
/// construction, so a run allocates nothing per step.
class SensorChannel {
 public:
  /// `noise_scale` multiplies spec.sigma (0: no noise); `step_s` is the interval between
  /// update() calls, which sizes the ring to cover the latency. Throws std::invalid_argument
  /// naming the bad value (rate_hz or step_s not positive, latency_s negative; all finite).
  SensorChannel(const scenario::TruckChannelSpec& spec, double noise_scale, double step_s, std::uint64_t seed);

  /// Takes the truth at t_s (non-decreasing from call to call) and returns the reading now.
  /// Throws std::logic_error when the calls come faster than step_s so that the ring no longer
  /// reaches back by the latency.
  double update(double t_s, double truth);
  double reading() const { return reading_; }
  /// The internal sampling rate: kInternalRate_hz, or rate_hz when that is faster.
  double internal_rate_hz() const { return internal_rate_hz_; }
  static constexpr double kInternalRate_hz = 1000.0;
  const scenario::TruckChannelSpec& spec() const { return spec_; }

 private:
  struct Entry {
    double t_s;
    double value;
  };
  double delayed_truth(double t_s) const;

  scenario::TruckChannelSpec spec_;
  double sigma_;
  common::Rng rng_;
  std::vector<Entry> ring_;  ///< capacity fixed at construction
  std::size_t head_ = 0;     ///< next slot to write
  std::size_t size_ = 0;
  double internal_rate_hz_;
  long long last_sample_ = -1;    ///< index k of the newest output instant k / rate_hz taken
  long long last_internal_ = -1;  ///< index j of the newest internal instant j / internal_rate_hz_ taken
  bool started_ = false;
  double sum_ = 0.0;              ///< the internal samples since the last output
  long long count_ = 0;
  double reading_ = 0.0;
};

/// What the harness knows of the drive besides the plant's outputs.
struct TruckKinematics {
  double speed_mps = 0.0;
  double yaw_rate_radps = 0.0;            ///< the tractor's, + = to the left
  double steering_wheel_angle_rad = 0.0;  ///< + = to the left
  double preview_left_m = 0.0;            ///< road elevation at the preview point, each wheel path
  double preview_right_m = 0.0;
};

/// Every channel of a truck's sensor set, each with its own noise stream (seeded from the
/// scenario seed and the channel, so adding a channel does not change the others' noise).
class TruckSensorSuite {
 public:
  /// The channels of sensors.truck; sigmas scaled by sensors.noise_scale, none when
  /// sensors.noise_on is false. `step_s`: the interval between update() calls. Throws
  /// std::invalid_argument for a channel spec it cannot simulate. `ride_height_offset_error_m`:
  /// each ride-height sensor's calibration error (m, scenario plant.ride_height_offset_error_m),
  /// added to its truth before noise and quantisation (a sensor that reads high by that much at
  /// its datum).
  TruckSensorSuite(const scenario::SensorSpec& sensors, std::uint64_t seed, double step_s,
                   const std::array<double, kTruckStationCount>& ride_height_offset_error_m = {});

  /// Once per simulation step: every channel's reading at t_s.
  const TruckReadings& update(double t_s, const plant::TruckOutputs& truth, const TruckKinematics& kinematics);
  const TruckReadings& readings() const { return readings_; }

 private:
  std::vector<SensorChannel> ride_height_;  ///< one per station
  std::array<double, kTruckStationCount> ride_height_offset_m_{};
  std::vector<SensorChannel> tractor_imu_;  ///< roll, pitch, yaw rate; accel x, y, z
  std::vector<SensorChannel> attitude_;     ///< roll, pitch
  std::vector<SensorChannel> semitrailer_imu_;  ///< roll, pitch rate; accel y, z (empty: not fitted)
  std::vector<SensorChannel> steering_, speed_, preview_;
  TruckReadings readings_;
};

}  // namespace wheelload::harness
