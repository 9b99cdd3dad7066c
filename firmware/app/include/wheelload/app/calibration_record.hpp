#pragma once
/// The vehicle description as the MCU keeps it (issue 15, docs/vehicles.md): a versioned byte
/// record in its own flash section (.wl_calibration), written by `wheelload-vehicle record` from
/// a vehicle file, checked at boot. No heap, no exceptions.
///
///   offset  size  field
///   0       4     magic "WLVD"
///   4       2     version (kCalibrationRecordVersion), little-endian
///   6       2     length: the whole record in bytes, this header and the CRC included
///   8       ...   every field of observer::VehicleDescription in the order of
///                 visit_record_fields(): doubles as IEEE 754 binary64, little-endian; counts
///                 and body indices as one byte; the calibration's texts as fixed-size,
///                 NUL-padded byte fields
///   length-4  4   CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320, init and final xor
///                 0xFFFFFFFF: zlib's crc32) of every byte before it, little-endian
///
/// Doubles rather than float32: the host's description is double, and the record must give the
/// MCU exactly the numbers the vehicle file has (a float32 record would round 0.9315 m and
/// 2.052e6 N/m, and the host and MCU would design their estimators for different trucks); the
/// record stays under 1 KiB of flash and is converted once at boot.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "wheelload/observer/vehicle_description.hpp"

namespace wheelload::app {

/// What parse_record() found. The values are those the status frame carries.
enum class CalibrationStatus : std::uint8_t {
  kOk = 0,          ///< a record of this version, intact and in range: the firmware runs on it
  kMissing = 1,     ///< no record: an empty section, or erased (all 0xFF) or zeroed flash
  kCorrupt = 2,     ///< wrong magic, a length that does not fit, or a CRC mismatch
  kVersion = 3,     ///< an intact record of another version than this firmware reads
  kOutOfRange = 4,  ///< intact, but observer::description_problem() refuses what it describes
  kNotAvailable = 7,  ///< the status frame's "not available" (no record checked: a host tool, the seed mode)
};

/// "ok", "missing", ... (for self-tests and tools).
constexpr const char* calibration_status_name(CalibrationStatus s) {
  switch (s) {
    case CalibrationStatus::kOk: return "ok";
    case CalibrationStatus::kMissing: return "missing";
    case CalibrationStatus::kCorrupt: return "corrupt";
    case CalibrationStatus::kVersion: return "version";
    case CalibrationStatus::kOutOfRange: return "out-of-range";
    case CalibrationStatus::kNotAvailable: return "not-available";
  }
  return "unknown";
}

inline constexpr std::uint8_t kCalibrationMagic[4] = {'W', 'L', 'V', 'D'};
inline constexpr std::uint16_t kCalibrationRecordVersion = 1;
inline constexpr std::size_t kCalibrationHeaderSize = 8;
inline constexpr std::size_t kCalibrationCrcSize = 4;

/// CRC-32 as zlib computes it (crc32(0, data, n)); bitwise, no table (the record is checked
/// once at boot).
inline std::uint32_t crc32_ieee(const std::uint8_t* data, std::size_t n) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= data[i];
    for (int b = 0; b < 8; ++b) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return crc ^ 0xFFFFFFFFu;
}

/// Calls f.real(double&), f.byte(std::uint8_t&) and f.text(char*, size) for every field of the
/// description, in the record's order (D is VehicleDescription or const VehicleDescription).
/// The one list of fields: the writer, the reader and the size below all use it.
template <typename D, typename F>
constexpr void visit_record_fields(D& d, F& f) {
  const auto body = [&](auto& b) {
    f.real(b.mass_kg);
    f.real(b.roll_inertia_kgm2);
    f.real(b.cg_height_m);
    f.real(b.cg_x_m);
  };
  body(d.vehicle.tractor);
  body(d.vehicle.semitrailer);
  for (auto& a : d.vehicle.axle) {
    f.real(a.x_m);
    f.real(a.half_track_m);
    f.real(a.unsprung_mass_kg);
    f.real(a.spring_rate_N_per_m);
    f.real(a.spring_progression_m);
    f.real(a.damper_compression_Ns_per_m);
    f.real(a.damper_rebound_Ns_per_m);
    f.real(a.tyre_rate_N_per_m);
    f.real(a.tyre_damping_Ns_per_m);
    f.body(a.body);
  }
  f.real(d.vehicle.fifth_wheel.x_m);
  f.real(d.vehicle.fifth_wheel.vertical_rate_N_per_m);
  f.real(d.vehicle.fifth_wheel.vertical_damping_Ns_per_m);
  f.real(d.vehicle.fifth_wheel.roll_rate_Nm_per_rad);
  f.real(d.vehicle.fifth_wheel.roll_damping_Nms_per_rad);
  f.real(d.vehicle.roll_axis_height_m);
  f.real(d.vehicle.wheel_centre_height_m);
  f.real(d.vehicle.gravity_mps2);
  f.real(d.extra.tractor_pitch_inertia_kgm2);
  f.real(d.extra.semitrailer_pitch_inertia_kgm2);
  f.real(d.extra.fifth_wheel_height_m);
  for (auto& n : d.geometry.axles_in_group) f.byte(n);
  for (auto& o : d.geometry.axle_offset_m) f.real(o);
  for (auto& s : d.geometry.spring_half_spacing_m) f.real(s);
  f.real(d.geometry.tractor_imu_x_m);
  f.real(d.geometry.tractor_imu_height_m);
  f.real(d.geometry.semitrailer_imu_x_m);
  f.real(d.geometry.semitrailer_imu_height_m);
  f.real(d.design_payload.mass_kg);
  f.real(d.design_payload.cg_x_m);
  f.real(d.design_payload.cg_y_m);
  f.real(d.design_payload.cg_height_m);
  f.real(d.design_payload.roll_inertia_kgm2);
  f.real(d.design_payload.pitch_inertia_kgm2);
  f.real(d.max_payload_kg);
  for (auto& o : d.calibration.offset_m) f.real(o);
  for (auto& s : d.calibration.spring_rate_scale) f.real(s);
  f.text(d.calibration.source, sizeof d.calibration.source);
  f.text(d.calibration.date, sizeof d.calibration.date);
}

namespace record_detail {
struct Size {
  std::size_t n = 0;
  constexpr void real(const double&) { n += 8; }
  constexpr void byte(const std::uint8_t&) { n += 1; }
  constexpr void body(const int&) { n += 1; }
  constexpr void text(const char*, std::size_t size) { n += size; }
};
constexpr std::size_t record_size() {
  const observer::VehicleDescription d{};
  Size s;
  visit_record_fields(d, s);
  return kCalibrationHeaderSize + s.n + kCalibrationCrcSize;
}

inline void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline std::uint16_t get_u16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
inline void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= std::uint32_t{p[i]} << (8 * i);
  return v;
}

struct Writer {
  std::uint8_t* p;
  void real(const double& x) {
    std::uint64_t u;
    std::memcpy(&u, &x, sizeof u);
    for (int i = 0; i < 8; ++i) *p++ = static_cast<std::uint8_t>(u >> (8 * i));
  }
  void byte(const std::uint8_t& b) { *p++ = b; }
  void body(const int& b) { *p++ = static_cast<std::uint8_t>(b); }
  void text(const char* s, std::size_t size) {
    std::size_t i = 0;
    for (; i < size && s[i] != '\0'; ++i) *p++ = static_cast<std::uint8_t>(s[i]);
    for (; i < size; ++i) *p++ = 0;
  }
};

struct Reader {
  const std::uint8_t* p;
  bool text_ok = true;
  void real(double& x) {
    std::uint64_t u = 0;
    for (int i = 0; i < 8; ++i) u |= std::uint64_t{*p++} << (8 * i);
    std::memcpy(&x, &u, sizeof u);
  }
  void byte(std::uint8_t& b) { b = *p++; }
  void body(int& b) { b = *p++; }
  void text(char* s, std::size_t size) {
    for (std::size_t i = 0; i < size; ++i) s[i] = static_cast<char>(*p++);
    if (s[size - 1] != '\0') text_ok = false;  // the field must hold its NUL
  }
};
}  // namespace record_detail

/// Bytes of a record of this version.
inline constexpr std::size_t kCalibrationRecordSize = record_detail::record_size();
static_assert(kCalibrationRecordSize < 0x10000, "the length field is 16 bits");

/// Writes the record of `desc` to `out` (at least kCalibrationRecordSize bytes). Returns the
/// bytes written, 0 when `capacity` is too small. It writes what it is given: a description
/// description_problem() refuses gives a record parse_record() answers kOutOfRange.
inline std::size_t serialise_record(const observer::VehicleDescription& desc, std::uint8_t* out, std::size_t capacity) {
  if (capacity < kCalibrationRecordSize) return 0;
  for (int i = 0; i < 4; ++i) out[i] = kCalibrationMagic[i];
  record_detail::put_u16(out + 4, kCalibrationRecordVersion);
  record_detail::put_u16(out + 6, static_cast<std::uint16_t>(kCalibrationRecordSize));
  record_detail::Writer w{out + kCalibrationHeaderSize};
  visit_record_fields(desc, w);
  const std::size_t body_end = kCalibrationRecordSize - kCalibrationCrcSize;
  record_detail::put_u32(out + body_end, crc32_ieee(out, body_end));
  return kCalibrationRecordSize;
}

/// Checks and reads a record of `len` bytes (the flash section: `len` is the section's size,
/// which may be larger than the record). kOk: `desc` holds it; anything else leaves `desc` as
/// it was. Bit flips and truncation give kCorrupt (a CRC-32 detects every single, double and
/// odd-count bit error and every burst up to 32 bits).
inline CalibrationStatus parse_record(const std::uint8_t* bytes, std::size_t len, observer::VehicleDescription& desc) {
  if (bytes == nullptr || len == 0) return CalibrationStatus::kMissing;
  // Erased flash reads 0xFF, a zero-filled section 0x00: nothing was ever written there.
  {
    const std::size_t n = len < kCalibrationHeaderSize ? len : kCalibrationHeaderSize;
    bool erased = true, zero = true;
    for (std::size_t i = 0; i < n; ++i) {
      erased = erased && bytes[i] == 0xFF;
      zero = zero && bytes[i] == 0x00;
    }
    if (erased || zero) return CalibrationStatus::kMissing;
  }
  if (len < kCalibrationHeaderSize + kCalibrationCrcSize) return CalibrationStatus::kCorrupt;
  for (int i = 0; i < 4; ++i)
    if (bytes[i] != kCalibrationMagic[i]) return CalibrationStatus::kCorrupt;
  const std::size_t length = record_detail::get_u16(bytes + 6);
  if (length < kCalibrationHeaderSize + kCalibrationCrcSize || length > len) return CalibrationStatus::kCorrupt;
  const std::size_t body_end = length - kCalibrationCrcSize;
  if (crc32_ieee(bytes, body_end) != record_detail::get_u32(bytes + body_end)) return CalibrationStatus::kCorrupt;
  if (record_detail::get_u16(bytes + 4) != kCalibrationRecordVersion) return CalibrationStatus::kVersion;
  if (length != kCalibrationRecordSize) return CalibrationStatus::kCorrupt;  // intact, but not what version 1 holds
  observer::VehicleDescription d{};
  record_detail::Reader r{bytes + kCalibrationHeaderSize};
  visit_record_fields(d, r);
  if (!r.text_ok) return CalibrationStatus::kOutOfRange;
  for (int j = 0; j < observer::kAxleCount; ++j) {
    // The firmware's statics: groups 0 and 1 carry the tractor, group 2 the semitrailer.
    if (d.vehicle.axle[j].body != (j == 2 ? 1 : 0)) return CalibrationStatus::kOutOfRange;
  }
  for (const char* t : {d.calibration.source, d.calibration.date}) {
    for (const char* c = t; *c != '\0'; ++c)
      if (static_cast<unsigned char>(*c) < 0x20 || static_cast<unsigned char>(*c) >= 0x7f) return CalibrationStatus::kOutOfRange;
  }
  if (observer::description_problem(d) != nullptr) return CalibrationStatus::kOutOfRange;
  desc = d;
  return CalibrationStatus::kOk;
}

}  // namespace wheelload::app
