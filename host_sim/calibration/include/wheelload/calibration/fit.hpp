#pragma once
/// Calibration against a weighbridge (issue 15, docs/calibration.md): the ride-height sensors'
/// offsets and the axle groups' spring-rate scales fitted to standstill readings at known
/// weights.
///
/// The model is the firmware's convention (observer/vehicle_description.hpp): a sensor reads
/// its offset minus its spring's compression from the unladen datum. Each real axle of a group
/// carries 1/n of the group's spring (rate and unsprung mass per side), the group's rate scaled
/// by its spring_rate_scale; the spring's force follows from the weighed load of its axle side
/// less the side's unsprung weight, and its compression from the design ride height through
/// the progressive characteristic (observer::spring_compression_for_N). The datum is the
/// position of each spring under the statics of the description's empty combination.
#include <stdexcept>
#include <string>
#include <vector>

#include "wheelload/observer/vehicle_description.hpp"

namespace wheelload::calibration {

inline constexpr int kRealAxleCount = observer::kRealAxleCount;  ///< steer, two drive, three semitrailer
inline constexpr int kSensorCount = observer::kRideHeightCount;  ///< 12, axle by axle, left first

/// One weighing: the truck standing still on a level weighbridge.
struct WeighbridgeRecord {
  std::string name;                              ///< for messages (the log's file name)
  double ride_height_m[kSensorCount] = {};       ///< each sensor's mean reading over the standstill
  double axle_weight_kg[kRealAxleCount] = {};    ///< measured, per real axle, front to back
  /// Optional: the weight under each axle side (wheel scales), left before right. Without it
  /// each side carries half its axle's weight.
  bool has_side_weights = false;
  double side_weight_kg[kSensorCount] = {};
};

/// Input the fit cannot use (a group whose scale is not observable, a weight that cannot be,
/// a reading off the characteristic): one line naming the record, axle or group.
struct CalibrationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// One axle of one record: what was weighed and what the fitted calibration reads back.
struct AxleCheck {
  double measured_kg = 0.0;
  double predicted_kg = 0.0;  ///< from the record's readings through the fitted calibration
  double residual_kg() const { return predicted_kg - measured_kg; }
  double residual_pct() const { return 100.0 * residual_kg() / measured_kg; }
};

struct CalibrationFit {
  /// The nominal's calibration with offset_m and spring_rate_scale replaced (source and date
  /// are the caller's to fill in).
  observer::RideHeightCalibration calibration{};
  /// Whether each group's scale was fitted; false: kept at 1 (a single record).
  bool scale_fitted[observer::kAxleCount] = {false, false, false};
  /// checks[r][a]: record r, real axle a.
  std::vector<std::vector<AxleCheck>> checks;
  double rms_reading_residual_m = 0.0;  ///< of the readings against the fitted model
  int iterations = 0;                   ///< Gauss-Newton steps taken
};

/// Smallest spread of a group's spring compression (from the nominal characteristic, over the
/// records) that makes its rate scale observable: below it a tenth of a millimetre of error would
/// move the scale by more than 5 %. (The steer axle barely feels the semitrailer's payload: 3.6 mm
/// empty to laden on the reference.)
inline constexpr double kMinCompressionSpread_m = 0.002;

/// Fits the 12 offsets and (with two or more records) the 3 group scales by least squares on
/// the readings (Gauss-Newton). One record fits the offsets only and keeps the scales at 1.
/// Throws CalibrationError: no records; a weight not positive or not finite; a side weight that
/// leaves the spring no load; with two or more records, a group whose compression spread over
/// the records is below kMinCompressionSpread_m (records with the same load on it: its scale is
/// not observable); a fit that does not converge or puts a value outside the description's
/// ranges.
CalibrationFit fit_calibration(const observer::VehicleDescription& nominal, const std::vector<WeighbridgeRecord>& records);

/// The weight of each real axle that the calibration in `desc` reads from `ride_height_m`
/// (the model above, inverted): what the fit's residuals compare.
void predicted_axle_weights_kg(const observer::VehicleDescription& desc, const double (&ride_height_m)[kSensorCount],
                               double (&axle_kg)[kRealAxleCount]);

}  // namespace wheelload::calibration
