// Vehicle description files (host_sim/vehicle, docs/vehicles.md), the MCU's calibration record
// (firmware/app/calibration_record.hpp) and the plant's details from a description.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "wheelload/app/calibration_record.hpp"
#include "wheelload/app/ecu_app.hpp"
#include "wheelload/observer/pitch_estimator.hpp"
#include "wheelload/observer/vehicle_description.hpp"
#include "wheelload/plant/loaded_truck.hpp"
#include "wheelload/plant/truck_description.hpp"
#include "wheelload/vehicle/vehicle_file.hpp"

namespace {

namespace wo = wheelload::observer;
namespace wv = wheelload::vehicle;
namespace wa = wheelload::app;
namespace wp = wheelload::plant;

const std::string kSource = WHEELLOAD_SOURCE_DIR;

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string temp_dir() {
  char tmpl[] = "/tmp/wl_vehicle_XXXXXX";
  const char* d = mkdtemp(tmpl);
  return d ? d : "/tmp";
}

// Every field, by name, so a failure says which one.
void expect_same(const wo::VehicleDescription& a, const wo::VehicleDescription& b) {
  const auto body = [](const char* n, const wo::BodyParams& x, const wo::BodyParams& y) {
    SCOPED_TRACE(n);
    EXPECT_EQ(x.mass_kg, y.mass_kg);
    EXPECT_EQ(x.roll_inertia_kgm2, y.roll_inertia_kgm2);
    EXPECT_EQ(x.cg_height_m, y.cg_height_m);
    EXPECT_EQ(x.cg_x_m, y.cg_x_m);
  };
  body("tractor", a.vehicle.tractor, b.vehicle.tractor);
  body("semitrailer", a.vehicle.semitrailer, b.vehicle.semitrailer);
  for (int j = 0; j < wo::kAxleCount; ++j) {
    SCOPED_TRACE("axle group " + std::to_string(j));
    const wo::AxleParams &x = a.vehicle.axle[j], &y = b.vehicle.axle[j];
    EXPECT_EQ(x.x_m, y.x_m);
    EXPECT_EQ(x.half_track_m, y.half_track_m);
    EXPECT_EQ(x.unsprung_mass_kg, y.unsprung_mass_kg);
    EXPECT_EQ(x.spring_rate_N_per_m, y.spring_rate_N_per_m);
    EXPECT_EQ(x.spring_progression_m, y.spring_progression_m);
    EXPECT_EQ(x.damper_compression_Ns_per_m, y.damper_compression_Ns_per_m);
    EXPECT_EQ(x.damper_rebound_Ns_per_m, y.damper_rebound_Ns_per_m);
    EXPECT_EQ(x.tyre_rate_N_per_m, y.tyre_rate_N_per_m);
    EXPECT_EQ(x.tyre_damping_Ns_per_m, y.tyre_damping_Ns_per_m);
    EXPECT_EQ(x.body, y.body);
    EXPECT_EQ(a.geometry.axles_in_group[j], b.geometry.axles_in_group[j]);
    EXPECT_EQ(a.geometry.spring_half_spacing_m[j], b.geometry.spring_half_spacing_m[j]);
    EXPECT_EQ(a.calibration.spring_rate_scale[j], b.calibration.spring_rate_scale[j]);
  }
  EXPECT_EQ(a.vehicle.fifth_wheel.x_m, b.vehicle.fifth_wheel.x_m);
  EXPECT_EQ(a.vehicle.fifth_wheel.vertical_rate_N_per_m, b.vehicle.fifth_wheel.vertical_rate_N_per_m);
  EXPECT_EQ(a.vehicle.fifth_wheel.vertical_damping_Ns_per_m, b.vehicle.fifth_wheel.vertical_damping_Ns_per_m);
  EXPECT_EQ(a.vehicle.fifth_wheel.roll_rate_Nm_per_rad, b.vehicle.fifth_wheel.roll_rate_Nm_per_rad);
  EXPECT_EQ(a.vehicle.fifth_wheel.roll_damping_Nms_per_rad, b.vehicle.fifth_wheel.roll_damping_Nms_per_rad);
  EXPECT_EQ(a.vehicle.roll_axis_height_m, b.vehicle.roll_axis_height_m);
  EXPECT_EQ(a.vehicle.wheel_centre_height_m, b.vehicle.wheel_centre_height_m);
  EXPECT_EQ(a.vehicle.gravity_mps2, b.vehicle.gravity_mps2);
  EXPECT_EQ(a.extra.tractor_pitch_inertia_kgm2, b.extra.tractor_pitch_inertia_kgm2);
  EXPECT_EQ(a.extra.semitrailer_pitch_inertia_kgm2, b.extra.semitrailer_pitch_inertia_kgm2);
  EXPECT_EQ(a.extra.fifth_wheel_height_m, b.extra.fifth_wheel_height_m);
  for (int k = 0; k < wo::kRealAxleCount; ++k) EXPECT_EQ(a.geometry.axle_offset_m[k], b.geometry.axle_offset_m[k]) << "real axle " << k;
  EXPECT_EQ(a.geometry.tractor_imu_x_m, b.geometry.tractor_imu_x_m);
  EXPECT_EQ(a.geometry.tractor_imu_height_m, b.geometry.tractor_imu_height_m);
  EXPECT_EQ(a.geometry.semitrailer_imu_x_m, b.geometry.semitrailer_imu_x_m);
  EXPECT_EQ(a.geometry.semitrailer_imu_height_m, b.geometry.semitrailer_imu_height_m);
  EXPECT_EQ(a.design_payload.mass_kg, b.design_payload.mass_kg);
  EXPECT_EQ(a.design_payload.cg_x_m, b.design_payload.cg_x_m);
  EXPECT_EQ(a.design_payload.cg_y_m, b.design_payload.cg_y_m);
  EXPECT_EQ(a.design_payload.cg_height_m, b.design_payload.cg_height_m);
  EXPECT_EQ(a.design_payload.roll_inertia_kgm2, b.design_payload.roll_inertia_kgm2);
  EXPECT_EQ(a.design_payload.pitch_inertia_kgm2, b.design_payload.pitch_inertia_kgm2);
  EXPECT_EQ(a.max_payload_kg, b.max_payload_kg);
  for (int i = 0; i < wo::kRideHeightCount; ++i) EXPECT_EQ(a.calibration.offset_m[i], b.calibration.offset_m[i]) << "sensor " << i;
  EXPECT_STREQ(a.calibration.source, b.calibration.source);
  EXPECT_STREQ(a.calibration.date, b.calibration.date);
}

const std::string& reference_text() {
  static const std::string t = read_text(kSource + "/vehicles/reference.json");
  return t;
}

// The error parse_vehicle_json gives for the reference file with `from` replaced by `to` once.
std::string error_for(const std::string& from, const std::string& to) {
  std::string text = reference_text();
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos == std::string::npos) return "";
  text.replace(pos, from.size(), to);
  try {
    wv::parse_vehicle_json(text, "vehicles/x.json");
  } catch (const wv::VehicleFileError& e) {
    EXPECT_FALSE(e.io);
    return e.what();
  }
  return "(accepted)";
}

TEST(VehicleFile, ReferenceFileIsTheReferenceDescription) {
  const wo::VehicleDescription d = wv::load_vehicle_file(kSource + "/vehicles/reference.json");
  expect_same(d, wo::reference_description());
}

TEST(VehicleFile, TankerIsAnotherCombinationTheEstimatorIsDesignedFor) {
  const wo::VehicleDescription d = wv::load_vehicle_file(kSource + "/vehicles/6x4-tanker.json");
  const wo::VehicleDescription r = wo::reference_description();
  EXPECT_EQ(wo::description_problem(d), nullptr);
  // Another tractor (wheelbase, mass, springs) and another semitrailer (shorter, higher CG,
  // wider axle spread).
  EXPECT_NE(d.vehicle.axle[1].x_m, r.vehicle.axle[1].x_m);
  EXPECT_NE(d.vehicle.tractor.mass_kg, r.vehicle.tractor.mass_kg);
  EXPECT_NE(d.vehicle.axle[0].spring_rate_N_per_m, r.vehicle.axle[0].spring_rate_N_per_m);
  EXPECT_LT(d.vehicle.fifth_wheel.x_m - d.vehicle.axle[2].x_m, 6.0);  // kingpin to axle centre
  EXPECT_GT(d.vehicle.semitrailer.cg_height_m, r.vehicle.semitrailer.cg_height_m);
  EXPECT_GT(d.geometry.axle_offset_m[3], r.geometry.axle_offset_m[3]);
  const wo::PitchEstimator<double> est(d.vehicle, d.extra, d.geometry,
                                       wheelload::app::EcuApp<double>::pitch_tuning(wheelload::app::default_ecu_config()));
  EXPECT_TRUE(est.design_ok());
}

TEST(VehicleFile, ErrorsNameTheFileAndTheFieldAsAJsonPointer) {
  EXPECT_EQ(error_for("\"spring_rate_N_per_m\": 2052000.0", "\"spring_rate_N_per_m\": 5"),
            "vehicles/x.json: /axle_groups/1/spring_rate_N_per_m: must be a number in 10000..2e+07, is 5");
  EXPECT_EQ(error_for("\"spring_rate_N_per_m\": 2052000.0", "\"spring_rate_N_per_m\": \"2e6\""),
            "vehicles/x.json: /axle_groups/1/spring_rate_N_per_m: must be a number in 10000..2e+07, is \"2e6\"");
  const std::string typo = error_for("\"mass_kg\": 10000.0", "\"mas_kg\": 10000.0");
  EXPECT_EQ(typo.rfind("vehicles/x.json: /tractor/mass_kg: missing", 0), 0u) << typo;
  const std::string unknown = error_for("\"cg_height_m\": 1.1", "\"cg_height_m\": 1.1, \"cg_heigth_m\": 1.2");
  EXPECT_EQ(unknown.rfind("vehicles/x.json: /tractor/cg_heigth_m: unknown key (a typo?)", 0), 0u) << unknown;
  EXPECT_EQ(error_for("\"wheelload-vehicle/1\"", "\"wheelload-vehicle/2\"").rfind("vehicles/x.json: /schema: must be", 0), 0u);
  const std::string offs = error_for("\"axle_offsets_m\": [0.7, -0.7]", "\"axle_offsets_m\": [0.7, 0.0, -0.7]");
  EXPECT_NE(offs.find("/axle_groups/1/axle_offsets_m: must hold 2 offsets: the firmware supports 1 steer, 2 drive and 3 "
                      "semitrailer axles"),
            std::string::npos)
      << offs;
  EXPECT_NE(error_for("\"axle_offsets_m\": [0.7, -0.7]", "\"axle_offsets_m\": [0.9, -0.7]")
                .find("/axle_groups/1/axle_offsets_m: must average to 0"),
            std::string::npos);
  EXPECT_NE(error_for("\"spring_rate_scale\": [1.0, 1.0, 1.0]", "\"spring_rate_scale\": [1.0, 1.0]")
                .find("/calibration/spring_rate_scale: must hold 3 numbers, holds 2"),
            std::string::npos);
  EXPECT_NE(error_for("\"cg_y_m\": 0.0", "\"cg_y_m\": 0.3").find("/semitrailer/design_payload/cg_y_m: must be 0"),
            std::string::npos);
  // description_problem() after the per-field checks: a payload heavier than its semitrailer.
  EXPECT_NE(error_for("\"mass_kg\": 14000.0", "\"mass_kg\": 19800.0").find("vehicles/x.json: /: design_payload"),
            std::string::npos);
  EXPECT_EQ(error_for("{", "[").rfind("vehicles/x.json: not valid JSON: ", 0), 0u);
}

TEST(VehicleFile, UnreadableFilesAreIoErrors) {
  const std::string dir = temp_dir();
  for (const std::string& p : {dir + "/none.json", dir}) {
    try {
      wv::load_vehicle_file(p);
      ADD_FAILURE() << p << " accepted";
    } catch (const wv::VehicleFileError& e) {
      EXPECT_TRUE(e.io) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind(p + ": ", 0), 0u) << e.what();
    }
  }
}

TEST(VehicleFile, WriteReplacesTheCalibrationAndKeepsTheRest) {
  const std::string dir = temp_dir(), path = dir + "/v.json";
  const std::string original = reference_text();
  wo::VehicleDescription d = wv::parse_vehicle_json(original, "reference.json");
  d.calibration.offset_m[5] = -0.0123;
  d.calibration.spring_rate_scale[2] = 1.07;
  std::strcpy(d.calibration.source, "weighbridge 2 loads");
  std::strcpy(d.calibration.date, "2024-05-01");
  wv::write_vehicle_file(path, d, original);
  const std::string written = read_text(path);
  expect_same(wv::load_vehicle_file(path), d);
  // The user's keys and their order stay.
  EXPECT_LT(written.find("\"name\": \"reference\""), written.find("\"tractor\""));
  EXPECT_NE(written.find("\"notes\""), std::string::npos);
  // Only the calibration changed: the text before it is the original's.
  const auto cal = original.find("\"calibration\"");
  EXPECT_EQ(written.substr(0, cal), original.substr(0, cal));
}

TEST(VehicleFile, AFailedWriteLeavesTheOldFile) {
  const std::string dir = temp_dir(), path = dir + "/v.json";
  const std::string original = reference_text();
  { std::ofstream(path) << original; }
  wo::VehicleDescription bad = wo::reference_description();
  bad.calibration.spring_rate_scale[0] = 5.0;  // description_problem refuses it
  EXPECT_THROW(wv::write_vehicle_file(path, bad, original), wv::VehicleFileError);
  EXPECT_EQ(read_text(path), original);
  // A folder that cannot be written to: the write fails, the file stays.
  if (geteuid() != 0) {
    ASSERT_EQ(chmod(dir.c_str(), 0555), 0);
    try {
      wv::write_vehicle_file(path, wo::reference_description(), original);
      ADD_FAILURE() << "wrote into a read-only folder";
    } catch (const wv::VehicleFileError& e) {
      EXPECT_TRUE(e.io) << e.what();
    }
    chmod(dir.c_str(), 0755);
    EXPECT_EQ(read_text(path), original);
  }
}

TEST(CalibrationRecord, RoundTripsEveryField) {
  wo::VehicleDescription d = wv::load_vehicle_file(kSource + "/vehicles/6x4-tanker.json");
  d.calibration.offset_m[11] = 0.0042;
  std::strcpy(d.calibration.date, "2024-05-01T10:00Z");
  std::uint8_t rec[wa::kCalibrationRecordSize];
  ASSERT_EQ(wa::serialise_record(d, rec, sizeof rec), wa::kCalibrationRecordSize);
  EXPECT_EQ(std::memcmp(rec, "WLVD", 4), 0);
  wo::VehicleDescription back = wo::reference_description();
  ASSERT_EQ(wa::parse_record(rec, sizeof rec, back), wa::CalibrationStatus::kOk);
  expect_same(back, d);
  // A flash section larger than the record reads the same.
  std::uint8_t section[1024];
  std::memset(section, 0xFF, sizeof section);
  std::memcpy(section, rec, sizeof rec);
  wo::VehicleDescription back2{};
  EXPECT_EQ(wa::parse_record(section, sizeof section, back2), wa::CalibrationStatus::kOk);
  expect_same(back2, d);
  EXPECT_EQ(wa::serialise_record(d, rec, sizeof rec - 1), 0u);
}

TEST(CalibrationRecord, EverySingleBitFlipIsDetected) {
  std::uint8_t rec[wa::kCalibrationRecordSize];
  wa::serialise_record(wo::reference_description(), rec, sizeof rec);
  for (std::size_t byte = 0; byte < sizeof rec; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      rec[byte] ^= static_cast<std::uint8_t>(1u << bit);
      wo::VehicleDescription d = wo::reference_description();
      d.vehicle.tractor.mass_kg = 1234.0;  // untouched unless the record were taken
      const wa::CalibrationStatus s = wa::parse_record(rec, sizeof rec, d);
      EXPECT_EQ(s, wa::CalibrationStatus::kCorrupt) << "byte " << byte << " bit " << bit;
      EXPECT_EQ(d.vehicle.tractor.mass_kg, 1234.0);
      rec[byte] ^= static_cast<std::uint8_t>(1u << bit);
    }
  }
}

TEST(CalibrationRecord, TruncationMissingAndVersion) {
  std::uint8_t rec[wa::kCalibrationRecordSize];
  wa::serialise_record(wo::reference_description(), rec, sizeof rec);
  wo::VehicleDescription d{};
  for (std::size_t n = 1; n < sizeof rec; ++n) EXPECT_EQ(wa::parse_record(rec, n, d), wa::CalibrationStatus::kCorrupt) << n << " bytes";
  EXPECT_EQ(wa::parse_record(rec, 0, d), wa::CalibrationStatus::kMissing);
  EXPECT_EQ(wa::parse_record(nullptr, 100, d), wa::CalibrationStatus::kMissing);
  std::uint8_t erased[wa::kCalibrationRecordSize];
  std::memset(erased, 0xFF, sizeof erased);
  EXPECT_EQ(wa::parse_record(erased, sizeof erased, d), wa::CalibrationStatus::kMissing);
  std::memset(erased, 0x00, sizeof erased);
  EXPECT_EQ(wa::parse_record(erased, sizeof erased, d), wa::CalibrationStatus::kMissing);
  // An intact record of version 2 (its CRC recomputed).
  rec[4] = 2;
  const std::size_t end = sizeof rec - 4;
  const std::uint32_t crc = wa::crc32_ieee(rec, end);
  for (int i = 0; i < 4; ++i) rec[end + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  EXPECT_EQ(wa::parse_record(rec, sizeof rec, d), wa::CalibrationStatus::kVersion);
}

TEST(CalibrationRecord, OutOfRangeFieldIsRefused) {
  wo::VehicleDescription bad = wo::reference_description();
  bad.vehicle.axle[1].spring_rate_N_per_m = 1.0;  // a mistyped rate, intact record
  std::uint8_t rec[wa::kCalibrationRecordSize];
  wa::serialise_record(bad, rec, sizeof rec);
  wo::VehicleDescription d = wo::reference_description();
  EXPECT_EQ(wa::parse_record(rec, sizeof rec, d), wa::CalibrationStatus::kOutOfRange);
  EXPECT_EQ(d.vehicle.axle[1].spring_rate_N_per_m, wo::reference_description().vehicle.axle[1].spring_rate_N_per_m);
  bad = wo::reference_description();
  bad.calibration.offset_m[3] = 0.5;
  wa::serialise_record(bad, rec, sizeof rec);
  EXPECT_EQ(wa::parse_record(rec, sizeof rec, d), wa::CalibrationStatus::kOutOfRange);
}

TEST(CalibrationRecord, CrcIsZlibs) {
  // zlib.crc32(b"123456789") == 0xCBF43926 (the CRC-32 check value).
  const std::uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(wa::crc32_ieee(check, sizeof check), 0xCBF43926u);
}

TEST(TruckDetails, FromTheReferenceDescriptionAreTheReferenceDetails) {
  const wp::TruckDetails a = wp::details_from(wo::reference_description()), b = wp::reference_truck_details();
  for (int g = 0; g < wo::kAxleCount; ++g) {
    EXPECT_EQ(a.axles_in_group[g], b.axles_in_group[g]);
    EXPECT_EQ(a.spring_half_spacing_m[g], b.spring_half_spacing_m[g]);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(a.axle_offsets_m[g][k], b.axle_offsets_m[g][k]) << g << "/" << k;
  }
  EXPECT_EQ(a.tractor_pitch_inertia_kgm2, b.tractor_pitch_inertia_kgm2);
  EXPECT_EQ(a.semitrailer_pitch_inertia_kgm2, b.semitrailer_pitch_inertia_kgm2);
  EXPECT_EQ(a.fifth_wheel_height_m, b.fifth_wheel_height_m);
  EXPECT_EQ(a.anti_roll_share, b.anti_roll_share);
  EXPECT_EQ(a.sensors.tractor_imu.x_m, b.sensors.tractor_imu.x_m);
  EXPECT_EQ(a.sensors.tractor_imu.y_m, b.sensors.tractor_imu.y_m);
  EXPECT_EQ(a.sensors.tractor_imu.height_m, b.sensors.tractor_imu.height_m);
  EXPECT_EQ(a.sensors.semitrailer_imu.x_m, b.sensors.semitrailer_imu.x_m);
  EXPECT_EQ(a.sensors.semitrailer_imu.y_m, b.sensors.semitrailer_imu.y_m);
  EXPECT_EQ(a.sensors.semitrailer_imu.height_m, b.sensors.semitrailer_imu.height_m);
  EXPECT_EQ(a.sensors.preview_distance_m, b.sensors.preview_distance_m);
  EXPECT_EQ(a.sensors.legacy_heave_x_m, b.sensors.legacy_heave_x_m);
}

TEST(TruckDetails, FromTheTankerDescribeItsTruck) {
  const wo::VehicleDescription d = wv::load_vehicle_file(kSource + "/vehicles/6x4-tanker.json");
  const wp::TruckDescription t = wp::describe_truck(d.vehicle, wp::details_from(d));
  // The tanker's real axles: steer at 0, drive at -4.185 +- 0.685, semitrailer at -9.15 +- 1.36.
  EXPECT_DOUBLE_EQ(t.axle[1].x_m, -3.5);
  EXPECT_DOUBLE_EQ(t.axle[5].x_m, -10.51);
  EXPECT_EQ(t.fifth_wheel_height_m, 1.15);
  EXPECT_EQ(t.sensors.semitrailer_imu.x_m, -7.0);
}

}  // namespace
