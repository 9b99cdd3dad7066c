// Estimators that reach the firmware through a CAN bus: in this process over the in-memory bus
// (the demo), or in another process over SocketCAN (wheelload-sim --can).
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <thread>

#include "wheelload/hal/memory/memory_can_bus.hpp"
#include "wheelload/harness/bus_frames.hpp"
#include "wheelload/harness/bus_profile_inputs.hpp"
#include "wheelload/harness/setup.hpp"
#include "wheelload/harness/record_bus.hpp"
#include "wheelload/harness/scorer.hpp"
#include "wheelload/harness/sensor_nodes.hpp"
#include "wheelload/harness/simulation.hpp"

namespace wheelload::harness {
namespace {

// A SampleCounter value from a count (a negative phase included): 0 .. modulo - 1.
int wrap_counter(long long k) {
  const long long m = protocol::kSampleCounterModulo;
  return static_cast<int>(((k % m) + m) % m);
}

using protocol::MessageId;

// Sends one sample's frames (sensor_nodes.hpp: WL_SUSPENSION_B, which completes a sample for a
// sensor-synchronous ECU, last).
void send_sample(hal::CanBus& bus, const SensorSample& s, const SensorNodeOptions& o) {
  for (const hal::CanFrame& f : sensor_frames(s, o)) {
    // A full transmit queue (vcan's default is 10 frames) empties as soon as the receivers run:
    // yield to them (a sleep would cost a whole timer tick on a slow or single-CPU machine).
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (bus.send(f) == hal::CanStatus::kFull && std::chrono::steady_clock::now() < give_up) std::this_thread::yield();
  }
}

long long steps_per_10ms(const scenario::Scenario& s) {
  return std::max(1LL, static_cast<long long>(std::llround(0.01 * s.observer.rate_hz)));
}

// What the truck's nodes send for scenario `s`: its bus profile's frames at their periods (the
// legacy plants: the seed's 1 kHz feed). The seed's WL_SUSPENSION_A/_B only where the ECU's
// estimator reads them (seed-8dof, the legacy plants' default): not part of a truck profile.
SensorNodeOptions node_options(const scenario::Scenario& s) {
  SensorNodeOptions o;
  o.steps_per_10ms = steps_per_10ms(s);
  if (!s.bus_profile.empty()) {
    o.profile = profile_inputs(s.bus_profile);
    o.suspension = ecu_config_for(s).estimator == app::EstimatorKind::kSeed8Dof;
  }
  return o;
}

// Observer steps between two load outputs of the ECU: its profile's load period (without a
// scenario profile, the legacy plants' bench feed, the ECU still sends at its default profile's).
long long report_steps(const scenario::Scenario& s) {
  const long long per_10ms = steps_per_10ms(s);
  const std::string profile = s.bus_profile.empty() ? protocol::bus_profile(protocol::kDefaultBusProfile).name : s.bus_profile;
  return std::max(1LL, per_10ms * profile_inputs(profile).loads_ms / 10);
}

class InProcessEcuEstimator final : public Estimator {
 public:
  InProcessEcuEstimator(const scenario::Scenario& s, const observer::VehicleDescription& d, hal::CanBus* sensor_frame_sink)
      : hub_(2, 256), app_(ecu_config_for(s), d, hub_.node(kEcu)), nodes_(node_options(s)), report_steps_(report_steps(s)) {
    if (sensor_frame_sink != nullptr) recorder_ = std::make_unique<RecordingCanBus>(hub_.node(kHarness), *sensor_frame_sink);
  }
  std::string name() const override { return "ecu-float-memory-bus"; }
  void start(const SensorSample&) override {}
  Estimate estimate(const SensorSample& now) override {
    const auto t_us = static_cast<std::uint64_t>(std::llround(now.t_s * 1e6));
    hub_.set_time_us(t_us);
    if (recorder_) recorder_->set_time_us(t_us);
    send_sample(recorder_ ? static_cast<hal::CanBus&>(*recorder_) : hub_.node(kHarness), now, nodes_);
    app_.tick(t_us);
    const long before = report_.load_frames;
    hal::CanFrame f;
    while (hub_.node(kHarness).receive(f) == hal::CanStatus::kOk) absorb_ecu_frame(f, report_);
    return estimate_from_report(report_, report_.load_frames != before);
  }
  void update(const SensorSample&, double) override {}
  int report_every_steps() const override { return static_cast<int>(report_steps_); }
  const EcuReport& report() const { return report_; }

 private:
  static constexpr std::size_t kHarness = 0, kEcu = 1;
  hal::memory::MemoryCanBus hub_;
  app::EcuApp<float> app_;
  SensorNodeOptions nodes_;
  long long report_steps_;
  EcuReport report_;
  std::unique_ptr<RecordingCanBus> recorder_;  // --record: the sensor frames also go to a log
};

class RemoteEcuEstimator final : public Estimator {
 public:
  RemoteEcuEstimator(const scenario::Scenario& s, hal::CanBus& bus, double timeout_s, hal::CanBus* sensor_frame_sink)
      : bus_(bus), timeout_s_(timeout_s), nodes_(node_options(s)), report_steps_(report_steps(s)) {
    if (sensor_frame_sink != nullptr) recorder_ = std::make_unique<RecordingCanBus>(bus_, *sensor_frame_sink);
  }
  std::string name() const override { return "ecu-over-can"; }
  void start(const SensorSample&) override {}
  Estimate estimate(const SensorSample& now) override {
    if (recorder_) {
      recorder_->set_time_us(static_cast<std::uint64_t>(std::llround(now.t_s * 1e6)));
      send_sample(*recorder_, now, nodes_);
    } else {
      send_sample(bus_, now, nodes_);
    }
    // The newest SampleCounter the nodes sent (the road frame's; a profile sends it at the road
    // frame's period): the sample an output at this step answers.
    // (CAN FD: WL_SENSOR_FD's, every sample.)
    const int counter_ms = !nodes_.profile ? 0 : (nodes_.profile->fd ? nodes_.profile->sensor_fd_ms : nodes_.profile->road_preview_ms);
    // (it counts the carrying message's frames: one per counter_ms)
    const long long steps_per_count = std::max(1LL, nodes_.steps_per_10ms * counter_ms / 10);
    if (counter_ms == 0) {
      newest_counter_ = wrap_counter(now.step + nodes_.sample_counter_phase);
    } else if (now.step % steps_per_count == 0) {
      newest_counter_ = wrap_counter(now.step / steps_per_count + nodes_.sample_counter_phase);
    }
    const long before = report_.load_frames;
    const bool output_due = now.step % report_steps_ == 0;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s_);
    // On an output period, wait for the ECU's answer to this very sample; otherwise take what is
    // there (the ECU answers each sample within its tick).
    for (;;) {
      hal::CanFrame f;
      const hal::CanStatus st = bus_.receive(f);
      if (st == hal::CanStatus::kOk) {
        const MessageId id = absorb_ecu_frame(f, report_);
        // Only the answer to this very sample ends the wait (an older one may still be queued).
        if (output_due && (id == protocol::kMsgLoadsB || id == protocol::kMsgOutputFd) &&
            report_.answered_sample == newest_counter_ && (id == protocol::kMsgOutputFd || got_rest_of_burst()))
          break;
        continue;
      }
      if (!output_due) break;
      if (std::chrono::steady_clock::now() > deadline) {
        ++timeouts_;
        break;
      }
      std::this_thread::yield();
    }
    const bool answered = report_.load_frames != before && report_.answered_sample == newest_counter_;
    return estimate_from_report(report_, answered);
  }
  void update(const SensorSample&, double) override {}
  int report_every_steps() const override { return static_cast<int>(report_steps_); }
  long timeouts() const { return timeouts_; }

 private:
  // WL_LOADS_B comes after WL_LOADS_A; WL_LOAD_SIGMA (the loads' bands), the LTR, rate and
  // state frames follow it in the same burst: drain briefly so the estimate is complete.
  bool got_rest_of_burst() {
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(50);
    int seen = 0;
    while (seen < 5 && std::chrono::steady_clock::now() < until) {
      hal::CanFrame f;
      if (bus_.receive(f) == hal::CanStatus::kOk) {
        const MessageId id = absorb_ecu_frame(f, report_);
        if (id == protocol::kMsgLtr || id == protocol::kMsgRatesA || id == protocol::kMsgRatesB ||
            id == protocol::kMsgStateA || id == protocol::kMsgStateB)
          ++seen;
      } else {
        std::this_thread::yield();
      }
    }
    return true;
  }

  hal::CanBus& bus_;
  double timeout_s_;
  SensorNodeOptions nodes_;
  long long report_steps_;
  int newest_counter_ = -1;
  EcuReport report_;
  long timeouts_ = 0;
  std::unique_ptr<RecordingCanBus> recorder_;  // --record: the sensor frames also go to a log
};

}  // namespace

std::unique_ptr<Estimator> make_inprocess_ecu_estimator(const scenario::Scenario& s, const observer::VehicleParams& p,
                                                        hal::CanBus* sensor_frame_sink) {
  observer::VehicleDescription d = observer::reference_description();
  d.vehicle = p;
  return std::make_unique<InProcessEcuEstimator>(s, d, sensor_frame_sink);
}

std::unique_ptr<Estimator> make_inprocess_ecu_estimator(const scenario::Scenario& s, const observer::VehicleDescription& d,
                                                        hal::CanBus* sensor_frame_sink) {
  return std::make_unique<InProcessEcuEstimator>(s, d, sensor_frame_sink);
}

std::unique_ptr<Estimator> make_remote_ecu_estimator(const scenario::Scenario& s, hal::CanBus& bus, double timeout_s,
                                                     hal::CanBus* sensor_frame_sink) {
  return std::make_unique<RemoteEcuEstimator>(s, bus, timeout_s, sensor_frame_sink);
}

}  // namespace wheelload::harness
