#include "wheelload/plant/truck_description.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

namespace wheelload::plant {

TruckDetails reference_truck_details() {
  TruckDetails d;
  // Kraz 64431: steer axle at 0; drive axles at -4.08 and -5.48 (group centre -4.78); semitrailer
  // axles at -6.32, -7.63, -8.94 (centre -7.63).
  d.axles_in_group = {1, 2, 3};
  d.axle_offsets_m[0] = {0.0, 0.0, 0.0};
  d.axle_offsets_m[1] = {0.70, -0.70, 0.0};
  d.axle_offsets_m[2] = {1.31, 0.0, -1.31};
  d.spring_half_spacing_m = {0.529, 0.429, 0.729};
  d.tractor_pitch_inertia_kgm2 = 28485.0;
  d.semitrailer_pitch_inertia_kgm2 = 322240.0;
  // Chrono's connector sits 0.82 m above the chassis reference, whose CG is 0.6 m above it at a
  // CG height of 1.10 m: 1.32 m above the road.
  d.fifth_wheel_height_m = 1.32;
  d.anti_roll_share = 1.0;
  return d;
}


namespace {
[[noreturn]] void bad(const std::string& field, const std::string& why) {
  throw std::invalid_argument(fmt::format("truck description: {}: {}", field, why));
}
void require_positive(double v, const std::string& field) {
  if (!(std::isfinite(v) && v > 0.0)) bad(field, fmt::format("must be a positive finite number, is {}", v));
}
}  // namespace

TruckDescription describe_truck(const observer::VehicleParams& p, const TruckDetails& det) {
  TruckDescription d{};
  d.tractor = TruckBody{p.tractor.mass_kg, p.tractor.roll_inertia_kgm2, det.tractor_pitch_inertia_kgm2,
                        p.tractor.cg_x_m, p.tractor.cg_height_m};
  d.semitrailer = TruckBody{p.semitrailer.mass_kg, p.semitrailer.roll_inertia_kgm2,
                            det.semitrailer_pitch_inertia_kgm2, p.semitrailer.cg_x_m, p.semitrailer.cg_height_m};
  d.semitrailer_design = d.semitrailer;
  d.semitrailer_empty = d.semitrailer;
  require_positive(det.tractor_pitch_inertia_kgm2, "tractor_pitch_inertia_kgm2");
  require_positive(det.semitrailer_pitch_inertia_kgm2, "semitrailer_pitch_inertia_kgm2");
  require_positive(det.fifth_wheel_height_m, "fifth_wheel_height_m");
  if (!(det.anti_roll_share >= 0.0 && det.anti_roll_share <= 1.0)) bad("anti_roll_share", "must lie in 0..1");

  int n_total = 0;
  for (int g = 0; g < observer::kAxleCount; ++g) n_total += det.axles_in_group[g];
  if (n_total != kRealAxleCount) {
    bad("axles_in_group", fmt::format("the groups hold {} axles; the truck plant has {}", n_total, kRealAxleCount));
  }
  int j = 0;
  for (int g = 0; g < observer::kAxleCount; ++g) {
    const observer::AxleParams& a = p.axle[g];
    const int n = det.axles_in_group[g];
    const std::string field = fmt::format("group {}", g);
    if (n < 1 || n > 3) bad(field + ".axles", "a group has 1 to 3 axles");
    const double s = det.spring_half_spacing_m[g];
    require_positive(s, field + ".spring_half_spacing_m");
    if (s > a.half_track_m) {
      bad(field + ".spring_half_spacing_m", fmt::format("{} m is wider than the half track {} m", s, a.half_track_m));
    }
    double mean_offset = 0.0;
    for (int k = 0; k < n; ++k) mean_offset += det.axle_offsets_m[g][k] / n;
    if (std::abs(mean_offset) > 1e-9) {
      // The lumped group sits at the centre of its axles; offsets that do not average to zero
      // would move the group's load and break the statics the lumping assumes.
      bad(field + ".axle_offsets_m", "must average to zero (the group sits at the centre of its axles)");
    }
    for (int k = 0; k < n; ++k, ++j) {
      RealAxle& r = d.axle[j];
      r.x_m = a.x_m + det.axle_offsets_m[g][k];
      r.half_track_m = a.half_track_m;
      r.spring_half_spacing_m = s;
      // Dampers near the wheel, as the lumped model has them: only the springs move inboard.
      r.damper_half_spacing_m = a.half_track_m;
      r.unsprung_mass_kg = a.unsprung_mass_kg / n;
      r.spring_rate_N_per_m = a.spring_rate_N_per_m / n;
      r.spring_progression_m = a.spring_progression_m;
      r.damper_compression_Ns_per_m = a.damper_compression_Ns_per_m / n;
      r.damper_rebound_Ns_per_m = a.damper_rebound_Ns_per_m / n;
      r.tyre_rate_N_per_m = a.tyre_rate_N_per_m / n;
      r.tyre_damping_Ns_per_m = a.tyre_damping_Ns_per_m / n;
      // The lumped model's springs act at the track (roll stiffness 2 k t^2 per axle); at their
      // real spacing they give 2 k s^2. An anti-roll bar makes up the difference, so both
      // models describe a truck of the same roll stiffness.
      r.anti_roll_Nm_per_rad = det.anti_roll_share * 2.0 * r.spring_rate_N_per_m *
                               (a.half_track_m * a.half_track_m - s * s);
      r.body = a.body;
      r.group = g;
    }
  }
  d.roll_axis_height_m = p.roll_axis_height_m;
  d.wheel_centre_height_m = p.wheel_centre_height_m;
  d.fifth_wheel_x_m = p.fifth_wheel.x_m;
  d.fifth_wheel_height_m = det.fifth_wheel_height_m;
  d.fifth_wheel_vertical_rate_N_per_m = p.fifth_wheel.vertical_rate_N_per_m;
  d.fifth_wheel_vertical_damping_Ns_per_m = p.fifth_wheel.vertical_damping_Ns_per_m;
  d.fifth_wheel_roll_rate_Nm_per_rad = p.fifth_wheel.roll_rate_Nm_per_rad;
  d.fifth_wheel_roll_damping_Nms_per_rad = p.fifth_wheel.roll_damping_Nms_per_rad;
  d.gravity_mps2 = p.gravity_mps2;
  d.sensors = det.sensors;
  return d;
}

int seed_wheel_of_station(const TruckDescription& d, int st) {
  return 2 * d.axle[st / 2].group + st % 2;
}

}  // namespace wheelload::plant
