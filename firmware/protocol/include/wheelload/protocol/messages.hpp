#pragma once
/// Typed views of the protocol table's messages: one struct per message with a named field,
/// carrying its unit in its name, for every signal, in the table's order. A view is encoded and
/// decoded through the table (codec.hpp), so the layout, the scale and the J1939 codes stay in
/// protocol_table.hpp alone and no caller indexes signals by number.
///
///   SuspensionB<float> s;  std::uint16_t valid = decode_view(frame.data, s);
///   if (all_valid(s, valid)) use(s.heave_m, s.roll_rad);
///   LoadsA<float> out{...};  encode_view(out, frame.data, available_mask);
///
/// Every field is a physical value in S (float or double; flags and counters as whole numbers).
/// A view declares kId (its MessageId) and kFields (pointers to its fields, table order); a
/// static_assert refuses a view whose field count is not its message's signal count.
/// Freestanding: no heap, no exceptions.
#include <cstdint>

#include "wheelload/protocol/codec.hpp"
#include "wheelload/protocol/protocol_table.hpp"

namespace wheelload::protocol {

/// Bit k set: field k. Masks say which fields a frame carries (encode) or which decoded as
/// valid (decode); a message has at most 32 signals (the CAN FD frames have 19).
using FieldMask = std::uint32_t;
inline constexpr FieldMask kAllFields = 0xFFFFFFFFu;

/// Mask of fields first..first+count-1.
constexpr FieldMask field_range(int first, int count) {
  return static_cast<FieldMask>((count >= 32 ? 0xFFFFFFFFu : ((1u << count) - 1u)) << first);
}

/// Number of fields of a view.
template <class View>
constexpr int field_count() {
  return static_cast<int>(sizeof(View::kFields) / sizeof(View::kFields[0]));
}

/// Mask of every field of a view.
template <class View>
constexpr FieldMask every_field() {
  return field_range(0, field_count<View>());
}

/// The mask bit of one field of a view: field_bit(&Vdc2<float>::lateral_accel_mps2).
template <class View, typename S>
constexpr FieldMask field_bit(S View::*field) {
  for (int k = 0; k < field_count<View>(); ++k) {
    if (View::kFields[k] == field) return static_cast<FieldMask>(1u << k);
  }
  return 0;
}

/// True when the fields of `wanted` (default: all) are valid in the decode result `valid`.
template <class View>
constexpr bool all_valid(const View&, FieldMask valid, FieldMask wanted = kAllFields) {
  const FieldMask w = static_cast<FieldMask>(wanted & every_field<View>());
  return (valid & w) == w;
}

/// The fields of `view` as values in table order, with `available` as flags: what
/// encode_message takes.
template <class View>
void view_values(const View& view, FieldMask available, typename View::Scalar* values, bool* avail) {
  for (int k = 0; k < field_count<View>(); ++k) {
    values[k] = view.*View::kFields[k];
    avail[k] = ((available >> k) & 1u) != 0;
  }
}

/// Fills a frame's data bytes (encode_message: 8 for a classic message, the DLC of an FD one) from `view`: fields outside `available` are
/// sent as J1939 "not available", a non-finite or out-of-range field as the error code.
template <class View>
void encode_view(const View& view, std::uint8_t* data, FieldMask available = kAllFields) {
  typename View::Scalar values[field_count<View>()];
  bool avail[field_count<View>()];
  view_values(view, available, values, avail);
  encode_message(kMessages[View::kId], values, avail, data);
}

/// Decodes the signals of `wanted` of message `msg` into values[0..signal_count-1] (0 where not
/// valid or not wanted); returns the mask of the valid ones. decode_view's work, shared by all
/// views of one scalar type.
template <typename S>
FieldMask decode_fields(const MessageDef& msg, const std::uint8_t* data, FieldMask wanted, S* values) {
  FieldMask valid = 0;
  // Each signal as decode_signal() decodes it; the scaling converted once for a run of signals
  // that scale alike (the table's doubles: library calls on a single-precision FPU).
  SignalScaling<S> scaling;
  const SignalDef* scaled = nullptr;  // the signal `scaling` was converted for
  for (std::uint8_t k = 0; k < msg.signal_count; ++k) {
    values[k] = S(0);
    if (((wanted >> k) & 1u) == 0) continue;
    const SignalDef& sig = msg.signals[k];
    const std::uint32_t raw = extract_raw(data, sig.start_bit, sig.bits);
    if (classify_raw(raw, sig.bits) != RawState::kValid) continue;
    if (scaled == nullptr || !same_scaling(*scaled, sig)) {
      scaling = signal_scaling<S>(sig);
      scaled = &sig;
    }
    const Decoded<S> d = decode_scaled(scaling, raw);
    if (d.status != SignalStatus::kValid) continue;
    values[k] = d.value;
    valid = static_cast<FieldMask>(valid | (1u << k));
  }
  return valid;
}

/// Decodes the fields of `wanted` (default: all) of a frame's data into `view`; returns the mask
/// of those that decoded as valid. A field not valid, or not wanted, is set to 0. The caller
/// decides which fields it needs (all_valid), so a partly valid frame is never half used.
template <class View>
FieldMask decode_view(const std::uint8_t* data, View& view, FieldMask wanted = kAllFields) {
  typename View::Scalar values[field_count<View>()];
  const FieldMask valid = decode_fields(kMessages[View::kId], data, wanted, values);
  for (int k = 0; k < field_count<View>(); ++k) view.*View::kFields[k] = values[k];
  return valid;
}

// Each view: `kId`, the fields in table order, `kFields` in the same order. The field comments
// name the table's signal.
#define WL_VIEW_CHECK(View)                                                                                        \
  static_assert(field_count<View<float>>() == kMessages[View<float>::kId].signal_count, #View " and its message differ"); \
  static_assert(field_count<View<float>>() <= 32, #View ": more fields than a FieldMask has bits")

/// WL_SUSPENSION_A: the tractor's measured suspension deflections (+ = rebound).
template <typename S>
struct SuspensionA {
  using Scalar = S;
  static constexpr MessageId kId = kMsgSuspensionA;
  S q1_m = S(0);  ///< Q1_FrontLeftDeflection
  S q2_m = S(0);  ///< Q2_FrontRightDeflection
  S q3_m = S(0);  ///< Q3_RearLeftDeflection
  S q4_m = S(0);  ///< Q4_RearRightDeflection
  static constexpr S SuspensionA::*kFields[] = {&SuspensionA::q1_m, &SuspensionA::q2_m, &SuspensionA::q3_m,
                                                &SuspensionA::q4_m};
};
WL_VIEW_CHECK(SuspensionA);

/// WL_SUSPENSION_B: the semitrailer's deflections, the tractor's heave and roll.
template <typename S>
struct SuspensionB {
  using Scalar = S;
  static constexpr MessageId kId = kMsgSuspensionB;
  S q5_m = S(0);      ///< Q5_TrailerLeftDeflection
  S q6_m = S(0);      ///< Q6_TrailerRightDeflection
  S heave_m = S(0);   ///< Z_TractorHeave, + = up
  S roll_rad = S(0);  ///< Theta_TractorRoll, + = left side up
  static constexpr S SuspensionB::*kFields[] = {&SuspensionB::q5_m, &SuspensionB::q6_m, &SuspensionB::heave_m,
                                                &SuspensionB::roll_rad};
};
WL_VIEW_CHECK(SuspensionB);

/// CCVS (J1939-71): the wheel-based vehicle speed.
template <typename S>
struct Ccvs {
  using Scalar = S;
  static constexpr MessageId kId = kMsgCcvs;
  S speed_kmh = S(0);  ///< WheelBasedVehicleSpeed (SPN 84)
  static constexpr S Ccvs::*kFields[] = {&Ccvs::speed_kmh};
};
WL_VIEW_CHECK(Ccvs);

/// VDC2 (J1939-71): the truck sends every signal; the seed observer uses only the lateral
/// acceleration.
template <typename S>
struct Vdc2 {
  using Scalar = S;
  static constexpr MessageId kId = kMsgVdc2;
  S steering_wheel_angle_rad = S(0);  ///< SteeringWheelAngle (SPN 1807)
  S yaw_rate_radps = S(0);            ///< YawRate (SPN 1808)
  S lateral_accel_mps2 = S(0);        ///< LateralAcceleration (SPN 1809), + = left
  S longitudinal_accel_mps2 = S(0);   ///< LongitudinalAcceleration (SPN 1810)
  static constexpr S Vdc2::*kFields[] = {&Vdc2::steering_wheel_angle_rad, &Vdc2::yaw_rate_radps,
                                         &Vdc2::lateral_accel_mps2, &Vdc2::longitudinal_accel_mps2};
};
WL_VIEW_CHECK(Vdc2);

/// WL_ROAD_PREVIEW: the road elevation of both wheel paths ahead of the front axle.
template <typename S>
struct RoadPreview {
  using Scalar = S;
  static constexpr MessageId kId = kMsgRoadPreview;
  S left_m = S(0);          ///< RoadLeftAhead
  S right_m = S(0);         ///< RoadRightAhead
  S sample_counter = S(0);  ///< SampleCounter, 0..kSampleCounterModulo-1 (optional)
  static constexpr S RoadPreview::*kFields[] = {&RoadPreview::left_m, &RoadPreview::right_m,
                                                &RoadPreview::sample_counter};
};
WL_VIEW_CHECK(RoadPreview);

/// WL_ROAD_WHEEL_A (bench): the road under each tractor wheel.
template <typename S>
struct RoadWheelA {
  using Scalar = S;
  static constexpr MessageId kId = kMsgRoadWheelA;
  S u1_m = S(0);  ///< U1_RoadFrontLeft
  S u2_m = S(0);  ///< U2_RoadFrontRight
  S u3_m = S(0);  ///< U3_RoadRearLeft
  S u4_m = S(0);  ///< U4_RoadRearRight
  static constexpr S RoadWheelA::*kFields[] = {&RoadWheelA::u1_m, &RoadWheelA::u2_m, &RoadWheelA::u3_m,
                                               &RoadWheelA::u4_m};
};
WL_VIEW_CHECK(RoadWheelA);

/// WL_ROAD_WHEEL_B (bench): the road under each semitrailer wheel.
template <typename S>
struct RoadWheelB {
  using Scalar = S;
  static constexpr MessageId kId = kMsgRoadWheelB;
  S u5_m = S(0);            ///< U5_RoadTrailerLeft
  S u6_m = S(0);            ///< U6_RoadTrailerRight
  S sample_counter = S(0);  ///< SampleCounter (optional)
  static constexpr S RoadWheelB::*kFields[] = {&RoadWheelB::u5_m, &RoadWheelB::u6_m, &RoadWheelB::sample_counter};
};
WL_VIEW_CHECK(RoadWheelB);

/// WL_LOADS_A: the tractor's estimated tyre loads.
template <typename S>
struct LoadsA {
  using Scalar = S;
  static constexpr MessageId kId = kMsgLoadsA;
  S f1_N = S(0);  ///< F1_FrontLeftLoad
  S f2_N = S(0);  ///< F2_FrontRightLoad
  S f3_N = S(0);  ///< F3_RearLeftLoad
  S f4_N = S(0);  ///< F4_RearRightLoad
  static constexpr S LoadsA::*kFields[] = {&LoadsA::f1_N, &LoadsA::f2_N, &LoadsA::f3_N, &LoadsA::f4_N};
};
WL_VIEW_CHECK(LoadsA);

/// WL_LOADS_B: the semitrailer's loads, the vehicle LTR and the sample they answer.
template <typename S>
struct LoadsB {
  using Scalar = S;
  static constexpr MessageId kId = kMsgLoadsB;
  S f5_N = S(0);             ///< F5_TrailerLeftLoad
  S f6_N = S(0);             ///< F6_TrailerRightLoad
  S vehicle_ltr = S(0);      ///< LtrVehicle, (F_right - F_left) / sum
  S answered_sample = S(0);  ///< AnsweredSample: the SampleCounter these loads are for
  static constexpr S LoadsB::*kFields[] = {&LoadsB::f5_N, &LoadsB::f6_N, &LoadsB::vehicle_ltr,
                                           &LoadsB::answered_sample};
};
WL_VIEW_CHECK(LoadsB);

/// WL_LTR: the load transfer ratio of each axle and of the vehicle.
template <typename S>
struct Ltr {
  using Scalar = S;
  static constexpr MessageId kId = kMsgLtr;
  S axle1_ltr = S(0);    ///< LtrAxle1 (tractor front)
  S axle2_ltr = S(0);    ///< LtrAxle2 (tractor rear)
  S axle3_ltr = S(0);    ///< LtrAxle3 (semitrailer)
  S vehicle_ltr = S(0);  ///< LtrVehicleCopy
  static constexpr S Ltr::*kFields[] = {&Ltr::axle1_ltr, &Ltr::axle2_ltr, &Ltr::axle3_ltr, &Ltr::vehicle_ltr};
};
WL_VIEW_CHECK(Ltr);

/// WL_RATES_A (diagnostic): the estimated deflection rates of the tractor's wheels.
template <typename S>
struct RatesA {
  using Scalar = S;
  static constexpr MessageId kId = kMsgRatesA;
  S q1_mps = S(0);  ///< Q1d_FrontLeftRate
  S q2_mps = S(0);  ///< Q2d_FrontRightRate
  S q3_mps = S(0);  ///< Q3d_RearLeftRate
  S q4_mps = S(0);  ///< Q4d_RearRightRate
  static constexpr S RatesA::*kFields[] = {&RatesA::q1_mps, &RatesA::q2_mps, &RatesA::q3_mps, &RatesA::q4_mps};
};
WL_VIEW_CHECK(RatesA);

/// WL_RATES_B (diagnostic): the semitrailer's deflection rates, the tractor's heave and roll rates.
template <typename S>
struct RatesB {
  using Scalar = S;
  static constexpr MessageId kId = kMsgRatesB;
  S q5_mps = S(0);      ///< Q5d_TrailerLeftRate
  S q6_mps = S(0);      ///< Q6d_TrailerRightRate
  S heave_mps = S(0);   ///< Zd_TractorHeaveRate
  S roll_radps = S(0);  ///< Thetad_TractorRollRate
  static constexpr S RatesB::*kFields[] = {&RatesB::q5_mps, &RatesB::q6_mps, &RatesB::heave_mps,
                                           &RatesB::roll_radps};
};
WL_VIEW_CHECK(RatesB);

/// WL_STATE_A (diagnostic): the estimated deflections of the tractor's wheels.
template <typename S>
struct StateA {
  using Scalar = S;
  static constexpr MessageId kId = kMsgStateA;
  S q1_m = S(0);  ///< Q1e_FrontLeftDeflection
  S q2_m = S(0);  ///< Q2e_FrontRightDeflection
  S q3_m = S(0);  ///< Q3e_RearLeftDeflection
  S q4_m = S(0);  ///< Q4e_RearRightDeflection
  static constexpr S StateA::*kFields[] = {&StateA::q1_m, &StateA::q2_m, &StateA::q3_m, &StateA::q4_m};
};
WL_VIEW_CHECK(StateA);

/// WL_STATE_B (diagnostic): the semitrailer's estimated deflections, the tractor's heave and roll.
template <typename S>
struct StateB {
  using Scalar = S;
  static constexpr MessageId kId = kMsgStateB;
  S q5_m = S(0);      ///< Q5e_TrailerLeftDeflection
  S q6_m = S(0);      ///< Q6e_TrailerRightDeflection
  S heave_m = S(0);   ///< Ze_TractorHeave
  S roll_rad = S(0);  ///< Thetae_TractorRoll
  static constexpr S StateB::*kFields[] = {&StateB::q5_m, &StateB::q6_m, &StateB::heave_m, &StateB::roll_rad};
};
WL_VIEW_CHECK(StateB);

/// VW (J1939-71 Vehicle Weight), one frame per real axle: its estimated static weight, with the
/// semitrailer's total and the payload.
template <typename S>
struct VehicleWeight {
  using Scalar = S;
  static constexpr MessageId kId = kMsgVehicleWeight;
  S axle_location = S(0);      ///< AxleLocation (SPN 928): real axle number (1-based) * 16 + 0xF
  S axle_weight_kg = S(0);     ///< AxleWeight (SPN 582)
  S trailer_weight_kg = S(0);  ///< TrailerWeight (SPN 180)
  S cargo_weight_kg = S(0);    ///< CargoWeight (SPN 181)
  static constexpr S VehicleWeight::*kFields[] = {&VehicleWeight::axle_location, &VehicleWeight::axle_weight_kg,
                                                  &VehicleWeight::trailer_weight_kg, &VehicleWeight::cargo_weight_kg};
};
WL_VIEW_CHECK(VehicleWeight);

/// The J1939 AxleLocation value of real axle `axle_index` (0 = front) weighed as a whole axle.
constexpr int axle_location_of(int axle_index) { return (axle_index + 1) * 16 + 0xF; }
/// The axle index (0 = front) an AxleLocation value names; -1 for none.
constexpr int axle_index_of(int axle_location) { return (axle_location >> 4) - 1; }

/// WL_STATUS: the health of the estimate. Flags are 0 or 1; the counts wrap below the J1939
/// reserved codes of their width (count_modulo).
template <typename S>
struct Status {
  using Scalar = S;
  static constexpr MessageId kId = kMsgStatus;
  S observer_converged = S(0);    ///< ObserverConverged
  S deflection_fresh = S(0);      ///< DeflectionFresh
  S speed_fresh = S(0);           ///< SpeedFresh
  S lateral_accel_fresh = S(0);   ///< LateralAccelFresh
  S road_fresh = S(0);            ///< RoadFresh
  S loads_valid = S(0);           ///< LoadsValid
  S road_mode = S(0);             ///< RoadMode: 0 = preview sensor, 1 = per-wheel (bench)
  S deflection_plausible = S(0);  ///< DeflectionPlausible
  S rejected_frames = S(0);       ///< RejectedFrames, modulo count_modulo(16)
  S missed_periods = S(0);        ///< MissedPeriods, modulo count_modulo(16)
  S sequence_counter = S(0);      ///< SequenceCounter, modulo count_modulo(8)
  S observer_restarts = S(0);     ///< ObserverRestarts, modulo count_modulo(8)
  static constexpr S Status::*kFields[] = {
      &Status::observer_converged, &Status::deflection_fresh, &Status::speed_fresh,
      &Status::lateral_accel_fresh, &Status::road_fresh, &Status::loads_valid,
      &Status::road_mode, &Status::deflection_plausible, &Status::rejected_frames,
      &Status::missed_periods, &Status::sequence_counter, &Status::observer_restarts};
};
WL_VIEW_CHECK(Status);

/// CVW (J1939-71 Combination Vehicle Weight): the tractor's and the combination's static weight.
template <typename S>
struct CombinationWeight {
  using Scalar = S;
  static constexpr MessageId kId = kMsgCombinationWeight;
  S powered_vehicle_kg = S(0);    ///< PoweredVehicleWeight (SPN 1585)
  S gross_combination_kg = S(0);  ///< GrossCombinationWeight (SPN 1760)
  static constexpr S CombinationWeight::*kFields[] = {&CombinationWeight::powered_vehicle_kg,
                                                      &CombinationWeight::gross_combination_kg};
};
WL_VIEW_CHECK(CombinationWeight);

/// WL_STATUS_B: the calibration record's and the payload estimate's state.
template <typename S>
struct StatusB {
  using Scalar = S;
  static constexpr MessageId kId = kMsgStatusB;
  S calibration_status = S(0);  ///< CalibrationStatus: 0 ok, 1 missing, 2 corrupt, 3 version, 4 out of range
  S payload_state = S(0);       ///< PayloadState: 0 settled, 1 learning (2: the error code, restarted)
  S payload_valid = S(0);       ///< PayloadValid: 0 or 1
  static constexpr S StatusB::*kFields[] = {&StatusB::calibration_status, &StatusB::payload_state,
                                            &StatusB::payload_valid};
};
WL_VIEW_CHECK(StatusB);

/// WL_ROLLOVER (issue 17): the rollover monitor's output (app/rollover_monitor.hpp).
template <typename S>
struct Rollover {
  using Scalar = S;
  static constexpr MessageId kId = kMsgRollover;
  S predicted_ltr = S(0);           ///< PredictedLtr: the worst axle's at the look-ahead
  S worst_axle_ltr = S(0);          ///< WorstAxleLtr: now
  S recommended_speed_kmh = S(0);   ///< RecommendedSpeed
  S time_to_rollover_s = S(0);      ///< TimeToRollover
  S warning_level = S(0);           ///< WarningLevel: 0..3
  S baseline_trigger = S(0);        ///< BaselineTrigger: 0 or 1
  static constexpr S Rollover::*kFields[] = {&Rollover::predicted_ltr,      &Rollover::worst_axle_ltr,
                                             &Rollover::recommended_speed_kmh, &Rollover::time_to_rollover_s,
                                             &Rollover::warning_level,      &Rollover::baseline_trigger};
};
WL_VIEW_CHECK(Rollover);

/// RQST (J1939-21 Request): the PGN asked for.
template <typename S>
struct Request {
  using Scalar = S;
  static constexpr MessageId kId = kMsgRequest;
  S requested_pgn = S(0);  ///< RequestedPgn
  static constexpr S Request::*kFields[] = {&Request::requested_pgn};
};
WL_VIEW_CHECK(Request);

/// ACKM (J1939-21 Acknowledgment): what is acknowledged, to whom.
template <typename S>
struct Acknowledgment {
  using Scalar = S;
  static constexpr MessageId kId = kMsgAcknowledgment;
  S control = S(0);           ///< ControlByte: 0 ACK, 1 NACK, 2 access denied, 3 cannot respond
  S group_function = S(0);    ///< GroupFunctionValue (usually not available)
  S address = S(0);           ///< AddressAcknowledged: the requester
  S acknowledged_pgn = S(0);  ///< AcknowledgedPgn
  static constexpr S Acknowledgment::*kFields[] = {&Acknowledgment::control, &Acknowledgment::group_function,
                                                   &Acknowledgment::address, &Acknowledgment::acknowledged_pgn};
};
WL_VIEW_CHECK(Acknowledgment);

/// ACKM's control byte values (J1939-21).
enum class AckControl : std::uint8_t { kAck = 0, kNack = 1, kAccessDenied = 2, kCannotRespond = 3 };

/// DM1 / DM2 (J1939-73) as the table describes them: the 8-byte single frame, lamps and the
/// first DTC (app/diagnostic_messages.hpp sends them; protocol/j1939_transport.hpp packs the
/// whole message with every DTC).
template <typename S, MessageId Id>
struct DmSingleFrame {
  using Scalar = S;
  static constexpr MessageId kId = Id;
  S protect_lamp = S(0);        ///< ProtectLampStatus: 0 off, 1 on
  S amber_warning_lamp = S(0);  ///< AmberWarningLampStatus
  S red_stop_lamp = S(0);       ///< RedStopLampStatus
  S mil = S(0);                 ///< MalfunctionIndicatorLampStatus
  S flash_protect = S(0);       ///< FlashProtectLamp (3: do not flash, sent as not available)
  S flash_amber = S(0);
  S flash_red = S(0);
  S flash_mil = S(0);
  S spn_low = S(0);             ///< DTC1_SpnLow: SPN bits 0-15
  S fmi = S(0);                 ///< DTC1_Fmi
  S spn_bit16 = S(0);           ///< DTC1_SpnBit16: 0 or 65536
  S spn_bit17 = S(0);           ///< DTC1_SpnBit17: 0 or 131072
  S spn_bit18 = S(0);           ///< DTC1_SpnBit18: 0 or 262144
  S occurrence_count = S(0);    ///< DTC1_OccurrenceCount
  S conversion_method = S(0);   ///< DTC1_SpnConversionMethod
  static constexpr S DmSingleFrame::*kFields[] = {
      &DmSingleFrame::protect_lamp, &DmSingleFrame::amber_warning_lamp, &DmSingleFrame::red_stop_lamp,
      &DmSingleFrame::mil,          &DmSingleFrame::flash_protect,      &DmSingleFrame::flash_amber,
      &DmSingleFrame::flash_red,    &DmSingleFrame::flash_mil,          &DmSingleFrame::spn_low,
      &DmSingleFrame::fmi,          &DmSingleFrame::spn_bit16,          &DmSingleFrame::spn_bit17,
      &DmSingleFrame::spn_bit18,    &DmSingleFrame::occurrence_count,   &DmSingleFrame::conversion_method};
  /// The first DTC's SPN: the four SPN signals added.
  S spn() const { return spn_low + spn_bit16 + spn_bit17 + spn_bit18; }
};
template <typename S>
using Dm1 = DmSingleFrame<S, kMsgDm1>;
template <typename S>
using Dm2 = DmSingleFrame<S, kMsgDm2>;
WL_VIEW_CHECK(Dm1);
WL_VIEW_CHECK(Dm2);

/// DM11 (J1939-73 clear/reset of active DTCs): no data.
template <typename S>
struct Dm11 {
  using Scalar = S;
  static constexpr MessageId kId = kMsgDm11;
  S reserved = S(0);  ///< Reserved (all ones on the bus)
  static constexpr S Dm11::*kFields[] = {&Dm11::reserved};
};
WL_VIEW_CHECK(Dm11);

/// TP_CM (J1939-21 connection management), as a BAM.
template <typename S>
struct TpCm {
  using Scalar = S;
  static constexpr MessageId kId = kMsgTpCm;
  S control = S(0);          ///< ControlByte: 32 BAM
  S message_size = S(0);     ///< MessageSize (bytes)
  S total_packets = S(0);    ///< TotalPackets
  S max_packets = S(0);      ///< MaxPacketsPerCts (all ones in a BAM)
  S packeted_pgn = S(0);     ///< PacketedPgn
  static constexpr S TpCm::*kFields[] = {&TpCm::control, &TpCm::message_size, &TpCm::total_packets,
                                         &TpCm::max_packets, &TpCm::packeted_pgn};
};
WL_VIEW_CHECK(TpCm);

/// TP_DT (J1939-21 data transfer): a sequence number and 7 data bytes.
template <typename S>
struct TpDt {
  using Scalar = S;
  static constexpr MessageId kId = kMsgTpDt;
  S sequence = S(0);  ///< SequenceNumber, from 1
  S d1 = S(0), d2 = S(0), d3 = S(0), d4 = S(0), d5 = S(0), d6 = S(0), d7 = S(0);  ///< Data1..Data7
  static constexpr S TpDt::*kFields[] = {&TpDt::sequence, &TpDt::d1, &TpDt::d2, &TpDt::d3,
                                         &TpDt::d4,       &TpDt::d5, &TpDt::d6, &TpDt::d7};
};
WL_VIEW_CHECK(TpDt);

/// ARI (J1939 Angular Rate Information): the tractor IMU's rates, ISO 8855 signs.
template <typename S>
struct Ari {
  using Scalar = S;
  static constexpr MessageId kId = kMsgAri;
  S pitch_rate_degps = S(0);  ///< PitchRateExtendedRange, + = nose down
  S roll_rate_degps = S(0);   ///< RollRateExtendedRange, + = left side up
  S yaw_rate_degps = S(0);    ///< YawRateExtendedRange, + = to the left
  static constexpr S Ari::*kFields[] = {&Ari::pitch_rate_degps, &Ari::roll_rate_degps, &Ari::yaw_rate_degps};
};
WL_VIEW_CHECK(Ari);

/// ACCS (J1939 Acceleration Sensor): the tractor IMU's specific force along its axes.
template <typename S>
struct Accs {
  using Scalar = S;
  static constexpr MessageId kId = kMsgAccs;
  S lateral_mps2 = S(0);       ///< LateralAccelExtendedRange, + = left
  S longitudinal_mps2 = S(0);  ///< LongitudinalAccelExtendedRange, + = forward
  S vertical_mps2 = S(0);      ///< VerticalAccelExtendedRange, + = up (+g at rest)
  static constexpr S Accs::*kFields[] = {&Accs::lateral_mps2, &Accs::longitudinal_mps2, &Accs::vertical_mps2};
};
WL_VIEW_CHECK(Accs);

/// SSI (J1939 Slope Sensor Information): the tractor's attitude against gravity.
template <typename S>
struct Ssi {
  using Scalar = S;
  static constexpr MessageId kId = kMsgSsi;
  S pitch_deg = S(0);         ///< PitchAngle (SPN 3318), + = nose down
  S roll_deg = S(0);          ///< RollAngle (SPN 3319), + = left side up
  S pitch_rate_degps = S(0);  ///< PitchRate (SPN 3322)
  static constexpr S Ssi::*kFields[] = {&Ssi::pitch_deg, &Ssi::roll_deg, &Ssi::pitch_rate_degps};
};
WL_VIEW_CHECK(Ssi);

/// WL_RIDE_HEIGHT_A: ride height (+ = rebound) at the steer axle and the first drive axle.
template <typename S>
struct RideHeightA {
  using Scalar = S;
  static constexpr MessageId kId = kMsgRideHeightA;
  S steer_left_m = S(0);    ///< SteerLeftRideHeight
  S steer_right_m = S(0);   ///< SteerRightRideHeight
  S drive1_left_m = S(0);   ///< Drive1LeftRideHeight
  S drive1_right_m = S(0);  ///< Drive1RightRideHeight
  static constexpr S RideHeightA::*kFields[] = {&RideHeightA::steer_left_m, &RideHeightA::steer_right_m,
                                                &RideHeightA::drive1_left_m, &RideHeightA::drive1_right_m};
};
WL_VIEW_CHECK(RideHeightA);

/// WL_RIDE_HEIGHT_B: ride height at the second drive axle and the first semitrailer axle.
template <typename S>
struct RideHeightB {
  using Scalar = S;
  static constexpr MessageId kId = kMsgRideHeightB;
  S drive2_left_m = S(0);     ///< Drive2LeftRideHeight
  S drive2_right_m = S(0);    ///< Drive2RightRideHeight
  S trailer1_left_m = S(0);   ///< Trailer1LeftRideHeight
  S trailer1_right_m = S(0);  ///< Trailer1RightRideHeight
  static constexpr S RideHeightB::*kFields[] = {&RideHeightB::drive2_left_m, &RideHeightB::drive2_right_m,
                                                &RideHeightB::trailer1_left_m, &RideHeightB::trailer1_right_m};
};
WL_VIEW_CHECK(RideHeightB);

/// WL_RIDE_HEIGHT_C: ride height at the second and third semitrailer axles.
template <typename S>
struct RideHeightC {
  using Scalar = S;
  static constexpr MessageId kId = kMsgRideHeightC;
  S trailer2_left_m = S(0);   ///< Trailer2LeftRideHeight
  S trailer2_right_m = S(0);  ///< Trailer2RightRideHeight
  S trailer3_left_m = S(0);   ///< Trailer3LeftRideHeight
  S trailer3_right_m = S(0);  ///< Trailer3RightRideHeight
  static constexpr S RideHeightC::*kFields[] = {&RideHeightC::trailer2_left_m, &RideHeightC::trailer2_right_m,
                                                &RideHeightC::trailer3_left_m, &RideHeightC::trailer3_right_m};
};
WL_VIEW_CHECK(RideHeightC);

/// WL_SEMITRAILER_IMU (optional): the semitrailer's roll and pitch rate and specific force.
template <typename S>
struct SemitrailerImu {
  using Scalar = S;
  static constexpr MessageId kId = kMsgSemitrailerImu;
  S roll_rate_degps = S(0);   ///< TrailerRollRate, + = left side up
  S pitch_rate_degps = S(0);  ///< TrailerPitchRate, + = nose down
  S lateral_mps2 = S(0);      ///< TrailerLateralAcceleration, + = left
  S vertical_mps2 = S(0);     ///< TrailerVerticalAcceleration, + = up (+g at rest)
  static constexpr S SemitrailerImu::*kFields[] = {&SemitrailerImu::roll_rate_degps, &SemitrailerImu::pitch_rate_degps,
                                                   &SemitrailerImu::lateral_mps2, &SemitrailerImu::vertical_mps2};
};
WL_VIEW_CHECK(SemitrailerImu);

/// WL_LOAD_SIGMA: the one-sigma error band of each estimated wheel load (N, seed's wheel order)
/// and the integrity monitor's verdict (1 = the model explains the sensors).
template <typename S>
struct LoadSigma {
  using Scalar = S;
  static constexpr MessageId kId = kMsgLoadSigma;
  S f1_sigma_N = S(0);          ///< F1_FrontLeftLoadSigma
  S f2_sigma_N = S(0);          ///< F2_FrontRightLoadSigma
  S f3_sigma_N = S(0);          ///< F3_RearLeftLoadSigma
  S f4_sigma_N = S(0);          ///< F4_RearRightLoadSigma
  S f5_sigma_N = S(0);          ///< F5_TrailerLeftLoadSigma
  S f6_sigma_N = S(0);          ///< F6_TrailerRightLoadSigma
  S model_consistent = S(0);    ///< ModelConsistent: 0 or 1
  static constexpr S LoadSigma::*kFields[] = {&LoadSigma::f1_sigma_N, &LoadSigma::f2_sigma_N, &LoadSigma::f3_sigma_N,
                                              &LoadSigma::f4_sigma_N, &LoadSigma::f5_sigma_N, &LoadSigma::f6_sigma_N,
                                              &LoadSigma::model_consistent};
};
WL_VIEW_CHECK(LoadSigma);

/// WL_SENSOR_FD (CAN FD): one whole truck-sensor sample. The ride heights carry
/// WL_RIDE_HEIGHT_A/B/C's field names (same order, same sign), the rates and specific forces
/// ARI's and ACCS's units and signs, the road WL_ROAD_PREVIEW's; only the resolution and range
/// differ (protocol_table.hpp kSensorFdSignals).
template <typename S>
struct SensorFd {
  using Scalar = S;
  static constexpr MessageId kId = kMsgSensorFd;
  S steer_left_m = S(0);        ///< SteerLeftRideHeight
  S steer_right_m = S(0);       ///< SteerRightRideHeight
  S drive1_left_m = S(0);       ///< Drive1LeftRideHeight
  S drive1_right_m = S(0);      ///< Drive1RightRideHeight
  S drive2_left_m = S(0);       ///< Drive2LeftRideHeight
  S drive2_right_m = S(0);      ///< Drive2RightRideHeight
  S trailer1_left_m = S(0);     ///< Trailer1LeftRideHeight
  S trailer1_right_m = S(0);    ///< Trailer1RightRideHeight
  S trailer2_left_m = S(0);     ///< Trailer2LeftRideHeight
  S trailer2_right_m = S(0);    ///< Trailer2RightRideHeight
  S trailer3_left_m = S(0);     ///< Trailer3LeftRideHeight
  S trailer3_right_m = S(0);    ///< Trailer3RightRideHeight
  S roll_rate_degps = S(0);     ///< TractorRollRate, + = left side up
  S pitch_rate_degps = S(0);    ///< TractorPitchRate, + = nose down
  S vertical_mps2 = S(0);       ///< TractorVerticalAccel, + = up (+g at rest)
  S longitudinal_mps2 = S(0);   ///< TractorLongitudinalAccel, + = forward
  S road_left_m = S(0);         ///< RoadLeftAhead
  S road_right_m = S(0);        ///< RoadRightAhead
  S sample_counter = S(0);      ///< SampleCounter, 0..kSampleCounterModulo-1
  static constexpr S SensorFd::*kFields[] = {
      &SensorFd::steer_left_m,     &SensorFd::steer_right_m,    &SensorFd::drive1_left_m,
      &SensorFd::drive1_right_m,   &SensorFd::drive2_left_m,    &SensorFd::drive2_right_m,
      &SensorFd::trailer1_left_m,  &SensorFd::trailer1_right_m, &SensorFd::trailer2_left_m,
      &SensorFd::trailer2_right_m, &SensorFd::trailer3_left_m,  &SensorFd::trailer3_right_m,
      &SensorFd::roll_rate_degps,  &SensorFd::pitch_rate_degps, &SensorFd::vertical_mps2,
      &SensorFd::longitudinal_mps2, &SensorFd::road_left_m,     &SensorFd::road_right_m,
      &SensorFd::sample_counter};
  /// The 12 ride-height fields in table order (steer left .. trailer 3 right), for loops.
  static constexpr S SensorFd::*kRideHeights[12] = {
      &SensorFd::steer_left_m,     &SensorFd::steer_right_m,    &SensorFd::drive1_left_m,
      &SensorFd::drive1_right_m,   &SensorFd::drive2_left_m,    &SensorFd::drive2_right_m,
      &SensorFd::trailer1_left_m,  &SensorFd::trailer1_right_m, &SensorFd::trailer2_left_m,
      &SensorFd::trailer2_right_m, &SensorFd::trailer3_left_m,  &SensorFd::trailer3_right_m};
};
WL_VIEW_CHECK(SensorFd);

/// WL_OUTPUT_FD (CAN FD): WL_LOADS_A/B, WL_LTR and WL_LOAD_SIGMA in one frame, their field
/// names and encodings.
template <typename S>
struct OutputFd {
  using Scalar = S;
  static constexpr MessageId kId = kMsgOutputFd;
  S f1_N = S(0);              ///< F1_FrontLeftLoad
  S f2_N = S(0);              ///< F2_FrontRightLoad
  S f3_N = S(0);              ///< F3_RearLeftLoad
  S f4_N = S(0);              ///< F4_RearRightLoad
  S f5_N = S(0);              ///< F5_TrailerLeftLoad
  S f6_N = S(0);              ///< F6_TrailerRightLoad
  S vehicle_ltr = S(0);       ///< LtrVehicle
  S axle1_ltr = S(0);         ///< LtrAxle1 (tractor front)
  S axle2_ltr = S(0);         ///< LtrAxle2 (tractor rear)
  S axle3_ltr = S(0);         ///< LtrAxle3 (semitrailer)
  S f1_sigma_N = S(0);        ///< F1_FrontLeftLoadSigma
  S f2_sigma_N = S(0);        ///< F2_FrontRightLoadSigma
  S f3_sigma_N = S(0);        ///< F3_RearLeftLoadSigma
  S f4_sigma_N = S(0);        ///< F4_RearRightLoadSigma
  S f5_sigma_N = S(0);        ///< F5_TrailerLeftLoadSigma
  S f6_sigma_N = S(0);        ///< F6_TrailerRightLoadSigma
  S loads_valid = S(0);       ///< LoadsValid: 0 or 1
  S model_consistent = S(0);  ///< ModelConsistent: 0 or 1
  S answered_sample = S(0);   ///< AnsweredSample: the SampleCounter these loads are for
  static constexpr S OutputFd::*kFields[] = {
      &OutputFd::f1_N,        &OutputFd::f2_N,        &OutputFd::f3_N,        &OutputFd::f4_N,
      &OutputFd::f5_N,        &OutputFd::f6_N,        &OutputFd::vehicle_ltr, &OutputFd::axle1_ltr,
      &OutputFd::axle2_ltr,   &OutputFd::axle3_ltr,   &OutputFd::f1_sigma_N,  &OutputFd::f2_sigma_N,
      &OutputFd::f3_sigma_N,  &OutputFd::f4_sigma_N,  &OutputFd::f5_sigma_N,  &OutputFd::f6_sigma_N,
      &OutputFd::loads_valid, &OutputFd::model_consistent, &OutputFd::answered_sample};
};
WL_VIEW_CHECK(OutputFd);

#undef WL_VIEW_CHECK

/// The view of message `Id` (ViewOf<kMsgLtr, float>::type is Ltr<float>).
template <MessageId Id, typename S>
struct ViewOf;
template <typename S> struct ViewOf<kMsgSuspensionA, S> { using type = SuspensionA<S>; };
template <typename S> struct ViewOf<kMsgSuspensionB, S> { using type = SuspensionB<S>; };
template <typename S> struct ViewOf<kMsgCcvs, S> { using type = Ccvs<S>; };
template <typename S> struct ViewOf<kMsgVdc2, S> { using type = Vdc2<S>; };
template <typename S> struct ViewOf<kMsgRoadPreview, S> { using type = RoadPreview<S>; };
template <typename S> struct ViewOf<kMsgRoadWheelA, S> { using type = RoadWheelA<S>; };
template <typename S> struct ViewOf<kMsgRoadWheelB, S> { using type = RoadWheelB<S>; };
template <typename S> struct ViewOf<kMsgLoadsA, S> { using type = LoadsA<S>; };
template <typename S> struct ViewOf<kMsgLoadsB, S> { using type = LoadsB<S>; };
template <typename S> struct ViewOf<kMsgLtr, S> { using type = Ltr<S>; };
template <typename S> struct ViewOf<kMsgRatesA, S> { using type = RatesA<S>; };
template <typename S> struct ViewOf<kMsgRatesB, S> { using type = RatesB<S>; };
template <typename S> struct ViewOf<kMsgStateA, S> { using type = StateA<S>; };
template <typename S> struct ViewOf<kMsgStateB, S> { using type = StateB<S>; };
template <typename S> struct ViewOf<kMsgVehicleWeight, S> { using type = VehicleWeight<S>; };
template <typename S> struct ViewOf<kMsgStatus, S> { using type = Status<S>; };
template <typename S> struct ViewOf<kMsgAri, S> { using type = Ari<S>; };
template <typename S> struct ViewOf<kMsgAccs, S> { using type = Accs<S>; };
template <typename S> struct ViewOf<kMsgSsi, S> { using type = Ssi<S>; };
template <typename S> struct ViewOf<kMsgRideHeightA, S> { using type = RideHeightA<S>; };
template <typename S> struct ViewOf<kMsgRideHeightB, S> { using type = RideHeightB<S>; };
template <typename S> struct ViewOf<kMsgRideHeightC, S> { using type = RideHeightC<S>; };
template <typename S> struct ViewOf<kMsgSemitrailerImu, S> { using type = SemitrailerImu<S>; };
template <typename S> struct ViewOf<kMsgLoadSigma, S> { using type = LoadSigma<S>; };
template <typename S> struct ViewOf<kMsgCombinationWeight, S> { using type = CombinationWeight<S>; };
template <typename S> struct ViewOf<kMsgStatusB, S> { using type = StatusB<S>; };
template <typename S> struct ViewOf<kMsgRollover, S> { using type = Rollover<S>; };
template <typename S> struct ViewOf<kMsgRequest, S> { using type = Request<S>; };
template <typename S> struct ViewOf<kMsgAcknowledgment, S> { using type = Acknowledgment<S>; };
template <typename S> struct ViewOf<kMsgDm1, S> { using type = Dm1<S>; };
template <typename S> struct ViewOf<kMsgDm2, S> { using type = Dm2<S>; };
template <typename S> struct ViewOf<kMsgDm11, S> { using type = Dm11<S>; };
template <typename S> struct ViewOf<kMsgTpCm, S> { using type = TpCm<S>; };
template <typename S> struct ViewOf<kMsgTpDt, S> { using type = TpDt<S>; };
template <typename S> struct ViewOf<kMsgSensorFd, S> { using type = SensorFd<S>; };
template <typename S> struct ViewOf<kMsgOutputFd, S> { using type = OutputFd<S>; };

}  // namespace wheelload::protocol
