#include "wheelload/plant/plant.hpp"

#include <stdexcept>

#include "wheelload/observer/load_estimator.hpp"

namespace wheelload::plant {
namespace {

template <int NB>
class ModelPlant final : public Plant {
  using Model = VehicleModel<double, NB>;
  using Vector = typename Model::Vector;

 public:
  explicit ModelPlant(const VehicleParams& p) : model_(p) { reset(0.0, 0.0); }

  PlantKind kind() const override { return NB == 1 ? PlantKind::kEightDof : PlantKind::kTenDof; }
  int dof() const override { return Model::kDof; }

  void reset(double heave_m, double roll_rad) override {
    q_.setZero();
    qd_.setZero();
    // Offsetting every body moves the whole sprung mass; the wheels stay on the road, so the
    // suspension deflections take up the difference (a physically consistent initial state).
    for (int b = 0; b < NB; ++b) {
      q_[Model::heave_index(b)] = heave_m;
      q_[Model::roll_index(b)] = roll_rad;
    }
    for (int i = 0; i < kWheelCount; ++i) q_[i] = heave_m + model_.lateral_position_m(i) * std::sin(roll_rad);
  }

  PlantOutputs outputs(const Inputs& in) const override {
    PlantOutputs o;
    for (int i = 0; i < 8; ++i) {
      o.measured_q[i] = q_[i];
      o.measured_qd[i] = qd_[i];
    }
    const auto loads = observer::estimate_loads(model_, q_, qd_, in);
    o.load_N = loads.load_N;
    for (int i = 0; i < kWheelCount; ++i) o.wheel_displacement_m[i] = model_.wheel_displacement_m(q_, i);
    o.semitrailer_heave_m = q_[Model::heave_index(NB - 1)];
    o.semitrailer_roll_rad = q_[Model::roll_index(NB - 1)];
    return o;
  }

  double energy_J() const override { return model_.kinetic_energy_J(q_, qd_) + model_.potential_energy_J(q_); }

 protected:
  void rk4(double dt, const Inputs& a, const Inputs& b, const Inputs& c) override {
    const Vector k1q = qd_, k1v = model_.accelerations(q_, qd_, a);
    const Vector q2 = q_ + 0.5 * dt * k1q, v2 = qd_ + 0.5 * dt * k1v;
    const Vector k2q = v2, k2v = model_.accelerations(q2, v2, b);
    const Vector q3 = q_ + 0.5 * dt * k2q, v3 = qd_ + 0.5 * dt * k2v;
    const Vector k3q = v3, k3v = model_.accelerations(q3, v3, b);
    const Vector q4 = q_ + dt * k3q, v4 = qd_ + dt * k3v;
    const Vector k4q = v4, k4v = model_.accelerations(q4, v4, c);
    q_ += (dt / 6.0) * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
    qd_ += (dt / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }

 private:
  Model model_;
  Vector q_, qd_;
};

}  // namespace

PlantKind parse_plant_kind(const std::string& name) {
  if (name == "8dof") return PlantKind::kEightDof;
  if (name == "10dof") return PlantKind::kTenDof;
  throw std::invalid_argument("unknown plant '" + name + "' (expected '8dof' or '10dof')");
}

const char* plant_kind_name(PlantKind kind) { return kind == PlantKind::kEightDof ? "8dof" : "10dof"; }

std::unique_ptr<Plant> make_plant(PlantKind kind, const VehicleParams& params) {
  if (kind == PlantKind::kEightDof) return std::make_unique<ModelPlant<1>>(params);
  return std::make_unique<ModelPlant<2>>(params);
}

}  // namespace wheelload::plant
