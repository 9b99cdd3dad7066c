#pragma once
/// The estimators the harness can drive: the observer in this process, the firmware application
/// behind the in-memory bus, or a wheelload-ecu on a CAN bus (docs/outputs.md, --estimator).
#include <memory>

#include "wheelload/hal/can_bus.hpp"
#include "wheelload/harness/types.hpp"
#include "wheelload/observer/vehicle_description.hpp"
#include "wheelload/observer/vehicle_params.hpp"
#include "wheelload/scenario/scenario.hpp"

namespace wheelload::harness {

/// The sliding-mode observer in this process, tuned by the rule of docs/model.md from the
/// scenario's sensor specification and started with its initial error: on the seed's 8-dof
/// model (observer.model = "8dof"), or on the 10-dof model with measured semitrailer heave
/// and roll (observer.model = "10dof", the remedy for the semitrailer's own roll).
std::unique_ptr<Estimator> make_observer_estimator(const scenario::Scenario& s, const observer::VehicleParams& p);

/// The firmware application (float, as on the Cortex-M4F) in this process behind the in-memory
/// CAN bus: the sensor frames go in, the load frames come out and are scored. What the demo runs.
/// With a `sensor_frame_sink`, every sensor frame sent also goes there, stamped with
/// kRecordEpochUs + the simulated time (record_bus.hpp; wheelload-sim --record).
std::unique_ptr<Estimator> make_inprocess_ecu_estimator(const scenario::Scenario& s, const observer::VehicleParams& p,
                                                        hal::CanBus* sensor_frame_sink = nullptr);
/// The same on the vehicle `d` describes (calibrated_vehicle(d), its geometry and pitch
/// parameters: wheelload-sim --vehicle).
std::unique_ptr<Estimator> make_inprocess_ecu_estimator(const scenario::Scenario& s, const observer::VehicleDescription& d,
                                                        hal::CanBus* sensor_frame_sink = nullptr);

/// The firmware on the far end of `bus` (a wheelload-ecu on vcan0 or can0). The harness sends
/// each sample's frames and, on output periods, waits (up to timeout_s of wall time) for the
/// ECU's load frames, so the run is in lockstep with a sensor-synchronous ECU at any speed.
/// `sensor_frame_sink`: as for make_inprocess_ecu_estimator (only frames the bus accepted).
std::unique_ptr<Estimator> make_remote_ecu_estimator(const scenario::Scenario& s, hal::CanBus& bus, double timeout_s,
                                                     hal::CanBus* sensor_frame_sink = nullptr);

}  // namespace wheelload::harness
