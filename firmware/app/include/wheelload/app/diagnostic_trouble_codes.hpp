#pragma once
/// The firmware's diagnostic trouble codes (J1939-73; issue 17): ONE table (kDtcTable) of every
/// fault the firmware detects, with its SPN, FMI, lamp and debounce, which the DM1/DM2 sender
/// (diagnostic_messages.hpp), docs/diagnostics.md (checked against it by a test) and the tests
/// all read; and DtcMonitor, the state of each DTC: active after its condition has held for the
/// debounce, inactive (previously active) as soon as it clears, the occurrence count counting
/// every inactive-to-active edge (7 bits, saturating at 126), everything cleared by DM11.
/// constexpr table (flash), 6 bytes of state per DTC, no heap.
#include <cstdint>

#include "wheelload/protocol/j1939_transport.hpp"
#include "wheelload/protocol/table_text.hpp"

namespace wheelload::app {

/// The faults, in kDtcTable order.
enum DtcId : std::uint8_t {
  kDtcRideHeightsMissing = 0,
  kDtcSpeedMissing,
  kDtcLateralMissing,
  kDtcRoadMissing,
  kDtcTractorImuMissing,
  kDtcTrailerImuMissing,
  kDtcRideHeightsStuck,
  kDtcRideHeightsOffLine,
  kDtcRideHeightsOutOfRange,
  kDtcSpeedOutOfRange,
  kDtcLateralOutOfRange,
  kDtcRoadOutOfRange,
  kDtcTractorImuOutOfRange,
  kDtcTrailerImuOutOfRange,
  kDtcCalibrationInvalid,
  kDtcConfigurationRefused,
  kDtcIntegrityFailed,
  kDtcBusOff,
  kDtcTransmitOverrun,
  kDtcCount
};

/// Lamps a DTC lights while active (bits; DM1 byte 0 ORs them over the active DTCs).
enum DtcLamp : std::uint8_t { kLampNone = 0, kLampAmber = 1u << 0, kLampProtect = 1u << 1 };

/// How a DTC's condition is judged: kState, the condition given at each update; kEvent, an
/// event (a rejected frame, a failed send, a bus-off report) within the last kDtcEventWindowMs,
/// so that the debounce asks for events that keep coming.
enum class DtcKind : std::uint8_t { kState, kEvent };

/// An event-kind condition holds this long after each event (ms).
inline constexpr std::uint16_t kDtcEventWindowMs = 200;

/// The proprietary SPN range J1939 leaves to manufacturers.
inline constexpr std::uint32_t kProprietarySpnFirst = 520192;
inline constexpr std::uint32_t kProprietarySpnLast = 524287;

/// wheelload's own SPNs (proprietary range).
inline constexpr std::uint32_t kSpnRideHeights = 520192;      ///< suspension deflection / ride-height sensors
inline constexpr std::uint32_t kSpnRoadPreview = 520193;      ///< road profile input
inline constexpr std::uint32_t kSpnTractorImu = 520194;       ///< ARI + ACCS
inline constexpr std::uint32_t kSpnSemitrailerImu = 520195;   ///< WL_SEMITRAILER_IMU
inline constexpr std::uint32_t kSpnCalibration = 520196;      ///< the calibration record
inline constexpr std::uint32_t kSpnConfiguration = 520197;    ///< the ECU configuration / vehicle description
inline constexpr std::uint32_t kSpnLoadEstimate = 520198;     ///< the load estimate (integrity monitor)
inline constexpr std::uint32_t kSpnOutputFrames = 520199;     ///< wheelload's transmitted frames

/// J1939-73 FMIs used here.
enum Fmi : std::uint8_t {
  kFmiErratic = 2,              ///< data erratic, intermittent or incorrect
  kFmiAbnormalUpdateRate = 9,   ///< abnormal update rate (missing)
  kFmiOutOfCalibration = 13,
  kFmiSpecialInstructions = 14,
  kFmiNetworkDataInError = 19,  ///< received network data in error
  kFmiConditionExists = 31,
};

/// One row of the table. The name and condition are the host's (docs check, reports): an MCU
/// build keeps "" (protocol/table_text.hpp), so they are not linked into a firmware image.
struct DtcDef {
  constexpr DtcDef(DtcId id_, std::uint32_t spn_, std::uint8_t fmi_, std::uint8_t lamps_, DtcKind kind_,
                   std::uint16_t debounce_ms_, const char* name_, const char* condition_)
      : id(id_), spn(spn_), fmi(fmi_), lamps(lamps_), kind(kind_), debounce_ms(debounce_ms_),
        name(protocol::table_text(name_)), condition(protocol::table_text(condition_)) {}

  DtcId id;
  std::uint32_t spn;
  std::uint8_t fmi;
  std::uint8_t lamps;  ///< DtcLamp bits
  DtcKind kind;
  std::uint16_t debounce_ms;  ///< the condition holds this long before the DTC is active
  const char* name;
  const char* condition;  ///< what sets it (docs/diagnostics.md prints this)
};

// Why these FMIs and lamps (docs/diagnostics.md has the whole argument):
// - missing input: FMI 9, abnormal update rate: the frames stopped coming within their timeout;
// - stuck: FMI 2 (data incorrect), not 7 (mechanical system not responding): the sensor's data
//   is frozen while the truck moves; 7 describes an actuator that does not follow its command;
// - ride heights off the line of their axle group: FMI 13, out of calibration;
// - rejected values (error / not-available codes, out of the table's range): FMI 19, received
//   network data in error, which says the fault is in what came over the bus;
// - calibration record not ok: FMI 13; configuration refused: FMI 14 (special instructions:
//   the service tool's config_error text says what);
// - integrity monitor failed: FMI 31, condition exists: the sensors and the model disagree and
//   the monitor cannot say which sensor;
// - bus-off: SPN 639 (J1939 network #1) FMI 14: no FMI 0-13 describes a controller that left the
//   bus (wiring, termination or another node's fault), so it needs the special instructions;
// - transmit overrun: FMI 9 on wheelload's own output frames: they did not go out at their rate.
// Amber warning lamp: every fault that makes the loads invalid (the estimator stops or refuses
// its loads). Protect lamp: the integrity monitor, whose most likely cause is mechanical rather
// than electronic (a broken spring or bellow, a shifted or over-limit payload): J1939-73's
// protect lamp is for a vehicle-system problem that is not electronic. Never red stop lamp
// (wheelload is advisory, never a reason to stop at once) nor MIL (not emissions related).
// Faults that leave the loads valid (VDC2 missing: the model runs without the lateral
// acceleration; occasional rejected frames; transmit overruns) light nothing.
inline constexpr DtcDef kDtcTable[kDtcCount] = {
    {kDtcRideHeightsMissing, kSpnRideHeights, kFmiAbnormalUpdateRate, kLampAmber, DtcKind::kState, 100,
     "RideHeightsMissing", "a suspension / ride-height frame (WL_SUSPENSION_*, WL_RIDE_HEIGHT_* or WL_SENSOR_FD) timed out"},
    {kDtcSpeedMissing, 84, kFmiAbnormalUpdateRate, kLampAmber, DtcKind::kState, 100, "SpeedMissing",
     "CCVS (SPN 84 wheel-based speed) timed out"},
    {kDtcLateralMissing, 1809, kFmiAbnormalUpdateRate, kLampNone, DtcKind::kState, 100, "LateralMissing",
     "VDC2 (SPN 1809 lateral acceleration) timed out"},
    {kDtcRoadMissing, kSpnRoadPreview, kFmiAbnormalUpdateRate, kLampAmber, DtcKind::kState, 100, "RoadMissing",
     "the road input (WL_ROAD_PREVIEW, or WL_ROAD_WHEEL_A/B on a bench) timed out"},
    {kDtcTractorImuMissing, kSpnTractorImu, kFmiAbnormalUpdateRate, kLampAmber, DtcKind::kState, 100,
     "TractorImuMissing", "ARI or ACCS (the tractor IMU) timed out (pitch estimators)"},
    {kDtcTrailerImuMissing, kSpnSemitrailerImu, kFmiAbnormalUpdateRate, kLampAmber, DtcKind::kState, 100,
     "TrailerImuMissing", "WL_SEMITRAILER_IMU timed out (when configured)"},
    {kDtcRideHeightsStuck, kSpnRideHeights, kFmiErratic, kLampAmber, DtcKind::kState, 0, "RideHeightsStuck",
     "a measured deflection or ride height frozen while moving (StuckDetector; its timeout is the debounce)"},
    {kDtcRideHeightsOffLine, kSpnRideHeights, kFmiOutOfCalibration, kLampAmber, DtcKind::kState, 0,
     "RideHeightsOffLine", "a three-axle group's middle ride height off the line of the outer two (1 s mean)"},
    {kDtcRideHeightsOutOfRange, kSpnRideHeights, kFmiNetworkDataInError, kLampNone, DtcKind::kEvent, 1000,
     "RideHeightsOutOfRange", "suspension / ride-height frames rejected for their values for 1 s"},
    {kDtcSpeedOutOfRange, 84, kFmiNetworkDataInError, kLampNone, DtcKind::kEvent, 1000, "SpeedOutOfRange",
     "CCVS frames rejected for their values for 1 s"},
    {kDtcLateralOutOfRange, 1809, kFmiNetworkDataInError, kLampNone, DtcKind::kEvent, 1000, "LateralOutOfRange",
     "VDC2 frames rejected for their values for 1 s"},
    {kDtcRoadOutOfRange, kSpnRoadPreview, kFmiNetworkDataInError, kLampNone, DtcKind::kEvent, 1000, "RoadOutOfRange",
     "road frames rejected for their values for 1 s"},
    {kDtcTractorImuOutOfRange, kSpnTractorImu, kFmiNetworkDataInError, kLampNone, DtcKind::kEvent, 1000,
     "TractorImuOutOfRange", "ARI / ACCS frames rejected for their values for 1 s"},
    {kDtcTrailerImuOutOfRange, kSpnSemitrailerImu, kFmiNetworkDataInError, kLampNone, DtcKind::kEvent, 1000,
     "TrailerImuOutOfRange", "WL_SEMITRAILER_IMU frames rejected for their values for 1 s"},
    {kDtcCalibrationInvalid, kSpnCalibration, kFmiOutOfCalibration, kLampAmber, DtcKind::kState, 0,
     "CalibrationInvalid", "the calibration record is missing, corrupt, of another version or out of range"},
    {kDtcConfigurationRefused, kSpnConfiguration, kFmiSpecialInstructions, kLampAmber, DtcKind::kState, 0,
     "ConfigurationRefused", "the configuration or vehicle description was refused (config_error says why)"},
    {kDtcIntegrityFailed, kSpnLoadEstimate, kFmiConditionExists, kLampAmber | kLampProtect, DtcKind::kState, 500,
     "IntegrityFailed", "the integrity monitor's mean NIS above its limit with the estimate inconsistent"},
    {kDtcBusOff, 639, kFmiSpecialInstructions, kLampAmber, DtcKind::kEvent, 0, "BusOff",
     "the CAN interface reported an error (bus off) or a controller error frame said bus off"},
    {kDtcTransmitOverrun, kSpnOutputFrames, kFmiAbnormalUpdateRate, kLampNone, DtcKind::kEvent, 1000,
     "TransmitOverrun", "frames refused by a full transmit queue (send_failures) for 1 s"},
};

constexpr bool dtc_table_in_order() {
  for (int i = 0; i < kDtcCount; ++i) {
    if (kDtcTable[i].id != i) return false;
  }
  return true;
}
static_assert(dtc_table_in_order(), "kDtcTable in DtcId order");
static_assert(kDtcCount <= 32, "DtcMonitor's masks hold one bit per DTC");

/// A set of DTCs, bit i: DtcId i.
using DtcMask = std::uint32_t;
constexpr DtcMask dtc_bit(DtcId id) { return DtcMask(1) << id; }

/// The state of every DTC of kDtcTable.
class DtcMonitor {
 public:
  /// One update at now_us: `conditions` holds the kState DTCs whose condition holds now, `events`
  /// the kEvent DTCs whose event happened since the last update. Returns the DTCs whose active
  /// state changed (either way).
  DtcMask update(std::uint64_t now_us, DtcMask conditions, DtcMask events) {
    // Whole milliseconds (a 32-bit division: a 64-bit one is a library call on a Cortex-M); the
    // remainder carries to the next update.
    std::uint32_t dt_ms = 0;
    if (!have_time_) {
      last_us_ = now_us;
      have_time_ = true;
    } else if (now_us > last_us_) {
      const std::uint64_t d_us = now_us - last_us_;
      if (d_us >= 65535000u) {
        dt_ms = 0xFFFFu;
        last_us_ = now_us;
      } else {
        dt_ms = static_cast<std::uint32_t>(d_us) / 1000u;
        last_us_ += std::uint64_t(dt_ms) * 1000u;
      }
    }
    DtcMask changed = 0;
    for (int i = 0; i < kDtcCount; ++i) {
      const DtcDef& def = kDtcTable[i];
      State& s = state_[i];
      bool condition;
      if (def.kind == DtcKind::kEvent) {
        if ((events >> i) & 1u) s.since_event_ms = 0;
        else s.since_event_ms = add_sat(s.since_event_ms, dt_ms);
        condition = s.since_event_ms < kDtcEventWindowMs;
      } else {
        condition = ((conditions >> i) & 1u) != 0;
      }
      if (!condition) {
        s.held_ms = 0;
        s.flags &= static_cast<std::uint8_t>(~kConditionSeen);
        if (s.flags & kActive) {
          s.flags = static_cast<std::uint8_t>((s.flags & ~kActive) | kPreviouslyActive);
          changed |= DtcMask(1) << i;
        }
        continue;
      }
      // The first update with the condition counts nothing; the debounce counts from there.
      if (s.flags & kConditionSeen) s.held_ms = add_sat(s.held_ms, dt_ms);
      s.flags |= kConditionSeen;
      if (!(s.flags & kActive) && s.held_ms >= def.debounce_ms) {
        s.flags = static_cast<std::uint8_t>((s.flags | kActive) & ~kPreviouslyActive);
        if (s.occurrence < protocol::kOccurrenceCountMax) ++s.occurrence;
        changed |= DtcMask(1) << i;
      }
    }
    return changed;
  }

  /// DM11: every DTC inactive and not previously active, every occurrence count 0, every
  /// debounce restarted (a condition still present comes back after its debounce). Returns the
  /// DTCs that were active.
  DtcMask clear() {
    const DtcMask was = active();
    for (State& s : state_) {
      s.held_ms = 0;
      s.occurrence = 0;
      s.flags = 0;
    }
    return was;
  }

  bool active(DtcId id) const { return (state_[id].flags & kActive) != 0; }
  bool previously_active(DtcId id) const { return (state_[id].flags & kPreviouslyActive) != 0; }
  std::uint8_t occurrence(DtcId id) const { return state_[id].occurrence; }
  DtcMask active() const { return mask_of(kActive); }
  DtcMask previously_active() const { return mask_of(kPreviouslyActive); }

  /// The DTCs of `set` in table order (at most kDtcCount) into out; returns the count.
  int list(DtcMask set, protocol::Dtc* out) const {
    int n = 0;
    for (int i = 0; i < kDtcCount; ++i) {
      if (!((set >> i) & 1u)) continue;
      out[n].spn = kDtcTable[i].spn;
      out[n].fmi = kDtcTable[i].fmi;
      out[n].occurrence = state_[i].occurrence;
      ++n;
    }
    return n;
  }
  /// The lamps the DTCs of `set` light.
  static protocol::DmLamps lamps(DtcMask set) {
    std::uint8_t on = 0;
    for (int i = 0; i < kDtcCount; ++i) {
      if ((set >> i) & 1u) on = static_cast<std::uint8_t>(on | kDtcTable[i].lamps);
    }
    protocol::DmLamps l;
    l.amber_warning = (on & kLampAmber) != 0;
    l.protect = (on & kLampProtect) != 0;
    return l;
  }

 private:
  enum Flag : std::uint8_t { kActive = 1u << 0, kPreviouslyActive = 1u << 1, kConditionSeen = 1u << 2 };
  struct State {
    std::uint16_t held_ms = 0;         ///< how long the condition has held (saturating)
    std::uint16_t since_event_ms = 0xFFFFu;  ///< kEvent: since the last event (saturating)
    std::uint8_t occurrence = 0;
    std::uint8_t flags = 0;
  };
  static std::uint16_t add_sat(std::uint16_t a, std::uint32_t b) {
    const std::uint32_t s = a + b;
    return static_cast<std::uint16_t>(s > 0xFFFFu ? 0xFFFFu : s);
  }
  DtcMask mask_of(std::uint8_t flag) const {
    DtcMask m = 0;
    for (int i = 0; i < kDtcCount; ++i) {
      if (state_[i].flags & flag) m |= DtcMask(1) << i;
    }
    return m;
  }

  State state_[kDtcCount];
  std::uint64_t last_us_ = 0;
  bool have_time_ = false;
};

}  // namespace wheelload::app
