#pragma once
/// One vehicle as the firmware knows it (issue 15): the combination at its design payload, the
/// payload that design includes, the sensors' layout and their calibration. A host loads it from
/// a vehicle description file (vehicles/*.json, docs/vehicles.md); an MCU reads it from its
/// calibration record (calibration_record.hpp). Plain aggregates in double, no heap.
///
/// Ride heights are measured against the calibrated unladen datum (docs/sensors.md): a sensor
/// reads `calibration.offset_m` minus the spring's compression from the position it has with
/// the semitrailer empty. The springs are described at the design ride height (the rate a leaf
/// spring is specified at its rated load), rising by their rate over `spring_progression_m` of
/// compression (VehicleParams); the datum follows from the statics of the empty combination.
#include <cmath>
#include <cstdint>

#include "wheelload/observer/generated/pitch_model.hpp"
#include "wheelload/observer/truck_sensor_geometry.hpp"
#include "wheelload/observer/vehicle_params.hpp"

namespace wheelload::observer {

/// The semitrailer's payload: a rigid load on its bed. Inertias about the payload's own CG.
struct PayloadParams {
  double mass_kg = 0.0;
  double cg_x_m = 0.0;       ///< x forward, the tractor's front axle at 0
  double cg_y_m = 0.0;       ///< + left of the centreline
  double cg_height_m = 0.0;  ///< above the road
  double roll_inertia_kgm2 = 0.0;
  double pitch_inertia_kgm2 = 0.0;
};

/// Longest free text a calibration keeps (bytes, including the terminating NUL): the
/// calibration record stores these fields at this fixed size.
inline constexpr int kCalibrationSourceSize = 64;
inline constexpr int kCalibrationDateSize = 32;

/// What a calibration (docs/calibration.md) fits: each ride-height sensor's reading at the
/// unladen datum, and a scale on each axle group's spring rate.
struct RideHeightCalibration {
  double offset_m[kRideHeightCount] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  double spring_rate_scale[kAxleCount] = {1.0, 1.0, 1.0};
  /// Who or what made it (a weighbridge log, "nominal"), NUL-terminated, printable ASCII.
  char source[kCalibrationSourceSize] = {};
  /// When (free text, ISO 8601 by convention), NUL-terminated, printable ASCII.
  char date[kCalibrationDateSize] = {};
};

struct VehicleDescription {
  /// The combination at its design payload (semitrailer = tare + design_payload), the springs'
  /// rates at the design ride height: what the estimators are designed for.
  VehicleParams vehicle{};
  generated::PitchExtraParams extra{};  ///< pitch inertias at the design payload, fifth-wheel height
  TruckSensorGeometry geometry{};
  PayloadParams design_payload{};       ///< the part of vehicle.semitrailer that is payload (centred)
  double max_payload_kg = 0.0;          ///< the semitrailer's rated payload
  RideHeightCalibration calibration{};
};

/// The reference combination (reference_vehicle(), Project Chrono's Kraz 64431 and a tri-axle
/// semitrailer) with its 14 t design payload: a 6 t semitrailer (CG 1.30 m high) carrying a
/// 13 m x 2.4 m x 2.2 m load whose CG is 2.443 m high, the two together the 20 t body
/// reference_vehicle() describes (roll 23,904 and pitch 322,240 kg m^2 about their common CG).
/// vehicles/reference.json holds the same numbers (a test keeps them equal).
inline VehicleDescription reference_description() {
  VehicleDescription d;
  d.vehicle = reference_vehicle();
  d.extra = generated::PitchExtraParams{};
  d.geometry = TruckSensorGeometry{};
  d.design_payload = PayloadParams{14000.0, -6.0, 0.0, 2.443, 12367.0, 202813.0};
  d.max_payload_kg = 24000.0;
  return d;
}

/// Two bodies combined (masses, CG, inertias about the common CG by the parallel-axis rule);
/// `sign` -1 removes `part` from `whole` instead.
struct RigidBody {
  double mass_kg, cg_x_m, cg_y_m, cg_height_m, roll_inertia_kgm2, pitch_inertia_kgm2;
};
inline RigidBody combine(const RigidBody& whole, const RigidBody& part, double sign) {
  RigidBody r{};
  r.mass_kg = whole.mass_kg + sign * part.mass_kg;
  if (!(r.mass_kg > 0.0)) return r;
  r.cg_x_m = (whole.mass_kg * whole.cg_x_m + sign * part.mass_kg * part.cg_x_m) / r.mass_kg;
  r.cg_y_m = (whole.mass_kg * whole.cg_y_m + sign * part.mass_kg * part.cg_y_m) / r.mass_kg;
  r.cg_height_m = (whole.mass_kg * whole.cg_height_m + sign * part.mass_kg * part.cg_height_m) / r.mass_kg;
  // Inertia about the common CG: each body's own plus m d^2 from its CG to the common one.
  const auto about = [&](const RigidBody& b, double own_roll, double own_pitch, double& roll, double& pitch) {
    const double dy = b.cg_y_m - r.cg_y_m, dz = b.cg_height_m - r.cg_height_m, dx = b.cg_x_m - r.cg_x_m;
    roll = own_roll + b.mass_kg * (dy * dy + dz * dz);
    pitch = own_pitch + b.mass_kg * (dx * dx + dz * dz);
  };
  double wr, wp, pr, pp;
  about(whole, whole.roll_inertia_kgm2, whole.pitch_inertia_kgm2, wr, wp);
  about(part, part.roll_inertia_kgm2, part.pitch_inertia_kgm2, pr, pp);
  if (sign > 0.0) {
    r.roll_inertia_kgm2 = wr + pr;
    r.pitch_inertia_kgm2 = wp + pp;
  } else {
    // whole = rest + part about whole's CG: rest's own = I_whole - I_part(about whole CG) - m_rest d_rest^2.
    const double dyw = part.cg_y_m - whole.cg_y_m, dzw = part.cg_height_m - whole.cg_height_m, dxw = part.cg_x_m - whole.cg_x_m;
    const double roll_rest_about_whole = whole.roll_inertia_kgm2 - (part.roll_inertia_kgm2 + part.mass_kg * (dyw * dyw + dzw * dzw));
    const double pitch_rest_about_whole = whole.pitch_inertia_kgm2 - (part.pitch_inertia_kgm2 + part.mass_kg * (dxw * dxw + dzw * dzw));
    const double dy = r.cg_y_m - whole.cg_y_m, dz = r.cg_height_m - whole.cg_height_m, dx = r.cg_x_m - whole.cg_x_m;
    r.roll_inertia_kgm2 = roll_rest_about_whole - r.mass_kg * (dy * dy + dz * dz);
    r.pitch_inertia_kgm2 = pitch_rest_about_whole - r.mass_kg * (dx * dx + dz * dz);
  }
  return r;
}

/// The empty semitrailer: the description's semitrailer without its design payload.
inline RigidBody semitrailer_tare(const VehicleDescription& d) {
  const RigidBody whole{d.vehicle.semitrailer.mass_kg, d.vehicle.semitrailer.cg_x_m, 0.0,
                        d.vehicle.semitrailer.cg_height_m, d.vehicle.semitrailer.roll_inertia_kgm2,
                        d.extra.semitrailer_pitch_inertia_kgm2};
  const PayloadParams& p = d.design_payload;
  return combine(whole, RigidBody{p.mass_kg, p.cg_x_m, p.cg_y_m, p.cg_height_m, p.roll_inertia_kgm2, p.pitch_inertia_kgm2},
                 -1.0);
}

/// The force change of a spring described at the design ride height (rate k there, rising by k
/// over p of compression, never below half of k: VehicleParams and the estimators' progressive
/// spring) when it is compressed by c (m, negative = extended) from the design ride height.
inline double spring_force_change_N(double k_N_per_m, double p_m, double c_m) {
  if (!(p_m > 0.0)) return k_N_per_m * c_m;
  const double c_lim = -0.5 * p_m;
  if (c_m >= c_lim) return k_N_per_m * (c_m + c_m * c_m / (2.0 * p_m));
  return k_N_per_m * (c_lim + c_lim * c_lim / (2.0 * p_m)) + 0.5 * k_N_per_m * (c_m - c_lim);
}

/// The compression from the design ride height at which spring_force_change_N gives dF (its
/// inverse; the characteristic rises monotonically).
inline double spring_compression_for_N(double k_N_per_m, double p_m, double dF_N) {
  if (!(k_N_per_m > 0.0)) return 0.0;
  if (!(p_m > 0.0)) return dF_N / k_N_per_m;
  const double c_lim = -0.5 * p_m;
  const double f_lim = spring_force_change_N(k_N_per_m, p_m, c_lim);
  if (dF_N < f_lim) return c_lim + (dF_N - f_lim) / (0.5 * k_N_per_m);
  // k (c + c^2 / 2p) = dF  ->  c = p (-1 + sqrt(1 + 2 dF / (k p))).
  return p_m * (-1.0 + std::sqrt(1.0 + 2.0 * dF_N / (k_N_per_m * p_m)));
}

/// The description's vehicle with the calibration's spring-rate scales applied.
inline VehicleParams calibrated_vehicle(const VehicleDescription& d) {
  VehicleParams v = d.vehicle;
  for (int j = 0; j < kAxleCount; ++j) v.axle[j].spring_rate_N_per_m *= d.calibration.spring_rate_scale[j];
  return v;
}

/// Each lumped wheel station's spring compression at the design payload from the unladen datum
/// (m): the design statics against those of the empty combination, through the (calibrated)
/// spring characteristic.
struct DatumCompression {
  double station_m[kWheelCount];
};
inline DatumCompression design_compression_from_datum(const VehicleDescription& d) {
  const VehicleParams design = calibrated_vehicle(d);
  VehicleParams empty = design;
  const RigidBody tare = semitrailer_tare(d);
  empty.semitrailer.mass_kg = tare.mass_kg;
  empty.semitrailer.cg_x_m = tare.cg_x_m;
  empty.semitrailer.cg_height_m = tare.cg_height_m;
  const StaticLoads sd = static_loads(design), se = static_loads(empty);
  DatumCompression out{};
  for (int i = 0; i < kWheelCount; ++i) {
    const AxleParams& a = design.axle[axle_of(i)];
    // The empty position is an extension of the design's by the force the payload adds.
    out.station_m[i] = -spring_compression_for_N(a.spring_rate_N_per_m, a.spring_progression_m, se.spring_N[i] - sd.spring_N[i]);
  }
  return out;
}

/// What is wrong with a description, naming the field (nullptr: usable). Ranges are those of a
/// road vehicle: they catch a corrupt or mistyped record, not a subtly wrong one.
inline const char* description_problem(const VehicleDescription& d) {
  const auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  const VehicleParams& v = d.vehicle;
  if (!in(v.tractor.mass_kg, 1000, 30000)) return "vehicle: tractor.mass_kg not in 1000..30000";
  if (!in(v.semitrailer.mass_kg, 1000, 60000)) return "vehicle: semitrailer.mass_kg not in 1000..60000";
  if (!in(v.tractor.roll_inertia_kgm2, 100, 1e6) || !in(v.semitrailer.roll_inertia_kgm2, 100, 1e6))
    return "vehicle: a roll_inertia_kgm2 not in 100..1e6";
  if (!in(v.tractor.cg_height_m, 0.3, 3.5) || !in(v.semitrailer.cg_height_m, 0.3, 3.5))
    return "vehicle: a cg_height_m not in 0.3..3.5";
  if (!(v.axle[0].x_m > v.axle[1].x_m && v.axle[1].x_m > v.axle[2].x_m)) return "vehicle: axle groups not front to back";
  if (!in(v.fifth_wheel.x_m, v.axle[2].x_m, v.axle[0].x_m)) return "vehicle: fifth_wheel.x_m not between the axles";
  for (int j = 0; j < kAxleCount; ++j) {
    const AxleParams& a = v.axle[j];
    if (!in(a.half_track_m, 0.5, 1.5)) return "vehicle: an axle's half_track_m not in 0.5..1.5";
    if (!in(a.unsprung_mass_kg, 10, 5000)) return "vehicle: an axle's unsprung_mass_kg not in 10..5000";
    if (!in(a.spring_rate_N_per_m, 1e4, 2e7) || !in(a.tyre_rate_N_per_m, 1e4, 5e7))
      return "vehicle: an axle's spring or tyre rate not in range";
    if (!in(a.spring_progression_m, 0.0, 1.0)) return "vehicle: an axle's spring_progression_m not in 0..1";
    if (!in(a.damper_compression_Ns_per_m, 0, 1e6) || !in(a.damper_rebound_Ns_per_m, 0, 1e6))
      return "vehicle: an axle's damper not in 0..1e6";
    if (!in(d.calibration.spring_rate_scale[j], 0.5, 2.0)) return "calibration: spring_rate_scale not in 0.5..2";
  }
  if (!in(d.extra.tractor_pitch_inertia_kgm2, 100, 1e7) || !in(d.extra.semitrailer_pitch_inertia_kgm2, 100, 1e8))
    return "vehicle: a pitch_inertia_kgm2 not in range";
  for (double o : d.calibration.offset_m)
    if (!in(o, -0.2, 0.2)) return "calibration: a ride-height offset_m not in -0.2..0.2";
  if (const char* g = geometry_problem(d.geometry)) return g;
  const PayloadParams& p = d.design_payload;
  if (!in(p.mass_kg, 0.0, v.semitrailer.mass_kg - 500.0)) return "design_payload: mass_kg not below the semitrailer's mass";
  if (!in(d.max_payload_kg, p.mass_kg, 60000)) return "max_payload_kg below the design payload or above 60000";
  if (p.cg_y_m != 0.0) return "design_payload: cg_y_m must be 0 (the design is symmetric)";
  if (!in(p.cg_x_m, v.axle[2].x_m - 8.0, v.fifth_wheel.x_m + 2.0)) return "design_payload: cg_x_m not on the semitrailer";
  if (!in(p.cg_height_m, 0.5, 4.5)) return "design_payload: cg_height_m not in 0.5..4.5";
  const RigidBody tare = semitrailer_tare(d);
  if (!(tare.mass_kg >= 500.0 && tare.roll_inertia_kgm2 > 0.0 && tare.pitch_inertia_kgm2 > 0.0))
    return "design_payload: larger than the semitrailer it is part of (tare mass or inertia not positive)";
  return nullptr;
}

}  // namespace wheelload::observer
