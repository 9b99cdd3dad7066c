#pragma once
/// Bus profiles (issue 16): each a named configuration of the bus wheelload sits on: its bit
/// rates, whether it is CAN FD, and the period of every message of the protocol table in it
/// (the truck's sensor rates, wheelload's output rates, and so the frame set). The ECU takes
/// its output periods from its profile (EcuConfig::bus_profile, app/output_encoder.hpp) and its
/// input timeouts from the profile's input periods; wheelload-dbc --bus-load computes each
/// profile's bus load from this table (protocol/bus_load.hpp). Header-only, constexpr.
///
/// Why these rates (docs/firmware.md "Bus profiles"):
/// - j1939-500k (J1939-14, the default): the sensors at the rates production trucks send them
///   (ride heights and ARI every 10 ms, ACCS 20 ms), the loads and LTRs every 20 ms (50 Hz):
///   a rollover warning needs the LTR well inside the roll mode's ~0.5-1 Hz and its ~1 s lead
///   time, so 20 ms of latency is small, and J1939's stability messages run at 10-20 ms.
/// - j1939-250k (J1939-11/-15): half the bit rate, so the fast inputs at 20 ms and the outputs
///   at 50 ms (20 Hz), still 10-20x faster than the roll mode.
/// - j1939-fd (ISO CAN FD, J1939-22 style, 500 kbit/s arbitration, 2 Mbit/s data): one
///   WL_SENSOR_FD frame carries the whole sensor sample at 1 kHz, WL_OUTPUT_FD all outputs
///   every 20 ms.
/// WL_ROLLOVER (issue 17) goes out every 50 ms in every profile: at the loads' 20 ms j1939-500k
/// would be over its 30 % budget (30.3 %) and j1939-fd at 39.95 % of its 40 %.
/// In every profile the diagnostics (WL_RATES_*, WL_STATE_*) are sent only on request (RQST),
/// CCVS/VDC2/VW/CVW/WL_STATUS* keep their J1939 rates, and RQST/ACKM are events (period 0).
#include <cstdint>

#include "wheelload/protocol/protocol_table.hpp"

namespace wheelload::protocol {

enum class BusProfileId : std::uint8_t { kJ1939_500k = 0, kJ1939_250k = 1, kJ1939Fd = 2 };
inline constexpr int kBusProfileCount = 3;

struct BusProfile {
  const char* name;                   ///< "j1939-500k" (default), "j1939-250k", "j1939-fd"
  std::uint32_t nominal_bitrate_bps;  ///< arbitration (and classic) bit rate
  std::uint32_t data_bitrate_bps;     ///< == nominal for classic; the FD data phase's rate
  bool fd;                            ///< a CAN FD bus (classic frames may still run on it)
  /// This profile's period of every message, by MessageId:
  /// inputs: the period the truck's nodes send at (and the ECU expects);
  /// outputs: the ECU's transmit period; 0 = not sent periodically in this profile
  /// (on request / on event, or not part of the profile's frame set).
  std::uint16_t period_ms[kMessageCount];
  const char* comment;
};

inline constexpr BusProfileId kDefaultBusProfile = BusProfileId::kJ1939_500k;

namespace detail {
// One row per message, in MessageId order: {j1939-500k, j1939-250k, j1939-fd}. A static_assert
// below checks the row count against kMessageCount, so a new message cannot be forgotten here.
struct PeriodRow {
  MessageId id;
  std::uint16_t period_ms[kBusProfileCount];
};
inline constexpr PeriodRow kPeriodRows[] = {
    // The seed's legacy / bench feed (deflections, per-wheel road): the table's 1 ms in every
    // profile, not part of a truck profile's frame set (is_bench_feed; no bus budget counts it).
    {kMsgSuspensionA, {1, 1, 1}},
    {kMsgSuspensionB, {1, 1, 1}},
    {kMsgCcvs, {100, 100, 100}},
    {kMsgVdc2, {10, 10, 10}},
    {kMsgRoadPreview, {10, 20, 0}},  // FD: in WL_SENSOR_FD
    {kMsgRoadWheelA, {1, 1, 1}},
    {kMsgRoadWheelB, {1, 1, 1}},
    {kMsgLoadsA, {20, 50, 0}},  // FD: in WL_OUTPUT_FD
    {kMsgLoadsB, {20, 50, 0}},
    {kMsgLtr, {20, 50, 0}},
    {kMsgRatesA, {0, 0, 0}},  // diagnostics: on request only
    {kMsgRatesB, {0, 0, 0}},
    {kMsgStateA, {0, 0, 0}},
    {kMsgStateB, {0, 0, 0}},
    {kMsgVehicleWeight, {1000, 1000, 1000}},  // six frames (one per axle) each period
    {kMsgStatus, {100, 100, 100}},
    {kMsgAri, {10, 20, 0}},   // FD: in WL_SENSOR_FD
    {kMsgAccs, {20, 20, 0}},  // FD: in WL_SENSOR_FD
    {kMsgSsi, {0, 0, 0}},     // not read by the ECU (its attitude comes from the rates)
    {kMsgRideHeightA, {10, 20, 0}},  // FD: in WL_SENSOR_FD
    {kMsgRideHeightB, {10, 20, 0}},
    {kMsgRideHeightC, {10, 20, 0}},
    {kMsgSemitrailerImu, {20, 20, 10}},  // FD: a classic frame on the FD bus
    {kMsgLoadSigma, {100, 100, 0}},      // FD: in WL_OUTPUT_FD
    {kMsgCombinationWeight, {1000, 1000, 1000}},
    {kMsgStatusB, {100, 100, 100}},
    {kMsgRollover, {50, 50, 50}},  // not the loads' 20 ms: 500k would be at 30.3 %, FD at 39.95 %
    {kMsgRequest, {0, 0, 0}},  // events
    {kMsgAcknowledgment, {0, 0, 0}},
    {kMsgDm1, {1000, 1000, 1000}},  // J1939-73: every second (one frame; a BAM with more than one DTC)
    {kMsgDm2, {0, 0, 0}},           // on request
    {kMsgDm11, {0, 0, 0}},          // events
    {kMsgTpCm, {0, 0, 0}},          // with a DM1/DM2 of more than one DTC
    {kMsgTpDt, {0, 0, 0}},
    {kMsgSensorFd, {0, 0, 1}},
    {kMsgOutputFd, {0, 0, 20}},
};
static_assert(sizeof(kPeriodRows) / sizeof(kPeriodRows[0]) == kMessageCount, "a period row for every message");

constexpr bool rows_in_order() {
  for (int i = 0; i < kMessageCount; ++i) {
    if (kPeriodRows[i].id != i) return false;
  }
  return true;
}
static_assert(rows_in_order(), "kPeriodRows in MessageId order");

constexpr BusProfile make_profile(const char* name, std::uint32_t nominal_bps, std::uint32_t data_bps, bool fd,
                                  int column, const char* comment) {
  BusProfile p{name, nominal_bps, data_bps, fd, {}, comment};
  for (int i = 0; i < kMessageCount; ++i) p.period_ms[i] = kPeriodRows[i].period_ms[column];
  return p;
}

inline constexpr BusProfile kBusProfiles[kBusProfileCount] = {
    make_profile("j1939-500k", 500000, 500000, false, 0,
                 "classic CAN at 500 kbit/s (J1939-14): sensors at production rates, loads and LTR at 50 Hz"),
    make_profile("j1939-250k", 250000, 250000, false, 1,
                 "classic CAN at 250 kbit/s (J1939-11/-15): fast sensors at 50 Hz, loads and LTR at 20 Hz"),
    make_profile("j1939-fd", 500000, 2000000, true, 2,
                 "CAN FD, 500 kbit/s arbitration and 2 Mbit/s data (J1939-22 style): one FD frame per 1 kHz sensor "
                 "sample, one FD output frame at 50 Hz"),
};

constexpr bool same_name(const char* a, const char* b) {
  if (a == nullptr || b == nullptr) return false;
  while (*a != '\0' && *a == *b) {
    ++a;
    ++b;
  }
  return *a == *b;
}
}  // namespace detail

/// The profile `id` (an id outside the enum gives the default profile).
constexpr const BusProfile& bus_profile(BusProfileId id) {
  const int i = static_cast<int>(id);
  return detail::kBusProfiles[i >= 0 && i < kBusProfileCount ? i : static_cast<int>(kDefaultBusProfile)];
}

/// Finds a profile by its exact name; false (and `out` untouched) when none has it.
constexpr bool find_bus_profile(const char* name, BusProfileId& out) {
  for (int i = 0; i < kBusProfileCount; ++i) {
    if (detail::same_name(detail::kBusProfiles[i].name, name)) {
      out = static_cast<BusProfileId>(i);
      return true;
    }
  }
  return false;
}

/// The seed's legacy and bench frames (WL_SUSPENSION_A/B, WL_ROAD_WHEEL_A/B): they keep the
/// table's 1 ms in every profile so the bench and old logs still run, but no truck sends them,
/// so a profile's frame set and bus budget leave them out.
constexpr bool is_bench_feed(MessageId id) {
  return id == kMsgSuspensionA || id == kMsgSuspensionB || id == kMsgRoadWheelA || id == kMsgRoadWheelB;
}

/// Frames of message `id` sent each period: VW is one frame per real axle (six), every other
/// message one.
constexpr int frames_per_period(MessageId id) { return id == kMsgVehicleWeight ? 6 : 1; }

/// True when `id` is periodic in `profile` and part of its frame set (not the bench feed).
constexpr bool in_profile(const BusProfile& profile, MessageId id) {
  return id < kMessageCount && profile.period_ms[id] != 0 && !is_bench_feed(id);
}

}  // namespace wheelload::protocol
