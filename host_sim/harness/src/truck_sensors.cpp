#include <algorithm>
#include "wheelload/harness/truck_sensors.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace wheelload::harness {

static_assert(kTruckStationCount == plant::kStationCount, "TruckReadings must hold every wheel station");

namespace {
// Times compare with a tolerance far below any step, so that t = k * dt computed in floating
// point still lands on its sample instant.
constexpr double kTimeSlack_s = 1e-9;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("truck sensors: " + what);
}
}  // namespace

SensorChannel::SensorChannel(const scenario::TruckChannelSpec& spec, double noise_scale, double step_s,
                             std::uint64_t seed)
    : spec_(spec),
      sigma_(spec.sigma * noise_scale),
      rng_(seed),
      internal_rate_hz_(std::max(kInternalRate_hz, std::isfinite(spec.rate_hz) ? spec.rate_hz : 0.0)) {
  require(std::isfinite(spec.rate_hz) && spec.rate_hz > 0.0, "rate_hz " + std::to_string(spec.rate_hz) + " is not positive");
  require(std::isfinite(spec.latency_s) && spec.latency_s >= 0.0,
          "latency_s " + std::to_string(spec.latency_s) + " is negative");
  require(std::isfinite(step_s) && step_s > 0.0, "step_s " + std::to_string(step_s) + " is not positive");
  require(std::isfinite(sigma_) && sigma_ >= 0.0 && std::isfinite(spec.bias) && std::isfinite(spec.quantum) &&
              spec.quantum >= 0.0,
          "sigma, bias and quantum must be finite, sigma and quantum not negative");
  // The truth of latency_s before the oldest internal instant an update() takes must still be in
  // the ring: latency / step entries, one step of internal instants (a step longer than 1 ms
  // takes several), the newest and one before the wanted instant.
  ring_.resize(static_cast<std::size_t>(std::ceil(spec.latency_s / step_s)) + 4);
}

double SensorChannel::delayed_truth(double t_s) const {
  // The newest stored truth not later than t_s (zero-order hold between steps); before the
  // first step, the first truth (the plant starts at rest).
  const std::size_t cap = ring_.size();
  for (std::size_t n = 0; n < size_; ++n) {
    const Entry& e = ring_[(head_ + cap - 1 - n) % cap];
    if (e.t_s <= t_s + kTimeSlack_s) return e.value;
  }
  if (size_ == cap) {
    throw std::logic_error("truck sensors: update() called more often than its step_s: the truth of " +
                           std::to_string(t_s) + " s has left the latency ring");
  }
  return ring_[(head_ + cap - size_) % cap].value;
}

double SensorChannel::update(double t_s, double truth) {
  ring_[head_] = Entry{t_s, truth};
  head_ = (head_ + 1) % ring_.size();
  if (size_ < ring_.size()) ++size_;
  // The internal samples whose instants have passed since the last call (one per 1 ms step),
  // each with its own noise draw; the first call starts the internal clock at its own instant.
  const long long j_now = static_cast<long long>(std::floor(t_s * internal_rate_hz_ + kTimeSlack_s));
  if (!started_) {
    started_ = true;
    last_internal_ = j_now - 1;
  }
  for (long long j = last_internal_ + 1; j <= j_now; ++j) {
    const double t_j = static_cast<double>(j) / internal_rate_hz_;
    double v = delayed_truth(std::min(t_j, t_s) - spec_.latency_s);
    if (sigma_ > 0.0) v += sigma_ * rng_.normal();
    sum_ += v;
    ++count_;
  }
  if (j_now > last_internal_) last_internal_ = j_now;
  const long long k = static_cast<long long>(std::floor(t_s * spec_.rate_hz + kTimeSlack_s));
  if (k != last_sample_ && count_ > 0) {  // an output instant has passed: send the period's mean, hold it
    last_sample_ = k;
    double v = sum_ / static_cast<double>(count_) + spec_.bias;
    if (spec_.quantum > 0.0) v = spec_.quantum * std::round(v / spec_.quantum);
    reading_ = v;
    sum_ = 0.0;
    count_ = 0;
  }
  return reading_;
}

TruckSensorSuite::TruckSensorSuite(const scenario::SensorSpec& sensors, std::uint64_t seed, double step_s,
                                   const std::array<double, kTruckStationCount>& ride_height_offset_error_m)
    : ride_height_offset_m_(ride_height_offset_error_m) {
  for (int i = 0; i < kTruckStationCount; ++i) {
    require(std::isfinite(ride_height_offset_m_[static_cast<std::size_t>(i)]),
            "ride-height sensor " + std::to_string(i) + ": offset error is not finite");
  }
  const scenario::TruckSensorSpec& t = sensors.truck;
  const double scale = sensors.noise_on ? sensors.noise_scale : 0.0;
  // Channel n's noise stream: seed * 64 + n (splitmix64 makes neighbouring seeds unrelated).
  std::uint64_t n = 0;
  const auto add = [&](std::vector<SensorChannel>& into, const scenario::TruckChannelSpec& spec, int count) {
    into.reserve(static_cast<std::size_t>(count));
    for (int i = 0; i < count; ++i) into.emplace_back(spec, scale, step_s, seed * 64u + n++);
  };
  add(ride_height_, t.ride_height_m, kTruckStationCount);
  add(tractor_imu_, t.angular_rate_radps, 3);
  add(tractor_imu_, t.specific_force_mps2, 3);
  add(attitude_, t.attitude_rad, 2);
  add(steering_, t.steering_wheel_angle_rad, 1);
  add(speed_, t.wheel_speed_mps, 1);
  add(preview_, t.road_preview_m, 2);
  if (t.semitrailer_imu) {
    // Its own noise as the tractor IMU's, at its own rate (its own frame, WL_SEMITRAILER_IMU).
    scenario::TruckChannelSpec rate = t.angular_rate_radps, force = t.specific_force_mps2;
    rate.rate_hz = force.rate_hz = t.semitrailer_imu_rate_hz;
    add(semitrailer_imu_, rate, 2);
    add(semitrailer_imu_, force, 2);
  }
  readings_.has_semitrailer_imu = t.semitrailer_imu;
}

const TruckReadings& TruckSensorSuite::update(double t_s, const plant::TruckOutputs& truth,
                                              const TruckKinematics& k) {
  TruckReadings& r = readings_;
  for (int i = 0; i < kTruckStationCount; ++i) {
    r.ride_height_m[static_cast<std::size_t>(i)] =
        ride_height_[static_cast<std::size_t>(i)].update(t_s, truth.ride_height_m[static_cast<std::size_t>(i)] +
                                                                  ride_height_offset_m_[static_cast<std::size_t>(i)]);
  }
  const plant::ImuTruth& imu = truth.tractor_imu;
  r.tractor_imu.roll_rate_radps = tractor_imu_[0].update(t_s, imu.roll_rate_radps);
  r.tractor_imu.pitch_rate_radps = tractor_imu_[1].update(t_s, imu.pitch_rate_radps);
  r.tractor_imu.yaw_rate_radps = tractor_imu_[2].update(t_s, k.yaw_rate_radps);  // the plant has no yaw
  r.tractor_imu.accel_x_mps2 = tractor_imu_[3].update(t_s, imu.accel_x_mps2);
  r.tractor_imu.accel_y_mps2 = tractor_imu_[4].update(t_s, imu.accel_y_mps2);
  r.tractor_imu.accel_z_mps2 = tractor_imu_[5].update(t_s, imu.accel_z_mps2);
  r.tractor_roll_rad = attitude_[0].update(t_s, imu.roll_rad);
  r.tractor_pitch_rad = attitude_[1].update(t_s, imu.pitch_rad);
  if (!semitrailer_imu_.empty()) {
    const plant::ImuTruth& trailer = truth.semitrailer_imu;
    r.semitrailer_imu.roll_rate_radps = semitrailer_imu_[0].update(t_s, trailer.roll_rate_radps);
    r.semitrailer_imu.pitch_rate_radps = semitrailer_imu_[1].update(t_s, trailer.pitch_rate_radps);
    r.semitrailer_imu.accel_y_mps2 = semitrailer_imu_[2].update(t_s, trailer.accel_y_mps2);
    r.semitrailer_imu.accel_z_mps2 = semitrailer_imu_[3].update(t_s, trailer.accel_z_mps2);
  }
  r.steering_wheel_angle_rad = steering_[0].update(t_s, k.steering_wheel_angle_rad);
  // A wheel-speed sensor counts pulses: it reads a magnitude, never below zero, and nothing at
  // all below its lowest detectable speed (about 0.5 km/h for ABS sensors). Noise must not make
  // a standing truck "drive backwards" (CCVS has no negative speed: the ECU would reject it).
  constexpr double kLowestDetectable_mps = 0.5 / 3.6;
  const double speed = speed_[0].update(t_s, k.speed_mps);
  r.speed_mps = k.speed_mps < kLowestDetectable_mps ? 0.0 : std::max(0.0, speed);
  r.preview_left_m = preview_[0].update(t_s, k.preview_left_m);
  r.preview_right_m = preview_[1].update(t_s, k.preview_right_m);
  return r;
}

}  // namespace wheelload::harness
