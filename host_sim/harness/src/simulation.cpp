#include "wheelload/harness/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <ostream>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "wheelload/common/rng.hpp"
#include "wheelload/harness/bus_profile_inputs.hpp"
#include "wheelload/harness/payload.hpp"
#include "wheelload/harness/scorer.hpp"
#include "wheelload/harness/steer_drive.hpp"
#include "wheelload/harness/truck_sensors.hpp"
#include "wheelload/observer/pitch_estimator.hpp"
#include "wheelload/observer/truck_sensor_geometry.hpp"
#include "wheelload/observer/sliding_mode_observer.hpp"
#include "wheelload/plant/plant.hpp"
#include "wheelload/plant/truck_plant.hpp"
#include "wheelload/plant/yaw_plane.hpp"
#include "wheelload/road/road_profile.hpp"

namespace wheelload::harness {
namespace {

using observer::kWheelCount;
using Model8 = observer::VehicleModel<double, 1>;

// ---------------------------------------------------------------- the in-process observer
// NB = 1: the seed's 8-dof observer; NB = 2: the remedy with measured semitrailer heave and roll.
template <int NB>
class ObserverEstimator final : public Estimator {
  using Model = observer::VehicleModel<double, NB>;
  using Vec = typename Model::Vector;

 public:
  ObserverEstimator(const scenario::Scenario& s, const observer::VehicleParams& p)
      : model_(p), smo_(model_, gains(s)), spec_(s.observer) {}

  std::string name() const override {
    return std::string("smo-") + (NB == 1 ? "8dof-" : "10dof-") + (spec_.switching == "sign" ? "sign" : "saturation");
  }

  void start(const SensorSample& first) override {
    Vec x1 = measured(first);
    for (int i = 0; i < kWheelCount; ++i) x1[i] += spec_.initial_deflection_error_m;
    for (int b = 0; b < NB; ++b) {
      x1[Model::heave_index(b)] += spec_.initial_heave_error_m;
      x1[Model::roll_index(b)] += spec_.initial_roll_error_rad;
    }
    smo_.reset(x1, Vec::Zero());
  }

  Estimate estimate(const SensorSample& now) override {
    Estimate e;
    e.q = smo_.x1().template head<8>();
    e.qd = smo_.x2().template head<8>();
    e.loads = observer::estimate_loads(model_, smo_.x1(), smo_.x2(), inputs(now));
    return e;
  }

  void update(const SensorSample& now, double dt_s) override { smo_.step(measured(now), inputs(now), dt_s); }

 private:
  static observer::ObserverGains<double, Model::kDof> gains(const scenario::Scenario& s) {
    const Vec8 b8 = observer_boundary_layer(s.sensors);
    Vec band;
    band.template head<8>() = b8;
    if constexpr (NB == 2) {
      band[8] = b8[6];
      band[9] = b8[7];
    }
    return observer::tune_gains<double, Model::kDof>(
        band, 2.0 * 3.14159265358979323846 * s.observer.bandwidth_hz, s.observer.damping,
        s.observer.switching == "sign" ? observer::SwitchFunction::kSign : observer::SwitchFunction::kSaturation);
  }
  static Vec measured(const SensorSample& now) {
    Vec y;
    y.template head<8>() = now.y;
    if constexpr (NB == 2) {
      y[8] = now.semitrailer_heave_m;
      y[9] = now.semitrailer_roll_rad;
    }
    return y;
  }
  static typename Model::Inputs inputs(const SensorSample& now) {
    typename Model::Inputs in;
    in.road_m = now.road_m;
    in.road_rate_mps = now.road_rate_mps;
    in.lateral_accel_mps2 = now.lateral_accel_mps2;
    return in;
  }

  Model model_;
  observer::SlidingModeObserver<Model> smo_;
  scenario::ObserverSpec spec_;
};

// ---------------------------------------------------------------- the in-process pitch estimators
// The estimators on the model with pitch (observer/pitch_estimator.hpp) fed the truck's own
// sensor set directly (no frames): the EKF ("pitch-ekf") or the sliding-mode form ("pitch-smo").
class PitchEstimatorAdapter final : public Estimator {
  using Est = observer::PitchEstimator<double>;

 public:
  PitchEstimatorAdapter(const scenario::Scenario& s, const observer::VehicleParams& p)
      : est_(p, {}, {}, tuning(s)), smo_(s.observer.model == "pitch-smo") {
    if (!est_.design_ok()) throw std::runtime_error("pitch estimator: the Riccati design did not converge");
    // The ride heights are against the unladen datum; the estimator's q = 0 is the design ride
    // height (the reference description's design payload on these parameters).
    observer::VehicleDescription d = observer::reference_description();
    d.vehicle = p;
    datum_ = observer::design_compression_from_datum(d);
  }

  std::string name() const override { return smo_ ? "pitch-smo" : "pitch-ekf"; }
  void start(const SensorSample& now) override {
    Est::Meas y = Est::Meas::Zero();
    lumped(now, y);
    est_.reset_to_static(est_.payload_from_static(y));
  }

  Estimate estimate(const SensorSample&) override {
    Estimate e;
    e.loads = est_.loads();
    return e;
  }

  void update(const SensorSample& now, double) override {
    Est::Input u;
    for (int i = 0; i < kWheelCount; ++i) {
      u[i] = now.group_road_m[i];
      u[6 + i] = now.group_road_rate_mps[i];
    }
    u[12] = now.lateral_accel_mps2;
    // The IMU's x specific force is the path's plus g times the body's pitch (nose down tilts it).
    u[13] = now.truck.tractor_imu.accel_x_mps2 + 9.80665 * est_.state()[observer::pitch_coord::kTractorPitch];
    observer::AxleGroupRoad<double> group_road;
    for (int j = 0; j < observer::kAxleCount; ++j) {
      group_road.moment_m2[j] = now.group_road_moment_m2[j];
      group_road.moment_rate_m2ps[j] = now.group_road_moment_rate_m2ps[j];
    }
    est_.predict(u, group_road);
    ++tick_;
    if (!now.has_truck || tick_ % 10 != 0) return;
    Est::Meas y = Est::Meas::Zero(), w;
    lumped(now, y);
    y[observer::pitch_meas::kTractorRollRate] = now.truck.tractor_imu.roll_rate_radps;
    y[observer::pitch_meas::kTractorPitchRate] = now.truck.tractor_imu.pitch_rate_radps;
    y[observer::pitch_meas::kTractorVertical] = now.truck.tractor_imu.accel_z_mps2 - 9.80665;
    y[observer::pitch_meas::kTrailerRollRate] = now.truck.semitrailer_imu.roll_rate_radps;
    y[observer::pitch_meas::kTrailerPitchRate] = now.truck.semitrailer_imu.pitch_rate_radps;
    y[observer::pitch_meas::kTrailerVertical] = now.truck.semitrailer_imu.accel_z_mps2 - 9.80665;
    est_.correct(Est::kRideHeights, y, w);
    est_.correct(Est::kTractorImu, y, w);
    if (now.truck.has_semitrailer_imu) est_.correct(Est::kTrailerImu, y, w);
  }

 private:
  void lumped(const SensorSample& now, Est::Meas& y) const {
    double rh[observer::kRideHeightCount];
    for (int i = 0; i < observer::kRideHeightCount; ++i) rh[i] = now.truck.ride_height_m[i];
    est_.lump_ride_heights(rh, y);
    for (int i = 0; i < kWheelCount; ++i) y[i] += datum_.station_m[i];
  }

  static observer::PitchEstimatorTuning tuning(const scenario::Scenario& s) {
    observer::PitchEstimatorTuning t;
    t.tick_s = 1.0 / s.observer.rate_hz;
    t.semitrailer_imu = s.sensors.truck.semitrailer_imu;
    t.correction = s.observer.model == "pitch-smo" ? observer::PitchCorrection::kSlidingMode : observer::PitchCorrection::kKalman;
    // The firmware's defaults (EcuConfig): the same filter in double.
    t.body_heave_psd = 1e-3;
    t.body_angle_psd = 1e-4;
    t.wheel_psd = 0.1;
    return t;
  }

  Est est_;
  observer::DatumCompression datum_{};
  bool smo_;
  long long tick_ = 0;
};

// ---------------------------------------------------------------- sensors
class Sensors {
 public:
  Sensors(const scenario::SensorSpec& spec, std::uint64_t seed) : spec_(spec), rng_(seed) {}

  double measure(double truth, const scenario::ChannelNoise& c) {
    double v = truth + c.bias;
    if (spec_.noise_on) v += spec_.noise_scale * c.sigma * rng_.normal();
    if (c.quantum > 0.0) v = c.quantum * std::round(v / c.quantum);
    return v;
  }

  Vec8 measure_q(const Vec8& q) {
    Vec8 y;
    for (int i = 0; i < kWheelCount; ++i) y[i] = measure(q[i], spec_.deflection_m);
    y[6] = measure(q[6], spec_.heave_m);
    y[7] = measure(q[7], spec_.roll_rad);
    return y;
  }

 private:
  scenario::SensorSpec spec_;
  common::Rng rng_;
};

road::RoadProfile build_road(const scenario::Scenario& s, const observer::VehicleParams& p) {
  const double rear_m = -p.axle[observer::kAxleCount - 1].x_m;
  const double travel_m = scenario::distance_m(s.speed, s.duration_s);
  road::RoadProfile profile;
  switch (s.road.kind) {
    case scenario::RoadSpec::Kind::kIso8608: {
      road::Iso8608Settings set;
      set.road_class = s.road.road_class;
      set.seed = s.road.seed;
      set.start_m = -rear_m - 20.0;
      set.length_m = travel_m + rear_m + 40.0;
      set.track_width_m = p.axle[1].half_track_m + p.axle[0].half_track_m;
      profile = road::make_iso8608_profile(set);
      break;
    }
    case scenario::RoadSpec::Kind::kCsv: {
      // A folder opens as a stream and fails on the first read with a message about a filebuf.
      std::error_code ec;
      if (std::filesystem::is_directory(s.road.csv_path, ec)) {
        throw road::ProfileError(scenario_field_prefix(s, "road.path") + s.road.csv_path +
                                 ": is a folder, not a road profile file");
      }
      profile = road::read_profile_csv(s.road.csv_path);
      break;
    }
    case scenario::RoadSpec::Kind::kFlat:
      profile = road::make_flat_profile(-rear_m - 20.0, travel_m + rear_m + 40.0);
      break;
  }
  for (const auto& e : s.road.events) road::add_event(profile, e);
  return profile;
}

// ---------------------------------------------------------------- the plants behind one face
// The harness needs of a plant, each instant: the truth in the seed's terms (its measured
// coordinates, the six lumped wheel loads) and, from the truck plant, everything the truck's
// real sensors see. The truck plant runs on its own inputs (every real axle's road, the path's
// longitudinal acceleration, grade and cross-slope); the legacy plants on the seed's.
struct Truth {
  plant::PlantOutputs seed;
  plant::TruckOutputs truck;  ///< only from the truck plant
  bool has_truck = false;
};

class TruthSource {
 public:
  virtual ~TruthSource() = default;
  virtual Truth at(double t_s) const = 0;
  virtual void advance(double t_s, double dt_s) = 0;
};

using LegacyInputs = std::function<plant::Plant::Inputs(double)>;

class LegacyTruth final : public TruthSource {
 public:
  LegacyTruth(plant::PlantKind kind, const observer::VehicleParams& p, LegacyInputs inputs)
      : plant_(plant::make_plant(kind, p)), inputs_(std::move(inputs)) {
    // The truck starts at rest where it stands on the road at t = 0, not level above it (a level
    // start on an uneven road lifts a wheel off at t = 0: a true load of 0 N).
    plant_->start_at_rest(inputs_(0.0));
  }
  Truth at(double t) const override { return Truth{plant_->outputs(inputs_(t)), {}, false}; }
  void advance(double t, double dt) override { plant_->advance(t, dt, inputs_); }

 private:
  std::unique_ptr<plant::Plant> plant_;
  LegacyInputs inputs_;
};

class TruckTruth final : public TruthSource {
 public:
  // `described`: the vehicle as the estimators know it (its design payload and empty
  // semitrailer); `p`: the simulated truck's parameters (described.vehicle, or perturbed). The
  // semitrailer carries the scenario's payload.
  // `drive`: the steering-driven drive's yaw-plane model (nullptr: the manoeuvre's a_y).
  TruckTruth(const scenario::Scenario& s, const plant::TruckDescription& truck, const road::RoadProfile& profile,
             const SteerDrive* drive)
      : s_(s), plant_(truck), profile_(profile), drive_(drive) {
    plant_.start_at_rest(inputs(0.0));
  }

  plant::TruckInputs inputs(double t) const {
    plant::TruckInputs in;
    const double x = scenario::distance_m(s_.speed, t), v = scenario::speed_mps(s_.speed, t);
    const plant::TruckDescription& d = plant_.description();
    for (int j = 0; j < plant::kRealAxleCount; ++j) {
      const road::TrackSample r = profile_.at(x + d.axle[j].x_m);
      in.road_m[plant::station(j, 0)] = r.left_m;
      in.road_m[plant::station(j, 1)] = r.right_m;
      in.road_rate_mps[plant::station(j, 0)] = r.left_slope * v;
      in.road_rate_mps[plant::station(j, 1)] = r.right_slope * v;
    }
    if (drive_ != nullptr) {
      // Each body its own lateral acceleration, from the yaw-plane model.
      const plant::YawPlaneOutputs y = drive_->at(t);
      in.lateral_accel_mps2 = y.tractor_lateral_accel_mps2;
      in.semitrailer_lateral_accel_mps2 = y.semitrailer_lateral_accel_mps2;
    } else {
      in.lateral_accel_mps2 = scenario::lateral_accel_mps2(s_.manoeuvre, t);
    }
    in.longitudinal_accel_mps2 = longitudinal_accel_mps2(t);
    in.grade_rad = std::atan(s_.road.grade_pct / 100.0);
    in.cross_slope_rad = std::atan(s_.road.cross_slope_pct / 100.0);
    return in;
  }

  Truth at(double t) const override {
    Truth tr;
    tr.truck = plant_.outputs(inputs(t));
    tr.has_truck = true;
    const plant::TruckOutputs& o = tr.truck;
    plant::PlantOutputs& seed = tr.seed;
    for (int i = 0; i < observer::kWheelCount; ++i) {
      seed.measured_q[i] = o.seed_extension_m[i];
      seed.measured_qd[i] = o.seed_extension_rate_mps[i];
      seed.load_N[i] = o.seed_wheel_load_N[i];
      seed.wheel_displacement_m[i] = o.seed_wheel_displacement_m[i];
    }
    // The legacy feed: the tractor's roll-axis heave at one stated point and its roll.
    seed.measured_q[6] = o.legacy_heave_m;
    seed.measured_qd[6] = o.legacy_heave_rate_mps;
    seed.measured_q[7] = o.body_roll_rad[0];
    seed.measured_qd[7] = o.body_roll_rate_radps[0];
    seed.semitrailer_heave_m = o.legacy_semitrailer_heave_m;
    seed.semitrailer_roll_rad = o.body_roll_rad[1];
    return tr;
  }

  void advance(double t, double dt) override { plant_.step_rk4(dt, inputs(t), inputs(t + 0.5 * dt), inputs(t + dt)); }

 private:
  // The speed profile is piecewise linear: its slope, taken as the mean over +-5 ms so that a
  // corner of the profile becomes a short ramp of the acceleration, not a jump inside an RK4 step.
  double longitudinal_accel_mps2(double t) const {
    constexpr double h = 0.005;
    const double t0 = std::max(0.0, t - h);
    return (scenario::speed_mps(s_.speed, t + h) - scenario::speed_mps(s_.speed, t0)) / (t + h - t0);
  }

  const scenario::Scenario& s_;
  plant::TruckPlant plant_;
  const road::RoadProfile& profile_;
  const SteerDrive* drive_;
};

// What the harness knows of the drive besides the plant. An a_y-driven drive: the path's yaw rate
// is its lateral acceleration over its speed, and the steering-wheel angle the kinematic
// (low-slip) one for the tractor's wheelbase (steer axle to the drive group's centre), times an
// overall steering ratio of 20 (heavy trucks: 18-25; the yaw-plane model's too). A
// steering-driven one (drive not null): the steering is the scenario's, the yaw rate the
// yaw-plane model's.
TruckKinematics truck_kinematics(const SensorSample& sample, double lateral_accel_mps2, double wheelbase_m,
                                 const SteerDrive* drive) {
  constexpr double kSteeringRatio = 20.0;
  TruckKinematics k;
  k.speed_mps = sample.speed_mps;
  if (drive != nullptr) {
    k.yaw_rate_radps = drive->at(sample.t_s).tractor_yaw_rate_radps;
    k.steering_wheel_angle_rad = drive->steering_wheel_angle_rad(sample.t_s);
  } else {
    const double v = std::max(sample.speed_mps, 0.5);  // below walking pace the path is not a curve
    k.yaw_rate_radps = sample.speed_mps > 0.5 ? lateral_accel_mps2 / v : 0.0;
    k.steering_wheel_angle_rad =
        sample.speed_mps > 0.5 ? kSteeringRatio * std::atan(wheelbase_m * lateral_accel_mps2 / (v * v)) : 0.0;
  }
  k.preview_left_m = sample.preview_left_m;
  k.preview_right_m = sample.preview_right_m;
  return k;
}

}  // namespace

observer::VehicleParams plant_parameters(const scenario::Scenario& s, const observer::VehicleParams& p) {
  const double e = s.vehicle.parameter_error_pct / 100.0;
  if (e <= 0.0) return p;
  common::Rng rng(s.vehicle.seed);
  const auto scale = [&](double& v) { v *= 1.0 + e * (2.0 * rng.uniform() - 1.0); };
  observer::VehicleParams q = p;
  for (observer::BodyParams* b : {&q.tractor, &q.semitrailer}) {
    scale(b->mass_kg);
    scale(b->roll_inertia_kgm2);
    scale(b->cg_height_m);
    // The CG's position moves by up to error x 1 m (15 cm at 15 %), not by a share of its
    // distance to the front axle (which would move the semitrailer's CG at -6 m by 0.9 m).
    b->cg_x_m += e * (2.0 * rng.uniform() - 1.0) * 1.0;
  }
  for (observer::AxleParams& a : q.axle) {
    scale(a.unsprung_mass_kg);
    scale(a.spring_rate_N_per_m);
    scale(a.damper_compression_Ns_per_m);
    scale(a.damper_rebound_Ns_per_m);
    scale(a.tyre_rate_N_per_m);
    scale(a.tyre_damping_Ns_per_m);
  }
  scale(q.fifth_wheel.vertical_rate_N_per_m);
  scale(q.fifth_wheel.roll_rate_Nm_per_rad);
  scale(q.roll_axis_height_m);
  return q;
}

std::unique_ptr<Estimator> make_observer_estimator(const scenario::Scenario& s, const observer::VehicleParams& p) {
  if (s.observer.model == "10dof") return std::make_unique<ObserverEstimator<2>>(s, p);
  if (s.observer.model == "pitch-ekf" || s.observer.model == "pitch-smo") return std::make_unique<PitchEstimatorAdapter>(s, p);
  return std::make_unique<ObserverEstimator<1>>(s, p);
}

RunResult run(const scenario::Scenario& s, const observer::VehicleParams& p, Estimator& estimator,
              const RunOptions& options) {
  const Progress& progress = options.progress;
  const auto wall_start = std::chrono::steady_clock::now();
  const road::RoadProfile profile = build_road(s, p);
  const Model8 reference(p);  // for the direct baseline and wheel displacements of estimates
  const double dt = 1.0 / s.observer.rate_hz;

  // The truck simulated: the description the estimators have, or a truck that differs from it.
  const observer::VehicleParams truck_params = plant_parameters(s, p);
  // On the truck plant, the vehicle the truck is built from (its design payload, empty
  // semitrailer, sensor layout: the --vehicle file or the reference description) with the
  // parameters simulated (p, or a perturbed copy); the semitrailer carries the scenario's payload.
  std::optional<plant::TruckDescription> truck_description;
  if (s.plant == "truck") {
    observer::VehicleDescription described =
        options.plant_vehicle != nullptr ? *options.plant_vehicle : observer::reference_description();
    described.vehicle = p;
    truck_description = loaded_truck_for(s, described, truck_params);
  }
  // A steering-driven drive: the yaw-plane model of the truck simulated (on a legacy plant, the
  // truck plant's description of its parameters), run once ahead of the plant.
  std::optional<SteerDrive> drive;
  if (scenario::steering_driven(s.manoeuvre)) {
    const plant::TruckDescription d = truck_description ? *truck_description : plant::describe_truck(truck_params);
    const plant::TruckPlant statics(d);
    drive.emplace(s.manoeuvre, s.speed, plant::yaw_plane_params(d, statics.static_tyre_load_N()), s.duration_s, dt);
  }
  const SteerDrive* const drive_ptr = drive ? &*drive : nullptr;
  const auto tractor_lateral_accel_mps2 = [&](double t) {
    return drive_ptr != nullptr ? drive_ptr->at(t).tractor_lateral_accel_mps2 : scenario::lateral_accel_mps2(s.manoeuvre, t);
  };

  const auto inputs_at = [&](double t) {
    plant::Plant::Inputs in;
    const double x = scenario::distance_m(s.speed, t), v = scenario::speed_mps(s.speed, t);
    for (int j = 0; j < observer::kAxleCount; ++j) {
      const road::TrackSample r = profile.at(x + p.axle[j].x_m);  // axle j runs -x_m behind the front axle
      in.road_m[2 * j] = r.left_m;
      in.road_m[2 * j + 1] = r.right_m;
      in.road_rate_mps[2 * j] = r.left_slope * v;
      in.road_rate_mps[2 * j + 1] = r.right_slope * v;
    }
    in.lateral_accel_mps2 = tractor_lateral_accel_mps2(t);
    return in;
  };
  std::unique_ptr<TruthSource> plant;
  if (truck_description) {
    plant = std::make_unique<TruckTruth>(s, *truck_description, profile, drive_ptr);
  } else {
    plant = std::make_unique<LegacyTruth>(plant::parse_plant_kind(s.plant), truck_params, inputs_at);
  }

  const int substeps = static_cast<int>(std::lround(s.plant_rate_hz / s.observer.rate_hz));
  const double dt_plant = dt / substeps;
  const long long steps = static_cast<long long>(std::floor(s.duration_s / dt + 1e-9));
  const int sensor_hold = std::max(1, static_cast<int>(std::lround(s.observer.rate_hz / s.sensors.rate_hz)));
  const int output_every = std::max(1, static_cast<int>(std::lround(s.observer.rate_hz / s.output_rate_hz)));

  Sensors sensors(s.sensors, s.seed);
  // The truck's own sensor set, on the truck plant only (the legacy plants have no real axles,
  // no pitch and no IMU to read); sampled once per observer step.
  std::optional<TruckSensorSuite> truck_sensors;
  // Each channel at its bus profile's rate unless the scenario gives one (bus_profile_inputs.hpp).
  if (s.plant == "truck") truck_sensors.emplace(truck_sensors_for(s), s.seed, dt, s.ride_height_offset_error_m);
  RunResult result;
  Summary& sum = result.summary;
  sum.scenario = s.name;
  sum.plant = s.plant;
  sum.estimator = estimator.name();
  sum.duration_s = static_cast<double>(steps) * dt;
  sum.observer_rate_hz = s.observer.rate_hz;
  sum.plant_rate_hz = s.plant_rate_hz;
  sum.metrics_start_s = s.metrics_start_s;
  sum.noise_band = convergence_band(s.sensors);
  for (int i = 0; i < kWheelCount; ++i) sum.static_load_N[i] = reference.static_load_N(i);
  if (options.keep_rows) result.rows.reserve(static_cast<std::size_t>(steps / output_every + 2));

  // Scored on the estimator's fresh estimates, one every report period (Scorer ignores the rest).
  Scorer scorer(sum.noise_band, s.metrics_start_s, dt * static_cast<double>(estimator.report_every_steps()));
  SensorSample sample;
  auto last_wall = wall_start;
  double lift_run_start_s = -1.0;  // since when a tyre has been off the road (< 0: it is not)
  RolloverEventLog rollover_log;

  for (long long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    const plant::Plant::Inputs in = inputs_at(t);
    const Truth truth_now = plant->at(t);
    const plant::PlantOutputs& truth = truth_now.seed;
    if (truth_now.has_truck) {
      // Rolled over: the run ends here, cleanly, with the rows so far (past this the plant's
      // state would run off to what doubles cannot hold, which is an error, below).
      const auto& roll = truth_now.truck.body_roll_rad;
      if (std::abs(roll[0]) > kRolledOverRoll_rad || std::abs(roll[1]) > kRolledOverRoll_rad) {
        sum.rolled_over_at_s = t;
        sum.duration_s = t;
        break;
      }
      const auto& load = truth_now.truck.tyre_load_N;
      const bool lifted = std::any_of(load.begin(), load.end(), [](double f) { return f <= 0.0; });
      if (lifted && !sum.first_wheel_lift_s) sum.first_wheel_lift_s = t;
      // The sustained lift: a run of steps with a tyre off the road, kept from its start.
      if (!lifted) {
        lift_run_start_s = -1.0;
      } else if (!sum.first_sustained_wheel_lift_s) {
        if (lift_run_start_s < 0.0) lift_run_start_s = t;
        if (t - lift_run_start_s >= kSustainedLift_s - 1e-9) sum.first_sustained_wheel_lift_s = lift_run_start_s;
      }
    }
    // A plant driven past what doubles hold (a road or parameters far out of range) must stop the
    // run with an error, not leave NaN scores in a summary that looks like a result.
    if (!truth.measured_q.allFinite() || !truth.load_N.allFinite()) {
      throw std::runtime_error(fmt::format("scenario '{}': the plant's state is no longer finite at t = {:.4f} s "
                                           "(road elevations or vehicle parameters out of range?)",
                                           s.name, t));
    }
    if (k % sensor_hold == 0) {
      sample.y = sensors.measure_q(truth.measured_q);
      sample.semitrailer_heave_m = sensors.measure(truth.semitrailer_heave_m, s.sensors.heave_m);
      sample.semitrailer_roll_rad = sensors.measure(truth.semitrailer_roll_rad, s.sensors.roll_rad);
      sample.lateral_accel_mps2 = sensors.measure(in.lateral_accel_mps2, s.sensors.lateral_accel_mps2);
    }
    sample.t_s = t;
    sample.step = k;
    {
      const road::TrackSample ahead = profile.at(scenario::distance_m(s.speed, t) + kPreviewDistance_m);
      sample.preview_left_m = ahead.left_m;
      sample.preview_right_m = ahead.right_m;
    }
    sample.road_m = in.road_m;
    sample.road_rate_mps = (inputs_at(t + 0.5 * dt).road_m - inputs_at(t - 0.5 * dt).road_m) / dt;
    sample.speed_mps = scenario::speed_mps(s.speed, t);
    {
      // The road under each lumped wheel station as the mean of its real axles' (diagnostic, for
      // the in-process pitch estimators; the firmware forms it from the preview sensor).
      const observer::TruckSensorGeometry geo;
      const double xd = scenario::distance_m(s.speed, t), v = scenario::speed_mps(s.speed, t);
      sample.group_road_m.setZero();
      sample.group_road_rate_mps.setZero();
      sample.group_road_moment_m2 = {};
      sample.group_road_moment_rate_m2ps = {};
      for (int a = 0; a < observer::kRealAxleCount; ++a) {
        const int j = observer::group_of_real_axle(geo, a);
        const road::TrackSample r = profile.at(xd + p.axle[j].x_m + geo.axle_offset_m[a]);
        const double n = geo.axles_in_group[j];
        sample.group_road_m[2 * j] += r.left_m / n;
        sample.group_road_m[2 * j + 1] += r.right_m / n;
        sample.group_road_rate_mps[2 * j] += r.left_slope * v / n;
        sample.group_road_rate_mps[2 * j + 1] += r.right_slope * v / n;
        sample.group_road_moment_m2[j] += geo.axle_offset_m[a] * (r.left_m + r.right_m);
        sample.group_road_moment_rate_m2ps[j] += geo.axle_offset_m[a] * (r.left_slope + r.right_slope) * v;
      }
    }
    if (truck_sensors && truth_now.has_truck) {
      sample.truck = truck_sensors->update(
          t, truth_now.truck, truck_kinematics(sample, in.lateral_accel_mps2, p.axle[0].x_m - p.axle[1].x_m, drive_ptr));
      sample.has_truck = true;
    }
    if (k == 0) estimator.start(sample);

    const Estimate est = estimator.estimate(sample);
    // The rollover outputs at the step they arrive: a level change goes out at once, between
    // the load reports the rows are written at.
    rollover_log.note(sum, t, est.warning_level, est.baseline_triggered);
    Model8::Inputs direct_in;
    direct_in.road_m = in.road_m;
    const auto direct = observer::estimate_loads(reference, sample.y, Vec8::Zero().eval(), direct_in);
    const auto truth_ltr_left = truth.load_N[0] + truth.load_N[2] + truth.load_N[4];
    const auto truth_ltr_right = truth.load_N[1] + truth.load_N[3] + truth.load_N[5];
    const double ltr_true = observer::load_transfer_ratio(truth_ltr_left, truth_ltr_right);
    std::array<double, 3> axle_true{};
    for (int j = 0; j < 3; ++j) axle_true[j] = observer::load_transfer_ratio(truth.load_N[2 * j], truth.load_N[2 * j + 1]);

    if (est.fresh) {
      ScoringTruth scoring_truth;
      scoring_truth.q = truth.measured_q;
      scoring_truth.qd = truth.measured_qd;
      for (int i = 0; i < kWheelCount; ++i) {
        scoring_truth.load_N[i] = truth.load_N[i];
        scoring_truth.direct_load_N[i] = direct.load_N[i];
      }
      scoring_truth.axle_ltr = axle_true;
      scoring_truth.vehicle_ltr = ltr_true;
      scorer.add(t, est, scoring_truth);
    }

    if (k % output_every == 0 && est.fresh) {
      Row r;
      r.est_valid = est.valid;
      r.axle_weight_kg = est.axle_weight_kg;
      r.ltr_predicted = est.ltr_predicted;
      r.time_to_rollover_s = est.time_to_rollover_s;
      r.warning_level = est.warning_level;
      r.recommended_speed_mps = est.recommended_speed_mps;
      r.baseline_triggered = est.baseline_triggered;
      r.t_s = t;
      r.speed_mps = sample.speed_mps;
      r.lateral_accel_mps2 = in.lateral_accel_mps2;
      r.road_m = in.road_m;
      r.q_true = truth.measured_q;
      r.q_est = est.q;
      r.qd_true = truth.measured_qd;
      r.qd_est = est.qd;
      r.y_meas = sample.y;
      r.wheel_disp_true_m = truth.wheel_displacement_m;
      for (int i = 0; i < kWheelCount; ++i) r.wheel_disp_est_m[i] = reference.wheel_displacement_m(est.q, i);
      r.load_true_N = truth.load_N;
      if (truth_now.has_truck) {
        for (int st = 0; st < plant::kStationCount; ++st) r.station_load_true_N[st] = truth_now.truck.tyre_load_N[st];
      } else {
        r.station_load_true_N.fill(std::numeric_limits<double>::quiet_NaN());
      }
      r.semitrailer_lateral_accel_mps2 =
          drive_ptr != nullptr ? drive_ptr->at(t).semitrailer_lateral_accel_mps2 : in.lateral_accel_mps2;
      r.load_est_N = est.loads.load_N;
      r.load_direct_N = direct.load_N;
      r.load_sigma_N = est.loads.load_sigma_N;
      r.axle_ltr_true = axle_true;
      for (int j = 0; j < 3; ++j) r.axle_ltr_est[j] = est.loads.axle_ltr[j];
      r.ltr_true = ltr_true;
      r.ltr_est = est.loads.vehicle_ltr;
      r.semitrailer_heave_m = truth.semitrailer_heave_m;
      r.semitrailer_roll_rad = truth.semitrailer_roll_rad;
      if (options.on_row) options.on_row(r);
      if (options.keep_rows) result.rows.push_back(r);
    }
    if (k == steps) break;

    estimator.update(sample, dt);
    for (int sub = 0; sub < substeps; ++sub) plant->advance(t + sub * dt_plant, dt_plant);
    ++sum.observer_steps;

    if (progress && (k & 1023) == 0) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last_wall > std::chrono::seconds(1)) {
        last_wall = now;
        progress(t, sum.duration_s);
      }
    }
  }

  scorer.finish(sum);  // after duration_s and static_load_N, which it reads
  sum.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

// ---------------------------------------------------------------- outputs
namespace {

void format_timeseries_header(fmt::memory_buffer& b) {
  fmt::format_to(std::back_inserter(b), "t_s,speed_mps,lateral_accel_mps2");
  for (int i = 1; i <= 6; ++i) fmt::format_to(std::back_inserter(b), ",road{}_m", i);
  for (const char* n : kStateNames) fmt::format_to(std::back_inserter(b), ",true_{}", n);
  for (const char* n : kStateNames) fmt::format_to(std::back_inserter(b), ",meas_{}", n);
  for (const char* n : kStateNames) fmt::format_to(std::back_inserter(b), ",est_{}", n);
  for (const char* n : kRateNames) fmt::format_to(std::back_inserter(b), ",true_{}", n);
  for (const char* n : kRateNames) fmt::format_to(std::back_inserter(b), ",est_{}", n);
  for (const char* kind : {"true", "est"})
    for (int i = 1; i <= 6; ++i) fmt::format_to(std::back_inserter(b), ",{}_wheel{}_disp_m", kind, i);
  for (const char* kind : {"true", "est", "direct"})
    for (int i = 1; i <= 6; ++i) fmt::format_to(std::back_inserter(b), ",{}_load{}_N", kind, i);
  for (const char* kind : {"true", "est"})
    for (int j = 1; j <= 3; ++j) fmt::format_to(std::back_inserter(b), ",{}_ltr_axle{}", kind, j);
  fmt::format_to(std::back_inserter(b), ",true_ltr,est_ltr,true_semitrailer_heave_m,true_semitrailer_roll_rad");
  // Last, so that the columns before keep their places.
  for (int i = 1; i <= 6; ++i) fmt::format_to(std::back_inserter(b), ",est_load{}_sigma_N", i);
  // Issue 17, after the rest: the rollover monitor's outputs (WL_ROLLOVER) and the truth of a lift.
  fmt::format_to(std::back_inserter(b), ",pred_ltr,time_to_rollover_s,warning_level,recommended_speed_mps,baseline_trigger");
  fmt::format_to(std::back_inserter(b), ",true_min_station_load_N,true_semitrailer_lateral_accel_mps2");
  b.push_back('\n');
}

void format_timeseries_row(fmt::memory_buffer& b, const Row& r) {
  fmt::format_to(std::back_inserter(b), "{:.4f},{:.4f},{:.5f}", r.t_s, r.speed_mps, r.lateral_accel_mps2);
  const auto put = [&b](double v) { fmt::format_to(std::back_inserter(b), ",{:.6g}", v); };
  // A flagged estimate is "not available": an empty cell, never a made-up number.
  const auto est = [&](double v) {
    if (r.est_valid) put(v);
    else b.push_back(',');
  };
  for (int i = 0; i < 6; ++i) put(r.road_m[i]);
  for (const Vec8* v : {&r.q_true, &r.y_meas}) for (int i = 0; i < 8; ++i) put((*v)[i]);
  for (int i = 0; i < 8; ++i) est(r.q_est[i]);
  for (int i = 0; i < 8; ++i) put(r.qd_true[i]);
  for (int i = 0; i < 8; ++i) est(r.qd_est[i]);
  for (int i = 0; i < 6; ++i) put(r.wheel_disp_true_m[i]);
  for (int i = 0; i < 6; ++i) est(r.wheel_disp_est_m[i]);
  for (int i = 0; i < 6; ++i) put(r.load_true_N[i]);
  for (int i = 0; i < 6; ++i) est(r.load_est_N[i]);
  for (int i = 0; i < 6; ++i) put(r.load_direct_N[i]);
  for (int j = 0; j < 3; ++j) put(r.axle_ltr_true[j]);
  for (int j = 0; j < 3; ++j) est(r.axle_ltr_est[j]);
  put(r.ltr_true);
  est(r.ltr_est);
  put(r.semitrailer_heave_m);
  put(r.semitrailer_roll_rad);
  // A band is a number only where one was reported (> 0) with valid loads: 0 means "none".
  for (int i = 0; i < 6; ++i) {
    if (r.load_sigma_N[i] > 0.0) est(r.load_sigma_N[i]);
    else b.push_back(',');
  }
  // "Not available" (NaN, -1) is an empty cell. The prediction does not wait for valid loads
  // (the monitor carries on from the measured a_y and its learnt gains: docs/rollover.md).
  const auto opt = [&](double v) {
    if (std::isfinite(v)) put(v);
    else b.push_back(',');
  };
  const auto level = [&](int v) {
    if (v >= 0) fmt::format_to(std::back_inserter(b), ",{}", v);
    else b.push_back(',');
  };
  opt(r.ltr_predicted);
  opt(r.time_to_rollover_s);
  level(r.warning_level);
  opt(r.recommended_speed_mps);
  level(r.baseline_triggered);
  double min_station_N = std::numeric_limits<double>::quiet_NaN();
  for (double f : r.station_load_true_N) {
    if (std::isfinite(f) && !(f >= min_station_N)) min_station_N = f;
  }
  opt(min_station_N);
  opt(r.semitrailer_lateral_accel_mps2);
  b.push_back('\n');
}

}  // namespace

void write_timeseries_csv_header(std::ostream& out) {
  fmt::memory_buffer b;
  format_timeseries_header(b);
  out.write(b.data(), static_cast<std::streamsize>(b.size()));
}

void write_timeseries_csv_row(std::ostream& out, const Row& r) {
  fmt::memory_buffer b;
  format_timeseries_row(b, r);
  out.write(b.data(), static_cast<std::streamsize>(b.size()));
}

void write_timeseries_csv(const std::string& path, const std::vector<Row>& rows) {
  fmt::memory_buffer b;
  format_timeseries_header(b);
  for (const Row& r : rows) format_timeseries_row(b, r);
  write_file_atomically(path, std::string(b.data(), b.size()));
}

}  // namespace wheelload::harness
