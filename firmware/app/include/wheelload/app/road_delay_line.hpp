#pragma once
/// The road seen ahead of the front axle, kept by travelled distance so that each axle can read
/// the road under it when it gets there (the delay is distance, not time: it holds at any
/// speed). A fixed-size ring of float samples (8 KiB at the default capacity).
///
/// Not 16-bit at the CAN signal's 10 um resolution: the bins hold interpolations between CAN
/// samples, and rounding those to 10 um again flips the last bit between float and double builds
/// (and between compilers), which the trailer's tyre rate (47 N per bit) and the central
/// difference for the road rate (67 N per bit at 80 km/h) turn into 0.12 % of its static load
/// (docs/targets.md, "Float against double").
#include <cstdint>

namespace wheelload::app {

template <typename S, int kCapacity = 1024>
class RoadDelayLine {
 public:
  static constexpr S kSpacing_m = S(0.02);  ///< distance between stored samples

  void clear() {
    have_ = false;
    first_bin_ = 0;
    last_bin_ = -1;
  }

  /// Stores the elevations of both tracks at distance s_m (along the path, increasing), filling
  /// every bin since the previous sample by linear interpolation (at speed, one tick moves the
  /// preview point over more than one bin).
  void write(S s_m, S left_m, S right_m) {
    const std::int32_t bin = bin_of(s_m);
    if (!have_) {
      have_ = true;
      first_bin_ = bin;
      last_bin_ = bin - 1;
      last_s_ = s_m;
      last_left_ = left_m;
      last_right_ = right_m;
    }
    if (bin < last_bin_ + 1) {  // standing still or a sample inside an already written bin
      store(last_bin_ < first_bin_ ? first_bin_ : last_bin_, left_m, right_m);
      if (last_bin_ < first_bin_) last_bin_ = first_bin_;
      last_s_ = s_m;
      last_left_ = left_m;
      last_right_ = right_m;
      return;
    }
    const S span = s_m - last_s_;
    for (std::int32_t b = last_bin_ + 1; b <= bin; ++b) {
      const S sb = static_cast<S>(b) * kSpacing_m;
      S f = span > S(0) ? (sb - last_s_) / span : S(1);
      f = f < S(0) ? S(0) : (f > S(1) ? S(1) : f);
      store(b, last_left_ + f * (left_m - last_left_), last_right_ + f * (right_m - last_right_));
    }
    last_bin_ = bin;
    if (last_bin_ - first_bin_ >= kCapacity) first_bin_ = last_bin_ - kCapacity + 1;
    last_s_ = s_m;
    last_left_ = left_m;
    last_right_ = right_m;
  }

  /// Elevation of a track (0 left, 1 right) at s_m, linearly interpolated; false when s_m is not
  /// covered (not driven yet, or already forgotten).
  bool read(S s_m, int track, S& out_m) const {
    if (!have_) return false;
    const S pos = s_m / kSpacing_m;
    const std::int32_t b0 = floor_bin(pos);
    if (b0 < first_bin_ || b0 + 1 > last_bin_) return false;
    const S f = pos - static_cast<S>(b0);
    const S a = load(b0, track), c = load(b0 + 1, track);
    out_m = a + f * (c - a);
    return true;
  }

  /// read() at n points one bin apart from s0_m (out[k] at s0_m + k kSpacing_m), false when
  /// any of them is outside what is stored. One division and floor for the run instead of one
  /// per point (the points share their offset within a bin, up to float rounding of the
  /// distances): a tyre's footprint is read this way every tick.
  bool read_run(S s0_m, int track, int n, S* out_m) const {
    if (!have_ || n <= 0) return false;
    const S pos = s0_m / kSpacing_m;
    const std::int32_t b0 = floor_bin(pos);
    if (b0 < first_bin_ || b0 + n > last_bin_) return false;
    const S f = pos - static_cast<S>(b0);
    const float* bins = track == 0 ? left_ : right_;
    int k0 = slot(b0);
    S a = static_cast<S>(bins[k0]);
    for (int k = 0; k < n; ++k) {
      const int k1 = k0 + 1 == kCapacity ? 0 : k0 + 1;
      const S c = static_cast<S>(bins[k1]);
      out_m[k] = a + f * (c - a);
      a = c;
      k0 = k1;
    }
    return true;
  }

  /// Distance a caller should subtract from its own distance (and pass here) once it exceeds
  /// rebase_threshold_m(), so float distances never lose resolution on a long drive. A whole
  /// number of rings, so every stored sample keeps its slot.
  /// One ring (20.48 m at the defaults): the caller's distance stays below two rings, where a
  /// float still resolves 4 um (at the two thousand metres of 48 rings it resolved only 0.12 mm,
  /// half a percent of the 22 mm a tick moves at 80 km/h).
  static constexpr S rebase_step_m() { return static_cast<S>(kCapacity) * kSpacing_m; }
  static constexpr S rebase_threshold_m() { return S(2) * rebase_step_m(); }
  void rebase() {
    const std::int32_t bins = kCapacity;
    first_bin_ -= bins;
    last_bin_ -= bins;
    last_s_ -= rebase_step_m();
  }

  /// The farthest distance stored (only meaningful once written).
  S ahead_m() const { return static_cast<S>(last_bin_) * kSpacing_m; }

 private:
  // Bins are 32-bit: distances stay within two rings of 0 (rebase), and on a Cortex-M the
  // 64-bit modulo and float conversions of `long long` bins are library calls (they cost more
  // than the observer step).
  static std::int32_t floor_bin(S x) {
    const std::int32_t i = static_cast<std::int32_t>(x);
    return (static_cast<S>(i) > x) ? i - 1 : i;
  }
  static std::int32_t bin_of(S s) { return floor_bin(s / kSpacing_m); }
  static int slot(std::int32_t bin) {
    const std::int32_t m = bin % kCapacity;
    return static_cast<int>(m < 0 ? m + kCapacity : m);
  }
  void store(std::int32_t bin, S left, S right) {
    left_[slot(bin)] = static_cast<float>(left);
    right_[slot(bin)] = static_cast<float>(right);
  }
  S load(std::int32_t bin, int track) const { return static_cast<S>((track == 0 ? left_ : right_)[slot(bin)]); }

  float left_[kCapacity] = {};
  float right_[kCapacity] = {};
  bool have_ = false;
  std::int32_t first_bin_ = 0;
  std::int32_t last_bin_ = -1;
  S last_s_ = S(0), last_left_ = S(0), last_right_ = S(0);
};

}  // namespace wheelload::app
