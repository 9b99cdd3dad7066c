#include "wheelload/vehicle/vehicle_file.hpp"

#include <sys/stat.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "wheelload/common/atomic_file.hpp"
#include "wheelload/common/text.hpp"

namespace wheelload::vehicle {

namespace {

using json = nlohmann::ordered_json;
using observer::VehicleDescription;

// Real axles per group the firmware is built for (observer::TruckSensorGeometry: six axles,
// twelve ride-height sensors). Another layout needs another firmware build.
constexpr int kAxlesInGroup[observer::kAxleCount] = {1, 2, 3};
constexpr const char* kGroupBody[observer::kAxleCount] = {"tractor", "tractor", "semitrailer"};

[[noreturn]] void fail(const std::string& source, const std::string& pointer, const std::string& why) {
  throw VehicleFileError(fmt::format("{}: {}: {}", source, pointer.empty() ? "/" : pointer, why), false);
}

std::string show(const json& v) { return common::printable_excerpt(v.dump(), 60); }

// One JSON object being read: every key must be read (what is left are typos or fields of
// another schema), each value is checked against its range where it is read.
class Object {
 public:
  Object(const json& j, std::string pointer, const std::string& source)
      : j_(j), pointer_(std::move(pointer)), source_(source) {
    if (!j_.is_object()) fail(source_, pointer_, fmt::format("must be an object, is {}", show(j_)));
  }
  Object(const Object&) = delete;

  std::string at(const std::string& key) const { return pointer_ + "/" + key; }
  const std::string& source() const { return source_; }

  const json& get(const std::string& key) {
    seen_.insert(key);
    const auto it = j_.find(key);
    if (it == j_.end()) fail(source_, at(key), "missing (docs/vehicles.md lists every field)");
    return *it;
  }
  bool has(const std::string& key) const { return j_.contains(key); }

  double number(const std::string& key, double lo, double hi) { return check_number(get(key), at(key), lo, hi); }
  double check_number(const json& v, const std::string& where, double lo, double hi) const {
    const bool ok = v.is_number() && std::isfinite(v.get<double>()) && v.get<double>() >= lo && v.get<double>() <= hi;
    if (!ok) fail(source_, where, fmt::format("must be a number in {:g}..{:g}, is {}", lo, hi, show(v)));
    return v.get<double>();
  }
  /// An array of exactly `n` numbers in lo..hi (n < 0: any length 1..3).
  std::vector<double> numbers(const std::string& key, int n, double lo, double hi) {
    const json& v = get(key);
    if (!v.is_array()) fail(source_, at(key), fmt::format("must be an array of numbers, is {}", show(v)));
    if (n >= 0 && static_cast<int>(v.size()) != n)
      fail(source_, at(key), fmt::format("must hold {} numbers, holds {}", n, v.size()));
    std::vector<double> out;
    for (std::size_t i = 0; i < v.size(); ++i) out.push_back(check_number(v[i], fmt::format("{}/{}", at(key), i), lo, hi));
    return out;
  }
  std::string text(const std::string& key, std::size_t max_bytes, bool required) {
    if (!required && !has(key)) {
      seen_.insert(key);
      return {};
    }
    const json& v = get(key);
    if (!v.is_string()) fail(source_, at(key), fmt::format("must be a string, is {}", show(v)));
    const std::string s = v.get<std::string>();
    if (s.size() > max_bytes) fail(source_, at(key), fmt::format("at most {} bytes, is {}", max_bytes, s.size()));
    for (unsigned char c : s)
      if (c < 0x20 || c >= 0x7f) fail(source_, at(key), "printable ASCII only (it goes into the MCU's record)");
    return s;
  }
  void optional_text(const std::string& key) {
    seen_.insert(key);
    if (has(key) && !j_.at(key).is_string()) fail(source_, at(key), fmt::format("must be a string, is {}", show(j_.at(key))));
  }

  /// Refuses the keys nobody read.
  void finish() const {
    std::string known;
    for (const auto& k : seen_) known += (known.empty() ? "" : ", ") + k;
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (seen_.count(it.key()) == 0)
        fail(source_, at(it.key()), fmt::format("unknown key (a typo?); this object has: {}", known));
    }
  }

 private:
  const json& j_;
  std::string pointer_;
  const std::string& source_;
  std::set<std::string> seen_;
};

void copy_text(char* dst, std::size_t size, const std::string& s) {
  std::memset(dst, 0, size);
  std::memcpy(dst, s.data(), std::min(s.size(), size - 1));
}

observer::BodyParams read_body(Object& o, double cg_x_lo, double mass_hi, double pitch_hi, double& pitch_inertia) {
  observer::BodyParams b{};
  b.mass_kg = o.number("mass_kg", 1000.0, mass_hi);
  b.roll_inertia_kgm2 = o.number("roll_inertia_kgm2", 100.0, 1e6);
  pitch_inertia = o.number("pitch_inertia_kgm2", 100.0, pitch_hi);
  b.cg_x_m = o.number("cg_x_m", cg_x_lo, 5.0);
  b.cg_height_m = o.number("cg_height_m", 0.3, 3.5);
  return b;
}

VehicleDescription read(const json& root, const std::string& src) {
  VehicleDescription d{};
  observer::VehicleParams& v = d.vehicle;
  Object top(root, "", src);
  {
    const json& schema = top.get("schema");
    if (!(schema.is_string() && schema.get<std::string>() == kVehicleSchema))
      fail(src, "/schema", fmt::format("must be \"{}\" (the only schema this build reads), is {}", kVehicleSchema, show(schema)));
  }
  top.optional_text("name");
  top.optional_text("notes");
  {
    Object o(top.get("tractor"), "/tractor", src);
    v.tractor = read_body(o, -15.0, 30000.0, 1e7, d.extra.tractor_pitch_inertia_kgm2);
    o.finish();
  }
  {
    Object o(top.get("semitrailer"), "/semitrailer", src);
    v.semitrailer = read_body(o, -25.0, 60000.0, 1e8, d.extra.semitrailer_pitch_inertia_kgm2);
    {
      Object p(o.get("design_payload"), "/semitrailer/design_payload", src);
      observer::PayloadParams& dp = d.design_payload;
      dp.mass_kg = p.number("mass_kg", 0.0, 60000.0);
      dp.cg_x_m = p.number("cg_x_m", -25.0, 5.0);
      dp.cg_y_m = p.number("cg_y_m", -2.0, 2.0);
      // The estimators are designed for a centred load; an off-centre one is estimated on the road.
      if (dp.cg_y_m != 0.0) fail(src, p.at("cg_y_m"), "must be 0 (the design payload is centred; the estimators are designed for a symmetric combination)");
      dp.cg_height_m = p.number("cg_height_m", 0.5, 4.5);
      dp.roll_inertia_kgm2 = p.number("roll_inertia_kgm2", 0.0, 1e6);
      dp.pitch_inertia_kgm2 = p.number("pitch_inertia_kgm2", 0.0, 1e8);
      p.finish();
    }
    d.max_payload_kg = o.number("max_payload_kg", 0.0, 60000.0);
    o.finish();
  }
  {
    Object o(top.get("fifth_wheel"), "/fifth_wheel", src);
    v.fifth_wheel.x_m = o.number("x_m", -15.0, 0.0);
    d.extra.fifth_wheel_height_m = o.number("height_m", 0.5, 2.5);
    v.fifth_wheel.vertical_rate_N_per_m = o.number("vertical_rate_N_per_m", 1e5, 1e9);
    v.fifth_wheel.vertical_damping_Ns_per_m = o.number("vertical_damping_Ns_per_m", 0.0, 1e7);
    v.fifth_wheel.roll_rate_Nm_per_rad = o.number("roll_rate_Nm_per_rad", 1e4, 1e9);
    v.fifth_wheel.roll_damping_Nms_per_rad = o.number("roll_damping_Nms_per_rad", 0.0, 1e7);
    o.finish();
  }
  {
    const json& groups = top.get("axle_groups");
    if (!groups.is_array() || groups.size() != observer::kAxleCount)
      fail(src, "/axle_groups",
           fmt::format("must be an array of 3 axle groups (steer, drive, semitrailer: the firmware supports 1 + 2 + 3 "
                       "real axles), is {}",
                       groups.is_array() ? fmt::format("an array of {}", groups.size()) : show(groups)));
    int real = 0;
    for (int j = 0; j < observer::kAxleCount; ++j) {
      Object o(groups[static_cast<std::size_t>(j)], fmt::format("/axle_groups/{}", j), src);
      observer::AxleParams& a = v.axle[j];
      {
        const json& body = o.get("body");
        if (!(body.is_string() && body.get<std::string>() == kGroupBody[j]))
          fail(src, o.at("body"),
               fmt::format("must be \"{}\" (groups 0 and 1 are the tractor's, group 2 the semitrailer's), is {}",
                           kGroupBody[j], show(body)));
        a.body = j == 2 ? 1 : 0;
      }
      a.x_m = o.number("centre_x_m", -25.0, 0.0);
      if (j == 0 && a.x_m != 0.0) fail(src, o.at("centre_x_m"), "must be 0 (x is measured from the steer axle)");
      {
        const json& offs = o.get("axle_offsets_m");
        if (!offs.is_array() || static_cast<int>(offs.size()) != kAxlesInGroup[j])
          fail(src, o.at("axle_offsets_m"),
               fmt::format("must hold {} offsets: the firmware supports 1 steer, 2 drive and 3 semitrailer axles "
                           "(6 axles, 12 ride-height sensors), is {}",
                           kAxlesInGroup[j], show(offs)));
        const std::vector<double> x = o.numbers("axle_offsets_m", kAxlesInGroup[j], -4.9, 4.9);
        double mean = 0.0;
        for (std::size_t k = 0; k < x.size(); ++k) {
          mean += x[k] / static_cast<double>(x.size());
          if (k > 0 && !(x[k] < x[k - 1])) fail(src, fmt::format("{}/{}", o.at("axle_offsets_m"), k), "the axles must go front to back");
          d.geometry.axle_offset_m[real + static_cast<int>(k)] = x[k];
        }
        // The lumped group acts at the centre of its axles (the statics assume it).
        if (std::abs(mean) > 1e-6)
          fail(src, o.at("axle_offsets_m"), fmt::format("must average to 0 (centre_x_m is the centre of the group's axles), average {:g}", mean));
        d.geometry.axles_in_group[j] = static_cast<std::uint8_t>(kAxlesInGroup[j]);
        real += kAxlesInGroup[j];
      }
      a.half_track_m = o.number("half_track_m", 0.5, 1.5);
      d.geometry.spring_half_spacing_m[j] = o.number("spring_half_spacing_m", 0.06, a.half_track_m);
      a.unsprung_mass_kg = o.number("unsprung_mass_kg", 10.0, 5000.0);
      a.spring_rate_N_per_m = o.number("spring_rate_N_per_m", 1e4, 2e7);
      a.spring_progression_m = o.number("spring_progression_m", 0.0, 1.0);
      a.damper_compression_Ns_per_m = o.number("damper_compression_Ns_per_m", 0.0, 1e6);
      a.damper_rebound_Ns_per_m = o.number("damper_rebound_Ns_per_m", 0.0, 1e6);
      a.tyre_rate_N_per_m = o.number("tyre_rate_N_per_m", 1e4, 5e7);
      a.tyre_damping_Ns_per_m = o.number("tyre_damping_Ns_per_m", 0.0, 1e6);
      o.finish();
    }
    if (!(v.axle[0].x_m > v.axle[1].x_m && v.axle[1].x_m > v.axle[2].x_m))
      fail(src, "/axle_groups", "the groups' centre_x_m must go front to back (steer, drive, semitrailer)");
  }
  v.roll_axis_height_m = top.number("roll_axis_height_m", 0.1, 2.0);
  v.wheel_centre_height_m = top.number("wheel_centre_height_m", 0.2, 1.5);
  // Anywhere on the Earth's surface (9.78 at the equator, 9.83 at the poles).
  v.gravity_mps2 = top.number("gravity_mps2", 9.7, 9.9);
  {
    Object s(top.get("sensors"), "/sensors", src);
    {
      Object i(s.get("tractor_imu"), "/sensors/tractor_imu", src);
      d.geometry.tractor_imu_x_m = i.number("x_m", -15.0, 5.0);
      d.geometry.tractor_imu_height_m = i.number("height_m", 0.2, 4.0);
      i.finish();
    }
    {
      Object i(s.get("semitrailer_imu"), "/sensors/semitrailer_imu", src);
      d.geometry.semitrailer_imu_x_m = i.number("x_m", -25.0, 5.0);
      d.geometry.semitrailer_imu_height_m = i.number("height_m", 0.2, 4.0);
      i.finish();
    }
    s.finish();
  }
  {
    Object c(top.get("calibration"), "/calibration", src);
    const std::vector<double> off = c.numbers("ride_height_offset_m", observer::kRideHeightCount, -0.2, 0.2);
    for (int i = 0; i < observer::kRideHeightCount; ++i) d.calibration.offset_m[i] = off[static_cast<std::size_t>(i)];
    const std::vector<double> sc = c.numbers("spring_rate_scale", observer::kAxleCount, 0.5, 2.0);
    for (int j = 0; j < observer::kAxleCount; ++j) d.calibration.spring_rate_scale[j] = sc[static_cast<std::size_t>(j)];
    copy_text(d.calibration.source, sizeof d.calibration.source,
              c.text("source", observer::kCalibrationSourceSize - 1, false));
    copy_text(d.calibration.date, sizeof d.calibration.date, c.text("date", observer::kCalibrationDateSize - 1, false));
    c.finish();
  }
  top.finish();
  if (const char* problem = observer::description_problem(d)) fail(src, "/", problem);
  return d;
}

json parse_text(const std::string& text, const std::string& source) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // nlohmann's message without its "[json.exception.parse_error.101] " tag.
    std::string what = e.what();
    const auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    throw VehicleFileError(fmt::format("{}: not valid JSON: {}", source, what), false);
  }
}

// Every field of `d` written over `into`, keys already there keeping their place.
void overlay(json& into, const json& from) {
  if (into.is_object() && from.is_object()) {
    for (auto it = from.begin(); it != from.end(); ++it) {
      if (into.contains(it.key())) overlay(into[it.key()], it.value());
      else into[it.key()] = it.value();
    }
  } else if (into.is_array() && from.is_array() && into.size() == from.size() && !from.empty() && from[0].is_object()) {
    for (std::size_t i = 0; i < from.size(); ++i) overlay(into[i], from[i]);
  } else {
    into = from;
  }
}

// JSON text with 2-space indent, arrays of numbers or strings on one line (the twelve offsets
// read as one row).
void pretty(const json& j, int depth, std::string& out) {
  const std::string pad(static_cast<std::size_t>(2 * (depth + 1)), ' '), end_pad(static_cast<std::size_t>(2 * depth), ' ');
  if (j.is_object()) {
    if (j.empty()) {
      out += "{}";
      return;
    }
    out += "{\n";
    bool first = true;
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!first) out += ",\n";
      first = false;
      out += pad + json(it.key()).dump() + ": ";
      pretty(it.value(), depth + 1, out);
    }
    out += "\n" + end_pad + "}";
  } else if (j.is_array()) {
    bool flat = true;
    for (const auto& e : j) flat = flat && e.is_primitive();
    if (flat) {
      out += "[";
      for (std::size_t i = 0; i < j.size(); ++i) out += (i ? ", " : "") + j[i].dump();
      out += "]";
      return;
    }
    out += "[\n";
    for (std::size_t i = 0; i < j.size(); ++i) {
      out += pad;
      pretty(j[i], depth + 1, out);
      out += i + 1 < j.size() ? ",\n" : "\n";
    }
    out += end_pad + "]";
  } else {
    out += j.dump();
  }
}
std::string pretty(const json& j) {
  std::string out;
  pretty(j, 0, out);
  return out + "\n";
}

json to_json(const VehicleDescription& d) {
  const observer::VehicleParams& v = d.vehicle;
  json j;
  j["schema"] = kVehicleSchema;
  j["tractor"] = {{"mass_kg", v.tractor.mass_kg},
                  {"roll_inertia_kgm2", v.tractor.roll_inertia_kgm2},
                  {"pitch_inertia_kgm2", d.extra.tractor_pitch_inertia_kgm2},
                  {"cg_x_m", v.tractor.cg_x_m},
                  {"cg_height_m", v.tractor.cg_height_m}};
  const observer::PayloadParams& p = d.design_payload;
  j["semitrailer"] = {{"mass_kg", v.semitrailer.mass_kg},
                      {"roll_inertia_kgm2", v.semitrailer.roll_inertia_kgm2},
                      {"pitch_inertia_kgm2", d.extra.semitrailer_pitch_inertia_kgm2},
                      {"cg_x_m", v.semitrailer.cg_x_m},
                      {"cg_height_m", v.semitrailer.cg_height_m},
                      {"design_payload",
                       {{"mass_kg", p.mass_kg},
                        {"cg_x_m", p.cg_x_m},
                        {"cg_y_m", p.cg_y_m},
                        {"cg_height_m", p.cg_height_m},
                        {"roll_inertia_kgm2", p.roll_inertia_kgm2},
                        {"pitch_inertia_kgm2", p.pitch_inertia_kgm2}}},
                      {"max_payload_kg", d.max_payload_kg}};
  j["fifth_wheel"] = {{"x_m", v.fifth_wheel.x_m},
                      {"height_m", d.extra.fifth_wheel_height_m},
                      {"vertical_rate_N_per_m", v.fifth_wheel.vertical_rate_N_per_m},
                      {"vertical_damping_Ns_per_m", v.fifth_wheel.vertical_damping_Ns_per_m},
                      {"roll_rate_Nm_per_rad", v.fifth_wheel.roll_rate_Nm_per_rad},
                      {"roll_damping_Nms_per_rad", v.fifth_wheel.roll_damping_Nms_per_rad}};
  json groups = json::array();
  int real = 0;
  for (int g = 0; g < observer::kAxleCount; ++g) {
    const observer::AxleParams& a = v.axle[g];
    json offs = json::array();
    for (int k = 0; k < d.geometry.axles_in_group[g]; ++k) offs.push_back(d.geometry.axle_offset_m[real + k]);
    real += d.geometry.axles_in_group[g];
    groups.push_back({{"body", a.body == 1 ? "semitrailer" : "tractor"},
                      {"centre_x_m", a.x_m},
                      {"axle_offsets_m", offs},
                      {"half_track_m", a.half_track_m},
                      {"spring_half_spacing_m", d.geometry.spring_half_spacing_m[g]},
                      {"unsprung_mass_kg", a.unsprung_mass_kg},
                      {"spring_rate_N_per_m", a.spring_rate_N_per_m},
                      {"spring_progression_m", a.spring_progression_m},
                      {"damper_compression_Ns_per_m", a.damper_compression_Ns_per_m},
                      {"damper_rebound_Ns_per_m", a.damper_rebound_Ns_per_m},
                      {"tyre_rate_N_per_m", a.tyre_rate_N_per_m},
                      {"tyre_damping_Ns_per_m", a.tyre_damping_Ns_per_m}});
  }
  j["axle_groups"] = groups;
  j["roll_axis_height_m"] = v.roll_axis_height_m;
  j["wheel_centre_height_m"] = v.wheel_centre_height_m;
  j["gravity_mps2"] = v.gravity_mps2;
  j["sensors"] = {
      {"tractor_imu", {{"x_m", d.geometry.tractor_imu_x_m}, {"height_m", d.geometry.tractor_imu_height_m}}},
      {"semitrailer_imu", {{"x_m", d.geometry.semitrailer_imu_x_m}, {"height_m", d.geometry.semitrailer_imu_height_m}}}};
  json offsets = json::array(), scales = json::array();
  for (double o : d.calibration.offset_m) offsets.push_back(o);
  for (double s : d.calibration.spring_rate_scale) scales.push_back(s);
  const auto bounded = [](const char* s, std::size_t n) { return std::string(s, strnlen(s, n)); };
  j["calibration"] = {{"ride_height_offset_m", offsets},
                      {"spring_rate_scale", scales},
                      {"source", bounded(d.calibration.source, sizeof d.calibration.source)},
                      {"date", bounded(d.calibration.date, sizeof d.calibration.date)}};
  return j;
}

}  // namespace

VehicleDescription parse_vehicle_json(const std::string& text, const std::string& source_name) {
  return read(parse_text(text, source_name), source_name);
}

VehicleDescription load_vehicle_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw VehicleFileError(fmt::format("{}: is a folder, not a vehicle file", path), true);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw VehicleFileError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)), true);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw VehicleFileError(fmt::format("{}: cannot read: {}", path, std::strerror(errno)), true);
  return parse_vehicle_json(text.str(), path);
}

VehicleDescription vehicle_or_reference(const std::string& path) {
  return path.empty() ? observer::reference_description() : load_vehicle_file(path);
}

std::string vehicle_json(const VehicleDescription& desc) { return pretty(to_json(desc)); }

void write_vehicle_file(const std::string& path, const VehicleDescription& desc, const std::string& original_json) {
  if (const char* problem = observer::description_problem(desc))
    throw VehicleFileError(fmt::format("{}: not written: the description is not usable: {}", path, problem), false);
  json out = original_json.empty() ? json::object() : parse_text(original_json, path + " (as read)");
  if (!out.is_object()) throw VehicleFileError(fmt::format("{}: not written: the text read is not a JSON object", path), false);
  overlay(out, to_json(desc));
  const std::string text = pretty(out);
  // What is written must load again (an old key of the original the loader refuses, say).
  parse_vehicle_json(text, path + " (about to be written)");
  try {
    common::write_file_atomically(path, text);
  } catch (const std::runtime_error& e) {
    throw VehicleFileError(e.what(), true);
  }
}

}  // namespace wheelload::vehicle
