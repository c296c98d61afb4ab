// Evaluating built tracks (track_build.cpp builds them), and the track names.
#include "kinema/curve/track.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "names.hpp"
#include "segments.hpp"
#include "track_impl.hpp"

#include "kinema/math/interpolation.hpp"
#include "kinema/math/quaternion.hpp"

namespace kinema::curve {
namespace {

using detail::is_spherical_cubic;
using detail::NormalCurve;
using detail::RotationCurve;
using detail::slerp_fraction;
using detail::SlerpSegment;
using detail::sphere_exp;
using detail::sphere_log;
using detail::sphere_slerp;
using detail::srgb_decode;
using detail::srgb_encode;
using math::Quat;
using math::Vec3;

constexpr std::array<std::string_view, 9> kTrackTypeNames{
    "scalar", "vec2", "vec3", "vec4", "color", "normal", "quaternion", "transform", "points"};

Quat rotation_in_segment(const RotationCurve& r, const std::vector<TrackKey>& keys, std::size_t i,
                         double t) {
  const TrackKey& a = keys[i];
  const double dt = keys[i + 1].time - a.time;
  switch (a.interpolation) {
    case Interpolation::kConstant:
      return r.keys[i];
    case Interpolation::kSquad:
      return math::squad(r.keys[i], r.squad_inner[i], r.squad_inner[i + 1], r.keys[i + 1],
                         (t - a.time) / dt);
    case Interpolation::kSpline:
      return r.c2->evaluate(t);
    case Interpolation::kLinear:
      return Quat(r.slerp[i].at(t));
    default:
      if (is_spherical_cubic(a.interpolation)) return r.c1->evaluate(t);
      return math::slerp(r.keys[i], r.keys[i + 1], slerp_fraction(a, dt, t));
  }
}

void store(const Vec3& v, std::span<double> out) noexcept {
  out[0] = v.x(), out[1] = v.y(), out[2] = v.z();
}
void store(const Quat& q, std::span<double> out) noexcept {
  out[0] = q.w(), out[1] = q.x(), out[2] = q.y(), out[3] = q.z();
}

}  // namespace

void Track::Impl::evaluate_normal(std::size_t i, double t, std::span<double> out) const {
  const TrackKey& a = desc.keys[i];
  const double dt = desc.keys[i + 1].time - a.time;
  const NormalCurve& nc = *normal;
  Vec3 v;
  if (a.interpolation == Interpolation::kConstant) {
    v = nc.keys[i];
  } else if (is_spherical_cubic(a.interpolation)) {
    // De Casteljau on the sphere: slerps replace the linear interpolations.
    const double u = (t - a.time) / dt;
    const Vec3& p0 = nc.keys[i];
    const Vec3& p1 = nc.control[2 * i];
    const Vec3& p2 = nc.control[2 * i + 1];
    const Vec3& p3 = nc.keys[i + 1];
    const Vec3 q0 = sphere_slerp(p0, p1, u), q1 = sphere_slerp(p1, p2, u),
               q2 = sphere_slerp(p2, p3, u);
    v = sphere_slerp(sphere_slerp(q0, q1, u), sphere_slerp(q1, q2, u), u);
  } else {
    const double f = slerp_fraction(a, dt, t);
    v = sphere_exp(nc.keys[i], f * sphere_log(nc.keys[i], nc.keys[i + 1]));
  }
  store(v, out);
}

void Track::Impl::evaluate_rotation(std::size_t i, double t, std::span<double> out) const {
  store(rotation_in_segment(*rotation, desc.keys, i, t), out);
}

void Track::Impl::evaluate_spherical(double t, std::span<double> out, SegmentCursor* cursor) const {
  const std::vector<TrackKey>& keys = desc.keys;
  const bool is_normal = normal.has_value();
  const auto write_key = [&](std::size_t k, const Quat& world_offset) {
    if (is_normal) {
      store(Vec3(world_offset * normal->keys[k]), out);
    } else {
      store(Quat(world_offset * rotation->keys[k]), out);
    }
  };
  const std::size_t n = keys.size();
  const double first = times.front(), last = times.back();
  const auto locate = [&](double x) {
    return cursor != nullptr ? detail::segment_of(times, x, *cursor) : detail::segment_of(times, x);
  };
  // `offset` turns the value (cyclic-with-offset rotations); null means none.
  const auto inside = [&](double x, const Quat* offset) {
    const std::size_t i = locate(x);
    if (x == times[i]) return write_key(i, offset != nullptr ? *offset : Quat::Identity());
    if (is_normal) {
      evaluate_normal(i, x, out);
      if (offset != nullptr) store(Vec3(*offset * Vec3(out[0], out[1], out[2])), out);
    } else {
      evaluate_rotation(i, x, out);
      if (offset != nullptr) store(Quat(*offset * Quat(out[0], out[1], out[2], out[3])), out);
    }
  };
  const Quat identity = Quat::Identity();
  if (t > first && t < last) return inside(t, nullptr);
  if (t == first || n == 1 || !std::isfinite(t)) return write_key(t > first ? n - 1 : 0, identity);
  if (t == last) return write_key(n - 1, identity);
  const Extrapolation e = desc.extrapolation;
  if (detail::repeats(e)) {
    const auto [x, cycles] = detail::map_into_cycle(t, first, last);
    Quat offset = identity;
    const bool turns = e == Extrapolation::kCyclicOffset && !is_normal;
    if (turns) {
      // Each cycle turns by the rotation taking the first key to the last one (world frame).
      const Quat delta = rotation->keys.back() * rotation->keys.front().conjugate();
      offset = math::pow(delta, cycles);
    }
    if (x <= first) return write_key(0, offset);
    if (x >= last) return write_key(n - 1, offset);
    return inside(x, turns ? &offset : nullptr);
  }
  const bool before = t < first;
  const std::size_t end = before ? 0 : n - 1;
  const TrackKey& end_key = keys[end];
  if (e != Extrapolation::kLinear ||
      (before ? end_key.interpolation : keys[n - 2].interpolation) == Interpolation::kConstant) {
    return write_key(end, identity);
  }
  const double dt = t - end_key.time;
  if (is_normal) {
    const Vec3 rate = before ? normal->rate_front : normal->rate_back;
    store(sphere_exp(normal->keys[end], rate * dt), out);
  } else {
    const Vec3 rate = before ? rotation->rate_front : rotation->rate_back;
    store(math::integrate_angular_velocity_world(rotation->keys[end], rate, dt), out);
  }
}

const TrackDesc& Track::desc() const noexcept { return impl_->desc; }

void Track::evaluate(double t, std::span<double> out) const noexcept {
  SegmentCursor cursor;  // its walk fails over to the binary search
  evaluate(t, out, cursor);
}

void Track::evaluate(double t, std::span<double> out, SegmentCursor& cursor) const noexcept {
  const Impl& impl = *impl_;
  if (type_ == TrackType::kQuaternion && t > times_.front() && t < times_.back()) {
    // The hot path of rotation clips (mocap: slerp keys): no dispatch beyond the segment's kind.
    const SlerpSegment& segment = impl.rotation->slerp[detail::segment_of(times_, t, cursor)];
    if (segment.linear) {
      store(Quat(segment.at(t)), out);  // exactly the key at its time (cos 0 = 1, sin 0 = 0)
      return;
    }
  }
  switch (type_) {
    case TrackType::kNormal:
    case TrackType::kQuaternion:
      impl.evaluate_spherical(t, out, times_.size() > 1 ? &cursor : nullptr);
      return;
    case TrackType::kTransform: {
      SegmentCursor rotation_cursor = cursor;
      for (std::size_t c = 0; c < 3; ++c) out[c] = impl.components[c].evaluate(t, cursor);
      impl.evaluate_spherical(t, out.subspan(3), times_.size() > 1 ? &rotation_cursor : nullptr);
      return;
    }
    default:
      break;
  }
  // Every component shares the key times, so one cursor serves them all.
  for (std::size_t c = 0; c < width_; ++c) out[c] = impl.components[c].evaluate(t, cursor);
  if (type_ == TrackType::kColor) {
    for (std::size_t c = 0; c < width_; ++c) {
      double v = out[c];
      if (!impl.clamp_low.empty()) v = std::clamp(v, impl.clamp_low[c], impl.clamp_high[c]);
      if (c < 3 && impl.decode_output) v = srgb_decode(v);
      if (c < 3 && impl.encode_output) v = srgb_encode(v);
      out[c] = v;
    }
  }
}

std::size_t fixed_width(TrackType type) noexcept {
  switch (type) {
    case TrackType::kScalar:
      return 1;
    case TrackType::kVec2:
      return 2;
    case TrackType::kVec3:
      return 3;
    case TrackType::kVec4:
      return 4;
    case TrackType::kNormal:
      return 3;
    case TrackType::kQuaternion:
      return 4;
    case TrackType::kTransform:
      return 7;
    case TrackType::kColor:
    case TrackType::kPoints:
      return 0;
  }
  return 0;
}

std::string_view to_string(TrackType type) noexcept {
  return kTrackTypeNames[static_cast<std::size_t>(type)];
}

core::Result<TrackType> parse_track_type(std::string_view name) {
  return detail::parse_name<TrackType>(name, kTrackTypeNames, "track type");
}

std::string_view to_string(ColorEncoding encoding) noexcept {
  return encoding == ColorEncoding::kSrgb ? "srgb" : "linear";
}

core::Result<ColorEncoding> parse_color_encoding(std::string_view name) {
  if (name == "linear") return ColorEncoding::kLinear;
  if (name == "srgb") return ColorEncoding::kSrgb;
  return core::parse_error(fmt::format("unknown colour encoding '{}'; use linear or srgb", name));
}

double srgb_to_linear(double encoded) noexcept { return srgb_decode(encoded); }
double linear_to_srgb(double linear) noexcept { return srgb_encode(linear); }

}  // namespace kinema::curve
