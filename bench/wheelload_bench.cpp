// wheelload-bench: what each part costs on this machine. The inputs are recorded from a run of
// the default scenario (class C, 80 km/h, sensor noise on), so every branch (damper direction,
// switching, tyre contact) is taken as often as on the road.
//
//   Model/*          M(q), h(q, q') (the C of eq. 1), Q = Fg - C_d q' - K (one function),
//                    the structured solve, accelerations() = everything the observer needs
//   ObserverStep/*   one step of the sliding-mode observer, float and double
//   EcuTick          the firmware tick, EcuApp<float>: decode one sample's frames, observer
//                    step, encode the due frames (with the in-memory bus transfer; BusOnly
//                    is that transfer alone)
//   EstimatorStep/*  cost per step of each estimator compared in docs/results.md, through the
//                    harness interface: estimate (loads) + update
//   Plant/*          the plant simulator: RK4 at 10 kHz; x_realtime = simulated s per wall s
//   HarnessRun/*     a whole wheelload-sim run (road, plant, sensors, estimator, scoring)
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <benchmark/benchmark.h>

#include "wheelload/cli/tool.hpp"

#include "wheelload/app/ecu_app.hpp"
#include "wheelload/baselines/baselines.hpp"
#include "wheelload/baselines/ekf.hpp"
#include "wheelload/hal/memory/memory_can_bus.hpp"
#include "wheelload/harness/sensor_nodes.hpp"
#include "wheelload/harness/simulation.hpp"
#include "wheelload/observer/load_estimator.hpp"
#include "wheelload/observer/sliding_mode_observer.hpp"
#include "wheelload/plant/plant.hpp"
#include "wheelload/road/road_profile.hpp"
#include "wheelload/scenario/scenario.hpp"

namespace {

using namespace wheelload;
using harness::SensorSample;

// ---------------------------------------------------------------- recorded inputs
class Recorder final : public harness::Estimator {
 public:
  explicit Recorder(std::vector<SensorSample>& out) : out_(out) {}
  std::string name() const override { return "recorder"; }
  void start(const SensorSample&) override {}
  harness::Estimate estimate(const SensorSample&) override { return {}; }
  void update(const SensorSample& now, double) override { out_.push_back(now); }

 private:
  std::vector<SensorSample>& out_;
};

scenario::Scenario bench_scenario(double duration_s) {
  scenario::Scenario s = scenario::builtin_scenario("default");
  s.duration_s = duration_s;
  s.manoeuvre.start_s = 0.5;  // the lane change inside the recording
  s.metrics_start_s = 0.0;
  return s;
}

// 4 s of the default scenario with its lane change, at the observer rate (4000 samples).
const std::vector<SensorSample>& samples() {
  static const std::vector<SensorSample> recorded = [] {
    std::vector<SensorSample> v;
    Recorder rec(v);
    harness::run(bench_scenario(4.0), observer::reference_vehicle(), rec);
    return v;
  }();
  return recorded;
}

template <typename S>
struct Cast {
  using Model = observer::VehicleModel<S, 1>;
  static typename Model::Vector q(const SensorSample& s) { return s.y.cast<S>(); }
  static typename Model::Inputs inputs(const SensorSample& s) {
    typename Model::Inputs in;
    in.road_m = s.road_m.cast<S>();
    in.road_rate_mps = s.road_rate_mps.cast<S>();
    in.lateral_accel_mps2 = static_cast<S>(s.lateral_accel_mps2);
    return in;
  }
};

// Model states along the recording (the observer's own estimates, so velocities are realistic).
template <typename S>
struct ModelStates {
  using Model = observer::VehicleModel<S, 1>;
  std::vector<typename Model::Vector> q, qd;
  std::vector<typename Model::Inputs> in;
  ModelStates() {
    const Model model(observer::reference_vehicle());
    typename Model::Vector band;
    band.setConstant(S(9e-4));
    band[6] = S(1.5e-3);
    observer::SlidingModeObserver<Model> smo(
        model, observer::tune_gains<S, 8>(band, S(2 * 3.14159265358979 * 15), S(1), observer::SwitchFunction::kSaturation));
    smo.reset(Cast<S>::q(samples().front()), Model::Vector::Zero());
    for (const auto& s : samples()) {
      q.push_back(smo.x1());
      qd.push_back(smo.x2());
      in.push_back(Cast<S>::inputs(s));
      smo.step(Cast<S>::q(s), in.back(), S(1e-3));
    }
  }
};

template <typename S>
const ModelStates<S>& states() {
  static const ModelStates<S> st;
  return st;
}

// ---------------------------------------------------------------- the model
template <typename S>
void ModelMassMatrix(benchmark::State& state) {
  const observer::VehicleModel<S, 1> model(observer::reference_vehicle());
  const auto& st = states<S>();
  std::size_t k = 0;
  for (auto _ : state) {
    auto m = model.mass_matrix(st.q[k]);
    benchmark::DoNotOptimize(m);
    k = (k + 1) % st.q.size();
  }
}
template <typename S>
void ModelCoriolis(benchmark::State& state) {
  const observer::VehicleModel<S, 1> model(observer::reference_vehicle());
  const auto& st = states<S>();
  std::size_t k = 0;
  for (auto _ : state) {
    auto h = model.coriolis_N(st.q[k], st.qd[k]);
    benchmark::DoNotOptimize(h);
    k = (k + 1) % st.q.size();
  }
}
template <typename S>
void ModelGeneralizedForce(benchmark::State& state) {
  const observer::VehicleModel<S, 1> model(observer::reference_vehicle());
  const auto& st = states<S>();
  std::size_t k = 0;
  for (auto _ : state) {
    auto f = model.generalized_force_N(st.q[k], st.qd[k], st.in[k]);
    benchmark::DoNotOptimize(f);
    k = (k + 1) % st.q.size();
  }
}
template <typename S>
void ModelSolveMass(benchmark::State& state) {
  const observer::VehicleModel<S, 1> model(observer::reference_vehicle());
  const auto& st = states<S>();
  std::size_t k = 0;
  for (auto _ : state) {
    auto a = model.solve_mass(st.q[k], st.qd[k]);
    benchmark::DoNotOptimize(a);
    k = (k + 1) % st.q.size();
  }
}
template <typename S>
void ModelAccelerations(benchmark::State& state) {
  const observer::VehicleModel<S, 1> model(observer::reference_vehicle());
  const auto& st = states<S>();
  std::size_t k = 0;
  for (auto _ : state) {
    auto a = model.accelerations(st.q[k], st.qd[k], st.in[k]);
    benchmark::DoNotOptimize(a);
    k = (k + 1) % st.q.size();
  }
}
template <typename S>
void ModelLoads(benchmark::State& state) {
  const observer::VehicleModel<S, 1> model(observer::reference_vehicle());
  const auto& st = states<S>();
  std::size_t k = 0;
  for (auto _ : state) {
    auto l = observer::estimate_loads(model, st.q[k], st.qd[k], st.in[k]);
    benchmark::DoNotOptimize(l);
    k = (k + 1) % st.q.size();
  }
}
BENCHMARK(ModelMassMatrix<float>)->Name("Model/MassMatrix/float");
BENCHMARK(ModelMassMatrix<double>)->Name("Model/MassMatrix/double");
BENCHMARK(ModelCoriolis<float>)->Name("Model/Coriolis/float");
BENCHMARK(ModelCoriolis<double>)->Name("Model/Coriolis/double");
BENCHMARK(ModelGeneralizedForce<float>)->Name("Model/GeneralizedForce/float");
BENCHMARK(ModelGeneralizedForce<double>)->Name("Model/GeneralizedForce/double");
BENCHMARK(ModelSolveMass<float>)->Name("Model/SolveMass/float");
BENCHMARK(ModelSolveMass<double>)->Name("Model/SolveMass/double");
BENCHMARK(ModelAccelerations<float>)->Name("Model/Accelerations/float");
BENCHMARK(ModelAccelerations<double>)->Name("Model/Accelerations/double");
BENCHMARK(ModelLoads<float>)->Name("Model/Loads/float");
BENCHMARK(ModelLoads<double>)->Name("Model/Loads/double");

// ---------------------------------------------------------------- the observer
template <typename S>
void ObserverStep(benchmark::State& state, observer::SwitchFunction sw) {
  using Model = observer::VehicleModel<S, 1>;
  const Model model(observer::reference_vehicle());
  typename Model::Vector band;
  band.setConstant(S(9e-4));
  band[6] = S(1.5e-3);
  observer::SlidingModeObserver<Model> smo(model, observer::tune_gains<S, 8>(band, S(2 * 3.14159265358979 * 15), S(1), sw));
  const auto& rec = samples();
  std::vector<typename Model::Vector> y;
  std::vector<typename Model::Inputs> in;
  for (const auto& s : rec) {
    y.push_back(Cast<S>::q(s));
    in.push_back(Cast<S>::inputs(s));
  }
  smo.reset(y.front(), Model::Vector::Zero());
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(smo.step(y[k], in[k], S(1e-3)));
    if (++k == y.size()) {
      k = 0;
      smo.reset(y.front(), Model::Vector::Zero());
    }
  }
}
void ObserverStepFloatSaturation(benchmark::State& st) { ObserverStep<float>(st, observer::SwitchFunction::kSaturation); }
void ObserverStepDoubleSaturation(benchmark::State& st) { ObserverStep<double>(st, observer::SwitchFunction::kSaturation); }
void ObserverStepFloatSign(benchmark::State& st) { ObserverStep<float>(st, observer::SwitchFunction::kSign); }
void ObserverStepDoubleSign(benchmark::State& st) { ObserverStep<double>(st, observer::SwitchFunction::kSign); }
BENCHMARK(ObserverStepFloatSaturation)->Name("ObserverStep/float/saturation");
BENCHMARK(ObserverStepDoubleSaturation)->Name("ObserverStep/double/saturation");
BENCHMARK(ObserverStepFloatSign)->Name("ObserverStep/float/sign");
BENCHMARK(ObserverStepDoubleSign)->Name("ObserverStep/double/sign");

// ---------------------------------------------------------------- the firmware tick
// One sample's frames as the truck's sensor nodes send them (harness/sensor_nodes.hpp; the
// recording is a 1 kHz scenario: the default options).
std::vector<harness::SensorFrames> sample_frames() {
  std::vector<harness::SensorFrames> all;
  for (const auto& s : samples()) all.push_back(harness::sensor_frames(s));
  return all;
}

void EcuTick(benchmark::State& state, bool with_tick) {
  const auto frames = sample_frames();
  hal::memory::MemoryCanBus hub(2, 256);
  const scenario::Scenario sc = bench_scenario(4.0);
  app::EcuApp<float> ecu(harness::ecu_config_for(sc), observer::reference_vehicle(), hub.node(1));
  std::uint64_t t_us = 0;
  std::size_t k = 0;
  long out = 0, valid = 0, ticks = 0;
  // The time runs on while the recorded samples repeat (the jump at the wrap is one bad road
  // reading, immaterial to the cost).
  const auto one = [&] {
    hub.set_time_us(t_us);
    for (const auto& f : frames[k]) hub.node(0).send(f);
    if (with_tick) {
      ecu.tick(t_us);
    } else {
      hal::CanFrame g;
      while (hub.node(1).receive(g) == hal::CanStatus::kOk) benchmark::DoNotOptimize(g);
    }
    hal::CanFrame r;
    while (hub.node(0).receive(r) == hal::CanStatus::kOk) ++out;
    t_us += 1000;
    k = (k + 1) % frames.size();
  };
  for (int i = 0; i < 1000; ++i) one();  // past the road delay: the observer runs and loads are valid
  out = 0;
  for (auto _ : state) {
    one();
    ++ticks;
    if (with_tick && ecu.loads_valid()) ++valid;
  }
  state.counters["frames_out_per_tick"] = static_cast<double>(out) / static_cast<double>(ticks);
  if (with_tick) state.counters["valid_share"] = static_cast<double>(valid) / static_cast<double>(ticks);
}
BENCHMARK_CAPTURE(EcuTick, tick, true)->Name("EcuTick/float/memory-bus");
BENCHMARK_CAPTURE(EcuTick, bus, false)->Name("EcuTick/BusOnly");

// ---------------------------------------------------------------- estimators, per step
enum class Kind { kSmoSaturation, kSmoSign, kEkf, kDirect, kEcu };

std::unique_ptr<harness::Estimator> make(Kind kind, const scenario::Scenario& base) {
  scenario::Scenario s = base;
  const auto p = observer::reference_vehicle();
  switch (kind) {
    case Kind::kSmoSaturation:
      return harness::make_observer_estimator(s, p);
    case Kind::kSmoSign:
      s.observer.switching = "sign";
      return harness::make_observer_estimator(s, p);
    case Kind::kEkf:
      return baselines::make_ekf_estimator(s, p);
    case Kind::kDirect:
      return baselines::make_direct_estimator(s, p);
    case Kind::kEcu:
      return harness::make_inprocess_ecu_estimator(s, p);
  }
  return nullptr;
}

void EstimatorStep(benchmark::State& state, Kind kind) {
  const auto& rec = samples();
  const scenario::Scenario sc = bench_scenario(4.0);
  auto est = make(kind, sc);
  est->start(rec.front());
  std::size_t k = 0;
  for (auto _ : state) {
    auto e = est->estimate(rec[k]);
    benchmark::DoNotOptimize(e);
    est->update(rec[k], 1e-3);
    if (++k == rec.size()) k = 0;  // the ECU's time runs on with each sample's own step index
  }
  state.SetLabel(est->name());
}
BENCHMARK_CAPTURE(EstimatorStep, smo_saturation, Kind::kSmoSaturation)->Name("EstimatorStep/smo-saturation");
BENCHMARK_CAPTURE(EstimatorStep, smo_sign, Kind::kSmoSign)->Name("EstimatorStep/smo-sign");
BENCHMARK_CAPTURE(EstimatorStep, ekf, Kind::kEkf)->Name("EstimatorStep/ekf");
BENCHMARK_CAPTURE(EstimatorStep, direct, Kind::kDirect)->Name("EstimatorStep/direct");

// The EKF's step split: the Jacobian by finite differences is most of it.
void EkfJacobian(benchmark::State& state) {
  using Ekf = baselines::ExtendedKalmanFilter;
  const auto& st = states<double>();
  const Ekf ekf(Ekf::Model(observer::reference_vehicle()), Ekf::Vec8::Ones(), Ekf::Vec8::Ones());
  Ekf::Mat8 aq, av;
  std::size_t k = 0;
  for (auto _ : state) {
    ekf.acceleration_jacobians(st.q[k], st.qd[k], st.in[k], aq, av);
    benchmark::DoNotOptimize(aq);
    benchmark::DoNotOptimize(av);
    k = (k + 1) % st.q.size();
  }
}
BENCHMARK(EkfJacobian)->Name("EstimatorStep/ekf/jacobian-only");

// ---------------------------------------------------------------- the plant simulator
void PlantRealtime(benchmark::State& state, plant::PlantKind kind) {
  const auto p = observer::reference_vehicle();
  auto pl = plant::make_plant(kind, p);
  road::Iso8608Settings set;
  set.road_class = road::Iso8608Class::C;
  set.start_m = -30.0;
  set.length_m = 400.0;
  const road::RoadProfile profile = road::make_iso8608_profile(set);
  const double v = 80.0 / 3.6, dt = 1e-4;
  const auto inputs = [&](double t) {
    plant::Plant::Inputs in;
    for (int j = 0; j < observer::kAxleCount; ++j) {
      const road::TrackSample r = profile.at(v * t + p.axle[j].x_m);
      in.road_m[2 * j] = r.left_m;
      in.road_m[2 * j + 1] = r.right_m;
      in.road_rate_mps[2 * j] = r.left_slope * v;
      in.road_rate_mps[2 * j + 1] = r.right_slope * v;
    }
    return in;
  };
  double t = 0.0;
  long long steps = 0;
  for (auto _ : state) {
    // 1 ms of simulated time: 10 RK4 steps at 10 kHz.
    for (int i = 0; i < 10; ++i) {
      pl->advance(t, dt, inputs);
      t += dt;
    }
    steps += 10;
    if (t > 15.0) {  // stay on the generated road
      t = 0.0;
      pl->reset();
    }
  }
  state.counters["x_realtime"] = benchmark::Counter(static_cast<double>(steps) * dt, benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(PlantRealtime, tendof, plant::PlantKind::kTenDof)->Name("Plant/10dof/1ms-simulated");
BENCHMARK_CAPTURE(PlantRealtime, eightdof, plant::PlantKind::kEightDof)->Name("Plant/8dof/1ms-simulated");

void HarnessRun(benchmark::State& state, Kind kind) {
  const scenario::Scenario sc = bench_scenario(2.0);
  const auto p = observer::reference_vehicle();
  double simulated = 0.0;
  for (auto _ : state) {
    auto est = make(kind, sc);
    auto r = harness::run(sc, p, *est);
    benchmark::DoNotOptimize(r.summary.ltr_rms_error);
    simulated += r.summary.duration_s;
  }
  state.counters["x_realtime"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(HarnessRun, ecu, Kind::kEcu)->Name("HarnessRun/10dof/ecu")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(HarnessRun, smo, Kind::kSmoSaturation)->Name("HarnessRun/10dof/smo-saturation")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(HarnessRun, ekf, Kind::kEkf)->Name("HarnessRun/10dof/ekf")->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  // --version and --help as every wheelload tool (docs/tools.md); the rest is Google Benchmark's.
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--version") {
      std::printf("%s\n", wheelload::cli::version_string("wheelload-bench").c_str());
      return 0;
    }
    if (a == "-h" || a == "--help") {
      std::printf(
          "wheelload-bench: Google Benchmark figures for the observer, the model, the firmware tick, the baselines "
          "and the plant simulator (scripts/run-benchmarks.sh writes docs/results.md from them).\n"
          "Usage: wheelload-bench [--version] [Google Benchmark options], e.g. --benchmark_filter=ObserverStep\n"
          "Exit status: 0 done; 1 an unknown option.\n\nGoogle Benchmark's options:\n");
      std::fflush(stdout);
      argv[i] = const_cast<char*>("--help");  // benchmark::Initialize prints its own flags for --help
      break;
    }
  }
  benchmark::AddCustomContext("compiler", "g++ " __VERSION__);
  benchmark::AddCustomContext("build_type", WHEELLOAD_BUILD_TYPE);
  benchmark::AddCustomContext("cxx_flags", WHEELLOAD_CXX_FLAGS);
  benchmark::AddCustomContext("eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                                           std::to_string(EIGEN_MINOR_VERSION));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
