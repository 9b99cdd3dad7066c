#pragma once
/// The plant simulator: the truth the observer is measured against. It integrates the shared
/// vehicle model (firmware/observer/vehicle_model.hpp) with classical RK4 at the plant rate.
/// The default plant is the two-body (10-dof) model, richer than the observer's 8-dof one:
/// the semitrailer has its own heave and roll, coupled to the tractor at the fifth wheel.
/// The one-body plant is exactly the observer's model, to check the observer's theory alone.
#include <memory>
#include <string>

#include "wheelload/observer/vehicle_model.hpp"

namespace wheelload::plant {

using observer::kWheelCount;
using observer::ModelInputs;
using observer::VehicleModel;
using observer::VehicleParams;

/// The plant's models by name: "8dof" (the observer's own model) and "10dof" (with the
/// semitrailer's own heave and roll).
enum class PlantKind { kEightDof, kTenDof };
PlantKind parse_plant_kind(const std::string& name);  ///< throws std::invalid_argument
const char* plant_kind_name(PlantKind kind);

/// What the vehicle's sensors can see and what the truth holds, at one instant.
struct PlantOutputs {
  /// The seed's measured y = [q1..q6, z, theta] of the tractor (m, m, rad).
  Eigen::Matrix<double, 8, 1> measured_q;
  Eigen::Matrix<double, 8, 1> measured_qd;  ///< its true rates (for error statistics only)
  observer::WheelVector<double> load_N;     ///< true tyre loads
  observer::WheelVector<double> wheel_displacement_m;  ///< true wheel vertical displacements
  double semitrailer_heave_m = 0.0;  ///< equal to the tractor's in the 8-dof plant
  double semitrailer_roll_rad = 0.0;
};

/// A plant of either kind behind one interface, so the harness need not know which runs.
class Plant {
 public:
  using Inputs = ModelInputs<double>;
  virtual ~Plant() = default;
  virtual PlantKind kind() const = 0;
  virtual int dof() const = 0;
  /// Advances the state by dt_s with classical RK4; inputs(t) gives the inputs at any t.
  /// The inputs are taken at t, t + dt/2 and t + dt as RK4 requires.
  template <class InputFn>
  void advance(double t_s, double dt_s, InputFn&& inputs) {
    const Inputs a = inputs(t_s), b = inputs(t_s + 0.5 * dt_s), c = inputs(t_s + dt_s);
    rk4(dt_s, a, b, c);
  }
  /// Sets the state to static equilibrium on a flat road plus a tractor-body offset (heave m,
  /// roll rad), at rest.
  virtual void reset(double heave_m = 0.0, double roll_rad = 0.0) = 0;
  /// Sets the state to rest in the static equilibrium of the plant's own model under `in`: the
  /// road elevation under each wheel and the lateral acceleration, held constant (the rates in
  /// `in` are ignored: at rest nothing moves). This is where a truck standing on that road sits,
  /// so its true loads sum to its weight from the first instant. Solved by Newton's method on
  /// the generalized forces (gravity, springs, tyres with their lift-off limit, fifth wheel).
  /// Throws std::runtime_error naming the worst residual when no equilibrium is found (a lateral
  /// acceleration past the rollover threshold has none; a road far out of range may not).
  virtual void start_at_rest(const Inputs& in) = 0;
  /// The generalized accelerations q'' of the present state under `in` (the model's unit per
  /// coordinate per s^2): 0 at an equilibrium.
  virtual Eigen::VectorXd accelerations(const Inputs& in) const = 0;
  virtual PlantOutputs outputs(const Inputs& in) const = 0;
  /// Total mechanical energy (J) relative to static equilibrium (tests: conservation).
  virtual double energy_J() const = 0;

 protected:
  virtual void rk4(double dt_s, const Inputs& start, const Inputs& mid, const Inputs& end) = 0;
};

std::unique_ptr<Plant> make_plant(PlantKind kind, const VehicleParams& params);

}  // namespace wheelload::plant
