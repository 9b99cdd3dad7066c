#include "wheelload/plant/plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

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

  void start_at_rest(const Inputs& in) override {
    Inputs still = in;
    still.road_rate_mps.setZero();
    const Vector rest = Vector::Zero();
    // First guess: each body lifted and rolled to the mean plane of the road under its wheels,
    // the suspensions at static. Newton's method then balances the forces (at rest the
    // velocity terms vanish, so q'' = 0 is Q(q, 0, u) = 0).
    Vector q = Vector::Zero();
    for (int b = 0; b < NB; ++b) {
      double sum_u = 0.0, sum_y = 0.0, sum_yy = 0.0, sum_yu = 0.0;
      int n = 0;
      for (int i = 0; i < kWheelCount; ++i) {
        if (model_.body_of_wheel(i) != b) continue;
        const double y = model_.lateral_position_m(i);
        sum_u += still.road_m[i];
        sum_y += y;
        sum_yy += y * y;
        sum_yu += y * still.road_m[i];
        ++n;
      }
      const double den = n * sum_yy - sum_y * sum_y;
      const double slope = den > 0.0 ? (n * sum_yu - sum_y * sum_u) / den : 0.0;
      q[Model::heave_index(b)] = (sum_u - slope * sum_y) / n;
      q[Model::roll_index(b)] = std::asin(std::clamp(slope, -0.5, 0.5));
    }

    // The residual in accelerations, so that wheel (m/s^2) and body (rad/s^2) rows compare.
    const auto residual = [&](const Vector& x) { return model_.accelerations(x, rest, still); };
    Vector r = residual(q);
    constexpr int kMaxIterations = 60;
    constexpr double kTolerance_per_s2 = 1e-8;  // m/s^2 or rad/s^2
    for (int it = 0; it < kMaxIterations && r.cwiseAbs().maxCoeff() > kTolerance_per_s2; ++it) {
      // Jacobian by central differences: the model is smooth except at a tyre's lift-off kink,
      // which the backtracking below steps over.
      typename Model::Matrix jac;
      for (int c = 0; c < Model::kDof; ++c) {
        const double h = 1e-7;
        Vector qp = q, qm = q;
        qp[c] += h;
        qm[c] -= h;
        jac.col(c) = (residual(qp) - residual(qm)) / (2.0 * h);
      }
      const Vector step = jac.fullPivLu().solve(-r);
      double scale = 1.0;
      Vector q_next = q + step, r_next = residual(q_next);
      for (int half = 0; half < 30 && !(r_next.norm() < r.norm()); ++half) {
        scale *= 0.5;
        q_next = q + scale * step;
        r_next = residual(q_next);
      }
      if (!(r_next.norm() < r.norm())) break;  // no progress: reported below
      q = q_next;
      r = r_next;
    }
    if (!q.allFinite() || !(r.cwiseAbs().maxCoeff() <= kTolerance_per_s2)) {
      int worst = 0;
      r.cwiseAbs().maxCoeff(&worst);
      static const char* const kNames[] = {"q1", "q2", "q3", "q4", "q5", "q6", "z", "theta", "z_t", "theta_t"};
      throw std::runtime_error("plant: no static equilibrium found for the road and lateral acceleration at the "
                               "start (" + std::string(kNames[worst]) + " still accelerates at " +
                               std::to_string(r[worst]) + (worst == Model::roll_index(NB - 1) || worst == Model::roll_index(0) ? " rad/s^2)" : " m/s^2)"));
    }
    q_ = q;
    qd_.setZero();
  }

  Eigen::VectorXd accelerations(const Inputs& in) const override { return model_.accelerations(q_, qd_, in); }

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
