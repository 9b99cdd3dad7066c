#include "wheelload/harness/bus_profile_inputs.hpp"

#include <algorithm>
#include <stdexcept>

#include "wheelload/protocol/bus_profiles.hpp"

namespace wheelload::harness {

ProfileInputs profile_inputs(const std::string& name) {
  // The periods of the protocol's one table (protocol/bus_profiles.hpp). SSI is read by nothing:
  // no profile sends it.
  protocol::BusProfileId id{};
  if (!protocol::find_bus_profile(name.c_str(), id)) {
    throw std::invalid_argument("bus profile '" + name + "' is not one of j1939-500k, j1939-250k, j1939-fd");
  }
  const protocol::BusProfile& b = protocol::bus_profile(id);
  ProfileInputs p;
  p.name = b.name;
  p.fd = b.fd;
  p.ccvs_ms = b.period_ms[protocol::kMsgCcvs];
  p.vdc2_ms = b.period_ms[protocol::kMsgVdc2];
  p.ari_ms = b.period_ms[protocol::kMsgAri];
  p.accs_ms = b.period_ms[protocol::kMsgAccs];
  p.ride_height_ms = b.period_ms[protocol::kMsgRideHeightA];
  p.semitrailer_imu_ms = b.period_ms[protocol::kMsgSemitrailerImu];
  p.road_preview_ms = b.period_ms[protocol::kMsgRoadPreview];
  p.sensor_fd_ms = b.period_ms[protocol::kMsgSensorFd];
  p.loads_ms = b.fd ? b.period_ms[protocol::kMsgOutputFd] : b.period_ms[protocol::kMsgLoadsB];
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
