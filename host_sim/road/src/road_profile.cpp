// RoadProfile storage and interpolation, ISO 8608 class table, flat profiles and single events.
// The synthesis, CSV import and PSD estimate live in their own files of this folder.
#include "wheelload/road/road_profile.hpp"

#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>

#include "road_internal.hpp"

namespace wheelload::road {

using detail::fmt;

RoadProfile::RoadProfile(double start_m, double spacing_m, std::vector<double> left_m,
                         std::vector<double> right_m)
    : start_m_(start_m),
      spacing_m_(spacing_m),
      left_(std::move(left_m)),
      right_(std::move(right_m)) {
  if (!std::isfinite(start_m_)) {
    throw ProfileError("RoadProfile: start_m must be finite, got " + fmt(start_m_));
  }
  if (!(spacing_m_ > 0.0) || !std::isfinite(spacing_m_)) {
    throw ProfileError("RoadProfile: spacing_m must be > 0 and finite, got " + fmt(spacing_m_));
  }
  if (left_.size() != right_.size()) {
    throw ProfileError("RoadProfile: left has " + std::to_string(left_.size()) +
                       " samples but right has " + std::to_string(right_.size()));
  }
  if (left_.size() < 2) {
    throw ProfileError("RoadProfile: need at least 2 samples per track, got " +
                       std::to_string(left_.size()));
  }
  // A NaN elevation would only show up much later as a NaN wheel load; refuse it here.
  for (std::size_t i = 0; i < left_.size(); ++i) {
    if (!std::isfinite(left_[i]) || !std::isfinite(right_[i])) {
      throw ProfileError("RoadProfile: non-finite elevation at sample " + std::to_string(i));
    }
  }
}

double RoadProfile::end_m() const {
  return start_m_ + static_cast<double>(left_.size() - 1) * spacing_m_;
}

TrackSample RoadProfile::at(double distance_m) const {
  TrackSample sample;
  if (std::isnan(distance_m)) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return TrackSample{nan, nan, nan, nan};
  }
  const std::size_t last = left_.size() - 1;
  if (distance_m < start_m_) {
    sample.left_m = left_.front();
    sample.right_m = right_.front();
    return sample;
  }
  if (distance_m > end_m()) {
    sample.left_m = left_[last];
    sample.right_m = right_[last];
    return sample;
  }
  const double cells = (distance_m - start_m_) / spacing_m_;
  // floor() of a value in [0, last]; the clamp keeps distance == end in the last cell.
  std::size_t i = static_cast<std::size_t>(cells);
  if (i >= last) i = last - 1;
  const double t = cells - static_cast<double>(i);
  const double dl = left_[i + 1] - left_[i];
  const double dr = right_[i + 1] - right_[i];
  sample.left_m = left_[i] + t * dl;
  sample.right_m = right_[i] + t * dr;
  sample.left_slope = dl / spacing_m_;
  sample.right_slope = dr / spacing_m_;
  return sample;
}

Iso8608Class parse_iso8608_class(const std::string& text) {
  if (text.size() == 1) {
    const char c = text[0];
    if (c >= 'A' && c <= 'H') return static_cast<Iso8608Class>(c - 'A');
    if (c >= 'a' && c <= 'h') return static_cast<Iso8608Class>(c - 'a');
  }
  throw ProfileError("ISO 8608 road class: expected one of A..H, got '" + text + "'");
}

double iso8608_gd_n0_m3(Iso8608Class cls) {
  // Class geometric means: 16e-6 m^3 for A, x4 per class (the class limits are at x2 of
  // these; using the limits would make every class one half-class too rough).
  const auto index = static_cast<unsigned>(cls);
  if (index > static_cast<unsigned>(Iso8608Class::H)) {
    throw ProfileError("ISO 8608 road class: invalid enum value " + std::to_string(index));
  }
  return 16e-6 * static_cast<double>(1u << (2u * index));
}

RoadProfile make_flat_profile(double start_m, double length_m, double spacing_m) {
  if (!std::isfinite(start_m)) {
    throw ProfileError("make_flat_profile: start_m must be finite, got " + fmt(start_m));
  }
  if (!(length_m > 0.0) || !std::isfinite(length_m)) {
    throw ProfileError("make_flat_profile: length_m must be > 0, got " + fmt(length_m));
  }
  if (!(spacing_m > 0.0) || !std::isfinite(spacing_m)) {
    throw ProfileError("make_flat_profile: spacing_m must be > 0, got " + fmt(spacing_m));
  }
  const std::size_t points = detail::grid_points("make_flat_profile", length_m, spacing_m);
  return RoadProfile(start_m, spacing_m, std::vector<double>(points, 0.0),
                     std::vector<double>(points, 0.0));
}

namespace {

const char* kind_name(RoadEvent::Kind kind) {
  switch (kind) {
    case RoadEvent::Kind::Bump:
      return "bump";
    case RoadEvent::Kind::Pothole:
      return "pothole";
    case RoadEvent::Kind::Step:
      return "step";
  }
  return "?";
}

}  // namespace

void add_event(RoadProfile& profile, const RoadEvent& event) {
  const std::string where = std::string("road event (") + kind_name(event.kind) +
                            ") at position_m=" + fmt(event.position_m) + ": ";
  if (event.kind != RoadEvent::Kind::Bump && event.kind != RoadEvent::Kind::Pothole &&
      event.kind != RoadEvent::Kind::Step) {
    throw ProfileError(where + "invalid kind");
  }
  if (event.track != RoadEvent::Track::Left && event.track != RoadEvent::Track::Right &&
      event.track != RoadEvent::Track::Both) {
    throw ProfileError(where + "invalid track");
  }
  if (!std::isfinite(event.position_m)) throw ProfileError(where + "position_m is not finite");
  if (!(event.length_m > 0.0) || !std::isfinite(event.length_m)) {
    throw ProfileError(where + "length_m must be > 0, got " + fmt(event.length_m));
  }
  if (!std::isfinite(event.height_m)) {
    throw ProfileError(where + "height_m is not finite");
  }
  const bool pulse = event.kind != RoadEvent::Kind::Step;
  if (pulse && event.height_m < 0.0) {
    // A negative bump is a pothole and a negative pothole a bump: ask for the intended kind
    // instead of guessing which sign convention the caller had in mind.
    throw ProfileError(where + "height_m must be >= 0 for a " + kind_name(event.kind) +
                       " (use the other kind for the opposite sign), got " + fmt(event.height_m));
  }
  const double spacing_m = profile.spacing_m();
  if (pulse && event.length_m < 2.0 * spacing_m) {
    // Shorter than two cells the shape is not represented on the grid at all.
    throw ProfileError(where + "length_m=" + fmt(event.length_m) +
                       " is shorter than two grid spacings (" + fmt(2.0 * spacing_m) + ")");
  }
  const double end_event_m = event.position_m + event.length_m;
  // A small tolerance so that an event ending exactly at the profile end (up to rounding of
  // start + n * spacing) is accepted.
  const double tol_m = 1e-9 * spacing_m;
  if (event.position_m < profile.start_m() - tol_m || end_event_m > profile.end_m() + tol_m) {
    throw ProfileError(where + "event [" + fmt(event.position_m) + ", " + fmt(end_event_m) +
                       "] m lies outside the profile [" + fmt(profile.start_m()) + ", " +
                       fmt(profile.end_m()) + "] m");
  }

  const double signed_height_m =
      event.kind == RoadEvent::Kind::Pothole ? -event.height_m : event.height_m;
  std::vector<double> left = profile.left();
  std::vector<double> right = profile.right();
  const bool on_left = event.track != RoadEvent::Track::Right;
  const bool on_right = event.track != RoadEvent::Track::Left;
  const double pi = 3.14159265358979323846;
  for (std::size_t j = 0; j < left.size(); ++j) {
    const double x_m = profile.start_m() + static_cast<double>(j) * spacing_m;
    const double u = (x_m - event.position_m) / event.length_m;  // 0..1 over the event
    double delta_m = 0.0;
    if (u <= 0.0) {
      continue;
    } else if (u < 1.0) {
      // Bump/pothole: one full (1-cos)/2 period over the length, zero slope at both ends.
      // Step: half a period, a smooth ramp from 0 to the full rise.
      delta_m = pulse ? signed_height_m * 0.5 * (1.0 - std::cos(2.0 * pi * u))
                      : signed_height_m * 0.5 * (1.0 - std::cos(pi * u));
    } else {
      if (pulse) continue;
      delta_m = signed_height_m;
    }
    if (on_left) left[j] += delta_m;
    if (on_right) right[j] += delta_m;
  }
  profile = RoadProfile(profile.start_m(), spacing_m, std::move(left), std::move(right));
}

}  // namespace wheelload::road
