#pragma once
/// The firmware's inputs: J1939 frames in, the newest typed value of every input out, each with
/// its arrival time. Frames are filtered (format, source allow-list, DLC), decoded through the
/// protocol table's typed views (protocol/messages.hpp) and counted (EcuCounters) by why they
/// were used, ignored or rejected. A frame with any unusable required field is rejected whole,
/// so a partly valid frame never mixes new and stale values. Road frames carry an optional
/// rolling sample counter: repeated or overtaken road frames are dropped (stale_frames).
/// J1939 requests (RQST) are taken from any sender and held for the encoder (take_requests()).
#include <cstdint>

#include "wheelload/app/ecu_config.hpp"
#include "wheelload/app/ecu_counters.hpp"
#include "wheelload/app/input_health.hpp"
#include "wheelload/app/j1939_requests.hpp"
#include "wheelload/hal/can_bus.hpp"
#include "wheelload/observer/truck_sensor_geometry.hpp"
#include "wheelload/observer/vehicle_model.hpp"
#include "wheelload/protocol/j1939.hpp"
#include "wheelload/protocol/messages.hpp"

namespace wheelload::app {

template <typename S>
class InputDecoder {
 public:
  using Model = observer::VehicleModel<S, 1>;
  using Vector = typename Model::Vector;
  /// The measured coordinates y: the six wheel deflections, then the tractor's heave and roll
  /// (Model::heave_index(0), Model::roll_index(0)).
  static constexpr int kMeasuredCount = Model::kDof;
  static constexpr int kHeave = Model::heave_index(0);
  static constexpr int kRoll = Model::roll_index(0);

  /// Keeps a reference to `config` (the caller's, which outlives the decoder).
  explicit InputDecoder(const EcuConfig& config) : config_(config) {}

  /// Takes one frame received at now_us.
  void handle(const hal::CanFrame& f, std::uint64_t now_us, EcuCounters& counters) {
    ++counters.frames_received;
    if (f.error) {
      ++counters.rejected_format;
      // The error class in the identifier, SocketCAN's layout (the HAL's error frames carry it).
      if ((f.id & kErrorClassBusOff) != 0) bus_off_reported_ = true;
      return;
    }
    if (!f.extended) {  // J1939 is 29-bit only: 11-bit frames belong to other protocols
      ++counters.frames_ignored;
      return;
    }
    const protocol::MessageId id = protocol::find_message(protocol::pgn_of(f.id));
    if (id == protocol::kMessageCount) {
      ++counters.frames_ignored;
      return;
    }
    const protocol::MessageDef& msg = protocol::kMessages[id];
    const std::uint8_t sa = protocol::source_of(f.id);
    if (msg.direction == protocol::Direction::kFromEcu) {
      // Someone else claims our outputs; another node's DM1, transport or ACKM frames are its
      // own (every J1939 node sends them).
      if (sa != config_.own_source && !protocol::shared_j1939_service(id)) ++counters.rejected_source;
      else ++counters.frames_ignored;  // our own frames, looped back
      return;
    }
    if (id == protocol::kMsgRequest) {  // any node may ask: no source allow-list
      take_request(f, counters);
      return;
    }
    if (id == protocol::kMsgDm11) {  // any node may clear (J1939-73): no source allow-list
      if (f.remote) {
        ++counters.rejected_format;
        return;
      }
      requests_.clear_dtcs = true;  // a broadcast: no acknowledgment
      ++counters.requests_answered;
      return;
    }
    if (f.remote) {
      ++counters.rejected_format;
      return;
    }
    if (!source_allowed(id, sa)) {
      ++counters.rejected_source;
      return;
    }
    // An FD message in a classic frame or a classic one in an FD frame is not the table's
    // frame (issue 16): refused like a wrong length.
    if (f.dlc != msg.dlc || f.fd != msg.fd) {
      ++counters.rejected_dlc;
      return;
    }
    const std::uint32_t rejected_before = counters.rejected_value;
    handle_input(f, id, now_us, counters);
    if (counters.rejected_value != rejected_before) value_rejects_ |= input_bit(id);
  }

  /// The inputs (InputBit) that had a frame rejected for its values since the last take.
  std::uint8_t take_value_rejects() {
    const std::uint8_t r = value_rejects_;
    value_rejects_ = 0;
    return r;
  }
  /// A controller error frame said bus off since the last take.
  bool take_bus_off_report() {
    const bool r = bus_off_reported_;
    bus_off_reported_ = false;
    return r;
  }
  /// The inputs by sensor, as the DTC table names them.
  enum InputBit : std::uint8_t {
    kInputRideHeights = 1u << 0,
    kInputSpeed = 1u << 1,
    kInputLateral = 1u << 2,
    kInputRoad = 1u << 3,
    kInputTractorImu = 1u << 4,
    kInputTrailerImu = 1u << 5,
  };
  /// SocketCAN's error class bit of a bus-off (CAN_ERR_BUSOFF, linux/can/error.h), in an error
  /// frame's identifier.
  static constexpr std::uint32_t kErrorClassBusOff = 0x40u;

  static constexpr std::uint8_t input_bit(protocol::MessageId id) {
    switch (id) {
      case protocol::kMsgSuspensionA:
      case protocol::kMsgSuspensionB:
      case protocol::kMsgRideHeightA:
      case protocol::kMsgRideHeightB:
      case protocol::kMsgRideHeightC:
      case protocol::kMsgSensorFd: return kInputRideHeights;
      case protocol::kMsgCcvs: return kInputSpeed;
      case protocol::kMsgVdc2: return kInputLateral;
      case protocol::kMsgRoadPreview:
      case protocol::kMsgRoadWheelA:
      case protocol::kMsgRoadWheelB: return kInputRoad;
      case protocol::kMsgAri:
      case protocol::kMsgAccs: return kInputTractorImu;
      case protocol::kMsgSemitrailerImu: return kInputTrailerImu;
      default: return 0;
    }
  }

 private:
  void handle_input(const hal::CanFrame& f, protocol::MessageId id, std::uint64_t now_us, EcuCounters& counters) {
    switch (id) {
      case protocol::kMsgSuspensionA: {
        protocol::SuspensionA<S> v;
        if (usable(v, protocol::decode_view(f.data, v), protocol::kAllFields, counters)) {
          set_measured(0, v.q1_m, now_us);
          set_measured(1, v.q2_m, now_us);
          set_measured(2, v.q3_m, now_us);
          set_measured(3, v.q4_m, now_us);
          susp_a_rx_ = now_us;
          got_a_since_step_ = true;
        }
        break;
      }
      case protocol::kMsgSuspensionB: {
        protocol::SuspensionB<S> v;
        if (usable(v, protocol::decode_view(f.data, v), protocol::kAllFields, counters)) {
          set_measured(4, v.q5_m, now_us);
          set_measured(5, v.q6_m, now_us);
          set_measured(kHeave, v.heave_m, now_us);
          set_measured(kRoll, v.roll_rad, now_us);
          susp_b_rx_ = now_us;
          got_b_since_step_ = true;
        }
        break;
      }
      case protocol::kMsgCcvs: {
        protocol::Ccvs<S> v;
        if (usable(v, protocol::decode_view(f.data, v), protocol::kAllFields, counters)) {
          speed_mps_ = v.speed_kmh / S(3.6);
          speed_rx_ = now_us;
        }
        break;
      }
      case protocol::kMsgVdc2: {
        protocol::Vdc2<S> v;
        constexpr protocol::FieldMask wanted = protocol::field_bit(&protocol::Vdc2<S>::lateral_accel_mps2);
        if (usable(v, protocol::decode_view(f.data, v, wanted), wanted, counters)) {
          lateral_accel_mps2_ = v.lateral_accel_mps2;
          lateral_rx_ = now_us;
          // The rollover monitor's steering model (issue 17): the yaw rate and the steering
          // angle, when the frame carries both (a node may send them as not available).
          constexpr protocol::FieldMask steer = protocol::field_bit(&protocol::Vdc2<S>::steering_wheel_angle_rad) |
                                                protocol::field_bit(&protocol::Vdc2<S>::yaw_rate_radps);
          if (protocol::all_valid(v, protocol::decode_view(f.data, v, steer), steer)) {
            steering_wheel_angle_rad_ = v.steering_wheel_angle_rad;
            yaw_rate_radps_ = v.yaw_rate_radps;
            steering_rx_ = now_us;
          }
        }
        break;
      }
      case protocol::kMsgRoadPreview: {
        if (config_.road_mode != RoadMode::kPreview) break;
        protocol::RoadPreview<S> v;
        const protocol::FieldMask valid = protocol::decode_view(f.data, v);
        const std::int16_t counter = counter_of(v, valid, &protocol::RoadPreview<S>::sample_counter);
        constexpr protocol::FieldMask road = protocol::field_bit(&protocol::RoadPreview<S>::left_m) |
                                         protocol::field_bit(&protocol::RoadPreview<S>::right_m);
        if (!stale(counter, preview_rx_, now_us, counters) && usable(v, valid, road, counters)) {
          take_preview_sample(v.left_m, v.right_m, counter, now_us);
        }
        break;
      }
      case protocol::kMsgRoadWheelA: {
        if (config_.road_mode != RoadMode::kPerWheel) break;
        protocol::RoadWheelA<S> v;
        if (usable(v, protocol::decode_view(f.data, v), protocol::kAllFields, counters)) {
          wheel_road_m_[0] = v.u1_m;
          wheel_road_m_[1] = v.u2_m;
          wheel_road_m_[2] = v.u3_m;
          wheel_road_m_[3] = v.u4_m;
          road_a_rx_ = now_us;
        }
        break;
      }
      case protocol::kMsgRoadWheelB: {
        if (config_.road_mode != RoadMode::kPerWheel) break;
        protocol::RoadWheelB<S> v;
        const protocol::FieldMask valid = protocol::decode_view(f.data, v);
        const std::int16_t counter = counter_of(v, valid, &protocol::RoadWheelB<S>::sample_counter);
        constexpr protocol::FieldMask road = protocol::field_bit(&protocol::RoadWheelB<S>::u5_m) |
                                         protocol::field_bit(&protocol::RoadWheelB<S>::u6_m);
        if (!stale(counter, road_b_rx_, now_us, counters) && usable(v, valid, road, counters)) {
          wheel_road_m_[4] = v.u5_m;
          wheel_road_m_[5] = v.u6_m;
          road_b_rx_ = now_us;
          got_road_since_step_ = true;
          take_counter(counter);
        }
        break;
      }
      case protocol::kMsgRideHeightA: {
        protocol::RideHeightA<S> v;
        if (usable(v, protocol::decode_view(f.data, v), protocol::kAllFields, counters)) {
          set_ride_height(0, v.steer_left_m, now_us);
          set_ride_height(1, v.steer_right_m, now_us);
          set_ride_height(2, v.drive1_left_m, now_us);
          set_ride_height(3, v.drive1_right_m, now_us);
          arrived(kRideA, now_us);
        }
        break;
      }
      case protocol::kMsgRideHeightB: {
        protocol::RideHeightB<S> v;
        if (usable(v, protocol::decode_view(f.data, v), protocol::kAllFields, counters)) {
          set_ride_height(4, v.drive2_left_m, now_us);
          set_ride_height(5, v.drive2_right_m, now_us);
          set_ride_height(6, v.trailer1_left_m, now_us);
          set_ride_height(7, v.trailer1_right_m, now_us);
          arrived(kRideB, now_us);
        }
        break;
      }
      case protocol::kMsgRideHeightC: {
        protocol::RideHeightC<S> v;
        if (usable(v, protocol::decode_view(f.data, v), protocol::kAllFields, counters)) {
          set_ride_height(8, v.trailer2_left_m, now_us);
          set_ride_height(9, v.trailer2_right_m, now_us);
          set_ride_height(10, v.trailer3_left_m, now_us);
          set_ride_height(11, v.trailer3_right_m, now_us);
          arrived(kRideC, now_us);
        }
        break;
      }
      case protocol::kMsgAri: {
        protocol::Ari<S> v;
        constexpr protocol::FieldMask wanted = protocol::field_bit(&protocol::Ari<S>::pitch_rate_degps) |
                                               protocol::field_bit(&protocol::Ari<S>::roll_rate_degps);
        if (usable(v, protocol::decode_view(f.data, v, wanted), wanted, counters)) {
          tractor_roll_rate_radps_ = v.roll_rate_degps * kRadPerDeg;
          tractor_pitch_rate_radps_ = v.pitch_rate_degps * kRadPerDeg;
          arrived(kAri, now_us);
        }
        break;
      }
      case protocol::kMsgAccs: {
        protocol::Accs<S> v;
        constexpr protocol::FieldMask wanted = protocol::field_bit(&protocol::Accs<S>::longitudinal_mps2) |
                                               protocol::field_bit(&protocol::Accs<S>::vertical_mps2);
        if (usable(v, protocol::decode_view(f.data, v, wanted), wanted, counters)) {
          tractor_longitudinal_mps2_ = v.longitudinal_mps2;
          tractor_vertical_mps2_ = v.vertical_mps2;
          arrived(kAccs, now_us);
        }
        break;
      }
      case protocol::kMsgSemitrailerImu: {
        protocol::SemitrailerImu<S> v;
        constexpr protocol::FieldMask wanted = protocol::field_bit(&protocol::SemitrailerImu<S>::roll_rate_degps) |
                                               protocol::field_bit(&protocol::SemitrailerImu<S>::pitch_rate_degps) |
                                               protocol::field_bit(&protocol::SemitrailerImu<S>::vertical_mps2);
        if (usable(v, protocol::decode_view(f.data, v, wanted), wanted, counters)) {
          trailer_roll_rate_radps_ = v.roll_rate_degps * kRadPerDeg;
          trailer_pitch_rate_radps_ = v.pitch_rate_degps * kRadPerDeg;
          trailer_vertical_mps2_ = v.vertical_mps2;
          arrived(kTrailerImu, now_us);
          constexpr protocol::FieldMask lateral = protocol::field_bit(&protocol::SemitrailerImu<S>::lateral_mps2);
          if (protocol::all_valid(v, protocol::decode_view(f.data, v, lateral), lateral)) {
            trailer_lateral_mps2_ = v.lateral_mps2;
            trailer_lateral_rx_ = now_us;
          }
        }
        break;
      }
      case protocol::kMsgSensorFd: {
        // The CAN FD profile's whole sensor sample (issue 16): the same newest-value slots and
        // arrival bookkeeping the ride-height, ARI, ACCS and road-preview cases set, all at
        // once, so the estimator sees one whole sample with one time stamp. Every field is
        // required but the counter (optional, as in WL_ROAD_PREVIEW), and the road only in
        // preview mode: a frame with any unusable required field is rejected whole.
        using V = protocol::SensorFd<S>;
        V v;
        const protocol::FieldMask valid = protocol::decode_view(f.data, v);
        const std::int16_t counter = counter_of(v, valid, &V::sample_counter);
        constexpr protocol::FieldMask road = protocol::field_bit(&V::road_left_m) | protocol::field_bit(&V::road_right_m);
        const bool preview = config_.road_mode == RoadMode::kPreview;
        constexpr protocol::FieldMask sensors =
            static_cast<protocol::FieldMask>(protocol::every_field<V>() & ~protocol::field_bit(&V::sample_counter) & ~road);
        const protocol::FieldMask wanted = static_cast<protocol::FieldMask>(sensors | (preview ? road : 0u));
        if ((preview && stale(counter, preview_rx_, now_us, counters)) || !usable(v, valid, wanted, counters)) break;
        // The sensor groups get the mean of fd_average_samples frames, at the mean of their
        // receive times: the estimator corrects at the classic rate with the noise of all the
        // samples averaged out (docs/firmware.md "Bus profiles": correcting with every 1 kHz
        // sample through the delayed-state filter was measured worse). The stuck check sees
        // every sample; the longitudinal force (an input) and the road are the newest.
        for (int k = 0; k < 12; ++k) {
          ride_stuck_.note(k, v.*V::kRideHeights[k], now_us);
          fd_sum_[k] += v.*V::kRideHeights[k];
        }
        fd_sum_[12] += v.roll_rate_degps * kRadPerDeg;
        fd_sum_[13] += v.pitch_rate_degps * kRadPerDeg;
        fd_sum_[14] += v.vertical_mps2;
        fd_rx_sum_us_ += now_us - (fd_count_ == 0 ? (fd_rx_base_us_ = now_us) : fd_rx_base_us_);
        tractor_longitudinal_mps2_ = v.longitudinal_mps2;
        if (++fd_count_ >= (config_.fd_average_samples == 0 ? 1u : config_.fd_average_samples)) {
          const S n = S(fd_count_);
          for (int k = 0; k < 12; ++k) ride_height_m_[k] = fd_sum_[k] / n;
          tractor_roll_rate_radps_ = fd_sum_[12] / n;
          tractor_pitch_rate_radps_ = fd_sum_[13] / n;
          tractor_vertical_mps2_ = fd_sum_[14] / n;
          const std::uint64_t mean_rx_us = fd_rx_base_us_ + fd_rx_sum_us_ / fd_count_;
          for (int g : {int(kRideA), int(kRideB), int(kRideC), int(kAri), int(kAccs)}) arrived(g, mean_rx_us);
          for (S& x : fd_sum_) x = S(0);
          fd_rx_sum_us_ = 0;
          fd_count_ = 0;
        }
        if (preview) take_preview_sample(v.road_left_m, v.road_right_m, counter, now_us);
        break;
      }
      case protocol::kMsgSsi:
        // The slope sensor's attitude includes the road's grade and cross-slope, which no
        // estimator state carries: checked like every input, not used.
        ++counters.frames_ignored;
        break;
      default:
        ++counters.frames_ignored;
        break;
    }
  }

 public:
  /// Both suspension frames arrived since the last begin_step() (the seed's 8-dof estimator);
  /// for the pitch estimators, whose 100 Hz sensors cannot pace a 1 kHz loop, the road frame
  /// that completes a road sample (the preview frame, or WL_ROAD_WHEEL_B on a bench).
  bool sample_ready() const {
    if (config_.estimator != EstimatorKind::kSeed8Dof) return got_road_since_step_;
    return got_a_since_step_ && got_b_since_step_;
  }
  /// The sample counter of the newest road frame since the last begin_step() (-1: none).
  std::int16_t pending_counter() const { return pending_counter_; }
  /// A step takes the sample: sample_ready() and pending_counter() start over.
  void begin_step() {
    got_a_since_step_ = got_b_since_step_ = got_road_since_step_ = false;
    pending_counter_ = -1;
  }

  /// The newest measurement y (kMeasuredCount coordinates, as the observer takes them).
  const Vector& measured() const { return y_; }
  /// Both suspension frames, the speed, the lateral acceleration: fresh at now_us.
  bool deflection_fresh(std::uint64_t now_us) const {
    return fresh(susp_a_rx_, config_.deflection_timeout_us, now_us) &&
           fresh(susp_b_rx_, config_.deflection_timeout_us, now_us);
  }
  bool speed_fresh(std::uint64_t now_us) const { return fresh(speed_rx_, config_.speed_timeout_us, now_us); }
  bool lateral_fresh(std::uint64_t now_us) const { return fresh(lateral_rx_, config_.lateral_timeout_us, now_us); }
  S speed_mps() const { return speed_mps_; }
  S lateral_accel_mps2() const { return lateral_accel_mps2_; }
  /// VDC2's steering-wheel angle and yaw rate (issue 17), fresh within lateral_timeout_us.
  bool steering_fresh(std::uint64_t now_us) const { return fresh(steering_rx_, config_.lateral_timeout_us, now_us); }
  S steering_wheel_angle_rad() const { return steering_wheel_angle_rad_; }
  S yaw_rate_radps() const { return yaw_rate_radps_; }
  /// The semitrailer IMU's lateral specific force, fresh within imu_timeout_us.
  bool trailer_lateral_fresh(std::uint64_t now_us) const { return fresh(trailer_lateral_rx_, config_.imu_timeout_us, now_us); }
  S trailer_lateral_mps2() const { return trailer_lateral_mps2_; }

  /// The road preview input is fresh (kPreview).
  bool preview_fresh(std::uint64_t now_us) const { return fresh(preview_rx_, config_.road_timeout_us, now_us); }
  /// A preview sample arrived since the last take: hands it over once.
  /// When the newest preview frame arrived (us; meaningful once preview_fresh()).
  std::uint64_t preview_rx_us() const { return preview_rx_; }
  bool take_preview(S& left_m, S& right_m) {
    if (!preview_pending_) return false;
    left_m = preview_left_m_;
    right_m = preview_right_m_;
    preview_pending_ = false;
    return true;
  }
  /// The road under each wheel (kPerWheel): both frames fresh.
  bool wheel_road_fresh(std::uint64_t now_us) const {
    return fresh(road_a_rx_, config_.road_timeout_us, now_us) && fresh(road_b_rx_, config_.road_timeout_us, now_us);
  }
  S wheel_road_m(int wheel) const { return wheel_road_m_[wheel]; }

  /// The truck's own sensor set (docs/sensors.md), newest values. Groups, one per sensor
  /// message: the three ride-height frames (one sample), ARI, ACCS, the semitrailer IMU.
  enum TruckFrame : std::uint8_t { kRideA = 0, kRideB, kRideC, kAri, kAccs, kTrailerImu, kTruckFrameCount };
  /// Every frame of the group arrived since the group was last taken: hands the sample over
  /// once, with its instant (instant_us: when the sensor measured it, the receive time of the
  /// sample's first frame minus the group's latency, EcuConfig::*_latency_us; 0 at the latest).
  bool take_ride_heights(std::uint64_t& instant_us) {
    return take_group(kRideA, kRideC, config_.ride_height_latency_us, instant_us);
  }
  bool take_tractor_rates(std::uint64_t& instant_us) { return take_group(kAri, kAri, config_.imu_latency_us, instant_us); }
  bool take_tractor_accel(std::uint64_t& instant_us) { return take_group(kAccs, kAccs, config_.imu_latency_us, instant_us); }
  bool take_trailer_imu(std::uint64_t& instant_us) {
    return take_group(kTrailerImu, kTrailerImu, config_.imu_latency_us, instant_us);
  }
  /// Drops whatever samples are pending (a (re)start: what arrived before it is history).
  void drop_truck_samples() {
    for (bool& p : truck_pending_) p = false;
  }
  bool ride_heights_fresh(std::uint64_t now_us) const { return group_fresh(kRideA, kRideC, now_us); }
  bool tractor_imu_fresh(std::uint64_t now_us) const { return group_fresh(kAri, kAccs, now_us); }
  bool trailer_imu_fresh(std::uint64_t now_us) const { return group_fresh(kTrailerImu, kTrailerImu, now_us); }
  /// The 12 ride heights (m, + = rebound), real axles front to back, left before right.
  const S (&ride_heights_m() const)[observer::kRideHeightCount] { return ride_height_m_; }
  S tractor_roll_rate_radps() const { return tractor_roll_rate_radps_; }
  S tractor_pitch_rate_radps() const { return tractor_pitch_rate_radps_; }
  S tractor_vertical_mps2() const { return tractor_vertical_mps2_; }  ///< specific force, +g at rest
  S tractor_longitudinal_mps2() const { return tractor_longitudinal_mps2_; }
  S trailer_roll_rate_radps() const { return trailer_roll_rate_radps_; }
  S trailer_pitch_rate_radps() const { return trailer_pitch_rate_radps_; }
  S trailer_vertical_mps2() const { return trailer_vertical_mps2_; }
  /// The frozen-sensor clocks of the ride heights.
  StuckDetector<S, observer::kRideHeightCount>& ride_height_stuck() { return ride_stuck_; }

  /// The frozen-sensor clocks of the measured coordinates (input_health.hpp).
  StuckDetector<S, kMeasuredCount>& stuck() { return stuck_; }

  /// The requests received since the last take, handed over once (the encoder answers them).
  PendingRequests take_requests() {
    const PendingRequests r = requests_;
    requests_ = PendingRequests{};
    return r;
  }

 private:
  // A J1939 Request: 3 data bytes, the PGN little-endian (a longer, padded frame is taken too, as
  // some tools send 8 bytes), addressed to this ECU or global. Requests to other nodes are their
  // business; a NACK goes only to a request addressed to this ECU (J1939-21: never to a global one).
  void take_request(const hal::CanFrame& f, EcuCounters& counters) {
    if (f.remote) {
      ++counters.rejected_format;
      return;
    }
    const std::uint8_t destination = static_cast<std::uint8_t>((f.id >> 8) & 0xFFu);
    const bool to_us = destination == config_.own_source;
    if (!to_us && destination != protocol::kGlobalAddress) {
      ++counters.frames_ignored;
      return;
    }
    if (f.dlc < protocol::kMessages[protocol::kMsgRequest].dlc) {
      ++counters.rejected_dlc;
      return;
    }
    const std::uint8_t requester = protocol::source_of(f.id);
    if (requester >= 0xFE) {  // the null address (0xFE) may only ask for Address Claimed; 0xFF is no source
      ++counters.rejected_source;
      return;
    }
    protocol::Request<S> v;
    if (!usable(v, protocol::decode_view(f.data, v), protocol::kAllFields, counters)) return;
    const std::uint32_t pgn = static_cast<std::uint32_t>(v.requested_pgn);
    const protocol::MessageId asked = protocol::find_message(pgn);
    if (asked == protocol::kMsgDm11) {
      // J1939-73: DM11 is asked for with a Request; clear, and acknowledge one addressed to us.
      requests_.clear_dtcs = true;
      ++counters.requests_answered;
      if (to_us && !requests_.add_clear_ack(requester, pgn)) ++counters.requests_dropped;
      return;
    }
    if (protocol::answers_request(asked)) {
      requests_.request(asked);
      ++counters.requests_answered;
    } else if (!to_us) {
      ++counters.frames_ignored;
    } else if (requests_.add_nack(requester, pgn)) {
      ++counters.requests_nacked;
    } else {
      ++counters.requests_dropped;
    }
  }

  // The fields of `wanted` all valid; else the frame is rejected for its values.
  template <class View>
  static bool usable(const View& v, protocol::FieldMask valid, protocol::FieldMask wanted, EcuCounters& counters) {
    if (protocol::all_valid(v, valid, wanted)) return true;
    ++counters.rejected_value;
    return false;
  }

  static constexpr S kRadPerDeg = S(0.017453292519943295);

  // WL_SENSOR_FD's running sums (12 ride heights, roll rate, pitch rate, vertical force) and
  // receive times (from the first frame of the set) until fd_average_samples frames are in.
  S fd_sum_[15] = {};
  std::uint64_t fd_rx_base_us_ = 0, fd_rx_sum_us_ = 0;
  std::uint32_t fd_count_ = 0;
  void set_ride_height(int i, S value, std::uint64_t now_us) {
    ride_height_m_[i] = value;
    ride_stuck_.note(i, value, now_us);
  }
  void arrived(int frame, std::uint64_t now_us) {
    truck_rx_[frame] = now_us;
    truck_pending_[frame] = true;
  }
  bool take_group(int first, int last, std::uint32_t latency_us, std::uint64_t& instant_us) {
    for (int k = first; k <= last; ++k)
      if (!truck_pending_[k]) return false;
    std::uint64_t rx = truck_rx_[first];
    for (int k = first; k <= last; ++k) {
      truck_pending_[k] = false;
      if (truck_rx_[k] < rx) rx = truck_rx_[k];
    }
    instant_us = rx > latency_us ? rx - latency_us : 0;
    return true;
  }
  bool group_fresh(int first, int last, std::uint64_t now_us) const {
    for (int k = first; k <= last; ++k) {
      const std::uint32_t timeout = k <= kRideC ? config_.ride_height_timeout_us : config_.imu_timeout_us;
      if (!fresh(truck_rx_[k], timeout, now_us)) return false;
    }
    return true;
  }

  void set_measured(int i, S value, std::uint64_t now_us) {
    y_[i] = value;
    stuck_.note(i, value, now_us);
  }

  // The optional rolling sample counter of a road frame: -1 when absent (not available, which
  // is fine) or unusable (garbage is not used).
  template <class View>
  static std::int16_t counter_of(const View& v, protocol::FieldMask valid, S View::*field) {
    return (valid & protocol::field_bit(field)) != 0 ? static_cast<std::int16_t>(v.*field) : std::int16_t(-1);
  }
  void take_counter(std::int16_t counter) {
    if (counter < 0) return;
    pending_counter_ = counter;
    road_counter_ = counter;
  }
  // One road-preview sample taken (WL_ROAD_PREVIEW, or the road fields of WL_SENSOR_FD).
  void take_preview_sample(S left_m, S right_m, std::int16_t counter, std::uint64_t now_us) {
    preview_left_m_ = left_m;
    preview_right_m_ = right_m;
    preview_rx_ = now_us;
    preview_pending_ = true;
    got_road_since_step_ = true;
    take_counter(counter);
  }
  // A road frame whose sample counter is the last one's or older (a repeated or overtaken
  // frame) would write an old elevation at the present distance: the road under every axle
  // would carry it until it had passed under the last one. Judged only while the road input is
  // fresh: after a silence the counter may be anywhere. Without a counter nothing is stale.
  bool stale(std::int16_t counter, std::uint64_t last_rx_us, std::uint64_t now_us, EcuCounters& counters) const {
    if (counter < 0 || road_counter_ < 0 || !fresh(last_rx_us, config_.road_timeout_us, now_us)) return false;
    std::int32_t ahead = static_cast<std::int32_t>(counter) - road_counter_;
    if (ahead < 0) ahead += protocol::kSampleCounterModulo;
    if (ahead != 0 && ahead < protocol::kSampleCounterModulo / 2) return false;
    ++counters.stale_frames;
    return true;
  }

  bool source_allowed(int msg, std::uint8_t sa) const {
    for (int k = 0; k < config_.allowed_count[msg] && k < 4; ++k) {
      if (config_.allowed_sources[msg][k] == sa) return true;
    }
    return false;
  }

  // Most aligned members first (Eigen's 16-byte vector, then 8-byte times): less padding on a
  // 32-bit MCU.
  Vector y_ = Vector::Zero();
  std::uint64_t susp_a_rx_ = kNever, susp_b_rx_ = kNever, speed_rx_ = kNever, lateral_rx_ = kNever;
  std::uint64_t preview_rx_ = kNever, road_a_rx_ = kNever, road_b_rx_ = kNever;
  StuckDetector<S, kMeasuredCount> stuck_;
  std::uint64_t truck_rx_[kTruckFrameCount] = {kNever, kNever, kNever, kNever, kNever, kNever};
  StuckDetector<S, observer::kRideHeightCount> ride_stuck_;
  S ride_height_m_[observer::kRideHeightCount] = {};
  S tractor_roll_rate_radps_ = S(0), tractor_pitch_rate_radps_ = S(0), tractor_vertical_mps2_ = S(9.80665);
  S tractor_longitudinal_mps2_ = S(0);
  S trailer_roll_rate_radps_ = S(0), trailer_pitch_rate_radps_ = S(0), trailer_vertical_mps2_ = S(9.80665);
  bool truck_pending_[kTruckFrameCount] = {};
  S wheel_road_m_[observer::kWheelCount] = {};
  S speed_mps_ = S(0), lateral_accel_mps2_ = S(0);
  S steering_wheel_angle_rad_ = S(0), yaw_rate_radps_ = S(0), trailer_lateral_mps2_ = S(0);
  std::uint64_t steering_rx_ = kNever, trailer_lateral_rx_ = kNever;
  S preview_left_m_ = S(0), preview_right_m_ = S(0);
  const EcuConfig& config_;
  std::int16_t pending_counter_ = -1;
  std::int16_t road_counter_ = -1;  ///< the newest road frame's sample counter (-1: none yet)
  bool got_a_since_step_ = false, got_b_since_step_ = false, got_road_since_step_ = false;
  bool preview_pending_ = false;
  bool bus_off_reported_ = false;
  std::uint8_t value_rejects_ = 0;  ///< InputBit: frames rejected for their values since the last take
  PendingRequests requests_;
};

}  // namespace wheelload::app
