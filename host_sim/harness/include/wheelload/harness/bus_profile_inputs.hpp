#pragma once
/// What a bus profile (protocol/bus_profiles.hpp, docs/firmware.md "Bus profiles") asks of the
/// truck's sensor nodes: each input message's period, and from it each sensor group's output
/// rate. The harness's one reading of the profile's input periods: the sensor nodes
/// (sensor_nodes.hpp) send at these periods and the truck sensor suite samples at these rates.
#include <string>

#include "wheelload/scenario/scenario.hpp"

namespace wheelload::harness {

/// The input periods of one profile (ms; 0 = not sent in the profile).
struct ProfileInputs {
  const char* name = "";
  bool fd = false;             ///< WL_SENSOR_FD carries the whole sample (ride heights, tractor IMU, road)
  int ccvs_ms = 100;
  int vdc2_ms = 10;
  int ari_ms = 10;
  int accs_ms = 20;
  int ride_height_ms = 10;     ///< WL_RIDE_HEIGHT_A/_B/_C
  int semitrailer_imu_ms = 20;
  int road_preview_ms = 10;
  int sensor_fd_ms = 0;        ///< WL_SENSOR_FD
  /// The ECU's load output period in the profile (WL_LOADS_A/_B, or WL_OUTPUT_FD): what the
  /// harness scores at.
  int loads_ms = 20;
};

/// The profile named `name` (scenario::bus_profile_names()). Throws std::invalid_argument for
/// another name.
ProfileInputs profile_inputs(const std::string& name);

/// The scenario's sensor set with every truck channel rate the scenario did not give taken from
/// its bus profile (1000 / the period of the frame that carries the channel); unchanged for a
/// scenario without a profile (the legacy plants).
scenario::SensorSpec truck_sensors_for(const scenario::Scenario& s);

/// How old a channel's sent value is on average against the instant it is sent at: its own
/// latency plus half its output period less half an internal sample (the boxcar's centre;
/// truck_sensors.hpp), in microseconds.
double effective_latency_us(const scenario::TruckChannelSpec& c);

}  // namespace wheelload::harness
