#pragma once
/// The host side of the protocol: the sensor nodes' frames a simulated truck puts on the bus,
/// and the decoding of what the wheelload ECU sends back. Uses the same protocol table and
/// codec as the firmware (firmware/protocol).
#include <array>
#include <limits>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "wheelload/hal/can_bus.hpp"
#include "wheelload/protocol/messages.hpp"
#include "wheelload/protocol/protocol_table.hpp"

namespace wheelload::harness {

/// A sized, read-only view of signal values (physical, table order; NaN = not available): a
/// plain array or std::array converts to it, so its length travels with it.
struct SignalValues {
  const double* data = nullptr;
  std::size_t size = 0;
  SignalValues(const double* d, std::size_t n) : data(d), size(n) {}
  template <std::size_t N>
  SignalValues(const double (&a)[N]) : data(a), size(N) {}  // NOLINT(google-explicit-constructor)
  template <std::size_t N>
  SignalValues(const std::array<double, N>& a) : data(a.data()), size(N) {}  // NOLINT(google-explicit-constructor)
};

/// A frame of message `id` carrying `values`, from the message's default source address unless
/// `source` is given. Throws std::invalid_argument when `values` holds fewer values than the
/// message has signals (a shorter array used to be read past its end).
hal::CanFrame make_frame(protocol::MessageId id, SignalValues values, int source = -1);

/// An extended frame of message `id` with the table's priority, PGN and DLC, from its default
/// source address unless `source` (0..253) is given; data all zero.
hal::CanFrame frame_header(protocol::MessageId id, int source = -1);

/// A frame carrying a typed message view (protocol/messages.hpp): its named fields go into
/// their signals through the table; a non-finite field is sent as "not available". What the
/// truck's sensor nodes use (sensor_nodes.hpp), so no caller orders values by hand.
template <class View>
hal::CanFrame make_frame(const View& view, int source = -1) {
  hal::CanFrame f = frame_header(View::kId, source);
  protocol::FieldMask available = 0;
  for (int k = 0; k < protocol::field_count<View>(); ++k) {
    if (std::isfinite(static_cast<double>(view.*View::kFields[k]))) {
      available = static_cast<protocol::FieldMask>(available | (1u << k));
    }
  }
  protocol::encode_view(view, f.data, available);
  return f;
}

/// What the ECU last reported, decoded from its frames.
struct EcuReport {
  std::array<double, 6> load_N{};
  std::array<double, 3> axle_ltr{};
  double vehicle_ltr = 0.0;
  std::array<double, 8> q{};
  std::array<double, 8> qd{};
  bool loads_valid = false;      ///< the last load frames carried values (not "not available")
  bool state_valid = false;
  std::array<double, 6> axle_weight_kg{{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()}};  ///< VW: each real axle's static weight, front to back
  /// WL_LOAD_SIGMA: each wheel's one-sigma load band (N; NaN where the frame said "not
  /// available") and ModelConsistent (-1: not available, or no such frame yet).
  std::array<double, 6> load_sigma_N{};
  int model_consistent = -1;
  // Status frame (-1 in a field the frame carried as "not available")
  bool have_status = false;
  int converged = 0, deflection_fresh = 0, speed_fresh = 0, lateral_fresh = 0, road_fresh = 0, status_loads_valid = 0;
  int road_mode = 0;
  int deflection_plausible = 1;  ///< 0: the ECU found a measured coordinate frozen while moving
  long rejected_frames = 0, missed_periods = 0, sequence = -1, restarts = 0;
  // Bookkeeping
  long frames = 0;               ///< frames from the ECU absorbed
  long load_frames = 0;          ///< WL_LOADS_B frames absorbed (one per load update)
  long status_frames = 0;        ///< WL_STATUS frames absorbed
  int answered_sample = -1;      ///< SampleCounter the last WL_LOADS_B answered (-1: none)
  /// WL_ROLLOVER (issue 17), the last one received: NaN / -1 where the frame said "not available".
  double ltr_predicted = std::numeric_limits<double>::quiet_NaN();
  double worst_axle_ltr = std::numeric_limits<double>::quiet_NaN();
  double recommended_speed_mps = std::numeric_limits<double>::quiet_NaN();
  double time_to_rollover_s = std::numeric_limits<double>::quiet_NaN();  ///< NaN: none within the horizon, or not available
  int warning_level = -1;
  int baseline_triggered = -1;
  long rollover_frames = 0;
};

/// Updates `r` from one frame; returns the message it was (kMessageCount for other traffic).
protocol::MessageId absorb_ecu_frame(const hal::CanFrame& f, EcuReport& r);

}  // namespace wheelload::harness
