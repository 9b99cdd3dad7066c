#pragma once
/// The heavy-vehicle model of the seed, eq. (1): M(q) q'' + C(q,q') q' + K(q) = Fg, derived with
/// Lagrange's equations in docs/model.md, for one or two sprung bodies.
///
///  - VehicleModel<S, 1>: the seed's 8-dof model, q = [q1..q6, z, theta]: the tractor and the
///    semitrailer move as one sprung body in heave and roll. This is what the observer runs.
///  - VehicleModel<S, 2>: 10 dof, q = [q1..q6, z, theta, z_t, theta_t]: the semitrailer has its own
///    heave and roll, coupled to the tractor at the fifth wheel. The plant simulator runs it.
///
/// Coordinates are deviations from static equilibrium on a flat road. q_i (m) is the suspension
/// extension of wheel station i (positive = rebound, ride height up); z (m) the heave of a body's
/// roll axis, positive up; theta (rad) its roll about +x (x forward, y left, z up, ISO 8855):
/// positive theta lifts the left side. Generic over the scalar S (float on a Cortex-M4F,
/// double on the host); fixed-size Eigen only, no heap, no I/O, no exceptions.
#include <cmath>

#include <Eigen/Core>

#include "wheelload/observer/vehicle_params.hpp"

namespace wheelload::observer {

template <typename S>
using WheelVector = Eigen::Matrix<S, kWheelCount, 1>;

/// External inputs of the model at one instant.
template <typename S>
struct ModelInputs {
  WheelVector<S> road_m = WheelVector<S>::Zero();          ///< road elevation u_i under each wheel
  WheelVector<S> road_rate_mps = WheelVector<S>::Zero();   ///< du_i/dt
  S lateral_accel_mps2 = S(0);  ///< centripetal acceleration, +y (a left turn is positive)
};

template <typename S, int NB>
class VehicleModel {
  static_assert(NB == 1 || NB == 2, "one body (seed's 8-dof) or two bodies (tractor + semitrailer)");

 public:
  static constexpr int kBodies = NB;
  static constexpr int kDof = kWheelCount + 2 * NB;
  using Scalar = S;
  using Vector = Eigen::Matrix<S, kDof, 1>;
  using Matrix = Eigen::Matrix<S, kDof, kDof>;
  using Inputs = ModelInputs<S>;

  /// Index of a body's heave and roll in q.
  static constexpr int heave_index(int body) { return kWheelCount + 2 * body; }
  static constexpr int roll_index(int body) { return kWheelCount + 2 * body + 1; }

  /// Builds the model from the shared parameter set. With NB == 1 the two bodies are merged
  /// into one rigid sprung body with the same mass, centre-of-gravity height and roll inertia
  /// about the roll axis (the rigid-coupling limit of the two-body model).
  explicit VehicleModel(const VehicleParams& p) {
    const StaticLoads st = static_loads(p);
    const double h0 = p.tractor.cg_height_m - p.roll_axis_height_m;
    const double h1 = p.semitrailer.cg_height_m - p.roll_axis_height_m;
    if constexpr (NB == 1) {
      const double m = p.tractor.mass_kg + p.semitrailer.mass_kg;
      const double h = (p.tractor.mass_kg * h0 + p.semitrailer.mass_kg * h1) / m;
      // Roll inertia about the common roll axis is additive; shift back to the merged CG.
      const double i_axis = p.tractor.roll_inertia_kgm2 + p.tractor.mass_kg * h0 * h0 +
                            p.semitrailer.roll_inertia_kgm2 + p.semitrailer.mass_kg * h1 * h1;
      set_body(0, m, i_axis - m * h * h, h);
    } else {
      set_body(0, p.tractor.mass_kg, p.tractor.roll_inertia_kgm2, h0);
      set_body(1, p.semitrailer.mass_kg, p.semitrailer.roll_inertia_kgm2, h1);
      k5_ = S(p.fifth_wheel.vertical_rate_N_per_m);
      c5_ = S(p.fifth_wheel.vertical_damping_Ns_per_m);
      k5r_ = S(p.fifth_wheel.roll_rate_Nm_per_rad);
      c5r_ = S(p.fifth_wheel.roll_damping_Nms_per_rad);
    }
    g_ = S(p.gravity_mps2);
    for (int i = 0; i < kWheelCount; ++i) {
      const AxleParams& a = p.axle[axle_of(i)];
      y_[i] = S(side_sign(i) * a.half_track_m);
      mw_[i] = S(a.unsprung_mass_kg);
      ks_[i] = S(a.spring_rate_N_per_m);
      cp_[i] = S(a.spring_progression_m);
      cc_[i] = S(a.damper_compression_Ns_per_m);
      cr_[i] = S(a.damper_rebound_Ns_per_m);
      kt_[i] = S(a.tyre_rate_N_per_m);
      ct_[i] = S(a.tyre_damping_Ns_per_m);
      static_load_[i] = S(st.wheel_N[i]);
      body_[i] = (NB == 1) ? 0 : a.body;
    }
    for (int j = 0; j < kAxleCount; ++j) {
      // Quasi-static load transfer that bypasses the springs: the sprung mass's lateral force
      // enters the axle at the roll axis, the unsprung mass's at the wheel centre (docs/model.md).
      const double unsprung_kg = 2.0 * p.axle[j].unsprung_mass_kg;
      const double sprung_share_kg = st.axle_equivalent_mass_kg[j] - unsprung_kg;
      axle_couple_per_accel_[j] = S((sprung_share_kg * p.roll_axis_height_m +
                                     unsprung_kg * p.wheel_centre_height_m) /
                                    (2.0 * p.axle[j].half_track_m));
    }
  }

  /// Vertical displacement of wheel i from static (m): z_b + y_i sin(theta_b) - q_i.
  S wheel_displacement_m(const Vector& q, int i) const {
    const int b = body_[i];
    return q[heave_index(b)] + y_[i] * std::sin(q[roll_index(b)]) - q[i];
  }
  /// Its rate (m/s).
  S wheel_velocity_mps(const Vector& q, const Vector& qd, int i) const {
    const int b = body_[i];
    return qd[heave_index(b)] + y_[i] * std::cos(q[roll_index(b)]) * qd[roll_index(b)] - qd[i];
  }

  /// Tyre vertical force of wheel i (N), eq. (4) with tyre damping: F_ci + k_i (u_i - z_ri)
  /// + c_i (u_i' - z_ri'), and zero when the tyre leaves the road (it cannot pull).
  S tyre_load_N(const Vector& q, const Vector& qd, const Inputs& in, int i) const {
    const S f = static_load_[i] + tyre_load_change_N(q, qd, in, i);
    return f > S(0) ? f : S(0);
  }

  /// M(q): symmetric positive definite for every q.
  Matrix mass_matrix(const Vector& q) const {
    Matrix m = Matrix::Zero();
    for (int b = 0; b < NB; ++b) {
      const int iz = heave_index(b), it = roll_index(b);
      const S s = std::sin(q[it]);
      m(iz, iz) += mb_[b];
      m(iz, it) += -mb_[b] * hb_[b] * s;
      m(it, iz) += -mb_[b] * hb_[b] * s;
      m(it, it) += mb_[b] * hb_[b] * hb_[b] + ib_[b];
    }
    for (int i = 0; i < kWheelCount; ++i) {
      // Wheel mass m_i moves with J_i q', J_i = (dz_w/dq_i, dz_w/dz_b, dz_w/dtheta_b) = (-1, 1, y_i cos).
      const int b = body_[i];
      const int idx[3] = {i, heave_index(b), roll_index(b)};
      const S jac[3] = {S(-1), S(1), y_[i] * std::cos(q[roll_index(b)])};
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) m(idx[r], idx[c]) += mw_[i] * jac[r] * jac[c];
      }
    }
    return m;
  }

  /// Centripetal and Coriolis terms h(q, q') of the Lagrangian (part of C(q,q') q' in eq. 1).
  Vector coriolis_N(const Vector& q, const Vector& qd) const {
    Vector h = Vector::Zero();
    for (int b = 0; b < NB; ++b) {
      const S w = qd[roll_index(b)];
      h[heave_index(b)] += -mb_[b] * hb_[b] * std::cos(q[roll_index(b)]) * w * w;
    }
    for (int i = 0; i < kWheelCount; ++i) {
      const int b = body_[i];
      const S th = q[roll_index(b)], w = qd[roll_index(b)];
      const S a = -mw_[i] * y_[i] * std::sin(th) * w * w;  // m_i * (dJ_i/dt q')
      h[i] += -a;
      h[heave_index(b)] += a;
      h[roll_index(b)] += a * y_[i] * std::cos(th);
    }
    return h;
  }

  /// All applied generalized forces Q = Fg - C_d q' - K(q), where C_d is the suspension, tyre and
  /// coupling damping and K the springs, tyres and gravity (static preloads cancel exactly
  /// against gravity, so Q(0, 0, flat road) = 0). Includes the tyre lift-off limit.
  Vector generalized_force_N(const Vector& q, const Vector& qd, const Inputs& in) const {
    Vector f = Vector::Zero();
    for (int i = 0; i < kWheelCount; ++i) {
      const int b = body_[i];
      const S th = q[roll_index(b)];
      // Tyre force change, limited so that the total tyre force stays >= 0.
      S dft = tyre_load_change_N(q, qd, in, i);
      if (dft < -static_load_[i]) dft = -static_load_[i];
      const S couple = S(side_sign(i)) * axle_couple_per_accel_[axle_of(i)] * in.lateral_accel_mps2;
      const S on_wheel = dft + couple;  // upward force on the wheel mass beyond its static load
      f[i] += suspension_force_change_N(q[i], qd[i], i) - on_wheel;
      f[heave_index(b)] += on_wheel;
      f[roll_index(b)] += on_wheel * y_[i] * std::cos(th);
    }
    for (int b = 0; b < NB; ++b) {
      const S th = q[roll_index(b)];
      // Gravity's destabilising pendulum moment and the lateral d'Alembert force at the CG.
      f[roll_index(b)] += mb_[b] * hb_[b] * (g_ * std::sin(th) + in.lateral_accel_mps2 * std::cos(th));
    }
    if constexpr (NB == 2) {
      const S dz = q[heave_index(1)] - q[heave_index(0)];
      const S dzd = qd[heave_index(1)] - qd[heave_index(0)];
      const S up_on_trailer = -k5_ * dz - c5_ * dzd;
      f[heave_index(1)] += up_on_trailer;
      f[heave_index(0)] -= up_on_trailer;
      const S dth = q[roll_index(1)] - q[roll_index(0)];
      const S dthd = qd[roll_index(1)] - qd[roll_index(0)];
      const S moment_on_trailer = -k5r_ * dth - c5r_ * dthd;
      f[roll_index(1)] += moment_on_trailer;
      f[roll_index(0)] -= moment_on_trailer;
    }
    return f;
  }

  /// q'' = M(q)^-1 (Q - h). Solved through the structure of M: the wheel coordinates are
  /// relative, so the Schur complement of the wheel block is each body's own 2x2 inertia;
  /// O(dof) work, no factorisation (docs/model.md, "Solving for q''").
  Vector accelerations(const Vector& q, const Vector& qd, const Inputs& in) const {
    const Vector r = generalized_force_N(q, qd, in) - coriolis_N(q, qd);
    return solve_mass(q, r);
  }

  /// Solves M(q) a = r with the structure above.
  Vector solve_mass(const Vector& q, const Vector& r) const {
    Vector a;
    S cth[NB];
    for (int b = 0; b < NB; ++b) {
      const int iz = heave_index(b), it = roll_index(b);
      const S s = std::sin(q[it]);
      cth[b] = std::cos(q[it]);
      S rz = r[iz], rt = r[it];
      for (int i = 0; i < kWheelCount; ++i) {
        if (body_[i] != b) continue;
        rz += r[i];
        rt += r[i] * y_[i] * cth[b];
      }
      // 2x2 body inertia [[m, -m h s], [-m h s, m h^2 + I]]: determinant m (I + m h^2 c^2) > 0.
      const S a11 = mb_[b], a12 = -mb_[b] * hb_[b] * s, a22 = mb_[b] * hb_[b] * hb_[b] + ib_[b];
      const S det = a11 * a22 - a12 * a12;
      a[iz] = (a22 * rz - a12 * rt) / det;
      a[it] = (a11 * rt - a12 * rz) / det;
    }
    for (int i = 0; i < kWheelCount; ++i) {
      const int b = body_[i];
      a[i] = r[i] / mw_[i] + a[heave_index(b)] + y_[i] * cth[b] * a[roll_index(b)];
    }
    return a;
  }

  /// Kinetic energy (J): 1/2 q'^T M(q) q'.
  S kinetic_energy_J(const Vector& q, const Vector& qd) const { return S(0.5) * qd.dot(mass_matrix(q) * qd); }

  /// Potential energy (J) relative to static equilibrium on a flat road, with no lateral
  /// acceleration: springs, tyres (while in contact), gravity, fifth-wheel coupling.
  S potential_energy_J(const Vector& q) const {
    S v = S(0);
    for (int i = 0; i < kWheelCount; ++i) {
      v += spring_energy_J(-q[i], i);
      const S dz = wheel_displacement_m(q, i);
      v += S(0.5) * kt_[i] * dz * dz;
    }
    for (int b = 0; b < NB; ++b) v += mb_[b] * g_ * hb_[b] * (std::cos(q[roll_index(b)]) - S(1));
    if constexpr (NB == 2) {
      const S dz = q[heave_index(1)] - q[heave_index(0)];
      const S dth = q[roll_index(1)] - q[roll_index(0)];
      v += S(0.5) * (k5_ * dz * dz + k5r_ * dth * dth);
    }
    return v;
  }

  /// Static tyre load F_ci of wheel i (N).
  S static_load_N(int i) const { return static_load_[i]; }
  /// Lateral position of wheel station i (m, + left).
  S lateral_position_m(int i) const { return y_[i]; }
  /// Body a wheel station hangs from (0 tractor / merged body, 1 semitrailer).
  int body_of_wheel(int i) const { return body_[i]; }
  S body_mass_kg(int b) const { return mb_[b]; }
  S body_cg_above_roll_axis_m(int b) const { return hb_[b]; }
  S body_roll_inertia_kgm2(int b) const { return ib_[b]; }
  S unsprung_mass_kg(int i) const { return mw_[i]; }
  S gravity_mps2() const { return g_; }

  /// Suspension force change from static (N, compression positive) at extension q (m) and
  /// extension rate qd (m/s): progressive spring and asymmetric damper.
  S suspension_force_change_N(S q, S qd, int i) const {
    const S c = -q, cd = -qd;
    return spring_force_change_N(c, i) + (cd > S(0) ? cc_[i] : cr_[i]) * cd;
  }

 private:
  void set_body(int b, double mass, double inertia, double h) {
    mb_[b] = S(mass);
    ib_[b] = S(inertia);
    hb_[b] = S(h);
  }

  S tyre_load_change_N(const Vector& q, const Vector& qd, const Inputs& in, int i) const {
    return kt_[i] * (in.road_m[i] - wheel_displacement_m(q, i)) +
           ct_[i] * (in.road_rate_mps[i] - wheel_velocity_mps(q, qd, i));
  }

  // Progressive spring: rate k (1 + c / c_p) for compression c >= -c_p / 2 from static, and a
  // constant rate k / 2 beyond, so the rate never vanishes in deep rebound.
  S spring_force_change_N(S c, int i) const {
    if (cp_[i] <= S(0)) return ks_[i] * c;
    const S c_lim = S(-0.5) * cp_[i];
    if (c >= c_lim) return ks_[i] * (c + c * c / (S(2) * cp_[i]));
    const S f_lim = ks_[i] * (c_lim + c_lim * c_lim / (S(2) * cp_[i]));
    return f_lim + S(0.5) * ks_[i] * (c - c_lim);
  }
  S spring_energy_J(S c, int i) const {
    if (cp_[i] <= S(0)) return S(0.5) * ks_[i] * c * c;
    const S c_lim = S(-0.5) * cp_[i];
    const auto g = [&](S x) { return ks_[i] * (S(0.5) * x * x + x * x * x / (S(6) * cp_[i])); };
    if (c >= c_lim) return g(c);
    const S f_lim = ks_[i] * (c_lim + c_lim * c_lim / (S(2) * cp_[i]));
    const S d = c - c_lim;
    return g(c_lim) + f_lim * d + S(0.25) * ks_[i] * d * d;
  }

  S mb_[NB]{}, ib_[NB]{}, hb_[NB]{};
  S y_[kWheelCount]{}, mw_[kWheelCount]{}, ks_[kWheelCount]{}, cp_[kWheelCount]{};
  S cc_[kWheelCount]{}, cr_[kWheelCount]{}, kt_[kWheelCount]{}, ct_[kWheelCount]{};
  S static_load_[kWheelCount]{};
  int body_[kWheelCount]{};
  S axle_couple_per_accel_[kAxleCount]{};
  S g_ = S(9.81);
  S k5_ = S(0), c5_ = S(0), k5r_ = S(0), c5r_ = S(0);
};

}  // namespace wheelload::observer
