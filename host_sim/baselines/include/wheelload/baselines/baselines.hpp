#pragma once
/// The estimators the sliding-mode observer is compared with, behind the harness's Estimator
/// interface so that every estimator runs through the same harness::run() on the same runs.
///
///  - direct: the seed's eq. 5 on the raw measured q, no observer (no velocity, so no damping
///    term): the load a user gets without any estimator. Its reported q' is the backward
///    difference of y, what "differentiating the sensor" would give (not used for its loads).
///  - ekf: an extended Kalman filter on the same 8-dof model (ekf.hpp), tuned by the rule of
///    EkfTuning from the scenario's sensor datasheet.
#include <memory>

#include "wheelload/harness/simulation.hpp"
#include "wheelload/observer/vehicle_params.hpp"
#include "wheelload/scenario/scenario.hpp"

namespace wheelload::baselines {

/// The EKF's tuning rule. R = diag(sigma_i^2 + quantum_i^2 / 12) from the datasheet (the
/// nominal sigma, whatever the run's noise switch says: like the observer, the filter is designed
/// for the sensors it is sold with). Q: a white acceleration of sigma_a,i = omega_Q^2 sigma_i on
/// each coordinate, which would give a double integrator the Kalman bandwidth omega_Q
/// (Butterworth poles); omega_Q = 2 pi process_bandwidth_hz is the one knob.
struct EkfTuning {
  /// Chosen once by `wheelload-ekf-sweep` (the default scenario on the 8-dof plant, sensor noise
  /// on: the value with the lowest mean wheel-load RMS error), then fixed (docs/results.md).
  double process_bandwidth_hz = 1.0;
  /// P0: position sigma = the scenario's initial error (at least the sensor sigma); velocity
  /// sigma as below (the plant starts at rest; the filter starts at q' = 0).
  double initial_rate_sigma_mps = 0.05;
  double initial_roll_rate_sigma_radps = 0.02;
};

EkfTuning default_ekf_tuning();

/// The EKF, started like the observer: at the first measurement plus the scenario's initial errors.
std::unique_ptr<harness::Estimator> make_ekf_estimator(const scenario::Scenario& s, const observer::VehicleParams& p,
                                                       const EkfTuning& tuning = default_ekf_tuning());

/// The direct algebraic estimate (eq. 5 on raw y).
std::unique_ptr<harness::Estimator> make_direct_estimator(const scenario::Scenario& s, const observer::VehicleParams& p);

}  // namespace wheelload::baselines
