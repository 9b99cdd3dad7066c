#pragma once
/// How a scenario sets the firmware up: the ECU configuration the harness (and wheelload-replay
/// --scenario) runs the firmware with, the observer's boundary layer and the convergence bands
/// from the sensor specification, and errors that name the scenario field at fault. No plant:
/// wheelload-replay links this without the simulator.
#include <string>

#include "wheelload/app/ecu_app.hpp"
#include "wheelload/harness/types.hpp"
#include "wheelload/scenario/scenario.hpp"

namespace wheelload::harness {

/// The ECU configuration the harness expects the firmware to run for scenario `s` (tick,
/// observer tuning from the sensor specification, start offsets from the initial errors).
app::EcuConfig ecu_config_for(const scenario::Scenario& s);
/// The bands that define convergence: max(3 sigma_actual, quantum, floor) per coordinate,
/// floor 0.1 mm / 0.1 mrad so that a noise-free run has a meaningful band.
Vec8 convergence_band(const scenario::SensorSpec& sensors);
/// The observer's boundary layer (the nominal sensor's 3 sigma, at least its quantum): the
/// observer is designed for the datasheet, whatever the run's noise switch says.
Vec8 observer_boundary_layer(const scenario::SensorSpec& sensors);

/// "FILE: FIELD: " for an error about scenario field `field` ("observer.bandwidth_hz") of `s`,
/// FILE being the file it was read from (Scenario::source) or "scenario 'NAME'" for a built-in.
std::string scenario_field_prefix(const scenario::Scenario& s, const std::string& field);
/// The message for a configuration the firmware refuses (app::config_problem() said `problem`)
/// when it was built from `s` by ecu_config_for(): names the scenario field that set the
/// firmware's field, where one did ("s.json: observer.bandwidth_hz: the firmware cannot run
/// with it: bandwidth_hz not in ...").
std::string config_problem_message(const scenario::Scenario& s, const std::string& problem);

}  // namespace wheelload::harness
