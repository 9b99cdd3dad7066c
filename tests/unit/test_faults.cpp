// Fault injection (docs/robustness.md): the firmware application (EcuApp<float>, as on the ECU)
// driven by the real plant, road and sensors of the default scenario over the in-memory bus,
// with each fault injected through the bus's fault filter (drop, duplicate, delay, alter), its
// send hook, extra traffic or the ECU's loop timing. For each fault: the estimates stay finite,
// the status frame says what is wrong within one timeout (+ one status period), the loads are
// flagged "not available" while an input is missing rather than silently wrong (and stay valid
// when the fault is tolerable), and the observer re-converges within a stated time after the
// fault ends.
//
// The yardstick is the same scenario without the fault (the plant, road and sensor noise are
// seeded, and the faults touch only the bus, so both runs see the same truck): "accurate" means
// "as accurate as the fault-free run, within a margin", never a figure written here, so the
// tests hold when the vehicle parameters or the tuning change.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "wheelload/app/ecu_app.hpp"
#include "wheelload/common/rng.hpp"
#include "wheelload/hal/memory/memory_can_bus.hpp"
#include "wheelload/harness/bus_frames.hpp"
#include "wheelload/harness/scorer.hpp"
#include "wheelload/harness/sensor_nodes.hpp"
#include "wheelload/harness/simulation.hpp"
#include "wheelload/observer/vehicle_params.hpp"
#include "wheelload/protocol/codec.hpp"

namespace wa = wheelload::app;
namespace wh = wheelload::harness;
namespace wp = wheelload::protocol;
namespace wo = wheelload::observer;
namespace ws = wheelload::scenario;
using wheelload::hal::CanFrame;
using wheelload::hal::CanStatus;
using wheelload::hal::memory::FaultDecision;
using wheelload::hal::memory::MemoryCanBus;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ------------------------------------------------------------------ the run and its faults

/// The host's deterministic generator: the same faults on every machine and compiler.
using Rng = wheelload::common::Rng;

/// What a test does to the bus and to the ECU's loop.
struct Faults {
  /// Sees every frame a sensor node sends to the ECU at simulated time t_s (the MemoryCanBus
  /// fault filter): may drop, duplicate, delay or alter it.
  std::function<FaultDecision(double t_s, CanFrame& f)> filter;
  /// The ECU's sends at t_s (the MemoryCanBus send hook): anything but kOk refuses the frame.
  std::function<CanStatus(double t_s)> ecu_send;
  /// Unrelated traffic: this many frames per millisecond in [flood_from_s, flood_to_s).
  int flood_per_ms = 0;
  double flood_from_s = 0.0, flood_to_s = 0.0;
  /// The ECU's loop: the tick of period k runs at its nominal time + tick_offset_us(k), and not
  /// at all when skip_tick(k) (the loop missed the period).
  std::function<long(long long k)> tick_offset_us;
  std::function<bool(long long k)> skip_tick;
  /// Changes to the ECU's configuration (allow-lists).
  std::function<void(wa::EcuConfig&)> configure;
  /// Frames the sensor nodes send besides the scenario's own, at step k (a second node).
  std::function<void(long long k, MemoryCanBus::Node& tx)> extra_sensor_frames;
};

/// One observer period as the ECU and the bus saw it.
struct Step {
  double t_s = 0.0;
  bool ticked = false;
  bool loads_valid = false;  ///< the application's own flag
  bool converged = false;
  bool finite = true;        ///< the observer state, and the loads when valid, are finite
  std::array<double, 6> load_N{};  ///< the application's loads this step (sent every 10 ms)
  wh::EcuReport report;      ///< what the ECU's frames said, as a consumer decodes them
  wa::EcuCounters counters;
  std::uint64_t rx_overflow = 0;  ///< frames lost because the ECU's receive queue was full
};

// The ECU behind the in-memory bus (as harness::make_inprocess_ecu_estimator), with the faults.
class FaultyBusEcu final : public wh::Estimator {
 public:
  FaultyBusEcu(const ws::Scenario& s, const wo::VehicleParams& p, Faults faults)
      : faults_(std::move(faults)), hub_(3, 256), config_(config_for(s, faults_)), app_(config_, p, hub_.node(kEcu)) {
    steps_10ms_ = std::max(1LL, static_cast<long long>(std::llround(0.01 * s.observer.rate_hz)));
    hub_.set_fault_filter([this](std::size_t from, std::size_t to, CanFrame& f) {
      if (from != kSensors || to != kEcu || !faults_.filter) return FaultDecision{};
      return faults_.filter(now_s_, f);
    });
    if (faults_.ecu_send) {
      hub_.set_send_hook([this](std::size_t from, const CanFrame&) {
        return from == kEcu ? faults_.ecu_send(now_s_) : CanStatus::kOk;
      });
    }
  }
  std::string name() const override { return "ecu-float-memory-bus-faults"; }
  void start(const wh::SensorSample&) override {}
  wh::Estimate estimate(const wh::SensorSample& now) override {
    const long long k = now.step;
    now_s_ = now.t_s;
    const auto t_us = static_cast<std::uint64_t>(std::llround(now.t_s * 1e6));
    hub_.set_time_us(t_us);
    // Other traffic interleaves with the sensor frames: half before them, half after.
    const bool flooding = faults_.flood_per_ms > 0 && now.t_s >= faults_.flood_from_s && now.t_s < faults_.flood_to_s;
    if (flooding) flood(faults_.flood_per_ms / 2);
    send_sample(hub_.node(kSensors), now);
    if (faults_.extra_sensor_frames) faults_.extra_sensor_frames(k, hub_.node(kSensors));
    if (flooding) flood(faults_.flood_per_ms - faults_.flood_per_ms / 2);
    Step st;
    st.t_s = now.t_s;
    st.ticked = !(faults_.skip_tick && faults_.skip_tick(k));
    if (st.ticked) {
      const long offset = faults_.tick_offset_us ? faults_.tick_offset_us(k) : 0;
      app_.tick(static_cast<std::uint64_t>(static_cast<long long>(t_us) + offset));
    }
    const long before = report_.load_frames;
    CanFrame f;
    while (hub_.node(kSensors).receive(f) == CanStatus::kOk) wh::absorb_ecu_frame(f, report_);
    st.loads_valid = app_.loads_valid();
    st.converged = app_.converged();
    st.finite = app_.observer_state().x1().allFinite() && app_.observer_state().x2().allFinite() &&
                (!app_.loads_valid() || (app_.loads().load_N.allFinite() && std::isfinite(app_.loads().vehicle_ltr)));
    for (int i = 0; i < 6; ++i) st.load_N[static_cast<std::size_t>(i)] = static_cast<double>(app_.loads().load_N[i]);
    st.report = report_;
    st.counters = app_.counters();
    st.rx_overflow = hub_.node(kEcu).counters().dropped_frames;
    steps_.push_back(st);
    return wh::estimate_from_report(report_, report_.load_frames != before);
  }
  void update(const wh::SensorSample&, double) override {}
  int report_every_steps() const override { return static_cast<int>(steps_10ms_); }

  const std::vector<Step>& steps() const { return steps_; }
  const wa::EcuConfig& config() const { return config_; }
  const wheelload::hal::memory::MemoryHubCounters& hub_counters() const { return hub_.counters(); }

 private:
  static constexpr std::size_t kSensors = 0, kEcu = 1, kOtherNodes = 2;

  static wa::EcuConfig config_for(const ws::Scenario& s, const Faults& f) {
    wa::EcuConfig c = wh::ecu_config_for(s);
    // The nodes below send the seed's bench feed, a road frame with every 1 kHz sample (its
    // SampleCounter counts them), not the profile's 100 Hz road frames.
    c.road_period_us = c.tick_us;
    c.road_latency_us = 0;  // (the bench feed's preview is the step's own sample)
    if (f.configure) f.configure(c);
    return c;
  }

  // The vehicle's sensor nodes (harness/sensor_nodes.hpp), as harness::make_inprocess_ecu_estimator
  // sends them: speed every 100 ms, lateral acceleration every 10 ms, then the road preview and
  // both suspension frames (WL_SUSPENSION_B last) every period.
  void send_sample(MemoryCanBus::Node& tx, const wh::SensorSample& s) const {
    wh::SensorNodeOptions o;
    o.steps_per_10ms = steps_10ms_;
    for (const CanFrame& f : wh::sensor_frames(s, o)) tx.send(f);
  }

  // Other ECUs' traffic (engine, transmission, brakes, diagnostics): PGNs wheelload does not use.
  void flood(int frames) {
    static constexpr std::uint32_t kPgns[] = {0xF004, 0xF003, 0xFEF2, 0xFECA, 0xF001, 0xFEEE, 0xFEF6, 0xFE6C};
    static constexpr std::uint8_t kSources[] = {0x00, 0x03, 0x0B, 0x17, 0x21, 0x27};
    MemoryCanBus::Node& tx = hub_.node(kOtherNodes);
    for (int i = 0; i < frames; ++i) {
      CanFrame f;
      f.id = wp::make_j1939_id(6, kPgns[flood_n_ % 8], kSources[flood_n_ % 6]);
      f.dlc = 8;
      for (int b = 0; b < 8; ++b) f.data[b] = static_cast<std::uint8_t>(flood_n_ * 31 + b * 7);
      tx.send(f);
      ++flood_n_;
    }
  }

  Faults faults_;
  MemoryCanBus hub_;
  wa::EcuConfig config_;
  wa::EcuApp<float> app_;
  long long steps_10ms_ = 10;
  double now_s_ = 0.0;
  unsigned flood_n_ = 0;
  wh::EcuReport report_;
  std::vector<Step> steps_;
};

/// The scenario of the tests: the default one (ISO 8608 class C at 80 km/h, sensor noise, the
/// observer started 10 mm off), shortened to 4.5 s: straight running on a rough road. With
/// `manoeuvre`, its double lane change is brought forward to 1 s, so that a fault (2-3 s) hits
/// the truck in the middle of it.
ws::Scenario test_scenario(bool manoeuvre = false) {
  ws::Scenario s = ws::builtin_scenario("default");
  s.duration_s = 4.5;
  // On the legacy 10-dof plant, where the seed's observer converges: these tests judge how the
  // firmware handles a fault (flags, counters, rejoining the fault-free run), which needs an
  // estimator that settles. On the truck plant its 8-dof model cannot place the wheels at all
  // (docs/results.md, truck-baseline), so "rejoins the fault-free run" has no fixed point.
  s.plant = "10dof";
  if (manoeuvre) s.manoeuvre.start_s = 1.0;
  return s;
}

/// A fault's window, in simulated time.
constexpr double kFaultStart_s = 2.0;
constexpr double kFaultEnd_s = 3.0;

struct FaultRun {
  const FaultRun* reference = nullptr;  ///< the same scenario without the fault
  wh::RunResult result;
  std::vector<Step> steps;
  wa::EcuConfig config;
  wheelload::hal::memory::MemoryHubCounters hub;  ///< what the fault filter did
  std::map<long long, const wh::Row*> rows_by_ms;  ///< fresh estimates by time in ms
};

std::unique_ptr<FaultRun> simulate_scenario(const ws::Scenario& s, Faults faults) {
  const wo::VehicleParams p = wo::reference_vehicle();
  FaultyBusEcu ecu(s, p, std::move(faults));
  auto run = std::make_unique<FaultRun>();
  wh::RunOptions keep_rows;  // the tests compare the rows
  keep_rows.keep_rows = true;
  run->result = wh::run(s, p, ecu, keep_rows);
  run->steps = ecu.steps();
  run->config = ecu.config();
  run->hub = ecu.hub_counters();
  for (const wh::Row& r : run->result.rows) run->rows_by_ms[std::llround(r.t_s * 1e3)] = &r;
  return run;
}

std::unique_ptr<FaultRun> simulate(Faults faults, bool manoeuvre) { return simulate_scenario(test_scenario(manoeuvre), std::move(faults)); }

/// The fault-free run, computed once.
const FaultRun& clean(bool manoeuvre = false) {
  static const std::unique_ptr<FaultRun> straight = simulate({}, false);
  static const std::unique_ptr<FaultRun> turning = simulate({}, true);
  return manoeuvre ? *turning : *straight;
}

std::unique_ptr<FaultRun> run_with(Faults faults, bool manoeuvre = false) {
  auto run = simulate(std::move(faults), manoeuvre);
  run->reference = &clean(manoeuvre);
  return run;
}

// ------------------------------------------------------------------ measures

const std::array<double, 6>& static_loads() {
  static const std::array<double, 6> st = clean().result.summary.static_load_N;
  return st;
}

/// The largest wheel-load error of a row, as a fraction of that wheel's static load.
double load_error(const wh::Row& r) {
  double e = 0.0;
  for (int i = 0; i < 6; ++i) e = std::max(e, std::fabs(r.load_est_N[i] - r.load_true_N[i]) / static_loads()[i]);
  return e;
}

/// The largest difference between this run's loads and the fault-free run's at the same
/// instant, as a fraction of the static load; NaN when either has no valid estimate there.
double diff_to_clean(const FaultRun& run, const wh::Row& r) {
  const auto it = run.reference->rows_by_ms.find(std::llround(r.t_s * 1e3));
  if (it == run.reference->rows_by_ms.end() || !it->second->est_valid || !r.est_valid) return kNaN;
  double e = 0.0;
  for (int i = 0; i < 6; ++i) e = std::max(e, std::fabs(r.load_est_N[i] - it->second->load_est_N[i]) / static_loads()[i]);
  return e;
}

/// RMS over [from, to) of the rows' load_error (valid rows only).
double rms_error(const FaultRun& run, double from_s, double to_s) {
  double sum = 0.0;
  long n = 0;
  for (const wh::Row& r : run.result.rows) {
    if (r.t_s < from_s || r.t_s >= to_s || !r.est_valid) continue;
    sum += load_error(r) * load_error(r);
    ++n;
  }
  return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : kNaN;
}

/// The first step at or after from_s where `pred` holds; +inf if none.
double first_step(const FaultRun& run, double from_s, const std::function<bool(const Step&)>& pred) {
  for (const Step& st : run.steps) {
    if (st.t_s >= from_s - 1e-9 && pred(st)) return st.t_s;
  }
  return std::numeric_limits<double>::infinity();
}

/// The step at time t (the last one at or before it).
const Step& step_at(const FaultRun& run, double t_s) {
  const Step* found = &run.steps.front();
  for (const Step& st : run.steps) {
    if (st.t_s > t_s + 1e-9) break;
    found = &st;
  }
  return *found;
}

/// Every valid estimate agrees with the fault-free run's (to within `tol` of the static load)
/// from this time on; +inf if they never settle together. Invalid rows count as "not agreeing".
double agrees_with_clean_from(const FaultRun& run, double from_s, double tol) {
  double since = std::numeric_limits<double>::infinity();
  for (const wh::Row& r : run.result.rows) {
    if (r.t_s < from_s - 1e-9) continue;
    const double d = diff_to_clean(run, r);
    if (std::isnan(d) || d > tol) {
      since = std::numeric_limits<double>::infinity();
    } else if (std::isinf(since)) {
      since = r.t_s;
    }
  }
  return since;
}

/// Fraction of fresh estimates in [from, to) that are valid.
double availability(const FaultRun& run, double from_s, double to_s) {
  long valid = 0, n = 0;
  for (const wh::Row& r : run.result.rows) {
    if (r.t_s < from_s || r.t_s >= to_s) continue;
    ++n;
    if (r.est_valid) ++valid;
  }
  return n > 0 ? static_cast<double>(valid) / static_cast<double>(n) : kNaN;
}

bool all_finite(const FaultRun& run) {
  for (const Step& st : run.steps) {
    if (!st.finite) return false;
  }
  for (const wh::Row& r : run.result.rows) {
    if (!r.load_est_N.allFinite() || !r.q_est.allFinite() || !std::isfinite(r.ltr_est)) return false;
  }
  return true;
}

bool identical_loads_to_clean(const FaultRun& run) {
  const FaultRun& ref = *run.reference;
  if (run.result.rows.size() != ref.result.rows.size()) return false;
  for (std::size_t i = 0; i < run.result.rows.size(); ++i) {
    const wh::Row& a = run.result.rows[i];
    const wh::Row& b = ref.result.rows[i];
    if (a.t_s != b.t_s || a.est_valid != b.est_valid || a.load_est_N != b.load_est_N || a.ltr_est != b.ltr_est) return false;
  }
  return true;
}

/// Seconds the ECU needs, once the speed and road inputs return, to know the road under its
/// last axle again: the preview distance plus that axle's distance behind the front one, at the
/// scenario's speed (docs/firmware.md, "The road").
double road_refill_s() {
  const wo::VehicleParams p = wo::reference_vehicle();
  const ws::Scenario s = test_scenario();
  return (wh::kPreviewDistance_m - p.axle[wo::kAxleCount - 1].x_m) / ws::speed_mps(s.speed, kFaultEnd_s);
}

/// Status frame period (WL_STATUS) and the tolerance on a flag's timing: one timeout, one
/// status period and one tick.
double status_period_s() { return wp::kMessages[wp::kMsgStatus].period_ms * 1e-3; }
/// A flag change goes out in an extra status frame at once, unless one went out less than
/// status_min_gap_us before.
double flag_latency_s(std::uint32_t timeout_us) { return timeout_us * 1e-6 + wa::EcuConfig{}.status_min_gap_us * 1e-6 + 2e-3; }
double loads_latency_s(std::uint32_t timeout_us) { return timeout_us * 1e-6 + wp::kMessages[wp::kMsgLoadsA].period_ms * 1e-3 + 2e-3; }

bool is_msg(const CanFrame& f, wp::MessageId id) { return f.extended && wp::pgn_of(f.id) == wp::kMessages[id].pgn; }

// The stated re-convergence times after a fault ends (docs/robustness.md): the observer restarts
// from the measurement (here 10 mm off, the scenario's start error: the worst case) and its
// estimate joins the fault-free run's within kReconverge_s; when the road under the axles was
// lost too, the loads first wait for it to be known again (road_refill_s()). 0.5 s: the start
// error closes in some 0.1 s, and the integrity monitor then wants a whole window (200 ticks of
// the seed's observer) of innovations the model explains before the loads are valid again.
constexpr double kReconverge_s = 0.5;
/// "Joined the fault-free run": every wheel's load within this fraction of its static load.
constexpr double kAgree = 0.01;
/// A tolerable fault may cost this much RMS error over the fault-free run (fractions of the
/// static load): 25 % more, plus 0.5 % of the static load.
double tolerable_rms(double clean_rms) { return 1.25 * clean_rms + 0.005; }

/// The checks every faulty run must pass: finite estimates, and no loads flagged valid that are
/// grossly wrong (more than the fault-free run's worst error over the run plus 10 % of static).
void expect_finite_and_never_grossly_wrong(const FaultRun& run) {
  EXPECT_TRUE(all_finite(run));
  double clean_worst = 0.0;
  for (const wh::Row& r : run.reference->result.rows) {
    if (r.est_valid && r.t_s >= 1.0) clean_worst = std::max(clean_worst, load_error(r));
  }
  for (const wh::Row& r : run.result.rows) {
    if (r.est_valid && r.t_s >= 1.0) {
      EXPECT_LE(load_error(r), clean_worst + 0.10) << "a valid estimate is grossly wrong at t = " << r.t_s << " s";
    }
  }
}

/// t_s lies in the fault window [from, to).
bool in_window(double t_s, double from_s = kFaultStart_s, double to_s = kFaultEnd_s) {
  return t_s >= from_s - 1e-9 && t_s < to_s - 1e-9;
}

}  // namespace

// ------------------------------------------------------------------ the fault-free reference

TEST(BusFaults, TheFaultFreeRunIsValidConvergedAndCleanAfterTheStart) {
  const FaultRun& run = clean();
  EXPECT_TRUE(all_finite(run));
  EXPECT_EQ(availability(run, 1.0, 4.5), 1.0);
  const Step& last = run.steps.back();
  EXPECT_EQ(last.report.deflection_fresh, 1);
  EXPECT_LT(first_step(run, 0.0, [](const Step& st) { return st.report.converged == 1; }), 1.0);
  EXPECT_EQ(last.counters.rejected_total(), 0u);
  EXPECT_EQ(last.counters.missed_periods, 0u);
  EXPECT_EQ(last.counters.observer_restarts, 1u);  // the start
  std::cout << "[ fault-free ] load error RMS after 1 s: " << 100.0 * rms_error(run, 1.0, 4.5)
            << " % of static; first estimate " << run.result.summary.first_estimate_s.value_or(-1.0) << " s\n";
}

// ------------------------------------------------------------------ loss

TEST(BusFaults, TenPercentRandomFrameLossIsToleratedTheLoadsStayValidAndAccurate) {
  // GIVEN every sensor frame lost with probability 0.1 between 2 and 3 s
  Rng rng(10);
  Faults f;
  f.filter = [&rng](double t, CanFrame&) {
    FaultDecision d;
    if (in_window(t) && rng.uniform() < 0.10) d.copies = 0;
    return d;
  };
  const auto run = run_with(f);
  // THEN the estimates stay finite and valid, no input times out, and the error is within a
  // margin of the fault-free run's; the observer is never restarted; the estimate joins the
  // fault-free run's once the road written during the loss (a lost preview frame leaves an
  // interpolated stretch) has passed under the last axle, road_refill_s() after the fault
  expect_finite_and_never_grossly_wrong(*run);
  EXPECT_EQ(availability(*run, 1.0, 4.5), 1.0);
  EXPECT_EQ(run->steps.back().counters.observer_restarts, 1u);
  const double clean_rms = rms_error(*run->reference, kFaultStart_s, kFaultEnd_s);
  const double rms = rms_error(*run, kFaultStart_s, kFaultEnd_s);
  EXPECT_LE(rms, tolerable_rms(clean_rms));
  EXPECT_LE(agrees_with_clean_from(*run, kFaultEnd_s, kAgree), kFaultEnd_s + std::max(kReconverge_s, road_refill_s()));
  std::cout << "[ 10 % loss ] load error RMS in the fault " << 100.0 * rms << " % (fault-free " << 100.0 * clean_rms
            << " %)\n";
}

TEST(BusFaults, ABurstOfLossShorterThanTheTimeoutsIsBridged) {
  // GIVEN every frame on the bus lost for 15 ms, five times (shorter than the 20 ms timeouts)
  Faults f;
  f.filter = [](double t, CanFrame&) {
    FaultDecision d;
    for (double b = kFaultStart_s; b < kFaultEnd_s; b += 0.2) {
      if (t >= b - 1e-9 && t < b + 0.015 - 1e-9) d.copies = 0;
    }
    return d;
  };
  const auto run = run_with(f);
  // THEN nothing times out: the loads stay valid (held over the bursts) and accurate
  expect_finite_and_never_grossly_wrong(*run);
  EXPECT_EQ(availability(*run, 1.0, 4.5), 1.0);
  EXPECT_EQ(run->steps.back().counters.observer_restarts, 1u);
  EXPECT_LE(rms_error(*run, kFaultStart_s, kFaultEnd_s), tolerable_rms(rms_error(*run->reference, kFaultStart_s, kFaultEnd_s)));
}

TEST(BusFaults, ABurstOfLossLongerThanTheTimeoutIsFlaggedAndTheEstimateRecovers) {
  // GIVEN every sensor frame lost for 150 ms from 2 s (longer than a timeout + a status period)
  const double end_s = kFaultStart_s + 0.150;
  Faults f;
  f.filter = [end_s](double t, CanFrame&) {
    FaultDecision d;
    if (in_window(t, kFaultStart_s, end_s)) d.copies = 0;
    return d;
  };
  const auto run = run_with(f);
  const std::uint32_t timeout = run->config.deflection_timeout_us;
  expect_finite_and_never_grossly_wrong(*run);
  // THEN the load frames say "not available" within the timeout + one load period, the status
  // frame reports the stale suspension and road inputs within the timeout + one status period
  EXPECT_LE(first_step(*run, kFaultStart_s, [](const Step& s) { return !s.report.loads_valid; }),
            kFaultStart_s + loads_latency_s(timeout));
  EXPECT_LE(first_step(*run, kFaultStart_s, [](const Step& s) { return s.report.deflection_fresh == 0; }),
            kFaultStart_s + flag_latency_s(timeout));
  EXPECT_LE(first_step(*run, kFaultStart_s, [](const Step& s) { return s.report.road_fresh == 0; }),
            kFaultStart_s + flag_latency_s(run->config.road_timeout_us));
  // AND no estimate is given from the end of the timeout until the road is known again, and
  // then the estimate joins the fault-free run's within the stated time
  EXPECT_EQ(availability(*run, kFaultStart_s + loads_latency_s(timeout), end_s + road_refill_s() - 0.02), 0.0);
  const double back = first_step(*run, end_s, [](const Step& s) { return s.report.loads_valid; });
  EXPECT_LE(back, end_s + road_refill_s() + 0.03);
  EXPECT_LE(agrees_with_clean_from(*run, end_s, kAgree), back + kReconverge_s);
  EXPECT_EQ(run->steps.back().counters.observer_restarts, 2u);
  std::cout << "[ 150 ms burst ] loads back " << back - end_s << " s after the burst, with the fault-free run "
            << agrees_with_clean_from(*run, end_s, kAgree) - end_s << " s after\n";
}

TEST(BusFaults, ABurstBetweenTwoStatusFramesIsReportedByTheStatusFrameAtOnce) {
  // GIVEN every sensor frame lost for 40 ms starting just after a status frame (2.001 s): the
  // inputs time out at 2.021 s and are fresh again at 2.041 s, before the next periodic status
  // frame (2.1 s)
  const double end_s = kFaultStart_s + 0.041;
  Faults f;
  f.filter = [end_s](double t, CanFrame&) {
    FaultDecision d;
    if (in_window(t, kFaultStart_s + 0.001, end_s)) d.copies = 0;
    return d;
  };
  const auto run = run_with(f);
  expect_finite_and_never_grossly_wrong(*run);
  // THEN the load frames are flagged during the gap (they go out every 10 ms)...
  EXPECT_LE(first_step(*run, kFaultStart_s, [](const Step& s) { return !s.report.loads_valid; }),
            kFaultStart_s + 0.001 + loads_latency_s(run->config.deflection_timeout_us));
  // ... and the change of the freshness flags sends a status frame at once, between the periodic
  // ones, that says DeflectionFresh = 0 within the timeout
  const double stale = first_step(*run, kFaultStart_s, [](const Step& s) { return s.report.deflection_fresh == 0; });
  EXPECT_LE(stale, kFaultStart_s + 0.001 + run->config.deflection_timeout_us * 1e-6 + 0.002);
  // AND the inputs' return is reported before the next periodic frame, and the restart count goes
  // up once the observer has restarted (the road preview was lost too, so the restart waits
  // until the road is known again)
  EXPECT_LT(first_step(*run, stale, [](const Step& s) { return s.report.deflection_fresh == 1; }), kFaultStart_s + 0.1);
  EXPECT_LE(first_step(*run, kFaultStart_s, [](const Step& s) { return s.report.restarts >= 2; }),
            end_s + road_refill_s() + flag_latency_s(0) + 0.03);
}

// ------------------------------------------------------------------ silent inputs

TEST(BusFaults, ASilentSuspensionSensorIsFlaggedWithinItsTimeoutAndTheObserverReconverges) {
  // GIVEN the suspension sensor node (WL_SUSPENSION_A and _B) silent for 300 ms from 2 s
  const double end_s = kFaultStart_s + 0.3;
  Faults f;
  f.filter = [end_s](double t, CanFrame& fr) {
    FaultDecision d;
    if (in_window(t, kFaultStart_s, end_s) && (is_msg(fr, wp::kMsgSuspensionA) || is_msg(fr, wp::kMsgSuspensionB))) d.copies = 0;
    return d;
  };
  const auto run = run_with(f);
  const std::uint32_t timeout = run->config.deflection_timeout_us;
  expect_finite_and_never_grossly_wrong(*run);
  // THEN within the timeout the loads are flagged and the status frame says DeflectionFresh = 0,
  // while the other inputs stay fresh
  const double loads_flagged = first_step(*run, kFaultStart_s, [](const Step& s) { return !s.report.loads_valid; });
  EXPECT_LE(loads_flagged, kFaultStart_s + loads_latency_s(timeout));
  const double flagged = first_step(*run, kFaultStart_s, [](const Step& s) { return s.report.deflection_fresh == 0; });
  EXPECT_LE(flagged, kFaultStart_s + flag_latency_s(timeout));
  EXPECT_EQ(step_at(*run, flagged).report.road_fresh, 1);
  EXPECT_EQ(step_at(*run, flagged).report.speed_fresh, 1);
  EXPECT_EQ(step_at(*run, flagged).report.status_loads_valid, 0);
  EXPECT_EQ(availability(*run, kFaultStart_s + loads_latency_s(timeout), end_s), 0.0);
  // AND when the sensor returns the observer restarts from the measurement (counted), the loads
  // are valid again at once (the road is still known) and join the fault-free run's
  const double back = first_step(*run, end_s, [](const Step& s) { return s.report.loads_valid; });
  EXPECT_LE(back, end_s + 0.015);
  EXPECT_EQ(run->steps.back().counters.observer_restarts, 2u);
  EXPECT_EQ(run->steps.back().report.restarts, 2);
  const double agree = agrees_with_clean_from(*run, end_s, kAgree);
  EXPECT_LE(agree, end_s + kReconverge_s);
  EXPECT_LE(first_step(*run, end_s, [](const Step& s) { return s.report.deflection_fresh == 1; }),
            end_s + status_period_s() + 0.002);
  std::cout << "[ suspension silent ] load frames flagged after " << std::lround(1e3 * (loads_flagged - kFaultStart_s))
            << " ms, the status frame after " << std::lround(1e3 * (flagged - kFaultStart_s)) << " ms; after it returns, loads valid after " << std::lround(1e3 * (back - end_s))
            << " ms, with the fault-free run after " << std::lround(1e3 * (agree - end_s)) << " ms\n";
}

TEST(BusFaults, ASilentRoadSensorFlagsTheLoadsUntilTheRoadUnderEveryAxleIsKnownAgain) {
  // GIVEN the road profile sensor silent for 100 ms
  const double end_s = kFaultStart_s + 0.1;
  Faults f;
  f.filter = [end_s](double t, CanFrame& fr) {
    FaultDecision d;
    if (in_window(t, kFaultStart_s, end_s) && is_msg(fr, wp::kMsgRoadPreview)) d.copies = 0;
    return d;
  };
  const auto run = run_with(f);
  const std::uint32_t timeout = run->config.road_timeout_us;
  expect_finite_and_never_grossly_wrong(*run);
  // THEN RoadFresh = 0 and the loads are flagged within the timeout; the road already stored is
  // dropped (the distance it was stored at is no longer trusted) and the loads come back only
  // once the truck has driven preview + last axle distance again, then join the fault-free run
  EXPECT_LE(first_step(*run, kFaultStart_s, [](const Step& s) { return s.report.road_fresh == 0; }),
            kFaultStart_s + flag_latency_s(timeout));
  EXPECT_LE(first_step(*run, kFaultStart_s, [](const Step& s) { return !s.report.loads_valid; }),
            kFaultStart_s + loads_latency_s(timeout));
  EXPECT_EQ(availability(*run, kFaultStart_s + loads_latency_s(timeout), end_s + road_refill_s() - 0.02), 0.0);
  const double back = first_step(*run, end_s, [](const Step& s) { return s.report.loads_valid; });
  EXPECT_GE(back, end_s + road_refill_s() - 0.02);
  EXPECT_LE(back, end_s + road_refill_s() + 0.03);
  EXPECT_LE(agrees_with_clean_from(*run, end_s, kAgree), back + kReconverge_s);
}

TEST(BusFaults, ASilentSpeedSignalFlagsTheLoadsAfterItsTimeout) {
  // GIVEN CCVS (wheel-based speed, every 100 ms) silent for 700 ms
  const double end_s = kFaultStart_s + 0.7;
  Faults f;
  f.filter = [end_s](double t, CanFrame& fr) {
    FaultDecision d;
    if (in_window(t, kFaultStart_s, end_s) && is_msg(fr, wp::kMsgCcvs)) d.copies = 0;
    return d;
  };
  const auto run = run_with(f);
  const std::uint32_t timeout = run->config.speed_timeout_us;
  expect_finite_and_never_grossly_wrong(*run);
  // THEN SpeedFresh = 0 within its (longer) timeout counted from the last frame received, the
  // loads are flagged, and they come back once the road is known again after the speed returns
  const double last_ccvs = std::floor(kFaultStart_s * 10.0 - 1e-9) / 10.0;  // the frame before the fault
  const double flagged = first_step(*run, kFaultStart_s, [](const Step& s) { return s.report.speed_fresh == 0; });
  EXPECT_LE(flagged, last_ccvs + flag_latency_s(timeout));
  EXPECT_LE(first_step(*run, kFaultStart_s, [](const Step& s) { return !s.report.loads_valid; }),
            last_ccvs + loads_latency_s(timeout));
  const double back = first_step(*run, end_s, [](const Step& s) { return s.report.loads_valid; });
  EXPECT_LE(back, end_s + road_refill_s() + 0.03);
  EXPECT_LE(agrees_with_clean_from(*run, end_s, kAgree), back + kReconverge_s);
}

TEST(BusFaults, ASilentLateralAccelerationIsReportedButTheLoadsStayValid) {
  // GIVEN VDC2 (lateral acceleration) silent for the whole second of the fault, in the middle of a
  // lane change (the scenario's double lane change brought forward to 1 s)
  Faults f;
  f.filter = [](double t, CanFrame& fr) {
    FaultDecision d;
    if (in_window(t) && is_msg(fr, wp::kMsgVdc2)) d.copies = 0;
    return d;
  };
  const auto run = run_with(f, true);
  expect_finite_and_never_grossly_wrong(*run);
  // THEN LateralAccelFresh = 0 within its timeout, the loads stay valid (a_y only drives the
  // model's prediction; the loads come from the measured positions) and accurate
  EXPECT_LE(first_step(*run, kFaultStart_s, [](const Step& s) { return s.report.lateral_fresh == 0; }),
            kFaultStart_s + flag_latency_s(run->config.lateral_timeout_us));
  EXPECT_EQ(availability(*run, 1.0, 4.5), 1.0);
  EXPECT_LE(rms_error(*run, kFaultStart_s, kFaultEnd_s), tolerable_rms(rms_error(*run->reference, kFaultStart_s, kFaultEnd_s)));
  EXPECT_LE(first_step(*run, kFaultEnd_s, [](const Step& s) { return s.report.lateral_fresh == 1; }),
            kFaultEnd_s + status_period_s() + 0.012);
}

// ------------------------------------------------------------------ wrong values

/// The longest run of consecutive WL_SUSPENSION_A frames with the same payload that the ECU
/// received between `from` and `to`, in a run with filter `f` (which must not drop frames).
struct PayloadRuns {
  CanFrame last;
  long run = 0, longest = 0;
  void see(const CanFrame& fr) {
    run = (run > 0 && std::equal(fr.data, fr.data + 8, last.data)) ? run + 1 : 1;
    longest = std::max(longest, run);
    last = fr;
  }
};

TEST(BusFaults, AStuckSuspensionSensorIsFlaggedWithinTheStuckTimeoutAndTheEstimateRecoversWhenItMovesAgain) {
  // GIVEN the tractor's suspension sensor node stuck from 2 to 3 s: it keeps sending its last
  // frame, bit for bit, while the truck drives on (valid data: nothing on the bus is wrong)
  CanFrame stuck;
  bool have = false;
  Faults f;
  f.filter = [&](double t, CanFrame& fr) {
    if (is_msg(fr, wp::kMsgSuspensionA)) {
      if (!in_window(t)) {
        stuck = fr;
        have = true;
      } else if (have) {
        for (int b = 0; b < 8; ++b) fr.data[b] = stuck.data[b];
      }
    }
    return FaultDecision{};
  };
  const auto run = run_with(f);
  EXPECT_TRUE(all_finite(*run));
  const double timeout_s = run->config.stuck_timeout_us * 1e-6;
  // THEN the frames are accepted (nothing on the bus is malformed), but once the four frozen
  // coordinates have not changed for the stuck timeout, the loads are flagged and the status
  // frame says DeflectionPlausible = 0, at once; one detection is counted
  EXPECT_EQ(run->steps.back().counters.rejected_total(), 0u);
  EXPECT_EQ(run->steps.back().counters.stuck_detections, 1u);
  const double flagged = first_step(*run, kFaultStart_s, [](const Step& s) { return !s.report.loads_valid; });
  EXPECT_LE(flagged, kFaultStart_s + timeout_s + loads_latency_s(0));
  const double reported = first_step(*run, kFaultStart_s, [](const Step& s) { return s.report.deflection_plausible == 0; });
  EXPECT_LE(reported, kFaultStart_s + timeout_s + flag_latency_s(0));
  EXPECT_EQ(step_at(*run, reported).report.deflection_fresh, 1);  // fresh, but implausible
  // AND until then the estimate, wrong for a frozen tractor, stays within the fault-free run's
  // worst error + 10 % of the static load, and no valid load comes out for the rest of the fault
  expect_finite_and_never_grossly_wrong(*run);
  for (const Step& s : run->steps) {
    if (s.t_s > flagged + 0.011 && s.t_s < kFaultEnd_s - 1e-9) {
      ASSERT_FALSE(s.report.loads_valid) << "at t = " << s.t_s;
    }
  }
  // AND when the sensor moves again the flag clears, the observer restarts from the measurement
  // and the estimate joins the fault-free run's
  const double back = first_step(*run, kFaultEnd_s, [](const Step& s) { return s.report.loads_valid; });
  EXPECT_LE(back, kFaultEnd_s + loads_latency_s(0));
  const double agree = agrees_with_clean_from(*run, kFaultEnd_s, kAgree);
  EXPECT_LE(agree, kFaultEnd_s + kReconverge_s);
  std::cout << "[ stuck sensor ] loads flagged after " << std::lround(1e3 * (flagged - kFaultStart_s))
            << " ms, DeflectionPlausible = 0 after " << std::lround(1e3 * (reported - kFaultStart_s))
            << " ms; after it moves again, loads valid after " << std::lround(1e3 * (back - kFaultEnd_s))
            << " ms, with the fault-free run after " << std::lround(1e3 * (agree - kFaultEnd_s)) << " ms\n";
}

/// The fault-free run of scenario `s` and the longest time (s) any measured coordinate held one
/// raw value on the bus while the truck moved.
struct HoldRun {
  std::unique_ptr<FaultRun> run;
  double longest_hold_s = 0.0;
};
HoldRun longest_hold(const ws::Scenario& s) {
  auto held = std::make_shared<std::array<std::pair<std::uint32_t, double>, 8>>();
  auto longest = std::make_shared<double>(0.0);
  for (auto& h : *held) h = {0xFFFFFFFFu, 0.0};
  Faults watch;
  watch.filter = [held, longest](double t, CanFrame& fr) {
    const bool a = is_msg(fr, wp::kMsgSuspensionA);
    if (!a && !is_msg(fr, wp::kMsgSuspensionB)) return FaultDecision{};
    for (int k = 0; k < 4; ++k) {
      auto& [raw, since] = (*held)[static_cast<std::size_t>((a ? 0 : 4) + k)];
      const std::uint32_t now_raw = wp::extract_raw(fr.data, static_cast<std::uint8_t>(16 * k), 16);
      if (now_raw != raw) {
        raw = now_raw;
        since = t;
      }
      *longest = std::max(*longest, t - since);
    }
    return FaultDecision{};
  };
  HoldRun r;
  r.run = simulate_scenario(s, watch);
  r.longest_hold_s = *longest;
  return r;
}

TEST(BusFaults, TheStuckSensorCheckDoesNotFireOnASmoothRoadAtLowSpeed) {
  // GIVEN the smoothest road of ISO 8608 (class A) at 20 km/h, just above the check's minimum
  // speed, with the sensors' datasheet noise, and the default scenario for comparison
  ws::Scenario smooth = test_scenario();
  smooth.road.road_class = wheelload::road::Iso8608Class::A;
  smooth.speed = {{0.0, 20.0 / 3.6}};
  for (const ws::Scenario& s : {test_scenario(), smooth}) {
    const HoldRun h = longest_hold(s);
    // THEN no coordinate holds its value for anywhere near the stuck timeout, nothing is
    // detected and the loads stay valid once the road under the axles is known (1.7 s at
    // 20 km/h) and the integrity window that follows the start has filled
    EXPECT_LT(h.longest_hold_s, 0.1 * h.run->config.stuck_timeout_us * 1e-6);
    EXPECT_EQ(h.run->steps.back().counters.stuck_detections, 0u);
    EXPECT_EQ(availability(*h.run, 2.5, 4.5), 1.0);
    std::cout << "[ stuck check, class " << (s.road.road_class == wheelload::road::Iso8608Class::A ? "A" : "C") << " at "
              << std::lround(s.speed.front().speed_mps * 3.6) << " km/h ] longest hold of one raw value while moving "
              << 1e3 * h.longest_hold_s << " ms\n";
  }
  // AND what it needs is the noise: the same road with ideal sensors (quantised to 0.05 mm, no
  // noise) holds values for longer; with such a source (a bench, a simulation with the noise
  // off, for which the harness switches the check off) it must be off
  ws::Scenario ideal = smooth;
  ideal.sensors.noise_on = false;
  const HoldRun h = longest_hold(ideal);
  EXPECT_EQ(h.run->config.stuck_timeout_us, 0u);
  EXPECT_GT(h.longest_hold_s, 0.05);
  std::cout << "[ stuck check, class A at 20 km/h, noiseless sensors ] longest hold " << 1e3 * h.longest_hold_s
            << " ms; detections " << h.run->steps.back().counters.stuck_detections << "\n";
}

TEST(BusFaults, NotAvailableErrorAndReservedValuesAreRejectedCountedAndFlagged) {
  // GIVEN WL_SUSPENSION_B carrying, in turn, one signal "not available" (0xFFxx), the error code
  // (0xFExx) and a reserved raw value (0xFBxx: out of range) for 150 ms
  const double end_s = kFaultStart_s + 0.15;
  long altered = 0;
  Faults f;
  f.filter = [&](double t, CanFrame& fr) {
    if (in_window(t, kFaultStart_s, end_s) && is_msg(fr, wp::kMsgSuspensionB)) {
      static constexpr std::uint32_t kRaw[] = {0xFF00, 0xFE01, 0xFB00};
      wp::insert_raw(fr.data, static_cast<std::uint8_t>(16 * (altered % 4)), 16, kRaw[altered % 3]);
      ++altered;
    }
    return FaultDecision{};
  };
  const auto run = run_with(f);
  expect_finite_and_never_grossly_wrong(*run);
  // THEN each such frame is rejected whole (counted as a rejected value), the status frame's
  // RejectedFrames counts them, and since no usable WL_SUSPENSION_B arrives the deflections go
  // stale: flagged within the timeout, the loads "not available" (never computed from half a
  // sample), and back when the frames are good again
  const Step& last = run->steps.back();
  EXPECT_EQ(last.counters.rejected_value, static_cast<std::uint32_t>(altered));
  EXPECT_EQ(last.report.rejected_frames, altered);
  EXPECT_LE(first_step(*run, kFaultStart_s, [](const Step& s) { return s.report.deflection_fresh == 0; }),
            kFaultStart_s + flag_latency_s(run->config.deflection_timeout_us));
  EXPECT_LE(first_step(*run, kFaultStart_s, [](const Step& s) { return !s.report.loads_valid; }),
            kFaultStart_s + loads_latency_s(run->config.deflection_timeout_us));
  EXPECT_LE(first_step(*run, kFaultStart_s, [&](const Step& s) { return s.report.rejected_frames > 0; }),
            kFaultStart_s + status_period_s() + 0.002);
  EXPECT_LE(agrees_with_clean_from(*run, end_s, kAgree), end_s + kReconverge_s);
}

TEST(BusFaults, AnImplausibleSingleSampleIsNotDetectedAndItsEffectDiesOutQuickly) {
  // GIVEN one WL_SUSPENSION_A frame claiming +0.3 m on every tractor wheel (a valid value)
  Faults f;
  f.filter = [](double t, CanFrame& fr) {
    if (std::fabs(t - kFaultStart_s) < 1e-6 && is_msg(fr, wp::kMsgSuspensionA)) {
      for (int k = 0; k < 4; ++k) wp::insert_raw(fr.data, static_cast<std::uint8_t>(16 * k), 16, wp::encode_signal(wp::kSuspensionASignals[k], 0.3));
    }
    return FaultDecision{};
  };
  const auto run = run_with(f);
  // THEN it is accepted (valid data; the firmware has no plausibility or rate check), the
  // estimates stay finite, and the estimate is back with the fault-free run's within the
  // stated re-convergence time; nothing is flagged
  EXPECT_TRUE(all_finite(*run));
  EXPECT_EQ(run->steps.back().counters.rejected_total(), 0u);
  EXPECT_EQ(availability(*run, 1.0, 4.5), 1.0);
  const double agree = agrees_with_clean_from(*run, kFaultStart_s + 0.001, kAgree);
  EXPECT_LE(agree, kFaultStart_s + kReconverge_s);
  // (the saturated injection of the sliding-mode observer bounds what one outlier can do: the
  // loads of every step, not only those sent, move by a fraction of a percent)
  double worst = 0.0;
  for (std::size_t k = 0; k < run->steps.size(); ++k) {
    for (std::size_t i = 0; i < 6; ++i) {
      worst = std::max(worst, std::fabs(run->steps[k].load_N[i] - run->reference->steps[k].load_N[i]) / static_loads()[i]);
    }
  }
  EXPECT_LE(worst, 5.0 * kAgree);
  std::cout << "[ one 0.3 m spike ] largest load change in any step " << 100.0 * worst
            << " % of static; with the fault-free run again " << std::lround(1e3 * (agree - kFaultStart_s)) << " ms after\n";
}

// ------------------------------------------------------------------ duplicates, order, traffic

TEST(BusFaults, DuplicatedFramesChangeNothing) {
  // GIVEN every sensor frame delivered twice between 2 and 3 s
  Faults f;
  f.filter = [](double t, CanFrame&) {
    FaultDecision d;
    if (in_window(t)) d.copies = 2;
    return d;
  };
  const auto run = run_with(f);
  // THEN the estimates are bit for bit those of the fault-free run (a copy carries the same
  // values; the newest value of each input is used)
  EXPECT_TRUE(identical_loads_to_clean(*run));
  // AND every copy was received and looked at
  EXPECT_EQ(run->steps.back().counters.rejected_total(), 0u);
  EXPECT_GT(run->hub.filter_duplicated, 3000u);
  EXPECT_EQ(run->steps.back().counters.frames_received - run->reference->steps.back().counters.frames_received,
            run->hub.filter_duplicated);
}

TEST(BusFaults, ReorderedFramesCostBoundedAccuracyAndAreNotFlagged) {
  // GIVEN 10 % of the sensor frames held back by 0.5 to 2.5 ms between 2 and 3 s, so that they
  // arrive after newer frames of the same message
  Rng rng(20);
  Faults f;
  f.filter = [&rng](double t, CanFrame&) {
    FaultDecision d;
    if (in_window(t) && rng.uniform() < 0.10) d.delay_us = 500 + rng.next_u64() % 2001;
    return d;
  };
  const auto run = run_with(f);
  // THEN (the suspension frames carry no sequence number, so the firmware cannot see their
  // order) the step that gets an old frame last uses a sample 1-2 ms old: the loads stay valid,
  // the error within a margin of the fault-free run's, and the estimate joins it after the fault.
  // A road preview frame overtaken by a newer one is told by its sample counter and ignored
  // (counted): written at the present distance, its old elevation would ride under every axle
  // for the 0.43 s the road takes from the preview point to the last axle
  expect_finite_and_never_grossly_wrong(*run);
  EXPECT_EQ(availability(*run, 1.0, 4.5), 1.0);
  EXPECT_EQ(run->steps.back().counters.rejected_total(), 0u);
  EXPECT_GT(run->steps.back().counters.stale_frames, 0u);
  EXPECT_EQ(run->reference->steps.back().counters.stale_frames, 0u);
  EXPECT_LE(rms_error(*run, kFaultStart_s, kFaultEnd_s), tolerable_rms(rms_error(*run->reference, kFaultStart_s, kFaultEnd_s)));
  const double agree = agrees_with_clean_from(*run, kFaultEnd_s, kAgree);
  EXPECT_LE(agree, kFaultEnd_s + kReconverge_s);
  std::cout << "[ reordered ] " << run->steps.back().counters.stale_frames << " stale road frames ignored; error RMS "
            << 100.0 * rms_error(*run, kFaultStart_s, kFaultEnd_s) << " % (fault-free "
            << 100.0 * rms_error(*run->reference, kFaultStart_s, kFaultEnd_s) << " %); with the fault-free run "
            << std::lround(1e3 * (agree - kFaultEnd_s)) << " ms after the fault\n";
}

TEST(BusFaults, AFloodOfOtherTrafficAtFullBusLoadChangesNothing) {
  // GIVEN 4 frames of other ECUs' traffic per millisecond for 1 s on top of the sensor frames:
  // a 500 kbit/s bus at full load (about 4,000 extended frames per second)
  Faults f;
  f.flood_per_ms = 4;
  f.flood_from_s = kFaultStart_s;
  f.flood_to_s = kFaultEnd_s;
  const auto run = run_with(f);
  // THEN each frame is looked at and ignored within the tick's frame budget, nothing backs up,
  // and the estimates are those of the fault-free run, bit for bit
  const Step& last = run->steps.back();
  EXPECT_EQ(last.counters.frames_ignored - run->reference->steps.back().counters.frames_ignored, 4000u);
  EXPECT_EQ(last.counters.receive_budget_hits, 0u);
  EXPECT_EQ(last.rx_overflow, 0u);
  EXPECT_TRUE(identical_loads_to_clean(*run));
}

TEST(BusFaults, AFloodBeyondTheFrameBudgetDelaysTheInputsFlagsThemAndRecovers) {
  // GIVEN 100 frames per millisecond for 150 ms (beyond any classic CAN bus: the ECU's receive
  // queue of 256 frames overflows) from 2 s
  const double end_s = kFaultStart_s + 0.15;
  Faults f;
  f.flood_per_ms = 100;
  f.flood_from_s = kFaultStart_s;
  f.flood_to_s = end_s;
  const auto run = run_with(f);
  expect_finite_and_never_grossly_wrong(*run);
  // THEN each tick takes at most its budget (counted), the queue overflows (the controller
  // drops frames, sensor frames among them), the stale inputs are flagged as for a loss, and the
  // estimate recovers after the flood
  EXPECT_GT(run->steps.back().counters.receive_budget_hits, 40u);
  EXPECT_GT(run->steps.back().rx_overflow, 0u);
  for (std::size_t i = 1; i < run->steps.size(); ++i) {
    const std::uint32_t taken = run->steps[i].counters.frames_received - run->steps[i - 1].counters.frames_received;
    ASSERT_LE(taken, run->config.max_frames_per_receive);
  }
  EXPECT_LE(first_step(*run, kFaultStart_s, [](const Step& s) { return s.report.deflection_fresh == 0; }),
            kFaultStart_s + flag_latency_s(run->config.deflection_timeout_us));
  const double back = first_step(*run, end_s, [](const Step& s) { return s.report.loads_valid; });
  EXPECT_LE(agrees_with_clean_from(*run, end_s, kAgree), back + kReconverge_s);
  EXPECT_LE(back, end_s + 0.1 + road_refill_s());
}

// ------------------------------------------------------------------ the ECU's own loop and bus

TEST(BusFaults, ClockJitterChangesNothingButTheMissedPeriodCount) {
  // GIVEN the ECU's loop running up to 0.3 of a period early or late, at random (ticks from 0.4
  // to 1.6 periods apart)
  Rng rng(30);
  Faults f;
  f.tick_offset_us = [&rng](long long) { return static_cast<long>(rng.next_u64() % 601) - 300; };
  const auto run = run_with(f);
  // THEN no period counts as missed (the count is against a schedule that follows the loop's
  // mean phase, not from tick to tick), no input times out, and the estimates are those of the
  // fault-free run (the observer integrates over the nominal period; the inputs' ages are real)
  EXPECT_EQ(run->steps.back().counters.missed_periods, 0u);
  EXPECT_TRUE(identical_loads_to_clean(*run));
  // AND with up to 0.45 ms either way some jittered ticks do count as missed (jitter nearly a
  // period wide cannot be told from a lost period without a sample counter), but the periods
  // summed stay within half a period of the time elapsed, so the road under the axles does not
  // drift: the loads stay valid and within the tolerable margin of the fault-free run's (a step
  // that counted a false miss and the one after it read the road one period apart)
  Rng wide(31);
  Faults g;
  g.tick_offset_us = [&wide](long long) { return static_cast<long>(wide.next_u64() % 901) - 450; };
  const auto jittery = run_with(g);
  EXPECT_EQ(availability(*jittery, 1.0, 4.5), 1.0);
  expect_finite_and_never_grossly_wrong(*jittery);
  const double rms = rms_error(*jittery, 1.0, 4.5);
  const double clean_rms = rms_error(*jittery->reference, 1.0, 4.5);
  EXPECT_LE(rms, tolerable_rms(clean_rms));
  std::cout << "[ jitter +-0.45 ms ] " << jittery->steps.back().counters.missed_periods
            << " ticks counted as missed periods in " << jittery->steps.size() << "; load error RMS "
            << 100.0 * rms << " % (fault-free " << 100.0 * clean_rms << " %)\n";
}

/// Between 2 and 3 s the ECU's loop misses one period in fifty at random, and once five periods
/// in a row (a 6 ms stall), with 0.2 ms of jitter on every tick.
Faults missed_periods() {
  auto rng = std::make_shared<Rng>(40);
  auto jitter = std::make_shared<Rng>(41);
  Faults f;
  f.skip_tick = [rng](long long k) {
    const double t = static_cast<double>(k) * 1e-3;
    if (!in_window(t)) return false;
    if (k >= 2500 && k < 2505) return true;
    return rng->uniform() < 0.02;
  };
  f.tick_offset_us = [jitter](long long) { return static_cast<long>(jitter->next_u64() % 401) - 200; };
  return f;
}

TEST(BusFaults, MissedPeriodsAreCountedReportedAndTheLoadsStayValid) {
  const auto run = run_with(missed_periods());
  EXPECT_TRUE(all_finite(*run));
  // THEN every missed period is counted and the status frame reports the count; no input times
  // out (the 6 ms stall is well inside the timeouts), so the loads stay valid
  long skipped = 0;
  for (const Step& s : run->steps) skipped += s.ticked ? 0 : 1;
  const Step& last = run->steps.back();
  EXPECT_EQ(last.counters.missed_periods, static_cast<std::uint32_t>(skipped));
  EXPECT_EQ(last.report.missed_periods, skipped);
  EXPECT_EQ(availability(*run, 1.0, 4.5), 1.0);
}

// AND the road under the axles does not shift: a late step advances the travelled distance by
// the periods really elapsed, so the error in the fault stays within the tolerable margin of the
// fault-free run's and the estimate joins the fault-free run's as soon as the fault is over.
// (Before that fix, each missed period was 22 mm of travel at 80 km/h that the road delay line
// did not add; the error grew to three times the fault-free run's with the loads flagged valid.)
TEST(BusFaults, MissedPeriodsDoNotShiftTheRoadUnderTheAxles) {
  const auto run = run_with(missed_periods());
  expect_finite_and_never_grossly_wrong(*run);
  const double rms = rms_error(*run, kFaultStart_s, kFaultEnd_s);
  const double clean_rms = rms_error(*run->reference, kFaultStart_s, kFaultEnd_s);
  EXPECT_LE(rms, tolerable_rms(clean_rms));
  const double agree = agrees_with_clean_from(*run, kFaultEnd_s, kAgree);
  EXPECT_LE(agree, kFaultEnd_s + kReconverge_s);
  std::cout << "[ missed periods ] load error RMS in the fault " << 100.0 * rms << " % (fault-free "
            << 100.0 * clean_rms << " %); with the fault-free run again " << agree - kFaultEnd_s
            << " s after the fault\n";
}

TEST(BusFaults, AFullTransmitQueueDropsOutputFramesWithoutBlockingOrChangingTheEstimate) {
  // GIVEN the ECU's CAN controller refusing every send for 200 ms (TX mailboxes full, bus off)
  Faults f;
  f.ecu_send = [](double t) { return in_window(t, kFaultStart_s, kFaultStart_s + 0.2) ? CanStatus::kFull : CanStatus::kOk; };
  const auto run = run_with(f);
  // THEN the frames are dropped and counted (never waited for), the estimate itself is untouched
  // (the load frames after the fault are those of the fault-free run), and a consumer sees the
  // silence as its own timeout
  const std::uint32_t failures = run->steps.back().counters.send_failures;
  // The default profile sends a load set (WL_LOADS_A/B, WL_LTR) and, for the harness, the four
  // diagnostics every 20 ms: 70 frames in the 200 ms, the bands and status frames besides.
  EXPECT_GT(failures, 65u);
  EXPECT_EQ(failures + run->steps.back().counters.frames_sent, run->reference->steps.back().counters.frames_sent);
  for (const wh::Row& r : run->result.rows) {
    if (r.t_s >= kFaultStart_s + 0.25) {
      ASSERT_EQ(diff_to_clean(*run, r), 0.0) << "at t = " << r.t_s;
    }
  }
}

// ------------------------------------------------------------------ the source allow-list

TEST(AllowList, ASecondConfiguredSensorAddressIsAcceptedAndAnUnlistedOneIgnoredAndCounted) {
  // GIVEN the suspension frames accepted from the sensor node (0x2F) and from a second node
  // configured on the allow-list (0x50, e.g. a replacement sensor box); from 2 to 3 s the
  // WL_SUSPENSION_A frames come from 0x50 only, and a third node (0x77, on no list) sends
  // WL_SUSPENSION_A and _B claiming 50 mm on every wheel, every period
  constexpr std::uint8_t kSecond = 0x50, kStranger = 0x77;
  Faults f;
  f.configure = [](wa::EcuConfig& c) {
    c.allowed_sources[wp::kMsgSuspensionA][c.allowed_count[wp::kMsgSuspensionA]++] = kSecond;
    c.allowed_sources[wp::kMsgSuspensionB][c.allowed_count[wp::kMsgSuspensionB]++] = kSecond;
  };
  f.filter = [](double t, CanFrame& fr) {
    if (in_window(t) && is_msg(fr, wp::kMsgSuspensionA) && wp::source_of(fr.id) == wp::kSaSuspensionSensors) {
      fr.id = wp::make_j1939_id(wp::priority_of(fr.id), wp::kMessages[wp::kMsgSuspensionA].pgn, kSecond);
    }
    return FaultDecision{};
  };
  long stranger_frames = 0;
  f.extra_sensor_frames = [&stranger_frames](long long k, MemoryCanBus::Node& tx) {
    const double t = static_cast<double>(k) * 1e-3;
    if (!in_window(t)) return;
    // a suspension sensor node at the stranger's address: only WL_SUSPENSION_A and _B
    wh::SensorSample claim;
    claim.step = k;
    claim.y.setConstant(0.05);
    wh::SensorNodeOptions o;
    o.speed = o.lateral = false;
    o.road = wh::RoadFrames::kNone;
    o.source = kStranger;
    for (const CanFrame& fr : wh::sensor_frames(claim, o)) {
      tx.send(fr);
      ++stranger_frames;
    }
  };
  const auto run = run_with(f);
  // THEN the second node's frames are used as the first node's would be (the estimate is that of
  // the fault-free run, bit for bit), the stranger's are ignored, each counted as a rejected
  // source, and the status frame's RejectedFrames says so
  EXPECT_TRUE(identical_loads_to_clean(*run));
  const Step& last = run->steps.back();
  EXPECT_EQ(last.counters.rejected_source, static_cast<std::uint32_t>(stranger_frames));
  EXPECT_EQ(last.counters.rejected_total(), last.counters.rejected_source);
  EXPECT_EQ(last.report.rejected_frames, stranger_frames);
  // AND without 0x50 on the list, the same second node is a stranger too: its frames are counted
  // and the tractor's deflections go stale (flagged), as for a silent sensor
  Faults g = f;
  g.configure = {};
  stranger_frames = 0;
  const auto unlisted = run_with(g);
  EXPECT_GT(unlisted->steps.back().counters.rejected_source, static_cast<std::uint32_t>(stranger_frames) + 900u);
  EXPECT_LE(first_step(*unlisted, kFaultStart_s, [](const Step& s) { return s.report.deflection_fresh == 0; }),
            kFaultStart_s + flag_latency_s(unlisted->config.deflection_timeout_us));
  EXPECT_EQ(availability(*unlisted, kFaultStart_s + 0.05, kFaultEnd_s), 0.0);
}
