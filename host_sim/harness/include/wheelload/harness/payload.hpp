#pragma once
/// The scenario's payload (scenario::PayloadSpec, JSON plant.payload / plant.payload_fraction)
/// resolved against a vehicle description: each field not given is the design payload's.
#include <string>

#include "wheelload/observer/vehicle_description.hpp"
#include "wheelload/plant/loaded_truck.hpp"
#include "wheelload/scenario/scenario.hpp"

namespace wheelload::harness {

/// The payload `spec` describes on `v`'s semitrailer (no range check: plant::payload_problem).
inline observer::PayloadParams resolve_payload(const scenario::PayloadSpec& spec, const observer::VehicleDescription& v) {
  observer::PayloadParams p = spec.fraction ? plant::design_payload_fraction(v, *spec.fraction) : v.design_payload;
  if (spec.mass_kg) p.mass_kg = *spec.mass_kg;
  if (spec.cg_x_m) p.cg_x_m = *spec.cg_x_m;
  if (spec.cg_y_m) p.cg_y_m = *spec.cg_y_m;
  if (spec.cg_height_m) p.cg_height_m = *spec.cg_height_m;
  if (spec.roll_inertia_kgm2) p.roll_inertia_kgm2 = *spec.roll_inertia_kgm2;
  if (spec.pitch_inertia_kgm2) p.pitch_inertia_kgm2 = *spec.pitch_inertia_kgm2;
  return p;
}

/// The truck plant's description for a run: `v` with the scenario's payload, simulated with
/// `plant_params` (v.vehicle, or perturbed: plant_parameters). Throws scenario::ScenarioError
/// "SOURCE: plant.payload.FIELD: what" for a payload the description cannot carry.
inline plant::TruckDescription loaded_truck_for(const scenario::Scenario& s, const observer::VehicleDescription& v,
                                                const observer::VehicleParams& plant_params) {
  const observer::PayloadParams p = resolve_payload(s.payload, v);
  const std::string where = s.payload.fraction ? "plant.payload_fraction (payload)" : "plant.payload";
  const std::string bad = plant::payload_problem(v, p, where);
  if (!bad.empty()) throw scenario::ScenarioError((s.source.empty() ? s.name : s.source) + ": " + bad);
  return plant::describe_loaded_truck(v, plant_params, p, where);
}

}  // namespace wheelload::harness
