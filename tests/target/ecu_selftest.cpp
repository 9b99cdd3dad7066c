// On-target self-test of the firmware application: EcuApp<WHEELLOAD_SELFTEST_SCALAR> replays a
// recorded slice of the `default` scenario (selftest_vectors.hpp, generated on the host) through
// the CAN controller boundary, and its load frames are compared with those of the host's
// double-precision EcuApp<double> for the same frames.
//
// Each tick k: the scripted "bus" delivers tick k's sensor frames through the controller's RX
// interrupt path (deliver_from_isr into the RX FIFO), the application ticks (receive + step,
// timed with SysTick under -icount shift=0), the bus sends what the mailboxes hold, and the
// software TX queue refills them. Afterwards: the observer step alone, timed over many
// repetitions, and stack high-water marks of the step and of the deepest tick.
//
// Prints `selftest: PASS` (exit 0) when every load frame agrees with the host within 0.1 % of
// the static wheel load, the validity of every load frame agrees, and the application counted no
// rejected frame, lost frame or failed send; else `selftest: FAIL <reason>` (exit 1).

#include "wheelload/app/ecu_app.hpp"
#include "wheelload/hal/mcu/can_loopback.hpp"
#include "wheelload/hal/mcu/cycle_counter.hpp"
#include "wheelload/hal/mcu/semihost.hpp"
#include "wheelload/hal/mcu/stack_usage.hpp"
#include "wheelload/hal/mcu/text.hpp"
#include "wheelload/observer/load_estimator.hpp"
#include "wheelload/observer/vehicle_params.hpp"
#include "wheelload/protocol/codec.hpp"

#include "selftest_vectors.hpp"
#include "wheelload/hal/mcu/tx_queue_can_bus.hpp"

#include <cstdint>

#ifndef WHEELLOAD_SELFTEST_SCALAR
#error "build with -DWHEELLOAD_SELFTEST_SCALAR=float or double (tests/target/CMakeLists.txt)"
#endif

extern "C" {
extern std::uint32_t __stack_top__[];  // mps2.ld
}

namespace {

namespace mcu = wheelload::hal::mcu;
namespace vectors = wheelload::selftest;
namespace protocol = wheelload::protocol;
namespace observer = wheelload::observer;

using Scalar = WHEELLOAD_SELFTEST_SCALAR;
using App = wheelload::app::EcuApp<Scalar>;
using Observer = typename App::Observer;
using Model = typename App::Model;

/// A load frame may differ from the host's by at most this share of the static wheel load.
constexpr float kMaxLoadErrorPct = 0.1f;
/// Repetitions of the observer step for its instruction count: one step is too short to count
/// alone against the timer read around it, so time many and divide.
constexpr std::uint32_t kStepRepetitions = 5000;
/// Frames the software TX queue holds: the largest burst (11 frames every 100 ms) plus margin.
constexpr std::size_t kTxQueueDepth = 16;

// The firmware's objects in static storage, as on the ECU: their RAM is .bss, not stack.
mcu::LoopbackCanController g_can(false);
mcu::TxQueueCanBus<kTxQueueDepth> g_bus(g_can);
App g_app(vectors::ecu_config(), observer::reference_vehicle(), g_bus);

bool g_ok = true;
mcu::TextBuffer g_first_failure;

void fail(const char* what) {
  if (g_ok) {
    g_first_failure.append(what);
  }
  g_ok = false;
  mcu::semihost::write("check failed: ");
  mcu::semihost::write(what);
  mcu::semihost::write("\n");
}

void check(bool condition, const char* what) {
  if (!condition) {
    fail(what);
  }
}

void print(mcu::TextBuffer& line) {
  line.append('\n');
  mcu::semihost::write(line.c_str());
}

std::uintptr_t stack_pointer() {
  std::uintptr_t sp = 0;
  __asm volatile("mov %0, sp" : "=r"(sp));
  return sp;
}

float abs_f(float v) { return v < 0.0f ? -v : v; }

mcu::CanFrame sensor_frame(const vectors::SensorFrame& packed) {
  const protocol::MessageDef& m = protocol::kMessages[packed.code & vectors::kMessageMask];
  mcu::CanFrame f;
  f.id = protocol::make_j1939_id(m.priority, m.pgn, m.default_source);
  f.extended = true;
  f.dlc = m.dlc;
  for (int b = 0; b < 8; ++b) {
    f.data[b] = packed.data[b];
  }
  return f;
}

// --------------------------------------------------------------- load comparison

struct LoadComparison {
  std::uint32_t pairs = 0;           ///< WL_LOADS_A/B pairs compared with the host's
  std::uint32_t valid_pairs = 0;     ///< of which both carried loads
  std::uint32_t validity_mismatches = 0;
  float worst_frame_pct = 0.0f;      ///< decoded frames, 5 N per bit on both sides
  std::uint32_t worst_frame_tick = 0;
  int worst_frame_wheel = -1;
  std::uint32_t raw_samples = 0;
  float worst_raw_pct = 0.0f;        ///< the loads behind the frames, before quantisation
  std::uint8_t loads_a[8] = {};
  bool have_a = false;
};

LoadComparison g_loads;

// One wheel's load from a frame: the WL_LOADS_A signal i (wheels 0..3) or WL_LOADS_B (4, 5).
bool decode_load(const std::uint8_t* loads_a, const std::uint8_t* loads_b, int wheel, float& out_N) {
  const bool in_a = wheel < 4;
  const protocol::MessageDef& m = protocol::kMessages[in_a ? protocol::kMsgLoadsA : protocol::kMsgLoadsB];
  const auto d = protocol::decode_signal<float>(m.signals[in_a ? wheel : wheel - 4], in_a ? loads_a : loads_b);
  out_N = d.value;
  return d.status == protocol::SignalStatus::kValid;
}

void compare_frames(const std::uint8_t* loads_b, std::uint32_t tick) {
  if (g_loads.pairs >= vectors::kHostLoadsCount) {
    fail("more load frames than the host sent");
    return;
  }
  const vectors::HostLoads& host = vectors::kHostLoads[g_loads.pairs++];
  bool all_valid = true;
  for (int i = 0; i < 6; ++i) {
    float mine = 0.0f, theirs = 0.0f;
    const bool mine_valid = decode_load(g_loads.loads_a, loads_b, i, mine);
    const bool theirs_valid = decode_load(host.loads_a, host.loads_b, i, theirs);
    if (mine_valid != theirs_valid || theirs_valid != host.valid) {
      ++g_loads.validity_mismatches;
      all_valid = false;
      continue;
    }
    all_valid = all_valid && mine_valid;
    if (mine_valid) {
      const float pct = 100.0f * abs_f(mine - theirs) / vectors::kStaticLoad_N[i];
      if (pct > g_loads.worst_frame_pct) {
        g_loads.worst_frame_pct = pct;
        g_loads.worst_frame_tick = tick;
        g_loads.worst_frame_wheel = i;
      }
    }
  }
  if (all_valid) {
    ++g_loads.valid_pairs;
  }
}

// The frames the bus sent this tick, oldest first: pair up WL_LOADS_A with WL_LOADS_B.
void absorb_sent(std::size_t sent, std::uint32_t tick) {
  for (std::size_t i = sent; i-- > 0;) {
    const mcu::CanFrame& f = g_can.sent(i);
    const protocol::MessageId id = protocol::find_message(protocol::pgn_of(f.id));
    if (id == protocol::kMsgLoadsA) {
      for (int b = 0; b < 8; ++b) {
        g_loads.loads_a[b] = f.data[b];
      }
      g_loads.have_a = true;
    } else if (id == protocol::kMsgLoadsB) {
      if (!g_loads.have_a) {
        fail("WL_LOADS_B without WL_LOADS_A");
      }
      compare_frames(f.data, tick);
      g_loads.have_a = false;
    }
  }
}

// The application's own loads at a host output period, before they are quantised to 5 N.
void compare_raw(const vectors::HostLoads& host) {
  if (host.valid != g_app.loads_valid()) {
    ++g_loads.validity_mismatches;
    return;
  }
  if (!host.valid) {
    return;
  }
  ++g_loads.raw_samples;
  for (int i = 0; i < 6; ++i) {
    const float mine = static_cast<float>(g_app.loads().load_N[i]);
    const float pct = 100.0f * abs_f(mine - host.load_N[i]) / vectors::kStaticLoad_N[i];
    if (pct > g_loads.worst_raw_pct) {
      g_loads.worst_raw_pct = pct;
    }
  }
}

// --------------------------------------------------------------- timing

struct PhaseStats {
  std::uint64_t sum = 0;
  std::uint32_t count = 0;
  std::uint32_t max = 0;
  void add(std::uint32_t v) {
    sum += v;
    ++count;
    if (v > max) {
      max = v;
    }
  }
  std::uint32_t mean() const { return count > 0 ? static_cast<std::uint32_t>((sum + count / 2) / count) : 0; }
};

// Over the ticks in which the observer ran (the others only fill the road delay line); the step
// apart for ticks that send no frame and ticks that send some (every 10 ms).
PhaseStats g_receive, g_step, g_tick, g_step_quiet, g_step_sending;
std::size_t g_deepest_tick_stack = 0;

// The observer step alone, on the state the replay ended in: SlidingModeObserver::step and
// estimate_loads, as EcuApp::step calls them (without the road delay line and the frames).
struct ObserverBench {
  Observer observer;
  typename Model::Vector y;
  typename Model::Inputs in;
  Scalar dt_s;
  observer::StepStatus status = observer::StepStatus::kOk;
  observer::LoadEstimate<Scalar> loads;
  void operator()() {
    loads = observer::estimate_loads(observer.model(), observer.x1(), observer.x2(), in);
    status = observer.step(y, in, dt_s);
  }
};

// Placeholder gains: prepare_bench() copies the application's observer, gains included.
typename Observer::Gains placeholder_gains() {
  typename Observer::Gains g;
  g.h1.setZero();
  g.h2.setZero();
  g.boundary_layer.setZero();
  return g;
}

ObserverBench g_bench{Observer(Model(observer::reference_vehicle()), placeholder_gains()), Model::Vector::Zero(),
                      typename Model::Inputs{}, Scalar(1e-3), {}, {}};

// The last measured y, lateral acceleration and road (under each wheel, from the preview frames
// as they pass each axle) are not visible outside EcuApp; the bench uses the last recorded
// measurement and lateral acceleration, and the road the estimated state stands on.
void prepare_bench() {
  g_bench.observer = g_app.observer_state();
  g_bench.dt_s = static_cast<Scalar>(vectors::kTickUs) * Scalar(1e-6);
  for (std::uint32_t i = vectors::kSensorFrameCount; i-- > 0;) {
    const vectors::SensorFrame& f = vectors::kSensorFrames[i];
    const auto id = static_cast<protocol::MessageId>(f.code & vectors::kMessageMask);
    const protocol::MessageDef& m = protocol::kMessages[id];
    if (id == protocol::kMsgSuspensionA || id == protocol::kMsgSuspensionB) {
      const int first = id == protocol::kMsgSuspensionA ? 0 : 4;
      for (int k = 0; k < 4; ++k) {
        if (g_bench.y[first + k] == Scalar(0)) {
          g_bench.y[first + k] = protocol::decode_signal<Scalar>(m.signals[k], f.data).value;
        }
      }
    } else if (id == protocol::kMsgVdc2 && g_bench.in.lateral_accel_mps2 == Scalar(0)) {
      g_bench.in.lateral_accel_mps2 = protocol::decode_signal<Scalar>(m.signals[2], f.data).value;
    }
  }
  const Model& model = g_bench.observer.model();
  for (int i = 0; i < observer::kWheelCount; ++i) {
    g_bench.in.road_m[i] = model.wheel_displacement_m(g_bench.observer.x1(), i);
  }
}

void replay(std::uint32_t per_tick) {
  std::uint32_t next_frame = 0;
  std::uint32_t frame_tick = 0;
  std::uint32_t next_host = 0;
  const std::uintptr_t main_sp = stack_pointer();
  for (std::uint32_t k = 0; k < vectors::kTickCount; ++k) {
    const std::uint64_t now_us = vectors::kStartUs + std::uint64_t{k} * vectors::kTickUs;
    // The RX interrupt of a real controller: this tick's frames into the RX FIFO.
    while (next_frame < vectors::kSensorFrameCount) {
      const vectors::SensorFrame& packed = vectors::kSensorFrames[next_frame];
      const std::uint32_t at = frame_tick + packed.advance;
      if (at != k) {
        break;
      }
      frame_tick = at;
      mcu::CanFrame f = sensor_frame(packed);
      f.timestamp_us = now_us;
      check(g_can.deliver_from_isr(f), "RX FIFO overrun");
      ++next_frame;
    }

    const std::uint32_t steps_before = g_app.counters().observer_steps;
    const std::uint32_t sends_before = g_app.counters().frames_sent + g_app.counters().send_failures;
    mcu::paint_stack();
    const std::uint32_t t0 = mcu::systick::now();
    g_app.receive(now_us);
    const std::uint32_t t1 = mcu::systick::now();
    g_app.step(now_us);
    const std::uint32_t t2 = mcu::systick::now();
    const std::size_t used = mcu::stack_used_bytes();
    const std::size_t below_main = used - static_cast<std::size_t>(reinterpret_cast<std::uintptr_t>(__stack_top__) - main_sp);
    if (below_main > g_deepest_tick_stack) {
      g_deepest_tick_stack = below_main;
    }
    if (g_app.counters().observer_steps != steps_before) {
      const std::uint32_t receive = mcu::systick::elapsed_ticks(t0, t1) * per_tick;
      const std::uint32_t step = mcu::systick::elapsed_ticks(t1, t2) * per_tick;
      g_receive.add(receive);
      g_step.add(step);
      g_tick.add(receive + step);
      const bool sent = g_app.counters().frames_sent + g_app.counters().send_failures != sends_before;
      (sent ? g_step_sending : g_step_quiet).add(step);
    }

    if (next_host < vectors::kHostLoadsCount && vectors::kHostLoads[next_host].tick == k) {
      compare_raw(vectors::kHostLoads[next_host]);
      ++next_host;
    }
    // The bus sends the pending mailboxes (lowest identifier first); the TX-complete interrupt
    // refills them from the queue.
    absorb_sent(g_can.complete_transmissions(now_us), k);
    g_bus.service_tx();
  }
  check(next_frame == vectors::kSensorFrameCount, "not every recorded frame was delivered");
  check(next_host == vectors::kHostLoadsCount, "not every host output period was reached");
}

}  // namespace

int main() {
  {
    mcu::TextBuffer line;
    line.append("ecu_selftest on " WHEELLOAD_QEMU_MACHINE_NAME ": EcuApp<" WHEELLOAD_SELFTEST_SCALAR_NAME ">, ")
        .append_uint(vectors::kTickCount)
        .append(" ticks of ")
        .append_uint(vectors::kTickUs)
        .append(" us, ")
        .append_uint(vectors::kSensorFrameCount)
        .append(" recorded sensor frames");
    print(line);
  }
  const std::uint32_t per_tick = mcu::calibrate_instructions_per_tick();
  check(per_tick == WHEELLOAD_EXPECTED_INSTRUCTIONS_PER_TICK,
        "instructions per tick differs from the board's expected ratio (is -icount shift=0 set?)");

  // GIVEN the recorded sensor frames WHEN the application replays them tick by tick
  replay(per_tick);

  // THEN its load frames agree with the host's double-precision ones
  {
    mcu::TextBuffer line;
    line.append("load_frames: ").append_uint(g_loads.pairs).append(" of ").append_uint(vectors::kHostLoadsCount)
        .append(" WL_LOADS_A/B pairs compared, ").append_uint(g_loads.valid_pairs).append(" with loads, ")
        .append_uint(g_loads.validity_mismatches).append(" validity mismatches");
    print(line);
  }
  {
    mcu::TextBuffer line;
    line.append("load_error_pct: ").append_fixed(g_loads.worst_frame_pct, 4)
        .append(" (worst |frame - host frame| / static load, 5 N per bit; ");
    if (g_loads.worst_frame_wheel < 0) {
      line.append("every frame identical)");
    } else {
      line.append("wheel ").append_int(g_loads.worst_frame_wheel).append(" at tick ")
          .append_uint(g_loads.worst_frame_tick).append(")");
    }
    print(line);
  }
  {
    mcu::TextBuffer line;
    line.append("load_error_raw_pct: ").append_fixed(g_loads.worst_raw_pct, 5)
        .append(" (loads before quantisation, ").append_uint(g_loads.raw_samples).append(" output periods)");
    print(line);
  }
  check(g_loads.pairs == vectors::kHostLoadsCount, "load frame pairs missing");
  check(g_loads.validity_mismatches == 0, "load validity differs from the host's");
  check(g_loads.valid_pairs > 0 && g_loads.raw_samples > 0, "no valid loads to compare");
  check(g_loads.worst_frame_pct <= kMaxLoadErrorPct, "load frames differ from the host's by more than 0.1 %");
  check(g_loads.worst_raw_pct <= kMaxLoadErrorPct, "loads differ from the host's by more than 0.1 %");

  // AND the application lost, refused and rejected nothing
  const wheelload::app::EcuCounters& c = g_app.counters();
  {
    mcu::TextBuffer line;
    line.append("counters: received ").append_uint(c.frames_received).append(", rejected ")
        .append_uint(c.rejected_total()).append(", observer steps ").append_uint(c.observer_steps)
        .append(", restarts ").append_uint(c.observer_restarts).append(", sent ").append_uint(c.frames_sent)
        .append(", send failures ").append_uint(c.send_failures).append(", tx queue high water ")
        .append_uint(g_bus.high_water()).append(" of ").append_uint(kTxQueueDepth);
    print(line);
  }
  check(c.rejected_total() == 0, "the application rejected recorded frames");
  check(c.send_failures == 0 && g_bus.overflows() == 0, "frames could not be sent");
  check(g_can.error_status().rx_overruns == 0, "RX FIFO overruns");
  check(c.missed_periods == 0, "missed periods");

  // The whole tick over the replay: receive (drain + decode), step (road delay line, loads,
  // observer step, encode and send the frames due).
  {
    mcu::TextBuffer line;
    line.append("instructions_per_tick: ").append_uint(g_tick.mean()).append(" (mean over ")
        .append_uint(g_tick.count).append(" ticks with the observer running; max ").append_uint(g_tick.max)
        .append("; +-").append_uint(per_tick).append(" per reading)");
    print(line);
  }
  {
    mcu::TextBuffer line;
    line.append("instructions_per_receive: ").append_uint(g_receive.mean()).append(" (max ")
        .append_uint(g_receive.max).append("); instructions_per_app_step: ").append_uint(g_step.mean())
        .append(" (max ").append_uint(g_step.max).append(")");
    print(line);
  }
  {
    mcu::TextBuffer line;
    line.append("instructions_per_app_step_quiet: ").append_uint(g_step_quiet.mean()).append(" (max ")
        .append_uint(g_step_quiet.max).append(", ").append_uint(g_step_quiet.count)
        .append(" ticks sending no frame); instructions_per_app_step_sending: ").append_uint(g_step_sending.mean())
        .append(" (max ").append_uint(g_step_sending.max).append(", ").append_uint(g_step_sending.count).append(" ticks)");
    print(line);
  }
  check(g_tick.count > 0, "the observer never ran");

  // The observer step alone, many repetitions on the final state.
  prepare_bench();
  const std::uint32_t step_instructions = mcu::instructions_per_call(g_bench, kStepRepetitions, per_tick);
  {
    mcu::TextBuffer line;
    line.append("instructions_per_step: ").append_uint(step_instructions)
        .append(" (SlidingModeObserver::step + estimate_loads, ").append_uint(kStepRepetitions)
        .append(" repetitions)");
    print(line);
  }
  check(g_bench.status == observer::StepStatus::kOk, "benchmark step did not return kOk");
  check(step_instructions > 100, "implausible observer step instruction count");

  // Stack: the step alone below its caller's frame, the deepest tick, and the whole run.
  const std::uintptr_t sp = stack_pointer();
  mcu::paint_stack();
  g_bench();
  const std::size_t step_stack =
      mcu::stack_used_bytes() - static_cast<std::size_t>(reinterpret_cast<std::uintptr_t>(__stack_top__) - sp);
  {
    mcu::TextBuffer line;
    line.append("stack_step_bytes: ").append_uint(step_stack)
        .append(" (observer step + estimate_loads, below the caller's frame)");
    print(line);
  }
  {
    mcu::TextBuffer line;
    line.append("stack_tick_bytes: ").append_uint(g_deepest_tick_stack)
        .append(" (deepest EcuApp receive + step, below the main loop's frame of ")
        .append_uint(static_cast<std::size_t>(reinterpret_cast<std::uintptr_t>(__stack_top__) - sp))
        .append(" bytes)");
    print(line);
  }
  check(!mcu::stack_overflowed(), "stack overflow");

  if (g_ok) {
    mcu::semihost::write("selftest: PASS\n");
    return mcu::semihost::kStatusSuccess;
  }
  mcu::TextBuffer line;
  line.append("selftest: FAIL ").append(g_first_failure.c_str());
  print(line);
  return mcu::semihost::kStatusFailure;
}
