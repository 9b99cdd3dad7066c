#include "wheelload/plant/loaded_truck.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace wheelload::plant {
namespace {

bool same_payload(const observer::PayloadParams& a, const observer::PayloadParams& b) {
  return a.mass_kg == b.mass_kg && a.cg_x_m == b.cg_x_m && a.cg_y_m == b.cg_y_m && a.cg_height_m == b.cg_height_m &&
         a.roll_inertia_kgm2 == b.roll_inertia_kgm2 && a.pitch_inertia_kgm2 == b.pitch_inertia_kgm2;
}

TruckBody body_of(const observer::RigidBody& r) {
  TruckBody b{r.mass_kg, r.roll_inertia_kgm2, r.pitch_inertia_kgm2, r.cg_x_m, r.cg_height_m};
  b.cg_y_m = r.cg_y_m;
  return b;
}

}  // namespace

observer::PayloadParams design_payload_fraction(const observer::VehicleDescription& v, double fraction) {
  observer::PayloadParams p = v.design_payload;
  p.mass_kg *= fraction;
  p.roll_inertia_kgm2 *= fraction;
  p.pitch_inertia_kgm2 *= fraction;
  return p;
}

std::string payload_problem(const observer::VehicleDescription& v, const observer::PayloadParams& p,
                            const std::string& where) {
  const auto field = [&](const char* name, const std::string& what) { return fmt::format("{}.{}: {}", where, name, what); };
  const auto finite = [](double x) { return std::isfinite(x); };
  if (!finite(p.mass_kg) || p.mass_kg < 0.0) return field("mass_kg", fmt::format("{} kg is not a mass (must be >= 0)", p.mass_kg));
  if (p.mass_kg > v.max_payload_kg) {
    return field("mass_kg", fmt::format("{} kg is above the semitrailer's rated payload (max_payload_kg {} kg)", p.mass_kg,
                                        v.max_payload_kg));
  }
  const double x_lo = v.vehicle.axle[2].x_m - 8.0, x_hi = v.vehicle.fifth_wheel.x_m + 2.0;
  if (!finite(p.cg_x_m) || p.cg_x_m < x_lo || p.cg_x_m > x_hi) {
    return field("cg_x_m", fmt::format("{} m is off the semitrailer (its bed spans {} .. {} m)", p.cg_x_m, x_lo, x_hi));
  }
  if (!finite(p.cg_y_m) || std::abs(p.cg_y_m) > kBedHalfWidth_m) {
    return field("cg_y_m", fmt::format("{} m is off the semitrailer's bed (at most {} m either side)", p.cg_y_m, kBedHalfWidth_m));
  }
  if (!finite(p.cg_height_m) || p.cg_height_m < 0.5 || p.cg_height_m > 4.5) {
    return field("cg_height_m", fmt::format("{} m is not in 0.5 .. 4.5 m above the road", p.cg_height_m));
  }
  if (!finite(p.roll_inertia_kgm2) || p.roll_inertia_kgm2 < 0.0) {
    return field("roll_inertia_kgm2", fmt::format("{} kg m^2 is negative or not finite", p.roll_inertia_kgm2));
  }
  if (!finite(p.pitch_inertia_kgm2) || p.pitch_inertia_kgm2 < 0.0) {
    return field("pitch_inertia_kgm2", fmt::format("{} kg m^2 is negative or not finite", p.pitch_inertia_kgm2));
  }
  return {};
}

TruckDetails details_from(const observer::VehicleDescription& desc) {
  TruckDetails d = reference_truck_details();
  const observer::TruckSensorGeometry& g = desc.geometry;
  int real = 0;
  for (int j = 0; j < observer::kAxleCount; ++j) {
    d.axles_in_group[j] = g.axles_in_group[j];
    d.axle_offsets_m[j] = {0.0, 0.0, 0.0};
    for (int k = 0; k < g.axles_in_group[j] && k < 3 && real < observer::kRealAxleCount; ++k, ++real)
      d.axle_offsets_m[j][k] = g.axle_offset_m[real];
    d.spring_half_spacing_m[j] = g.spring_half_spacing_m[j];
  }
  d.tractor_pitch_inertia_kgm2 = desc.extra.tractor_pitch_inertia_kgm2;
  d.semitrailer_pitch_inertia_kgm2 = desc.extra.semitrailer_pitch_inertia_kgm2;
  d.fifth_wheel_height_m = desc.extra.fifth_wheel_height_m;
  d.sensors.tractor_imu = BodyPoint{g.tractor_imu_x_m, 0.0, g.tractor_imu_height_m};
  d.sensors.semitrailer_imu = BodyPoint{g.semitrailer_imu_x_m, 0.0, g.semitrailer_imu_height_m};
  // The seed's heave feed is read at the tractor's CG (SensorLayout::legacy_heave_x_m).
  d.sensors.legacy_heave_x_m = desc.vehicle.tractor.cg_x_m;
  return d;
}

TruckDetails truck_details(const observer::VehicleDescription& v) { return details_from(v); }

TruckDescription describe_loaded_truck(const observer::VehicleDescription& v, const observer::VehicleParams& plant_params,
                                       const observer::PayloadParams& payload, const std::string& where) {
  if (const char* problem = observer::description_problem(v)) {
    throw std::invalid_argument(fmt::format("vehicle description: {}", problem));
  }
  const std::string bad = payload_problem(v, payload, where);
  if (!bad.empty()) throw std::invalid_argument(bad);

  TruckDescription d = describe_truck(plant_params, truck_details(v));
  // The empty semitrailer of the description, moved as the simulated truck's semitrailer is
  // moved from the description's (nothing moves when plant_params is v.vehicle).
  const observer::BodyParams& described = v.vehicle.semitrailer;
  const observer::BodyParams& simulated = plant_params.semitrailer;
  observer::RigidBody tare = observer::semitrailer_tare(v);
  tare.mass_kg *= simulated.mass_kg / described.mass_kg;
  tare.roll_inertia_kgm2 *= simulated.roll_inertia_kgm2 / described.roll_inertia_kgm2;
  tare.cg_height_m *= simulated.cg_height_m / described.cg_height_m;
  tare.cg_x_m += simulated.cg_x_m - described.cg_x_m;
  d.semitrailer_empty = body_of(tare);
  if (!same_payload(payload, v.design_payload)) {
    // At the design payload the semitrailer stays the parameter set's own (bit for bit: the
    // runs of today); any other payload is added to the empty semitrailer.
    d.semitrailer = payload.mass_kg > 0.0
                        ? body_of(observer::combine(tare,
                                                    observer::RigidBody{payload.mass_kg, payload.cg_x_m, payload.cg_y_m,
                                                                        payload.cg_height_m, payload.roll_inertia_kgm2,
                                                                        payload.pitch_inertia_kgm2},
                                                    1.0))
                        : d.semitrailer_empty;
  }
  return d;
}

}  // namespace wheelload::plant
