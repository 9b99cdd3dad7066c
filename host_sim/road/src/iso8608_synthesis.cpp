// ISO 8608 two-track synthesis by a sum of cosines.
//
// Frequencies: the band [n_min, n_max] is cut into `components` bins of equal width on a log
// scale (edges e_k = n_min (n_max/n_min)^(k/N)); component i sits at the bin's geometric
// centre n_i = sqrt(e_i e_{i+1}) with dn_i = e_{i+1} - e_i, amplitude a_i = sqrt(2 Gd(n_i) dn_i).
// Log spacing puts as many components into each octave, so a PSD check in any band of the
// range sees several lines; with linear spacing 400 lines over 0.011..4 cycles/m would leave
// the whole decade below 0.1 cycles/m, where most of the variance is, with about ten. For
// w = 2, Gd(n_i) dn_i at the geometric centre equals the exact integral of Gd over the bin.
// The fixed, aperiodic frequency set makes the profile non-repeating over any practical
// length.
//
// Left/right coherence (an ASSUMPTION, not taken from ISO 8608, which describes one track):
//   right = sum a_i [ rho_i cos(2 pi n_i x + phi_i) + sqrt(1 - rho_i^2) cos(2 pi n_i x + psi_i) ]
//   rho(n) = exp(-n * track_width_m / 0.8)
// with phi_i and psi_i independent. Each right component has the left's expected power
// (rho^2 + 1 - rho^2 = 1, the cross term averaging out over psi) and the left/right
// cross-spectrum is rho(n) times the auto-spectrum, i.e. coherence rho(n)^2. Rationale: the
// two wheel paths lie on the same road, so undulations much longer than the track width
// (hills, settlements: n << 1/track_width) lift both wheels together (rho -> 1), while
// features about the track width long or shorter (cracks, patches, stones) are unrelated
// from one wheel path to the other (rho -> 0). The 0.8 m length scale puts rho = 0.09 at a
// 1 m wavelength and rho = 0.92 at 30 m for a 1.9 m track, the qualitative shape of measured
// two-track coherence functions; it has not been fitted to any measured road.
//
// Determinism: the phases come from xoshiro256** seeded through splitmix64, both defined by
// integer arithmetic, and the summation order is fixed, so a seed gives the same profile on
// every platform up to the last-bit rounding of the libm cos/sin used for the reseeds.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "road_internal.hpp"
#include "wheelload/common/rng.hpp"
#include "wheelload/road/road_profile.hpp"

namespace wheelload::road {

namespace {

using detail::fmt;

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kN0Cpm = 0.1;                 // ISO 8608 reference spatial frequency
constexpr double kCoherenceLengthM = 0.8;      // see the coherence note above
constexpr std::size_t kReseedInterval = 1024;  // exact cos/sin every this many points
constexpr std::size_t kLanes = 8;              // components advanced side by side

void check_settings(const Iso8608Settings& s) {
  const std::string prefix = "Iso8608Settings.";
  auto fail = [&](const char* field, const std::string& what) {
    throw ProfileError(prefix + field + ": " + what);
  };
  iso8608_gd_n0_m3(s.road_class);  // throws for an out-of-range enum value
  if (!std::isfinite(s.start_m)) fail("start_m", "must be finite, got " + fmt(s.start_m));
  if (!(s.length_m > 0.0) || !std::isfinite(s.length_m)) {
    fail("length_m", "must be > 0 and finite, got " + fmt(s.length_m));
  }
  if (!(s.spacing_m > 0.0) || !std::isfinite(s.spacing_m)) {
    fail("spacing_m", "must be > 0 and finite, got " + fmt(s.spacing_m));
  }
  if (!(s.n_min_cpm > 0.0) || !std::isfinite(s.n_min_cpm)) {
    fail("n_min_cpm", "must be > 0 and finite, got " + fmt(s.n_min_cpm));
  }
  if (!(s.n_max_cpm > s.n_min_cpm) || !std::isfinite(s.n_max_cpm)) {
    fail("n_max_cpm",
         "must be finite and > n_min_cpm (" + fmt(s.n_min_cpm) + "), got " + fmt(s.n_max_cpm));
  }
  // Above the grid's Nyquist frequency a component would alias onto a longer wavelength and
  // put its power in the wrong band.
  const double nyquist_cpm = 0.5 / s.spacing_m;
  if (s.n_max_cpm > nyquist_cpm) {
    fail("n_max_cpm", fmt(s.n_max_cpm) + " cycles/m is above the grid's Nyquist frequency " +
                          fmt(nyquist_cpm) + " (spacing_m " + fmt(s.spacing_m) + ")");
  }
  if (s.components < 1 || s.components > 100000) {
    fail("components", "must be in 1..100000, got " + std::to_string(s.components));
  }
  if (!std::isfinite(s.waviness)) fail("waviness", "must be finite, got " + fmt(s.waviness));
  if (!(s.track_width_m >= 0.0) || !std::isfinite(s.track_width_m)) {
    fail("track_width_m", "must be >= 0 and finite, got " + fmt(s.track_width_m));
  }
}

}  // namespace

RoadProfile make_iso8608_profile(const Iso8608Settings& settings) {
  check_settings(settings);
  const std::size_t points =
      detail::grid_points("Iso8608Settings", settings.length_m, settings.spacing_m);
  const std::size_t n_comp = static_cast<std::size_t>(settings.components);
  const double gd_n0_m3 = iso8608_gd_n0_m3(settings.road_class);

  // Phases: all left phases first, then all right ones, so the left track of a seed does not
  // change when the coherence model does.
  common::Rng rng(settings.seed);
  std::vector<double> phi(n_comp), psi(n_comp);
  for (auto& p : phi) p = kTwoPi * rng.uniform();
  for (auto& p : psi) p = kTwoPi * rng.uniform();

  // Per component: frequency, per-step rotation and the four coefficients that turn the
  // running phasor (cos theta, sin theta), theta = 2 pi n x, into both track contributions:
  //   left  += a cos(theta + phi)                  = a cos(phi) c - a sin(phi) s
  //   right += a Re{e^{i theta} (rho e^{i phi} + sqrt(1-rho^2) e^{i psi})}
  const std::size_t n_groups = (n_comp + kLanes - 1) / kLanes;
  const std::size_t n_padded = n_groups * kLanes;
  std::vector<double> freq_cpm(n_padded, 0.0), step_c(n_padded, 1.0), step_s(n_padded, 0.0);
  std::vector<double> left_c(n_padded, 0.0), left_s(n_padded, 0.0);
  std::vector<double> right_c(n_padded, 0.0), right_s(n_padded, 0.0);
  const double log_ratio = std::log(settings.n_max_cpm / settings.n_min_cpm);
  for (std::size_t i = 0; i < n_comp; ++i) {
    const double lo_cpm = settings.n_min_cpm * std::exp(log_ratio * static_cast<double>(i) /
                                                        static_cast<double>(n_comp));
    const double hi_cpm = settings.n_min_cpm * std::exp(log_ratio * static_cast<double>(i + 1) /
                                                        static_cast<double>(n_comp));
    const double n_cpm = std::sqrt(lo_cpm * hi_cpm);
    const double dn_cpm = hi_cpm - lo_cpm;
    const double gd_m3 = gd_n0_m3 * std::pow(n_cpm / kN0Cpm, -settings.waviness);
    const double amp_m = std::sqrt(2.0 * gd_m3 * dn_cpm);
    const double rho = std::exp(-n_cpm * settings.track_width_m / kCoherenceLengthM);
    const double rho_c = std::sqrt(1.0 - rho * rho);
    const double re = rho * std::cos(phi[i]) + rho_c * std::cos(psi[i]);
    const double im = rho * std::sin(phi[i]) + rho_c * std::sin(psi[i]);
    freq_cpm[i] = n_cpm;
    step_c[i] = std::cos(kTwoPi * n_cpm * settings.spacing_m);
    step_s[i] = std::sin(kTwoPi * n_cpm * settings.spacing_m);
    left_c[i] = amp_m * std::cos(phi[i]);
    left_s[i] = -amp_m * std::sin(phi[i]);
    right_c[i] = amp_m * re;
    right_s[i] = -amp_m * im;
  }

  std::vector<double> left(points, 0.0), right(points, 0.0);
  for (std::size_t block = 0; block < points; block += kReseedInterval) {
    const std::size_t block_end =
        block + kReseedInterval < points ? block + kReseedInterval : points;
    const double x0_m = settings.start_m + static_cast<double>(block) * settings.spacing_m;
    for (std::size_t g = 0; g < n_groups; ++g) {
      const std::size_t base = g * kLanes;
      // Exact phasor at the block start. The phase is reduced in cycles before scaling by
      // 2 pi so that far from the origin (large n x) it keeps its full precision.
      double c[kLanes], s[kLanes], sc[kLanes], ss[kLanes];
      double lc[kLanes], ls[kLanes], rc[kLanes], rs[kLanes];
      for (std::size_t k = 0; k < kLanes; ++k) {
        const double cycles = freq_cpm[base + k] * x0_m;
        const double theta = kTwoPi * (cycles - std::floor(cycles));
        c[k] = std::cos(theta);
        s[k] = std::sin(theta);
        sc[k] = step_c[base + k];
        ss[k] = step_s[base + k];
        lc[k] = left_c[base + k];
        ls[k] = left_s[base + k];
        rc[k] = right_c[base + k];
        rs[k] = right_s[base + k];
      }
      for (std::size_t j = block; j < block_end; ++j) {
        double l = 0.0, r = 0.0;
        for (std::size_t k = 0; k < kLanes; ++k) {
          l += lc[k] * c[k] + ls[k] * s[k];
          r += rc[k] * c[k] + rs[k] * s[k];
          // Angle addition: (c, s) <- (c, s) rotated by 2 pi n spacing. Its rounding error
          // grows linearly with the step count, hence the reseed every block.
          const double next_c = c[k] * sc[k] - s[k] * ss[k];
          s[k] = s[k] * sc[k] + c[k] * ss[k];
          c[k] = next_c;
        }
        left[j] += l;
        right[j] += r;
      }
    }
  }
  return RoadProfile(settings.start_m, settings.spacing_m, std::move(left), std::move(right));
}

}  // namespace wheelload::road
