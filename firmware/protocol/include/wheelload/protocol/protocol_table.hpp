#pragma once
/// The protocol table: every frame and signal wheelload reads or writes, the single source of
/// truth from which the codec works and wheelload.dbc is generated (tools/wheelload-dbc; a test
/// checks the committed DBC is current; docs/protocol-frames.md is generated from it the same
/// way). The comments here explain each choice; protocol/messages.hpp gives every message a
/// typed view with named, unit-carrying fields, so no caller indexes signals by number.
///
/// All multi-byte signals are little-endian (Intel), start_bit counts from bit 0 of byte 0.
#include <cstdint>

#include "wheelload/protocol/j1939.hpp"
#include "wheelload/protocol/table_text.hpp"

namespace wheelload::protocol {

/// The road frames' rolling SampleCounter counts 0..kSampleCounterModulo-1 and wraps: a
/// multiple of every output period in ticks of the bus profiles (1, 2, 4, 5, 10, 20, 25, 40,
/// 50, 100 ms at 1 kHz; 250 was not a multiple of 20 or 40), so a sensor-synchronous ECU can
/// send its outputs in phase with it (app/output_encoder.hpp). Below 251, the 8-bit codes.
inline constexpr int kSampleCounterModulo = 200;

enum class Direction : std::uint8_t { kToEcu, kFromEcu };

/// The rows' texts go through table_text() (table_text.hpp): an MCU build keeps only the numbers.
struct SignalDef {
  constexpr SignalDef(const char* name_, std::uint16_t start_bit_, std::uint8_t bits_, double scale_,
                      double offset_, double min_, double max_, const char* unit_, const char* comment_)
      : name(table_text(name_)), start_bit(start_bit_), bits(bits_), scale(scale_), offset(offset_), min(min_),
        max(max_), unit(table_text(unit_)), comment(table_text(comment_)) {}

  const char* name;
  std::uint16_t start_bit;  ///< up to 511: a CAN FD frame carries 64 bytes
  std::uint8_t bits;
  double scale;
  double offset;
  double min;  ///< physical range of valid values
  double max;
  const char* unit;
  const char* comment;
};

struct MessageDef {
  constexpr MessageDef(const char* name_, std::uint32_t pgn_, std::uint8_t priority_, std::uint8_t default_source_,
                       std::uint8_t dlc_, std::uint16_t period_ms_, Direction direction_, const SignalDef* signals_,
                       std::uint8_t signal_count_, const char* comment_, bool fd_ = false)
      : name(table_text(name_)), pgn(pgn_), priority(priority_), default_source(default_source_), dlc(dlc_),
        period_ms(period_ms_), direction(direction_), signals(signals_), signal_count(signal_count_),
        comment(table_text(comment_)), fd(fd_) {}

  const char* name;
  std::uint32_t pgn;
  std::uint8_t priority;
  std::uint8_t default_source;
  std::uint8_t dlc;         ///< payload length in bytes: 0..8 classic, an FD length (up to 64) when fd
  /// Nominal transmit period, the DBC's GenMsgCycleTime. Outputs: the default bus profile's
  /// (j1939-500k), or, for one that profile does not send, the profile's that does
  /// (WL_OUTPUT_FD), or 0 (on request or event: the diagnostics, ACKM). Inputs: the seed's and
  /// the simulated sensor nodes' rate (WL_SENSOR_FD: the FD profile's 1 ms; RQST: 0). Each
  /// profile's own periods, which the ECU and the bus load use: bus_profiles.hpp.
  std::uint16_t period_ms;
  Direction direction;
  const SignalDef* signals;
  std::uint8_t signal_count;
  const char* comment;
  bool fd = false;  ///< sent as a CAN FD frame (with bit-rate switch); classic CAN otherwise
};

/// Default source addresses (configurable in the firmware: EcuConfig::allowed_sources).
inline constexpr std::uint8_t kSaEngine = 0x00;           ///< sends CCVS
inline constexpr std::uint8_t kSaBrakes = 0x0B;           ///< brake system controller: VDC2
inline constexpr std::uint8_t kSaSuspensionSensors = 0x2F;
inline constexpr std::uint8_t kSaRoadSensor = 0x30;       ///< road profile sensor or bench road source
inline constexpr std::uint8_t kSaWheelload = 0x3A;        ///< the wheelload ECU
/// The tractor's IMU (ARI, ACCS, SSI): 0xE2 is the address of the example frames in Honeywell's
/// TARS manual (J1939 leaves it to the integrator); the semitrailer's IMU the next one. Both are
/// choices, configurable like every other source.
inline constexpr std::uint8_t kSaTractorImu = 0xE2;
inline constexpr std::uint8_t kSaSemitrailerImu = 0xE3;
/// A requester for the DBC (any node may send RQST): J1939's off-board diagnostic-service tool #1.
inline constexpr std::uint8_t kSaDiagnosticTool = 0xF9;

// Suspension deflection and body motion: 10 um / 10 urad per bit around a -0.32 offset gives
// +-0.32 m (rad) with room to spare and 0.01 mm resolution, finer than the sensors' 0.05 mm.
#define WL_DEFLECTION(name, start, comment) \
  SignalDef { name, start, 16, 1e-5, -0.32, -0.32, 0.32255, "m", comment }

inline constexpr SignalDef kSuspensionASignals[] = {
    WL_DEFLECTION("Q1_FrontLeftDeflection", 0, "suspension extension from static, + = rebound"),
    WL_DEFLECTION("Q2_FrontRightDeflection", 16, "suspension extension from static, + = rebound"),
    WL_DEFLECTION("Q3_RearLeftDeflection", 32, "suspension extension from static, + = rebound"),
    WL_DEFLECTION("Q4_RearRightDeflection", 48, "suspension extension from static, + = rebound"),
};
inline constexpr SignalDef kSuspensionBSignals[] = {
    WL_DEFLECTION("Q5_TrailerLeftDeflection", 0, "suspension extension from static, + = rebound"),
    WL_DEFLECTION("Q6_TrailerRightDeflection", 16, "suspension extension from static, + = rebound"),
    WL_DEFLECTION("Z_TractorHeave", 32, "tractor roll-axis heave from static, + = up"),
    SignalDef{"Theta_TractorRoll", 48, 16, 1e-5, -0.32, -0.32, 0.32255, "rad", "tractor roll, + = left side up"},
};
// J1939-71 CCVS (PGN 65265): only SPN 84 is used; the other bytes are sent as not available.
inline constexpr SignalDef kCcvsSignals[] = {
    SignalDef{"WheelBasedVehicleSpeed", 8, 16, 1.0 / 256.0, 0.0, 0.0, 250.996, "km/h", "SPN 84"},
};
// J1939-71 VDC2 (PGN 61449): the lateral acceleration (SPN 1809) drives the observer.
inline constexpr SignalDef kVdc2Signals[] = {
    SignalDef{"SteeringWheelAngle", 0, 16, 1.0 / 1024.0, -31.374, -31.374, 31.374, "rad",
              "SPN 1807, + = to the left (counter-clockwise); sent by the truck, not used by the seed observer"},
    SignalDef{"YawRate", 24, 16, 1.0 / 8192.0, -3.92, -3.92, 3.9236, "rad/s",
              "SPN 1808, + = to the left; sent by the truck, not used by the seed observer"},
    SignalDef{"LateralAcceleration", 40, 16, 1.0 / 2048.0, -15.687, -15.687, 15.687, "m/s^2", "SPN 1809, + = left"},
    SignalDef{"LongitudinalAcceleration", 56, 8, 0.1, -12.5, -12.5, 12.5, "m/s^2",
              "SPN 1810, + = forward; sent by the truck, not used by the seed observer"},
};
// The tractor's IMU in J1939's standard messages. Layouts, scales and offsets as published for
// devices that send them: ARI (PGN 61482) pitch, roll, yaw rate in bytes 1-2, 3-4, 5-6 at
// 1/128 deg/s, -250 deg/s ("extended range" rates; the ForkWorks J1939 header ARI_canmsg.h and
// tcan_can's AngularRateInformation parser; Honeywell's TARS manual gives 0x7D00 as 0 deg/s);
// ACCS (PGN 61485) lateral, longitudinal, vertical acceleration in bytes 1-2, 3-4, 5-6 at
// 0.01 m/s^2, -320 m/s^2 (ForkWorks ACCS_canmsg.h, LORD MV5-AR manual 4.2.3; TARS: +1 g
// vertical is 0x80D5 at rest, i.e. the specific force, z up); SSI (PGN 61459) SPN 3318 pitch
// angle, SPN 3319 roll angle, SPN 3322 pitch rate in bytes 1-2, 3-4, 5-6 at 0.002 deg (deg/s)
// per bit, -64 (Axiomatic's tri-axial J1939 inclinometer manual, 2.5.1.1). Choices made here:
// the SPN numbers of the ARI and ACCS extended-range signals were not in the sources found, so
// the comments name the signals only; the figure-of-merit and latency bits are not carried
// (sent as all ones, "not available"); the signs are ISO 8855's (x forward, y left, z up: roll
// + = left side up, pitch + = nose down, yaw + = to the left), which the sources did not fix
// (ifm's JD inclinometer manual shows the direction is a device setting): an integrator sets
// the sensor to them. The table keeps the standard's units (deg, deg/s) so the frames are
// bit-compatible with third-party J1939 databases; the typed views name them (_deg, _degps).
#define WL_ARI_RATE(name, start, comment) \
  SignalDef { name, start, 16, 1.0 / 128.0, -250.0, -250.0, 250.992, "deg/s", comment }
#define WL_ACCS_ACCEL(name, start, comment) \
  SignalDef { name, start, 16, 0.01, -320.0, -320.0, 322.55, "m/s^2", comment }
inline constexpr SignalDef kAriSignals[] = {
    WL_ARI_RATE("PitchRateExtendedRange", 0, "tractor pitch rate, + = nose down (ISO 8855)"),
    WL_ARI_RATE("RollRateExtendedRange", 16, "tractor roll rate, + = left side up (ISO 8855)"),
    WL_ARI_RATE("YawRateExtendedRange", 32, "tractor yaw rate, + = to the left (ISO 8855)"),
};
inline constexpr SignalDef kAccsSignals[] = {
    WL_ACCS_ACCEL("LateralAccelExtendedRange", 0, "tractor specific force along y, + = left"),
    WL_ACCS_ACCEL("LongitudinalAccelExtendedRange", 16, "tractor specific force along x, + = forward"),
    WL_ACCS_ACCEL("VerticalAccelExtendedRange", 32, "tractor specific force along z, + = up (+g at rest)"),
};
inline constexpr SignalDef kSsiSignals[] = {
    SignalDef{"PitchAngle", 0, 16, 0.002, -64.0, -64.0, 64.51, "deg", "SPN 3318, tractor pitch against gravity, + = nose down"},
    SignalDef{"RollAngle", 16, 16, 0.002, -64.0, -64.0, 64.51, "deg", "SPN 3319, tractor roll against gravity, + = left side up"},
    SignalDef{"PitchRate", 32, 16, 0.002, -64.0, -64.0, 64.51, "deg/s", "SPN 3322 (not sent: ARI carries the pitch rate)"},
};
// Ride height at each of the 12 wheel stations (every real axle, left before right): three
// frames of four, the deflection encoding (10 um per bit). J1939's own ASC3 (PGN 65113)
// carries four relative levels every 100 ms, too few and too slow for wheel loads.
#define WL_RIDE(name, start) \
  SignalDef { name, start, 16, 1e-5, -0.32, -0.32, 0.32255, "m", "extension at the spring against its calibrated unladen datum (0 with the semitrailer empty at rest), + = rebound" }
inline constexpr SignalDef kRideHeightASignals[] = {
    WL_RIDE("SteerLeftRideHeight", 0), WL_RIDE("SteerRightRideHeight", 16),
    WL_RIDE("Drive1LeftRideHeight", 32), WL_RIDE("Drive1RightRideHeight", 48),
};
inline constexpr SignalDef kRideHeightBSignals[] = {
    WL_RIDE("Drive2LeftRideHeight", 0), WL_RIDE("Drive2RightRideHeight", 16),
    WL_RIDE("Trailer1LeftRideHeight", 32), WL_RIDE("Trailer1RightRideHeight", 48),
};
inline constexpr SignalDef kRideHeightCSignals[] = {
    WL_RIDE("Trailer2LeftRideHeight", 0), WL_RIDE("Trailer2RightRideHeight", 16),
    WL_RIDE("Trailer3LeftRideHeight", 32), WL_RIDE("Trailer3RightRideHeight", 48),
};
#undef WL_RIDE
// The optional semitrailer IMU: proprietary, since the table keys on the PGN and ARI and ACCS
// are the tractor's; ARI's and ACCS's encodings.
inline constexpr SignalDef kSemitrailerImuSignals[] = {
    WL_ARI_RATE("TrailerRollRate", 0, "semitrailer roll rate, + = left side up"),
    WL_ARI_RATE("TrailerPitchRate", 16, "semitrailer pitch rate, + = nose down"),
    WL_ACCS_ACCEL("TrailerLateralAcceleration", 32, "semitrailer specific force along y, + = left"),
    WL_ACCS_ACCEL("TrailerVerticalAcceleration", 48, "semitrailer specific force along z, + = up (+g at rest)"),
};
#undef WL_ARI_RATE
#undef WL_ACCS_ACCEL
#define WL_ROAD(name, start, comment) \
  SignalDef { name, start, 16, 1e-5, -0.32, -0.32, 0.32255, "m", comment }
// A rolling sample counter (0..199, a multiple of every fast output period in ticks) lets a
// sensor-synchronous ECU put its output frames in phase with the samples and say which sample
// an estimate answers (WL_LOADS_B echoes it): latency and lockstep checks on a bench.
#define WL_SAMPLE_COUNTER(start) \
  SignalDef { "SampleCounter", start, 8, 1, 0, 0, kSampleCounterModulo - 1, "", "rolling sample counter, modulo 200" }
inline constexpr SignalDef kRoadPreviewSignals[] = {
    WL_ROAD("RoadLeftAhead", 0, "road elevation of the left wheel path at the preview point"),
    WL_ROAD("RoadRightAhead", 16, "road elevation of the right wheel path at the preview point"),
    WL_SAMPLE_COUNTER(32),
};
inline constexpr SignalDef kRoadWheelASignals[] = {
    WL_ROAD("U1_RoadFrontLeft", 0, "road under the wheel (bench)"),
    WL_ROAD("U2_RoadFrontRight", 16, "road under the wheel (bench)"),
    WL_ROAD("U3_RoadRearLeft", 32, "road under the wheel (bench)"),
    WL_ROAD("U4_RoadRearRight", 48, "road under the wheel (bench)"),
};
inline constexpr SignalDef kRoadWheelBSignals[] = {
    WL_ROAD("U5_RoadTrailerLeft", 0, "road under the wheel (bench)"),
    WL_ROAD("U6_RoadTrailerRight", 16, "road under the wheel (bench)"),
    WL_SAMPLE_COUNTER(32),
};
// Loads: 5 N per bit covers 0-321 kN per wheel station at 0.014 % of a front static load.
#define WL_LOAD(name, start) \
  SignalDef { name, start, 16, 5.0, 0.0, 0.0, 321275.0, "N", "estimated tyre vertical load" }
#define WL_LTR(name, start, comment) \
  SignalDef { name, start, 16, 1e-4, -3.2, -1.0, 1.0, "", comment }
inline constexpr SignalDef kLoadsASignals[] = {
    WL_LOAD("F1_FrontLeftLoad", 0), WL_LOAD("F2_FrontRightLoad", 16),
    WL_LOAD("F3_RearLeftLoad", 32), WL_LOAD("F4_RearRightLoad", 48),
};
inline constexpr SignalDef kLoadsBSignals[] = {
    WL_LOAD("F5_TrailerLeftLoad", 0),
    WL_LOAD("F6_TrailerRightLoad", 16),
    WL_LTR("LtrVehicle", 32, "whole-vehicle load transfer ratio (F_right - F_left) / sum"),
    SignalDef{"AnsweredSample", 48, 8, 1, 0, 0, kSampleCounterModulo - 1, "", "SampleCounter of the sample these loads are for (n/a: none)"},
};
inline constexpr SignalDef kLtrSignals[] = {
    WL_LTR("LtrAxle1", 0, "tractor front axle LTR"),
    WL_LTR("LtrAxle2", 16, "tractor rear axle LTR"),
    WL_LTR("LtrAxle3", 32, "semitrailer axle LTR"),
    WL_LTR("LtrVehicleCopy", 48, "whole-vehicle LTR (same as in WL_LOADS_B)"),
};
#define WL_RATE(name, start, unit) \
  SignalDef { name, start, 16, 1e-4, -3.2, -3.2, 3.2255, unit, "estimated rate (diagnostic)" }
inline constexpr SignalDef kRatesASignals[] = {
    WL_RATE("Q1d_FrontLeftRate", 0, "m/s"), WL_RATE("Q2d_FrontRightRate", 16, "m/s"),
    WL_RATE("Q3d_RearLeftRate", 32, "m/s"), WL_RATE("Q4d_RearRightRate", 48, "m/s"),
};
inline constexpr SignalDef kRatesBSignals[] = {
    WL_RATE("Q5d_TrailerLeftRate", 0, "m/s"), WL_RATE("Q6d_TrailerRightRate", 16, "m/s"),
    WL_RATE("Zd_TractorHeaveRate", 32, "m/s"), WL_RATE("Thetad_TractorRollRate", 48, "rad/s"),
};
#define WL_STATE(name, start, unit, comment) \
  SignalDef { name, start, 16, 1e-5, -0.32, -0.32, 0.32255, unit, comment }
inline constexpr SignalDef kStateASignals[] = {
    WL_STATE("Q1e_FrontLeftDeflection", 0, "m", "estimated x1 (diagnostic)"),
    WL_STATE("Q2e_FrontRightDeflection", 16, "m", "estimated x1 (diagnostic)"),
    WL_STATE("Q3e_RearLeftDeflection", 32, "m", "estimated x1 (diagnostic)"),
    WL_STATE("Q4e_RearRightDeflection", 48, "m", "estimated x1 (diagnostic)"),
};
inline constexpr SignalDef kStateBSignals[] = {
    WL_STATE("Q5e_TrailerLeftDeflection", 0, "m", "estimated x1 (diagnostic)"),
    WL_STATE("Q6e_TrailerRightDeflection", 16, "m", "estimated x1 (diagnostic)"),
    WL_STATE("Ze_TractorHeave", 32, "m", "estimated x1 (diagnostic)"),
    WL_STATE("Thetae_TractorRoll", 48, "rad", "estimated x1 (diagnostic)"),
};
#undef WL_STATE
// J1939-71 Vehicle Weight (PGN 65258, facts.md section 3), one frame for each of the six real
// axles (steer, two drive, three semitrailer axles), front to back. SPN 928's high nibble counts
// the axles front to back from 1 (0 is left unused: a receiver that reads 0 as "no axle" never
// mistakes the steer axle for none), its low nibble the position left to right; 0xF there, the
// 4-bit all-ones pattern, says no position on the axle: the weight is the whole axle's. Every
// weight is the ESTIMATED STATIC weight (app/output_encoder.hpp StaticWeights), never the
// instantaneous dynamic load (WL_LOADS_A/B carry that), and "not available" while not valid.
// SPN 180 is J1939's trailer weight; this ECU sends the semitrailer's total estimated mass with
// its payload (what its axles and the kingpin carry together), the figure a fleet system
// compares with the trailer's rated mass; SPN 181 the estimated payload alone.
inline constexpr SignalDef kVehicleWeightSignals[] = {
    SignalDef{"AxleLocation", 0, 8, 1.0, 0.0, 0.0, 250.0, "",
              "SPN 928: high nibble real axle number front to back (1-6), low nibble 0xF = whole axle"},
    SignalDef{"AxleWeight", 8, 16, 0.5, 0.0, 0.0, 32127.5, "kg",
              "SPN 582: estimated static weight of the axle (not the dynamic load); n/a while not valid"},
    SignalDef{"TrailerWeight", 24, 16, 2.0, 0.0, 0.0, 128510.0, "kg",
              "SPN 180: the semitrailer's estimated total mass including its payload; n/a while not valid"},
    SignalDef{"CargoWeight", 40, 16, 2.0, 0.0, 0.0, 128510.0, "kg", "SPN 181: the estimated payload; n/a while not valid or not estimated"},
};
// J1939-71 Combination Vehicle Weight (PGN 65136): SPN 1585 powered vehicle weight in bytes 0-1
// and SPN 1760 gross combination vehicle weight in bytes 2-3, 10 kg per bit, 0-642,550 kg; bytes
// 4-7 not used (all ones). Layout from public J1939-71-derived tables (Optio3's
// CombinationVehicleWeight model in github.com/sarvesh-sha/hub, core/protocol-stack-model; other
// public FMS parameter lists give the same 10 kg/bit, 0-642,550 kg), not checked against the standard.
// The powered vehicle's weight is what the tractor's tyres carry (its own mass and the kingpin
// load), the gross combination weight what all six axles carry.
inline constexpr SignalDef kCombinationWeightSignals[] = {
    SignalDef{"PoweredVehicleWeight", 0, 16, 10.0, 0.0, 0.0, 642550.0, "kg",
              "SPN 1585: estimated static weight on the tractor's axles (its mass and the kingpin load); n/a while not valid"},
    SignalDef{"GrossCombinationWeight", 16, 16, 10.0, 0.0, 0.0, 642550.0, "kg",
              "SPN 1760: estimated static weight on all axles of the combination; n/a while not valid"},
};
// J1939-21 Request (PGN 59904, PDU1: the identifier's PS byte is the destination, ours or global
// 0xFF): 3 data bytes, the requested PGN little-endian. Any node may request, so no source
// allow-list applies; the DBC names an off-board diagnostic tool (J1939 address 0xF9) as sender.
inline constexpr SignalDef kRequestSignals[] = {
    SignalDef{"RequestedPgn", 0, 24, 1.0, 0.0, 0.0, 262143.0, "", "the PGN requested (18 bits used)"},
};
// J1939-21 Acknowledgment (PGN 59392), sent to global as J1939-21 asks, here only as the NACK
// (control byte 1) to a request for a PGN this ECU does not send: byte 1 the group function
// (0xFF, none), bytes 2-3 reserved (ones), byte 4 the requester's address, bytes 5-7 the
// requested PGN (the layout of Open-SAE-J1939's Acknowledgement.c and microj1939).
inline constexpr SignalDef kAcknowledgmentSignals[] = {
    SignalDef{"ControlByte", 0, 8, 1.0, 0.0, 0.0, 3.0, "", "0 = ACK, 1 = NACK, 2 = access denied, 3 = cannot respond"},
    SignalDef{"GroupFunctionValue", 8, 8, 1.0, 0.0, 0.0, 250.0, "", "group function of the request (n/a: not a group function)"},
    SignalDef{"AddressAcknowledged", 32, 8, 1.0, 0.0, 0.0, 250.0, "",
              "source address of the requester (an address 0xFB-0xFD is sent as it is, though the 8-bit codes call it reserved)"},
    SignalDef{"AcknowledgedPgn", 40, 24, 1.0, 0.0, 0.0, 262143.0, "", "the PGN requested"},
};
// J1939-73 diagnostic messages (issue 17; app/diagnostic_trouble_codes.hpp holds the DTC table,
// docs/diagnostics.md the rules). DM1 (active DTCs) and DM2 (previously active) share a layout:
// byte 0 the four lamps (protect bits 0-1, amber warning 2-3, red stop 4-5, malfunction
// indicator 6-7: 0 off, 1 on), byte 1 their flash codes (3: do not flash), then 4 bytes per DTC:
// SPN bits 0-15 in bytes 2-3, FMI in byte 4 bits 0-4, SPN bits 16-18 in byte 4 bits 5-7, the
// occurrence count in byte 5 bits 0-6 (127: not available) and the SPN conversion method in bit
// 7 (0: the J1939-73 version 4 layout). The table describes the 8-byte single frame with the
// first DTC, as DBCs usually do; more than one DTC goes over TP.BAM (TP_CM / TP_DT below,
// protocol/j1939_transport.hpp). The SPN's 19 bits are not contiguous: DTC1_SpnLow and the three
// one-bit DTC1_SpnBit16..18 (scaled 65536, 131072, 262144) add up to the SPN; single bits,
// because the codec's 3-bit codes would call the proprietary SPNs' high bits (7) not available.
// DTC1_SpnLow's 16-bit codes call 0xFB00-0xFFFF reserved: no SPN this ECU sends has such low
// bits (the proprietary 520192.. have 0xF000..).
#define WL_DM_SIGNALS(kind)                                                                                            \
  SignalDef{"ProtectLampStatus", 0, 2, 1, 0, 0, 1, "", "0 = off, 1 = on"},                                            \
      SignalDef{"AmberWarningLampStatus", 2, 2, 1, 0, 0, 1, "", "0 = off, 1 = on"},                                   \
      SignalDef{"RedStopLampStatus", 4, 2, 1, 0, 0, 1, "", "0 = off, 1 = on (never set by this ECU)"},                \
      SignalDef{"MalfunctionIndicatorLampStatus", 6, 2, 1, 0, 0, 1, "", "0 = off, 1 = on (never set by this ECU)"},   \
      SignalDef{"FlashProtectLamp", 8, 2, 1, 0, 0, 1, "", "0 = slow flash, 1 = fast flash, 3 = do not flash"},        \
      SignalDef{"FlashAmberWarningLamp", 10, 2, 1, 0, 0, 1, "", "0 = slow flash, 1 = fast flash, 3 = do not flash"},  \
      SignalDef{"FlashRedStopLamp", 12, 2, 1, 0, 0, 1, "", "0 = slow flash, 1 = fast flash, 3 = do not flash"},       \
      SignalDef{"FlashMalfunctionIndicatorLamp", 14, 2, 1, 0, 0, 1, "", "0 = slow flash, 1 = fast flash, 3 = do not flash"}, \
      SignalDef{"DTC1_SpnLow", 16, 16, 1, 0, 0, 64255, "", kind " DTC: SPN bits 0-15 (0 with no DTC)"},               \
      SignalDef{"DTC1_Fmi", 32, 5, 1, 0, 0, 31, "", kind " DTC: failure mode identifier"},                            \
      SignalDef{"DTC1_SpnBit16", 37, 1, 65536, 0, 0, 65536, "", kind " DTC: SPN bit 16 (add to DTC1_SpnLow)"},        \
      SignalDef{"DTC1_SpnBit17", 38, 1, 131072, 0, 0, 131072, "", kind " DTC: SPN bit 17 (add to DTC1_SpnLow)"},      \
      SignalDef{"DTC1_SpnBit18", 39, 1, 262144, 0, 0, 262144, "", kind " DTC: SPN bit 18 (add to DTC1_SpnLow)"},      \
      SignalDef{"DTC1_OccurrenceCount", 48, 7, 1, 0, 0, 126, "", kind " DTC: inactive-to-active edges, saturating at 126"}, \
      SignalDef{"DTC1_SpnConversionMethod", 55, 1, 1, 0, 0, 1, "", "0 = J1939-73 version 4 SPN layout"}
inline constexpr SignalDef kDm1Signals[] = {WL_DM_SIGNALS("first active")};
inline constexpr SignalDef kDm2Signals[] = {WL_DM_SIGNALS("first previously active")};
#undef WL_DM_SIGNALS
// DM11 (J1939-73, clear/reset of active DTCs): no data (all ones). This ECU takes it as a
// broadcast frame from any node, and as a Request (RQST) for PGN 65235 (answered with ACKM's
// positive acknowledgment when addressed to this ECU).
inline constexpr SignalDef kDm11Signals[] = {
    SignalDef{"Reserved", 0, 8, 1, 0, 0, 250, "", "J1939-73 defines no data for DM11: all bytes 0xFF"},
};
// J1939-21 transport protocol, as this ECU uses it: the broadcast announce message (BAM) of a
// message longer than 8 bytes (DM1, DM2) to global, then its data packets.
inline constexpr SignalDef kTpCmSignals[] = {
    SignalDef{"ControlByte", 0, 8, 1, 0, 0, 250, "", "32 = BAM (16 RTS, 17 CTS, 19 EndOfMsgAck; 255 abort)"},
    SignalDef{"MessageSize", 8, 16, 1, 0, 0, 1785, "byte", "bytes of the message announced (9..1785)"},
    SignalDef{"TotalPackets", 24, 8, 1, 0, 0, 250, "", "TP_DT packets that follow (7 data bytes each)"},
    SignalDef{"MaxPacketsPerCts", 32, 8, 1, 0, 0, 250, "", "RTS only; all ones in a BAM"},
    SignalDef{"PacketedPgn", 40, 24, 1, 0, 0, 262143, "", "the PGN of the message carried"},
};
inline constexpr SignalDef kTpDtSignals[] = {
    SignalDef{"SequenceNumber", 0, 8, 1, 0, 0, 250, "", "1.. in order (255 packets at most)"},
    SignalDef{"Data1", 8, 8, 1, 0, 0, 250, "", "message byte 7 (n-1) + 1; after the message's end 0xFF"},
    SignalDef{"Data2", 16, 8, 1, 0, 0, 250, "", "message byte 7 (n-1) + 2"},
    SignalDef{"Data3", 24, 8, 1, 0, 0, 250, "", "message byte 7 (n-1) + 3"},
    SignalDef{"Data4", 32, 8, 1, 0, 0, 250, "", "message byte 7 (n-1) + 4"},
    SignalDef{"Data5", 40, 8, 1, 0, 0, 250, "", "message byte 7 (n-1) + 5"},
    SignalDef{"Data6", 48, 8, 1, 0, 0, 250, "", "message byte 7 (n-1) + 6"},
    SignalDef{"Data7", 56, 8, 1, 0, 0, 250, "", "message byte 7 (n-1) + 7"},
};
inline constexpr SignalDef kStatusSignals[] = {
    SignalDef{"ObserverConverged", 0, 2, 1, 0, 0, 1, "",
              "1 = converged since the last (re)start: innovation RMS inside its bands 50 ms, not above 3 bands for 200 ms"},
    SignalDef{"DeflectionFresh", 2, 2, 1, 0, 0, 1, "", "1 = both suspension frames within their timeout"},
    SignalDef{"SpeedFresh", 4, 2, 1, 0, 0, 1, "", "1 = CCVS within its timeout"},
    SignalDef{"LateralAccelFresh", 6, 2, 1, 0, 0, 1, "", "1 = VDC2 within its timeout"},
    SignalDef{"RoadFresh", 8, 2, 1, 0, 0, 1, "", "1 = road input within its timeout"},
    SignalDef{"LoadsValid", 10, 2, 1, 0, 0, 1, "", "1 = load frames carry valid values"},
    SignalDef{"RoadMode", 12, 2, 1, 0, 0, 1, "", "0 = preview sensor, 1 = per-wheel (bench)"},
    SignalDef{"DeflectionPlausible", 14, 2, 1, 0, 0, 1, "", "0 = a measured coordinate frozen while moving (stuck sensor)"},
    SignalDef{"RejectedFrames", 16, 16, 1, 0, 0, count_modulo(16) - 1, "", "count of frames rejected, modulo 64256 (J1939 reserves 0xFB00-0xFFFF)"},
    SignalDef{"MissedPeriods", 32, 16, 1, 0, 0, count_modulo(16) - 1, "", "count of missed tick periods, modulo 64256"},
    SignalDef{"SequenceCounter", 48, 8, 1, 0, 0, count_modulo(8) - 1, "", "increments with every status frame, modulo 251"},
    SignalDef{"ObserverRestarts", 56, 8, 1, 0, 0, count_modulo(8) - 1, "", "observer (re)starts (input gaps, non-finite state), modulo 251"},
};
// The calibration record and the payload estimate (issue 15), beside WL_STATUS, whose 64 bits
// are all taken (its bit positions stay as they are); sent with it, at its period and on change.
inline constexpr SignalDef kStatusBSignals[] = {
    SignalDef{"CalibrationStatus", 0, 3, 1, 0, 0, 4, "",
              "0 = ok, 1 = record missing, 2 = corrupt (CRC), 3 = version mismatch, 4 = out of range; 7 = not available"},
    SignalDef{"PayloadState", 4, 2, 1, 0, 0, 1, "",
              "0 = settled, 1 = learning; 2 (J1939's error code) = found implausible and restarted; 3 = no payload estimate"},
    SignalDef{"PayloadValid", 6, 2, 1, 0, 0, 1, "",
              "1 = settled payload and valid weights (VW's CargoWeight carries it); n/a without a payload estimate"},
};
// The one-sigma error band of each wheel's estimated load: the estimator's own covariance of
// that load plus the declared uncertainty of the vehicle parameters it assumes (issue 14). Sent
// with the load frames, and "not available" whenever they are (and when the estimator reports
// no band). 50 N per bit in 10 bits: 0..51,000 N (raw 0..1020; 0x3FD reserved, 0x3FE error,
// 0x3FF not available, j1939.hpp), 0.14 % of a front wheel's static load per bit; the ECU sends a wider
// band as the range's top (saturated, app/output_encoder.hpp). A consumer checks a load against
// its band as |F - F_true| <= 2 sigma (the +-2 sigma band covers 95 % of a Gaussian error).
#define WL_LOAD_SIGMA(name, start) \
  SignalDef { name, start, 10, 50.0, 0.0, 0.0, 51000.0, "N", "one-sigma error band of the wheel's estimated load: estimator covariance plus declared parameter uncertainty; n/a whenever the loads are, or none reported" }
inline constexpr SignalDef kLoadSigmaSignals[] = {
    WL_LOAD_SIGMA("F1_FrontLeftLoadSigma", 0), WL_LOAD_SIGMA("F2_FrontRightLoadSigma", 10),
    WL_LOAD_SIGMA("F3_RearLeftLoadSigma", 20), WL_LOAD_SIGMA("F4_RearRightLoadSigma", 30),
    WL_LOAD_SIGMA("F5_TrailerLeftLoadSigma", 40), WL_LOAD_SIGMA("F6_TrailerRightLoadSigma", 50),
    SignalDef{"ModelConsistent", 60, 2, 1, 0, 0, 1, "",
              "1 = the integrity monitor accepts the model's explanation of the sensors, 0 = it does not (n/a: estimator not running)"},
};
#undef WL_LOAD_SIGMA
// Issue 17: the rollover monitor's output (app/rollover_monitor.hpp, docs/rollover.md), with the
// loads at their period. The LTRs in WL_LTR's encoding (1e-4 per bit); the predicted one's
// range reaches past 1 (the model's course beyond wheel lift). TimeToRollover 0.02 s per bit up
// to 5 s (the horizon is 3 s); not available when no wheel lifts within the horizon. The
// recommended speed in CCVS's encoding. Bits 61-63 reserved (ones).
inline constexpr SignalDef kRolloverSignals[] = {
    SignalDef{"PredictedLtr", 0, 16, 1e-4, -3.2, -3.2, 3.2255, "",
              "worst axle's LTR predicted at the look-ahead (0.5 s); n/a while the loads are not valid"},
    SignalDef{"WorstAxleLtr", 16, 16, 1e-4, -3.2, -1.0, 1.0, "",
              "the estimated LTR of the axle with the largest |LTR| now; n/a while the loads are not valid"},
    SignalDef{"RecommendedSpeed", 32, 16, 1.0 / 256.0, 0.0, 0.0, 250.996, "km/h",
              "speed at which the present path keeps the predicted peak |LTR| at the margin; n/a when not turning"},
    SignalDef{"TimeToRollover", 48, 8, 0.02, 0.0, 0.0, 5.0, "s",
              "time until the predicted worst |LTR| reaches 1 (wheel lift); n/a: none within the horizon, or not available"},
    SignalDef{"WarningLevel", 56, 3, 1, 0, 0, 3, "",
              "0 = none, 1 = advisory, 2 = warning, 3 = imminent; 7 = not available (lateral acceleration stale)"},
    SignalDef{"BaselineTrigger", 59, 2, 1, 0, 0, 1, "",
              "1 = the lateral-acceleration baseline (load- and CG-scaled threshold) has triggered; n/a: a_y stale"},
};

// Issue 16, the CAN FD profile (J1939-22 style: 500 kbit/s arbitration, 2 Mbit/s data): one
// 32-byte FD frame carries a whole truck-sensor sample every 1 ms, so the ECU sees every sensor
// of one instant at once (one frame, one time stamp) instead of six classic frames. The fields
// are packed at the coarsest resolution that is still no coarser than the sensor's own quantum
// (docs/sensors.md), so the FD frame loses nothing the classic frames carry, and the ranges
// cover what the truck can reach with room to spare:
// - ride height 13 bits at 0.05 mm (the sensors' quantum is 0.1 mm), -204.8 .. +204.6 mm:
//   an air-suspension's travel from its datum is about +-100-150 mm;
// - roll and pitch rate 14 bits at 1/128 deg/s (ARI's resolution, the gyro's quantum),
//   -64 .. +63.97 deg/s: a truck's body rates stay below about 30 deg/s;
// - vertical specific force 13 bits at 0.01 m/s^2 (ACCS's, the accelerometer's quantum),
//   -30 .. +51.88 m/s^2: +g (9.81) at rest sits inside with +-3 g of road shock around it;
// - longitudinal specific force 12 bits at 0.01 m/s^2, -20.48 .. +20.44 m/s^2 (+-2 g);
// - road elevation ahead: WL_ROAD_PREVIEW's 16-bit encoding; SampleCounter as there.
// The 9..15-bit fields use this protocol's codes for those widths (j1939.hpp: all ones not
// available, all ones - 1 error, all ones - 2 reserved). Bits 249-255 reserved (ones).
#define WL_RIDE_FD(name, k) \
  SignalDef { name, static_cast<std::uint16_t>(13 * (k)), 13, 5e-5, -0.2048, -0.2048, 0.2046, "m", "ride height, as in WL_RIDE_HEIGHT_A/B/C (+ = rebound), 0.05 mm per bit" }
inline constexpr SignalDef kSensorFdSignals[] = {
    WL_RIDE_FD("SteerLeftRideHeight", 0), WL_RIDE_FD("SteerRightRideHeight", 1),
    WL_RIDE_FD("Drive1LeftRideHeight", 2), WL_RIDE_FD("Drive1RightRideHeight", 3),
    WL_RIDE_FD("Drive2LeftRideHeight", 4), WL_RIDE_FD("Drive2RightRideHeight", 5),
    WL_RIDE_FD("Trailer1LeftRideHeight", 6), WL_RIDE_FD("Trailer1RightRideHeight", 7),
    WL_RIDE_FD("Trailer2LeftRideHeight", 8), WL_RIDE_FD("Trailer2RightRideHeight", 9),
    WL_RIDE_FD("Trailer3LeftRideHeight", 10), WL_RIDE_FD("Trailer3RightRideHeight", 11),
    SignalDef{"TractorRollRate", 156, 14, 1.0 / 128.0, -64.0, -64.0, 63.96875, "deg/s",
              "tractor roll rate, + = left side up (ISO 8855), ARI's resolution"},
    SignalDef{"TractorPitchRate", 170, 14, 1.0 / 128.0, -64.0, -64.0, 63.96875, "deg/s",
              "tractor pitch rate, + = nose down (ISO 8855), ARI's resolution"},
    SignalDef{"TractorVerticalAccel", 184, 13, 0.01, -30.0, -30.0, 51.88, "m/s^2",
              "tractor specific force along z, + = up (+g at rest), ACCS's resolution"},
    SignalDef{"TractorLongitudinalAccel", 197, 12, 0.01, -20.48, -20.48, 20.44, "m/s^2",
              "tractor specific force along x, + = forward, ACCS's resolution"},
    WL_ROAD("RoadLeftAhead", 209, "road elevation of the left wheel path at the preview point"),
    WL_ROAD("RoadRightAhead", 225, "road elevation of the right wheel path at the preview point"),
    WL_SAMPLE_COUNTER(241),
};
#undef WL_RIDE_FD
// The FD profile's one output frame every 20 ms: WL_LOADS_A/B, WL_LTR and WL_LOAD_SIGMA in one
// 32-byte FD frame, each signal in its classic frame's encoding (bits 232-255 reserved, ones).
#define WL_LOAD_SIGMA_FD(name, k) \
  SignalDef { name, static_cast<std::uint16_t>(160 + 10 * (k)), 10, 50.0, 0.0, 0.0, 51000.0, "N", "one-sigma error band of the wheel's estimated load, as in WL_LOAD_SIGMA" }
inline constexpr SignalDef kOutputFdSignals[] = {
    WL_LOAD("F1_FrontLeftLoad", 0), WL_LOAD("F2_FrontRightLoad", 16),
    WL_LOAD("F3_RearLeftLoad", 32), WL_LOAD("F4_RearRightLoad", 48),
    WL_LOAD("F5_TrailerLeftLoad", 64), WL_LOAD("F6_TrailerRightLoad", 80),
    WL_LTR("LtrVehicle", 96, "whole-vehicle load transfer ratio (F_right - F_left) / sum"),
    WL_LTR("LtrAxle1", 112, "tractor front axle LTR"),
    WL_LTR("LtrAxle2", 128, "tractor rear axle LTR"),
    WL_LTR("LtrAxle3", 144, "semitrailer axle LTR"),
    WL_LOAD_SIGMA_FD("F1_FrontLeftLoadSigma", 0), WL_LOAD_SIGMA_FD("F2_FrontRightLoadSigma", 1),
    WL_LOAD_SIGMA_FD("F3_RearLeftLoadSigma", 2), WL_LOAD_SIGMA_FD("F4_RearRightLoadSigma", 3),
    WL_LOAD_SIGMA_FD("F5_TrailerLeftLoadSigma", 4), WL_LOAD_SIGMA_FD("F6_TrailerRightLoadSigma", 5),
    SignalDef{"LoadsValid", 220, 2, 1, 0, 0, 1, "", "1 = the loads and LTRs are valid (as WL_STATUS's LoadsValid)"},
    SignalDef{"ModelConsistent", 222, 2, 1, 0, 0, 1, "",
              "1 = the integrity monitor accepts the model's explanation of the sensors, 0 = it does not (n/a: estimator not running)"},
    SignalDef{"AnsweredSample", 224, 8, 1, 0, 0, kSampleCounterModulo - 1, "", "SampleCounter of the sample these loads are for (n/a: none)"},
};
#undef WL_LOAD_SIGMA_FD

#undef WL_SAMPLE_COUNTER
#undef WL_DEFLECTION
#undef WL_ROAD
#undef WL_LOAD
#undef WL_LTR
#undef WL_RATE

#define WL_MSG_FRAME(name, pgn, prio, sa, dlc, period, dir, sigs, comment, fd) \
  MessageDef { name, pgn, prio, sa, dlc, period, dir, sigs, static_cast<std::uint8_t>(sizeof(sigs) / sizeof(sigs[0])), comment, fd }
#define WL_MSG_DLC(name, pgn, prio, sa, dlc, period, dir, sigs, comment) \
  WL_MSG_FRAME(name, pgn, prio, sa, dlc, period, dir, sigs, comment, false)
#define WL_MSG(name, pgn, prio, sa, period, dir, sigs, comment) WL_MSG_DLC(name, pgn, prio, sa, 8, period, dir, sigs, comment)

/// Message indices into kMessages.
enum MessageId : std::uint8_t {
  kMsgSuspensionA = 0,
  kMsgSuspensionB,
  kMsgCcvs,
  kMsgVdc2,
  kMsgRoadPreview,
  kMsgRoadWheelA,
  kMsgRoadWheelB,
  kMsgLoadsA,
  kMsgLoadsB,
  kMsgLtr,
  kMsgRatesA,
  kMsgRatesB,
  kMsgStateA,
  kMsgStateB,
  kMsgVehicleWeight,
  kMsgStatus,
  kMsgAri,
  kMsgAccs,
  kMsgSsi,
  kMsgRideHeightA,
  kMsgRideHeightB,
  kMsgRideHeightC,
  kMsgSemitrailerImu,
  kMsgLoadSigma,
  kMsgCombinationWeight,
  kMsgStatusB,
  kMsgRollover,  // issue 17
  kMsgRequest,
  kMsgAcknowledgment,
  // Issue 17: J1939-73 diagnostics and the J1939-21 transport protocol they need.
  kMsgDm1,
  kMsgDm2,
  kMsgDm11,
  kMsgTpCm,
  kMsgTpDt,
  // Issue 16: the CAN FD profile's frames, appended so that every older id keeps its number.
  kMsgSensorFd,
  kMsgOutputFd,
  kMessageCount
};

inline constexpr MessageDef kMessages[kMessageCount] = {
    WL_MSG("WL_SUSPENSION_A", 0xFF10, 3, kSaSuspensionSensors, 1, Direction::kToEcu, kSuspensionASignals,
           "measured y: tractor suspension deflections"),
    WL_MSG("WL_SUSPENSION_B", 0xFF11, 3, kSaSuspensionSensors, 1, Direction::kToEcu, kSuspensionBSignals,
           "measured y: semitrailer deflections, tractor heave and roll"),
    WL_MSG("CCVS", 0xFEF1, 6, kSaEngine, 100, Direction::kToEcu, kCcvsSignals, "J1939 Cruise Control/Vehicle Speed"),
    WL_MSG("VDC2", 0xF009, 2, kSaBrakes, 10, Direction::kToEcu, kVdc2Signals, "J1939 Vehicle Dynamic Stability Control 2"),
    WL_MSG("WL_ROAD_PREVIEW", 0xFF12, 3, kSaRoadSensor, 1, Direction::kToEcu, kRoadPreviewSignals,
           "road profile sensor: elevation ahead of the front axle"),
    WL_MSG("WL_ROAD_WHEEL_A", 0xFF13, 3, kSaRoadSensor, 1, Direction::kToEcu, kRoadWheelASignals,
           "bench: road input under each tractor wheel"),
    WL_MSG("WL_ROAD_WHEEL_B", 0xFF14, 3, kSaRoadSensor, 1, Direction::kToEcu, kRoadWheelBSignals,
           "bench: road input under each semitrailer wheel"),
    WL_MSG("WL_LOADS_A", 0xFF20, 3, kSaWheelload, 20, Direction::kFromEcu, kLoadsASignals, "estimated tractor wheel loads"),
    WL_MSG("WL_LOADS_B", 0xFF21, 3, kSaWheelload, 20, Direction::kFromEcu, kLoadsBSignals,
           "estimated semitrailer wheel loads and vehicle LTR"),
    WL_MSG("WL_LTR", 0xFF22, 3, kSaWheelload, 20, Direction::kFromEcu, kLtrSignals, "load transfer ratios"),
    // The diagnostics: on request only (RQST), in every bus profile (issue 16).
    WL_MSG("WL_RATES_A", 0xFF23, 6, kSaWheelload, 0, Direction::kFromEcu, kRatesASignals, "estimated q' (diagnostic)"),
    WL_MSG("WL_RATES_B", 0xFF24, 6, kSaWheelload, 0, Direction::kFromEcu, kRatesBSignals, "estimated q' (diagnostic)"),
    WL_MSG("WL_STATE_A", 0xFF25, 6, kSaWheelload, 0, Direction::kFromEcu, kStateASignals, "estimated q (diagnostic)"),
    WL_MSG("WL_STATE_B", 0xFF26, 6, kSaWheelload, 0, Direction::kFromEcu, kStateBSignals, "estimated q (diagnostic)"),
    // J1939 sends VW and CVW on request; this ECU also sends them every second (a 1 Hz figure
    // is plenty for a static weight, and a display need not ask).
    WL_MSG("VW", 0xFEEA, 6, kSaWheelload, 1000, Direction::kFromEcu, kVehicleWeightSignals,
           "J1939 Vehicle Weight: one frame for each of the six real axles, each period and on request"),
    WL_MSG("WL_STATUS", 0xFF2F, 6, kSaWheelload, 100, Direction::kFromEcu, kStatusSignals, "health of the estimate"),
    // The truck's own sensors (issue 13), 10 ms each: the J1939 rates of ARI and SSI, the fast
    // end of ACCS's 10-20 ms, the rate an air-suspension ECU samples its height sensors at
    // (each bus profile's rates: bus_profiles.hpp).
    WL_MSG("ARI", 0xF02A, 3, kSaTractorImu, 10, Direction::kToEcu, kAriSignals, "J1939 Angular Rate Information: tractor IMU"),
    WL_MSG("ACCS", 0xF02D, 3, kSaTractorImu, 10, Direction::kToEcu, kAccsSignals, "J1939 Acceleration Sensor: tractor IMU"),
    WL_MSG("SSI", 0xF013, 3, kSaTractorImu, 10, Direction::kToEcu, kSsiSignals, "J1939 Slope Sensor Information: tractor attitude"),
    WL_MSG("WL_RIDE_HEIGHT_A", 0xFF15, 3, kSaSuspensionSensors, 10, Direction::kToEcu, kRideHeightASignals,
           "ride height: steer axle and first drive axle"),
    WL_MSG("WL_RIDE_HEIGHT_B", 0xFF16, 3, kSaSuspensionSensors, 10, Direction::kToEcu, kRideHeightBSignals,
           "ride height: second drive axle and first semitrailer axle"),
    WL_MSG("WL_RIDE_HEIGHT_C", 0xFF17, 3, kSaSuspensionSensors, 10, Direction::kToEcu, kRideHeightCSignals,
           "ride height: second and third semitrailer axles"),
    WL_MSG("WL_SEMITRAILER_IMU", 0xFF18, 3, kSaSemitrailerImu, 10, Direction::kToEcu, kSemitrailerImuSignals,
           "optional semitrailer IMU: roll and pitch rate, lateral and vertical specific force"),
    // Issue 14: the loads' error bands and the integrity monitor's verdict, with the load frames
    // (bits 62-63 reserved, sent as ones).
    WL_MSG("WL_LOAD_SIGMA", 0xFF27, 3, kSaWheelload, 100, Direction::kFromEcu, kLoadSigmaSignals,
           "one-sigma error band of each estimated wheel load, and whether the model explains the sensors; bits 62-63 reserved"),
    // Issue 15: the combination's weights, the calibration and payload status, and J1939's
    // request and acknowledgment. A period of 0: sent on event only (GenMsgCycleTime 0).
    WL_MSG("CVW", 0xFE70, 6, kSaWheelload, 1000, Direction::kFromEcu, kCombinationWeightSignals,
           "J1939 Combination Vehicle Weight, each period and on request"),
    WL_MSG("WL_STATUS_B", 0xFF28, 6, kSaWheelload, 100, Direction::kFromEcu, kStatusBSignals,
           "calibration record and payload estimate status, sent with WL_STATUS; bit 3 and bits 8-63 reserved"),
    // Issue 17: the rollover warning, 50 ms in every profile (at the loads' 20 ms j1939-500k
    // would reach 30.3 % of its 30 % budget and j1939-fd 39.95 % of its 40 %; bus_profiles.hpp).
    // 50 ms is 20 Hz against the roll mode's 0.5-1 Hz; a change of the warning level or the
    // baseline's trigger goes out at once besides (app/output_encoder.hpp).
    WL_MSG("WL_ROLLOVER", 0xFF2A, 3, kSaWheelload, 50, Direction::kFromEcu, kRolloverSignals,
           "rollover warning: predicted LTR, worst axle LTR, recommended speed, time to rollover, warning level, "
           "baseline trigger; every period and on a change of the level or the trigger; bits 61-63 reserved"),
    WL_MSG_DLC("RQST", 0xEA00, 6, kSaDiagnosticTool, 3, 0, Direction::kToEcu, kRequestSignals,
               "J1939 Request, to WHEELLOAD or global; any sender (DLC 3, a padded longer frame accepted)"),
    WL_MSG("ACKM", 0xE800, 6, kSaWheelload, 0, Direction::kFromEcu, kAcknowledgmentSignals,
           "J1939 Acknowledgment, to global: the NACK to a request to WHEELLOAD for a PGN it does not send"),
    // Issue 17: J1939-73 DM1 every second and on change (DTC table: app/diagnostic_trouble_codes.hpp),
    // DM2 on request, DM11 received; more than one DTC goes over TP.BAM (TP_CM, TP_DT).
    WL_MSG("DM1", 0xFECA, 6, kSaWheelload, 1000, Direction::kFromEcu, kDm1Signals,
           "J1939-73 DM1 active DTCs: lamps and the first DTC (more than one DTC: TP.BAM), every second and on change"),
    WL_MSG("DM2", 0xFECB, 6, kSaWheelload, 0, Direction::kFromEcu, kDm2Signals,
           "J1939-73 DM2 previously active DTCs, on request (more than one DTC: TP.BAM)"),
    WL_MSG("DM11", 0xFED3, 6, kSaDiagnosticTool, 0, Direction::kToEcu, kDm11Signals,
           "J1939-73 DM11 clear/reset active DTCs, from any node (also as a Request for PGN 65235)"),
    WL_MSG("TP_CM", 0xEC00, 7, kSaWheelload, 0, Direction::kFromEcu, kTpCmSignals,
           "J1939-21 transport connection management, here the BAM of a DM1/DM2 longer than 8 bytes, to global"),
    WL_MSG("TP_DT", 0xEB00, 7, kSaWheelload, 0, Direction::kFromEcu, kTpDtSignals,
           "J1939-21 transport data packet of a BAM, to global, 50-200 ms apart"),
    // Issue 16: CAN FD frames (fd = true), sent with bit-rate switch in the j1939-fd profile only
    // (bus_profiles.hpp); the period here is that profile's.
    WL_MSG_FRAME("WL_SENSOR_FD", 0xFF19, 3, kSaSuspensionSensors, 32, 1, Direction::kToEcu, kSensorFdSignals,
                 "CAN FD: one whole truck-sensor sample (12 ride heights, tractor roll and pitch rate, vertical and "
                 "longitudinal specific force, road preview, SampleCounter); bits 249-255 reserved",
                 true),
    WL_MSG_FRAME("WL_OUTPUT_FD", 0xFF29, 3, kSaWheelload, 32, 20, Direction::kFromEcu, kOutputFdSignals,
                 "CAN FD: the six loads, vehicle and axle LTRs, load sigmas and flags in one frame; bits 232-255 reserved",
                 true),
};
#undef WL_MSG
#undef WL_MSG_DLC
#undef WL_MSG_FRAME

/// The J1939 global destination address (PDU1 frames to every node).
inline constexpr std::uint8_t kGlobalAddress = 0xFF;

/// A message this ECU sends, periodically or on event, and so answers a Request (RQST) for at
/// the next step; the acknowledgment itself is only ever an answer (a request for it gets a NACK).
constexpr bool answers_request(MessageId id) {
  return id < kMessageCount && kMessages[id].direction == Direction::kFromEcu && id != kMsgAcknowledgment &&
         id != kMsgTpCm && id != kMsgTpDt;
}

/// A J1939 service message every node sends (ACKM, DM1, DM2, TP.CM, TP.DT): another node's is
/// its own business, not a node claiming this ECU's outputs.
constexpr bool shared_j1939_service(MessageId id) {
  return id == kMsgAcknowledgment || id == kMsgDm1 || id == kMsgDm2 || id == kMsgTpCm || id == kMsgTpDt;
}

/// Finds the message of a PGN; kMessageCount if none.
constexpr MessageId find_message(std::uint32_t pgn) {
  for (std::uint8_t i = 0; i < kMessageCount; ++i) {
    if (kMessages[i].pgn == pgn) return static_cast<MessageId>(i);
  }
  return kMessageCount;
}

}  // namespace wheelload::protocol
