#pragma once
/// The health of the inputs and of the estimate as ONE word of named bits (InputHealth): the
/// status frame (output_encoder.hpp), EcuApp's accessors and the tests read the same bits. And
/// the pieces that judge it: freshness of a timestamped input, and the frozen-sensor check
/// (StuckDetector).
#include <cstdint>

namespace wheelload::app {

/// The arrival time of an input that has never arrived.
inline constexpr std::uint64_t kNever = ~std::uint64_t(0);

/// An input received at rx_us is fresh at now_us while at most timeout_us old; one received
/// after now_us (a step stamped before frames already taken, as a replay's timer steps through
/// a gap are) is not old at all.
constexpr bool fresh(std::uint64_t rx_us, std::uint32_t timeout_us, std::uint64_t now_us) {
  return rx_us != kNever && (now_us < rx_us || now_us - rx_us <= timeout_us);
}

/// The health flags, bit by bit. The bit positions are part of nothing outside the firmware
/// (the status frame carries each flag in its own signal), but they order the word the status
/// frame compares to decide that something changed.
struct InputHealth {
  enum Bit : std::uint8_t {
    kDeflectionFresh = 1u << 0,      ///< both suspension frames within their timeout
    kSpeedFresh = 1u << 1,           ///< CCVS within its timeout
    kLateralFresh = 1u << 2,         ///< VDC2 within its timeout
    kRoadFresh = 1u << 3,            ///< the road under every axle known
    kLoadsValid = 1u << 4,           ///< the load frames carry values
    kDeflectionPlausible = 1u << 5,  ///< no measured coordinate frozen while moving
    kConverged = 1u << 6,            ///< ObserverConverged (set when the status is assembled)
  };

  /// The raw word. Starts plausible: nothing has been found frozen yet.
  std::uint8_t word = kDeflectionPlausible;

  constexpr bool has(Bit b) const { return (word & b) != 0; }
  constexpr void set(Bit b, bool on) { word = static_cast<std::uint8_t>(on ? (word | b) : (word & ~b)); }

  constexpr bool deflection_fresh() const { return has(kDeflectionFresh); }
  constexpr bool speed_fresh() const { return has(kSpeedFresh); }
  constexpr bool lateral_fresh() const { return has(kLateralFresh); }
  constexpr bool road_fresh() const { return has(kRoadFresh); }
  constexpr bool loads_valid() const { return has(kLoadsValid); }
  constexpr bool deflection_plausible() const { return has(kDeflectionPlausible); }
  constexpr bool converged() const { return has(kConverged); }
};

/// Finds a measured coordinate frozen while the truck moves (a stuck sensor): each of kCount
/// coordinates keeps the time its value last changed, and the clock runs only while moving.
template <typename S, int kCount>
class StuckDetector {
 public:
  StuckDetector() {
    for (std::uint64_t& t : changed_us_) t = kNever;
  }

  /// Notes the value of coordinate i just decoded at now_us (a decoded raw value is exactly
  /// reproducible, so == compares bits).
  void note(int i, S value, std::uint64_t now_us) {
    if (changed_us_[i] == kNever || value != last_[i]) {
      last_[i] = value;
      changed_us_[i] = now_us;
    }
  }

  /// False while some coordinate has been frozen for longer than timeout_us with the truck
  /// moving. Standing still a frozen value is normal, and the first metres after a stop must
  /// not count it: while not moving every clock restarts. A coordinate never received counts
  /// as plausible (its timeout flags it).
  bool plausible(std::uint64_t now_us, bool moving, std::uint32_t timeout_us) {
    bool ok = true;
    for (int i = 0; i < kCount; ++i) {
      if (changed_us_[i] == kNever) continue;
      if (!moving || now_us < changed_us_[i]) {
        changed_us_[i] = now_us;
      } else if (now_us - changed_us_[i] > timeout_us) {
        ok = false;
      }
    }
    return ok;
  }

 private:
  std::uint64_t changed_us_[kCount];
  S last_[kCount] = {};
};

}  // namespace wheelload::app
