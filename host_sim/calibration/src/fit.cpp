#include "wheelload/calibration/fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

namespace wheelload::calibration {
namespace {

namespace ob = observer;
constexpr const char* kGroupName[ob::kAxleCount] = {"steer", "drive", "semitrailer"};

/// One sensor's spring as the model sees it: the nominal rate of its axle side (1/n of the
/// group's), and its force at the design payload and with the semitrailer empty.
struct Station {
  int group = 0;
  double rate_N_per_m = 0.0;
  double progression_m = 0.0;
  double unsprung_kg = 0.0;  ///< of the axle side
  double design_N = 0.0;
  double empty_N = 0.0;
};

struct Model {
  Station st[kSensorCount];
  double g = 9.81;
};

Model model_of(const ob::VehicleDescription& d) {
  Model m;
  const ob::VehicleParams design = d.vehicle;
  ob::VehicleParams empty = design;
  const ob::RigidBody tare = ob::semitrailer_tare(d);
  empty.semitrailer.mass_kg = tare.mass_kg;
  empty.semitrailer.cg_x_m = tare.cg_x_m;
  empty.semitrailer.cg_height_m = tare.cg_height_m;
  const ob::StaticLoads sd = ob::static_loads(design), se = ob::static_loads(empty);
  m.g = design.gravity_mps2;
  for (int i = 0; i < kSensorCount; ++i) {
    const int axle = i / 2, side = i % 2;
    const int j = ob::group_of_real_axle(d.geometry, axle);
    const double n = d.geometry.axles_in_group[j];
    const ob::AxleParams& a = design.axle[j];
    Station& s = m.st[i];
    s.group = j;
    s.rate_N_per_m = a.spring_rate_N_per_m / n;
    s.progression_m = a.spring_progression_m;
    s.unsprung_kg = a.unsprung_mass_kg / n;
    // The lumped statics share a group's load equally between its axles (they sit
    // symmetrically about the group's centre).
    s.design_N = sd.spring_N[2 * j + side] / n;
    s.empty_N = se.spring_N[2 * j + side] / n;
  }
  return m;
}

/// The spring's compression from the unladen datum when it carries `force_N`, its rate scaled.
double compression_from_datum_m(const Station& s, double scale, double force_N) {
  const double k = scale * s.rate_N_per_m;
  return ob::spring_compression_for_N(k, s.progression_m, force_N - s.design_N) -
         ob::spring_compression_for_N(k, s.progression_m, s.empty_N - s.design_N);
}

/// The force that compresses the spring by `c_m` from the datum (the inverse of the above).
double force_at_compression_N(const Station& s, double scale, double c_m) {
  const double k = scale * s.rate_N_per_m;
  const double datum_m = ob::spring_compression_for_N(k, s.progression_m, s.empty_N - s.design_N);
  return s.design_N + ob::spring_force_change_N(k, s.progression_m, c_m + datum_m);
}

/// The spring force of each sensor's axle side in each record, from the weighed loads.
std::vector<std::array<double, kSensorCount>> spring_forces(const Model& m, const std::vector<WeighbridgeRecord>& records) {
  std::vector<std::array<double, kSensorCount>> out(records.size());
  for (std::size_t r = 0; r < records.size(); ++r) {
    const WeighbridgeRecord& rec = records[r];
    for (int a = 0; a < kRealAxleCount; ++a) {
      if (!(std::isfinite(rec.axle_weight_kg[a]) && rec.axle_weight_kg[a] > 0.0)) {
        throw CalibrationError(fmt::format("{}: axle {} weight {} kg is not a positive weight", rec.name, a + 1,
                                           rec.axle_weight_kg[a]));
      }
    }
    for (int i = 0; i < kSensorCount; ++i) {
      const int axle = i / 2;
      const double side_kg = rec.has_side_weights ? rec.side_weight_kg[i] : 0.5 * rec.axle_weight_kg[axle];
      const double spring_N = (side_kg - m.st[i].unsprung_kg) * m.g;
      if (!(std::isfinite(side_kg) && spring_N > 0.0)) {
        throw CalibrationError(fmt::format("{}: axle {} {} side: {} kg does not exceed the side's unsprung {} kg",
                                           rec.name, axle + 1, i % 2 ? "right" : "left", side_kg, m.st[i].unsprung_kg));
      }
      if (!std::isfinite(rec.ride_height_m[i])) {
        throw CalibrationError(fmt::format("{}: ride-height sensor {} has no reading", rec.name, i));
      }
      out[r][static_cast<std::size_t>(i)] = spring_N;
    }
  }
  return out;
}

}  // namespace

void predicted_axle_weights_kg(const ob::VehicleDescription& desc, const double (&ride_height_m)[kSensorCount],
                               double (&axle_kg)[kRealAxleCount]) {
  const Model m = model_of(desc);
  for (double& w : axle_kg) w = 0.0;
  for (int i = 0; i < kSensorCount; ++i) {
    const Station& s = m.st[i];
    const double c_m = desc.calibration.offset_m[i] - ride_height_m[i];
    const double force_N = force_at_compression_N(s, desc.calibration.spring_rate_scale[s.group], c_m);
    axle_kg[i / 2] += force_N / m.g + s.unsprung_kg;
  }
}

CalibrationFit fit_calibration(const ob::VehicleDescription& nominal, const std::vector<WeighbridgeRecord>& records) {
  if (records.empty()) throw CalibrationError("no weighbridge records to fit");
  const Model m = model_of(nominal);
  const auto forces = spring_forces(m, records);
  const std::size_t R = records.size();
  CalibrationFit fit;
  fit.calibration = nominal.calibration;
  const bool scales = R >= 2;

  if (scales) {
    // A group's scale shows only in how its compression changes between the records.
    for (int j = 0; j < ob::kAxleCount; ++j) {
      double lo = 1e300, hi = -1e300, lo_kg = 1e300, hi_kg = -1e300;
      for (std::size_t r = 0; r < R; ++r) {
        double c = 0.0, kg = 0.0;
        int count = 0;
        for (int i = 0; i < kSensorCount; ++i) {
          if (m.st[i].group != j) continue;
          c += compression_from_datum_m(m.st[i], 1.0, forces[r][static_cast<std::size_t>(i)]);
          ++count;
        }
        for (int a = 0; a < kRealAxleCount; ++a)
          if (ob::group_of_real_axle(nominal.geometry, a) == j) kg += records[r].axle_weight_kg[a];
        c /= count;
        lo = std::min(lo, c), hi = std::max(hi, c);
        lo_kg = std::min(lo_kg, kg), hi_kg = std::max(hi_kg, kg);
      }
      if (hi - lo < kMinCompressionSpread_m) {
        throw CalibrationError(fmt::format(
            "the {} group's spring-rate scale is not observable: the records load it {:.0f} .. {:.0f} kg, which moves "
            "its springs by {:.1f} mm (at least {:.0f} mm needed); weigh the truck at loads further apart",
            kGroupName[j], lo_kg, hi_kg, 1e3 * (hi - lo), 1e3 * kMinCompressionSpread_m));
      }
    }
  }

  // With the scales fixed the offsets are linear: each is the mean over the records of the
  // reading plus the compression. So the least-squares problem separates: per group, a
  // one-parameter Gauss-Newton on the scale with that group's offsets profiled out.
  const auto offsets_for = [&](int i, double scale) {
    double sum = 0.0;
    for (std::size_t r = 0; r < R; ++r)
      sum += records[r].ride_height_m[i] + compression_from_datum_m(m.st[i], scale, forces[r][static_cast<std::size_t>(i)]);
    return sum / static_cast<double>(R);
  };
  // Residuals of group j's readings (model - measured) at `scale`, offsets at their optimum.
  const auto residuals = [&](int j, double scale, std::vector<double>& e) {
    e.clear();
    for (int i = 0; i < kSensorCount; ++i) {
      if (m.st[i].group != j) continue;
      const double offset = offsets_for(i, scale);
      for (std::size_t r = 0; r < R; ++r) {
        const double model = offset - compression_from_datum_m(m.st[i], scale, forces[r][static_cast<std::size_t>(i)]);
        e.push_back(model - records[r].ride_height_m[i]);
      }
    }
  };
  double sum_sq = 0.0;
  std::size_t n_res = 0;
  for (int j = 0; j < ob::kAxleCount; ++j) {
    double scale = 1.0;
    std::vector<double> e, ep, em;
    if (scales) {
      bool converged = false;
      for (int it = 0; it < 50 && !converged; ++it) {
        residuals(j, scale, e);
        const double h = 1e-6 * scale;
        residuals(j, scale + h, ep);
        residuals(j, scale - h, em);
        double jtj = 0.0, jte = 0.0;
        for (std::size_t k = 0; k < e.size(); ++k) {
          const double d = (ep[k] - em[k]) / (2.0 * h);
          jtj += d * d;
          jte += d * e[k];
        }
        if (!(jtj > 0.0)) break;
        // Keep the step inside a factor of two: the characteristic is smooth there.
        const double step = std::clamp(-jte / jtj, -0.5 * scale, scale);
        scale += step;
        ++fit.iterations;
        converged = std::abs(step) < 1e-10 * scale;
      }
      if (!converged || !std::isfinite(scale)) {
        throw CalibrationError(fmt::format("the {} group's spring-rate scale did not converge", kGroupName[j]));
      }
      if (!(scale >= 0.5 && scale <= 2.0)) {
        throw CalibrationError(fmt::format(
            "the {} group's fitted spring-rate scale {:.3f} is outside 0.5 .. 2: the weights or the logs do not belong to "
            "this vehicle",
            kGroupName[j], scale));
      }
    }
    fit.scale_fitted[j] = scales;
    fit.calibration.spring_rate_scale[j] = scale;
    for (int i = 0; i < kSensorCount; ++i) {
      if (m.st[i].group != j) continue;
      const double offset = offsets_for(i, scale);
      if (!(std::abs(offset) <= 0.2)) {
        throw CalibrationError(fmt::format("ride-height sensor {}: fitted offset {:.1f} mm is outside +-200 mm", i, 1e3 * offset));
      }
      fit.calibration.offset_m[i] = offset;
    }
    residuals(j, scale, e);
    for (double x : e) sum_sq += x * x;
    n_res += e.size();
  }
  fit.rms_reading_residual_m = std::sqrt(sum_sq / static_cast<double>(n_res));

  ob::VehicleDescription fitted = nominal;
  fitted.calibration = fit.calibration;
  fit.checks.resize(R);
  for (std::size_t r = 0; r < R; ++r) {
    double predicted[kRealAxleCount];
    predicted_axle_weights_kg(fitted, records[r].ride_height_m, predicted);
    for (int a = 0; a < kRealAxleCount; ++a) fit.checks[r].push_back(AxleCheck{records[r].axle_weight_kg[a], predicted[a]});
  }
  return fit;
}

}  // namespace wheelload::calibration
