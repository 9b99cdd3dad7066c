#include "wheelload/harness/bus_profile_inputs.hpp"

#include <algorithm>
#include <stdexcept>

namespace wheelload::harness {

ProfileInputs profile_inputs(const std::string& name) {
  // The periods of docs/firmware.md's profile table (issue 16): classic 500 kbit/s, classic
  // 250 kbit/s (every truck frame at 20 ms), CAN FD (WL_SENSOR_FD every ms with the whole
  // sample; the semitrailer IMU a classic frame at 10 ms). SSI is read by nothing: not sent.
  ProfileInputs p;
  if (name == "j1939-500k") {
    p.name = "j1939-500k";
  } else if (name == "j1939-250k") {
    p.name = "j1939-250k";
    p.ari_ms = p.accs_ms = p.ride_height_ms = p.semitrailer_imu_ms = p.road_preview_ms = 20;
    p.loads_ms = 50;
  } else if (name == "j1939-fd") {
    p.name = "j1939-fd";
    p.fd = true;
    p.ari_ms = p.accs_ms = p.ride_height_ms = p.road_preview_ms = 0;
    p.semitrailer_imu_ms = 10;
    p.sensor_fd_ms = 1;
  } else {
    throw std::invalid_argument("bus profile '" + name + "' is not one of j1939-500k, j1939-250k, j1939-fd");
  }
  return p;
}

double effective_latency_us(const scenario::TruckChannelSpec& c) {
  const double internal_hz = std::max(1000.0, c.rate_hz);
  return 1e6 * (c.latency_s + 0.5 * (1.0 / c.rate_hz - 1.0 / internal_hz));
}

scenario::SensorSpec truck_sensors_for(const scenario::Scenario& s) {
  scenario::SensorSpec out = s.sensors;
  if (s.bus_profile.empty()) return out;
  const ProfileInputs p = profile_inputs(s.bus_profile);
  scenario::TruckSensorSpec& t = out.truck;
  // A channel inside WL_SENSOR_FD samples at its period; else at its own frame's.
  const auto rate = [&](int own_ms) { return 1000.0 / static_cast<double>(own_ms > 0 ? own_ms : p.sensor_fd_ms); };
  if (!t.ride_height_m.rate_given) t.ride_height_m.rate_hz = rate(p.ride_height_ms);
  if (!t.angular_rate_radps.rate_given) t.angular_rate_radps.rate_hz = rate(p.ari_ms);
  if (!t.specific_force_mps2.rate_given) t.specific_force_mps2.rate_hz = rate(p.accs_ms);
  if (!t.road_preview_m.rate_given) t.road_preview_m.rate_hz = rate(p.road_preview_ms);
  if (!t.semitrailer_imu_rate_given) t.semitrailer_imu_rate_hz = 1000.0 / static_cast<double>(p.semitrailer_imu_ms);
  return out;
}

}  // namespace wheelload::harness
