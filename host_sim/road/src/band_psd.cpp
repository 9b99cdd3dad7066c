// Welch PSD estimate used to check synthetic (and imported) tracks against ISO 8608.
//
// Method: segments of nfft samples (a power of two) overlapping by half; each segment has its
// mean removed and is multiplied by a periodic Hann window w_j = (1 - cos(2 pi j / nfft)) / 2.
// One-sided estimate at n_k = k / (nfft spacing), 0 < k < nfft/2:
//   G_k = 2 spacing |X_k|^2 / sum_j w_j^2,   X_k = sum_j w_j x_j e^{-2 pi i j k / nfft}
// averaged over the segments. With this scaling the sum of G_k times the bin width
// 1 / (nfft spacing) is the (window-weighted) variance, so G is in m^2 per cycle/m = m^3, the
// unit of ISO 8608's Gd(n). The band value is the plain mean of G_k over the bins with
// n_lo <= n_k <= n_hi. For a band symmetric on a log scale about n_c the band mean of
// Gd0 (n/n0)^-2 equals Gd(n_c) exactly (the mean of n^-2 over [n_lo, n_hi] is
// 1/(n_lo n_hi)), so such bands compare directly with Gd at their geometric centre.
//
// Segment length: the longest that still gives at least 8 segments (for a stable average),
// lengthened (fewer segments) while the band holds fewer than 3 bins.
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "road_internal.hpp"
#include "wheelload/road/road_profile.hpp"

namespace wheelload::road {

namespace {

using detail::fmt;
constexpr double kPi = 3.14159265358979323846;

/// Radix-2 FFT of a fixed power-of-two size on split real/imaginary arrays. The twiddle
/// factors e^{-2 pi i k / len} of every stage are stored contiguously, each from cos/sin of
/// its own angle (no recurrence), so the butterflies read them sequentially and exactly.
class Fft {
 public:
  explicit Fft(std::size_t n) : n_(n), tw_re_(n), tw_im_(n) {
    for (std::size_t half = 1; half < n_; half <<= 1) {
      for (std::size_t k = 0; k < half; ++k) {
        const double angle = -kPi * static_cast<double>(k) / static_cast<double>(half);
        tw_re_[half + k] = std::cos(angle);
        tw_im_[half + k] = std::sin(angle);
      }
    }
  }

  /// Forward transform in place, no scaling.
  void forward(std::vector<double>& re, std::vector<double>& im) const {
    for (std::size_t i = 1, j = 0; i < n_; ++i) {
      std::size_t bit = n_ >> 1;
      for (; j & bit; bit >>= 1) j ^= bit;
      j ^= bit;
      if (i < j) {
        std::swap(re[i], re[j]);
        std::swap(im[i], im[j]);
      }
    }
    for (std::size_t half = 1; half < n_; half <<= 1) {
      const double* wr = &tw_re_[half];
      const double* wi = &tw_im_[half];
      for (std::size_t start = 0; start < n_; start += 2 * half) {
        double* ar = &re[start];
        double* ai = &im[start];
        double* br = &re[start + half];
        double* bi = &im[start + half];
        for (std::size_t k = 0; k < half; ++k) {
          const double vr = br[k] * wr[k] - bi[k] * wi[k];
          const double vi = br[k] * wi[k] + bi[k] * wr[k];
          br[k] = ar[k] - vr;
          bi[k] = ai[k] - vi;
          ar[k] += vr;
          ai[k] += vi;
        }
      }
    }
  }

 private:
  std::size_t n_;
  std::vector<double> tw_re_, tw_im_;  // stage `half` at [half, 2 half)
};

std::size_t segment_count(std::size_t samples, std::size_t nfft) {
  return samples < nfft ? 0 : (samples - nfft) / (nfft / 2) + 1;
}

/// Number of bins k (0 < k < nfft/2) with n_lo <= k / (nfft spacing) <= n_hi.
std::size_t bins_in_band(std::size_t nfft, double spacing_m, double n_lo, double n_hi,
                         std::size_t* k_first) {
  const double bin_cpm = 1.0 / (static_cast<double>(nfft) * spacing_m);
  double lo = std::ceil(n_lo / bin_cpm);
  double hi = std::floor(n_hi / bin_cpm);
  if (lo < 1.0) lo = 1.0;
  const double k_max = static_cast<double>(nfft / 2 - 1);
  if (hi > k_max) hi = k_max;
  if (k_first != nullptr) *k_first = static_cast<std::size_t>(lo);
  return hi < lo ? 0 : static_cast<std::size_t>(hi - lo) + 1;
}

}  // namespace

double band_psd_m3(const std::vector<double>& track_m, double spacing_m, double n_lo_cpm,
                   double n_hi_cpm) {
  const std::string where = "band_psd_m3: ";
  if (!(spacing_m > 0.0) || !std::isfinite(spacing_m)) {
    throw ProfileError(where + "spacing_m must be > 0, got " + fmt(spacing_m));
  }
  const double nyquist_cpm = 0.5 / spacing_m;
  if (!(n_lo_cpm > 0.0) || !(n_hi_cpm > n_lo_cpm) || !(n_hi_cpm <= nyquist_cpm)) {
    throw ProfileError(where + "need 0 < n_lo < n_hi <= Nyquist (" + fmt(nyquist_cpm) +
                       " cycles/m), got [" + fmt(n_lo_cpm) + ", " + fmt(n_hi_cpm) + "]");
  }
  const std::size_t samples = track_m.size();
  if (samples < 16) {
    throw ProfileError(where + "need at least 16 samples, got " + std::to_string(samples));
  }
  for (const double v : track_m) {
    if (!std::isfinite(v)) throw ProfileError(where + "track has a non-finite sample");
  }

  std::size_t nfft = 16;
  while (nfft * 2 <= samples) nfft *= 2;
  while (nfft > 16 && segment_count(samples, nfft) < 8) nfft /= 2;
  while (nfft * 2 <= samples && bins_in_band(nfft, spacing_m, n_lo_cpm, n_hi_cpm, nullptr) < 3) {
    nfft *= 2;
  }
  std::size_t k_first = 0;
  const std::size_t k_count = bins_in_band(nfft, spacing_m, n_lo_cpm, n_hi_cpm, &k_first);
  if (k_count == 0) {
    throw ProfileError(where + "band [" + fmt(n_lo_cpm) + ", " + fmt(n_hi_cpm) +
                       "] cycles/m holds no frequency bin of a " +
                       fmt(static_cast<double>(samples) * spacing_m) +
                       " m track; widen the band or use a longer track");
  }

  std::vector<double> window(nfft);
  double window_power = 0.0;
  for (std::size_t j = 0; j < nfft; ++j) {
    window[j] =
        0.5 * (1.0 - std::cos(2.0 * kPi * static_cast<double>(j) / static_cast<double>(nfft)));
    window_power += window[j] * window[j];
  }

  const std::size_t segments = segment_count(samples, nfft);
  std::vector<double> band_sum(k_count, 0.0);
  std::vector<double> re(nfft), im(nfft);
  const Fft fft(nfft);
  for (std::size_t seg = 0; seg < segments; ++seg) {
    const std::size_t offset = seg * (nfft / 2);
    double mean = 0.0;
    for (std::size_t j = 0; j < nfft; ++j) mean += track_m[offset + j];
    mean /= static_cast<double>(nfft);
    for (std::size_t j = 0; j < nfft; ++j) {
      re[j] = (track_m[offset + j] - mean) * window[j];
      im[j] = 0.0;
    }
    fft.forward(re, im);
    for (std::size_t k = 0; k < k_count; ++k) {
      band_sum[k] += re[k_first + k] * re[k_first + k] + im[k_first + k] * im[k_first + k];
    }
  }
  double mean_psd = 0.0;
  for (const double s : band_sum) mean_psd += s;
  mean_psd /= static_cast<double>(k_count) * static_cast<double>(segments);
  return 2.0 * spacing_m * mean_psd / window_power;
}

}  // namespace wheelload::road
