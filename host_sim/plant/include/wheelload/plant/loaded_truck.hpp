#pragma once
/// The truck plant's description of a vehicle description (observer::VehicleDescription) carrying
/// a payload: parameter arithmetic only (the empty semitrailer is the description's semitrailer
/// without its design payload, and the payload is added to it by the parallel-axis rule). The
/// plant's model code (truck_*.cpp) sees only the resulting TruckDescription, so it still shares
/// nothing with the observer but numbers (tests/layering, rule 7).
#include <string>

#include "wheelload/observer/vehicle_description.hpp"
#include "wheelload/plant/truck_description.hpp"

namespace wheelload::plant {

/// The design payload scaled by `fraction` (0 = empty, 1 = the design payload): its mass and
/// inertias times the fraction, its CG where the design payload's is (the same load, less
/// dense). No range check: payload_problem() says whether the result fits.
observer::PayloadParams design_payload_fraction(const observer::VehicleDescription& v, double fraction);

/// What is wrong with `payload` on the semitrailer of `v`, as one line naming the field under
/// `where` (e.g. "plant.payload"): a negative or non-finite mass, a mass above max_payload_kg,
/// a CG off the semitrailer's bed (cg_x_m outside the range description_problem() allows the
/// design payload, |cg_y_m| > kBedHalfWidth_m, cg_height_m outside 0.5..4.5 m), a negative
/// inertia. Empty: usable.
inline constexpr double kBedHalfWidth_m = 1.25;  ///< a 2.5 m wide bed (EU maximum width 2.55 m)
std::string payload_problem(const observer::VehicleDescription& v, const observer::PayloadParams& payload,
                            const std::string& where);

/// The truck plant's description of `v` with `payload` on its semitrailer. `plant_params` are
/// the parameters of the simulated truck: v.vehicle, or v.vehicle perturbed
/// (harness::plant_parameters, a truck that differs from its description); the empty
/// semitrailer then takes the perturbed semitrailer's factors (mass, roll inertia and CG
/// height scaled, CG x shifted as the whole semitrailer's) and the payload stays as given.
/// With the design payload the semitrailer is plant_params' own (so runs at the design
/// payload are those of describe_truck(plant_params)); the springs are described there and
/// the ride heights' datum is the empty semitrailer. Throws std::invalid_argument with the
/// problem (the description's or the payload's, naming `where`).
TruckDescription describe_loaded_truck(const observer::VehicleDescription& v, const observer::VehicleParams& plant_params,
                                       const observer::PayloadParams& payload, const std::string& where = "payload");

/// The real-axle details of a description (axle offsets, spring spacings, pitch inertias,
/// fifth-wheel height, IMU positions; the rest as reference_truck_details()).
/// The details of the truck a vehicle description describes (vehicles/*.json): its real axles'
/// offsets, spring spacings, pitch inertias, fifth-wheel height and IMU positions; what the
/// description does not carry (the anti-roll share, the preview sensor, the legacy heave point
/// at the tractor's CG) as reference_truck_details() has it. details_from(reference_description())
/// is reference_truck_details() (a test keeps them equal).
TruckDetails details_from(const observer::VehicleDescription& desc);

TruckDetails truck_details(const observer::VehicleDescription& v);

}  // namespace wheelload::plant
