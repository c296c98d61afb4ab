#include "kinema/curve/track.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <tuple>

#include "hermite.hpp"
#include "names.hpp"
#include "segments.hpp"

#include "kinema/math/detail/fast_math.hpp"
#include "kinema/math/interpolation.hpp"
#include "kinema/math/quaternion.hpp"
#include "kinema/math/rotation_spline.hpp"

namespace kinema::curve {
namespace {

using math::Quat;
using math::Vec3;

constexpr double kEpsilon = std::numeric_limits<double>::epsilon();

constexpr std::array<std::string_view, 9> kTrackTypeNames{
    "scalar", "vec2", "vec3", "vec4", "color", "normal", "quaternion", "transform", "points"};

core::Error key_error(std::size_t i, const std::string& what) {
  return core::invalid_argument(fmt::format("key {}: {}", i, what));
}

bool is_easing(Interpolation i) noexcept {
  return static_cast<int>(i) >= static_cast<int>(Interpolation::kSine) &&
         static_cast<int>(i) <= static_cast<int>(Interpolation::kElastic);
}

// The fraction of the way from key a to key b at time t for slerp-based segments (linear or an
// easing family; easings may leave [0, 1] — back and elastic overshoot).
double slerp_fraction(const TrackKey& a, double dt, double t) {
  if (is_easing(a.interpolation)) {
    const auto function = static_cast<EasingFunction>(static_cast<int>(a.interpolation) -
                                                      static_cast<int>(Interpolation::kSine));
    return ease(function, a.easing, t - a.time, 0.0, 1.0, dt, a.easing_parameters);
  }
  return (t - a.time) / dt;
}

bool all_finite(std::span<const double> v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// ---- Per-component F-curves (scalar, vectors, points, colour, transform translation) ----------

// Builds one F-curve per component c in [offset, offset + dimension) of the keys' values, with
// `encode` applied to each value (colour decoding). Hermite-family tangents are computed over the
// whole vector and handed to the components as explicit Hermite tangents.
template <class Encode>
core::Result<std::vector<FCurve>> build_components(const std::vector<TrackKey>& keys,
                                                   std::size_t offset, std::size_t dimension,
                                                   Extrapolation extrapolation, Encode encode) {
  const std::size_t n = keys.size();
  std::vector<double> values(n * dimension), tangent_in(n * dimension, 0.0),
      tangent_out(n * dimension, 0.0);
  std::vector<Key> shape(n);
  for (std::size_t i = 0; i < n; ++i) {
    const TrackKey& k = keys[i];
    for (std::size_t c = 0; c < dimension; ++c) {
      values[i * dimension + c] = encode(c, k.value[offset + c]);
      if (!k.tangent_in.empty()) tangent_in[i * dimension + c] = k.tangent_in[offset + c];
      if (!k.tangent_out.empty()) tangent_out[i * dimension + c] = k.tangent_out[offset + c];
    }
    shape[i].time = k.time;
    shape[i].interpolation = k.interpolation;
    shape[i].tension = k.tension;
    shape[i].continuity = k.continuity;
    shape[i].bias = k.bias;
  }
  // Rotation-only interpolations fall back to smooth automatic Bézier for the vector part.
  for (Key& s : shape) {
    if (s.interpolation == Interpolation::kSquad || s.interpolation == Interpolation::kSpline) {
      s.interpolation = Interpolation::kBezier;
    }
  }
  std::vector<double> start(dimension), end(dimension);
  std::vector<double> seg_out(n * dimension, 0.0), seg_in(n * dimension, 0.0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (!detail::is_hermite_family(shape[i].interpolation)) continue;
    detail::hermite_segment_tangents(shape, values, dimension, i, tangent_out, tangent_in, start,
                                     end);
    std::copy(start.begin(), start.end(),
              seg_out.begin() + static_cast<std::ptrdiff_t>(i * dimension));
    std::copy(end.begin(), end.end(),
              seg_in.begin() + static_cast<std::ptrdiff_t>((i + 1) * dimension));
  }
  std::vector<FCurve> curves;
  curves.reserve(dimension);
  for (std::size_t c = 0; c < dimension; ++c) {
    FCurveDesc d;
    d.extrapolation = extrapolation;
    d.keys.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const TrackKey& k = keys[i];
      Key& out = d.keys[i];
      out.time = k.time;
      out.value = values[i * dimension + c];
      out.interpolation = detail::is_hermite_family(shape[i].interpolation)
                              ? Interpolation::kHermite
                              : shape[i].interpolation;
      out.easing = k.easing;
      out.easing_parameters = k.easing_parameters;
      out.left_type = k.left_type;
      out.right_type = k.right_type;
      out.left_handle = math::Vec2(
          k.left_handle_time,
          k.left_handle_value.empty() ? 0.0 : encode(c, k.left_handle_value[offset + c]));
      out.right_handle = math::Vec2(
          k.right_handle_time,
          k.right_handle_value.empty() ? 0.0 : encode(c, k.right_handle_value[offset + c]));
      out.tangent_out = seg_out[i * dimension + c];
      out.tangent_in = seg_in[i * dimension + c];
    }
    auto curve = FCurve::build(std::move(d));
    if (!curve) return curve.error();
    curves.push_back(std::move(*curve));
  }
  return curves;
}

// ---- Normals: curves on the unit sphere ----------------------------------------------------

Vec3 sphere_log(const Vec3& p, const Vec3& q) {
  const Vec3 w = q - p.dot(q) * p;
  const double s = w.norm();
  if (s == 0.0) return Vec3::Zero();
  return std::atan2(s, p.dot(q)) * (w / s);
}

Vec3 sphere_exp(const Vec3& p, const Vec3& v) {
  const double angle = v.norm();
  if (angle == 0.0) return p;
  return (std::cos(angle) * p + std::sin(angle) * (v / angle)).normalized();
}

Vec3 sphere_slerp(const Vec3& a, const Vec3& b, double u) {
  const double s = a.cross(b).norm();
  const double angle = std::atan2(s, a.dot(b));
  if (angle < 1e-9) return (a + u * (b - a)).normalized();
  return ((std::sin((1.0 - u) * angle) / s) * a + (std::sin(u * angle) / s) * b).normalized();
}

struct NormalCurve {
  std::vector<Vec3> keys;
  std::vector<Vec3> control;  // two inner Bézier points per segment (cubic segments)
  Vec3 rate_front = Vec3::Zero(), rate_back = Vec3::Zero();  // tangent at the ends (rad/s)
};

bool is_spherical_cubic(Interpolation i) noexcept {
  return i == Interpolation::kBezier || detail::is_hermite_family(i);
}

// Tangent (rad/s, in the tangent plane at key k) by the Kochanek–Bartels rule in the log map.
Vec3 normal_tangent(const std::vector<TrackKey>& keys, const std::vector<Vec3>& p, std::size_t k,
                    Interpolation rule, bool outgoing) {
  const std::size_t n = p.size();
  const TrackKey& key = keys[k];
  if (rule == Interpolation::kHermite) {
    const std::vector<double>& m = outgoing ? key.tangent_out : key.tangent_in;
    if (m.empty()) return Vec3::Zero();
    const Vec3 v(m[0], m[1], m[2]);
    return v - v.dot(p[k]) * p[k];  // onto the tangent plane
  }
  double tension = 0.0, continuity = 0.0, bias = 0.0;
  if (rule == Interpolation::kCardinal || rule == Interpolation::kKochanekBartels)
    tension = key.tension;
  if (rule == Interpolation::kKochanekBartels) {
    continuity = key.continuity;
    bias = key.bias;
  }
  if (k == 0) return (1.0 - tension) * sphere_log(p[0], p[1]) / (keys[1].time - keys[0].time);
  if (k + 1 == n)
    return -(1.0 - tension) * sphere_log(p[k], p[k - 1]) / (key.time - keys[k - 1].time);
  const Vec3 d0 = -sphere_log(p[k], p[k - 1]);
  const Vec3 d1 = sphere_log(p[k], p[k + 1]);
  const double w0 =
      outgoing ? (1.0 + bias) * (1.0 + continuity) : (1.0 + bias) * (1.0 - continuity);
  const double w1 =
      outgoing ? (1.0 - bias) * (1.0 - continuity) : (1.0 - bias) * (1.0 + continuity);
  return (1.0 - tension) * (w0 * d0 + w1 * d1) / (keys[k + 1].time - keys[k - 1].time);
}

// ---- Quaternions -------------------------------------------------------------------------

// A slerp segment prepared for sampling: q(u) = cos(uθ) q0 + sin(uθ) q⊥, with q⊥ the unit
// quaternion orthogonal to q0 in the plane of q0 and q1 (q1 sign-aligned to q0, so θ ≤ π/2).
// One sincos of an argument in [0, π/2] and eight multiply-adds per sample.
struct SlerpSegment {
  math::Vec4 q0;
  math::Vec4 perpendicular;
  double angle = 0.0;
  double start = 0.0;
  double inverse_duration = 0.0;
  bool linear = false;  // the segment's key interpolates by plain slerp

  [[nodiscard]] math::Vec4 at(double t) const noexcept {
    const double u = std::clamp((t - start) * inverse_duration, 0.0, 1.0);
    const math::detail::SinCos sc = math::detail::sincos_quarter_turn(u * angle);
    return sc.cos * q0 + sc.sin * perpendicular;
  }
};

SlerpSegment prepare_slerp(const Quat& a, const Quat& b, double t0, double t1) {
  SlerpSegment s;
  s.q0 = a.coeffs();
  math::Vec4 c = b.coeffs();
  double d = s.q0.dot(c);
  if (d < 0.0) c = -c, d = -d;
  const math::Vec4 w = c - d * s.q0;
  const double n = w.norm();
  s.angle = std::atan2(n, d);
  s.perpendicular = n > 0.0 ? math::Vec4(w / n) : math::Vec4::Zero();
  s.start = t0;
  s.inverse_duration = 1.0 / (t1 - t0);
  return s;
}

struct RotationCurve {
  std::vector<Quat> keys;
  std::vector<SlerpSegment> slerp;  // per segment
  std::vector<Quat> squad_inner;    // per key (squad segments)
  std::optional<math::RotationSpline> c1;
  std::optional<math::RotationSpline> c2;
  Vec3 rate_front = Vec3::Zero(), rate_back = Vec3::Zero();  // world angular velocity at the ends
};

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

double srgb_decode(double v) noexcept {
  const double a = std::abs(v);
  const double l = a <= 0.04045 ? a / 12.92 : std::pow((a + 0.055) / 1.055, 2.4);
  return std::copysign(l, v);
}
double srgb_encode(double v) noexcept {
  const double a = std::abs(v);
  // 1.055 (p − 1) + 1 is 1.055 p − 0.055 written so that 1 maps to exactly 1.
  const double e = a <= 0.0031308 ? a * 12.92 : 1.055 * (std::pow(a, 1.0 / 2.4) - 1.0) + 1.0;
  return std::copysign(e, v);
}

void store(const Vec3& v, std::span<double> out) noexcept {
  out[0] = v.x(), out[1] = v.y(), out[2] = v.z();
}
void store(const Quat& q, std::span<double> out) noexcept {
  out[0] = q.w(), out[1] = q.x(), out[2] = q.y(), out[3] = q.z();
}

}  // namespace

struct Track::Impl {
  TrackDesc desc;
  std::vector<double> times;
  std::vector<FCurve> components;  // vector types; the translation of a transform
  std::optional<NormalCurve> normal;
  std::optional<RotationCurve> rotation;
  // Colour: interpolation space → output conversion, and the gamut clamp.
  bool decode_output = false, encode_output = false;
  std::vector<double> clamp_low, clamp_high;

  // The spherical types: t strictly inside the key range, segment i.
  void evaluate_normal(std::size_t i, double t, std::span<double> out) const;
  void evaluate_rotation(std::size_t i, double t, std::span<double> out) const;
  void evaluate_spherical(double t, std::span<double> out, SegmentCursor* cursor) const;
};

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

core::Result<Track> Track::build(TrackDesc desc) {
  const auto fail = [&](const core::Error& e) {
    core::Error out = e;
    if (!desc.name.empty()) out.message = fmt::format("track '{}': {}", desc.name, e.message);
    return out;
  };
  std::vector<TrackKey>& keys = desc.keys;
  if (keys.empty()) return fail(core::invalid_argument("a track needs at least one key"));
  std::size_t width = fixed_width(desc.type);
  if (desc.type == TrackType::kColor) {
    width = keys.front().value.size();
    if (width != 3 && width != 4) {
      return fail(
          key_error(0, fmt::format("a colour has 3 (RGB) or 4 (RGBA) components, not {}", width)));
    }
  }
  if (desc.type == TrackType::kPoints) {
    width = keys.front().value.size();
    if (width == 0 || width % 3 != 0) {
      return fail(key_error(
          0,
          fmt::format("a point array has 3 numbers per point; {} is not a positive multiple of 3",
                      width)));
    }
  }
  const bool spherical = desc.type == TrackType::kNormal || desc.type == TrackType::kQuaternion ||
                         desc.type == TrackType::kTransform;
  const bool rotation_type =
      desc.type == TrackType::kQuaternion || desc.type == TrackType::kTransform;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    TrackKey& k = keys[i];
    if (!std::isfinite(k.time)) return fail(key_error(i, "time must be finite"));
    if (i > 0 && !(k.time > keys[i - 1].time)) {
      return fail(key_error(i, fmt::format("time {} does not come after the previous key's {}",
                                           k.time, keys[i - 1].time)));
    }
    const auto check = [&](const std::vector<double>& v, std::string_view what,
                           bool optional) -> std::optional<core::Error> {
      if (optional && v.empty()) return std::nullopt;
      if (v.size() != width) {
        return key_error(i, fmt::format("{} has {} numbers; a {} track takes {}", what, v.size(),
                                        to_string(desc.type), width));
      }
      if (!all_finite(v)) return key_error(i, fmt::format("{} must be finite", what));
      return std::nullopt;
    };
    for (auto [v, what, optional] : {std::tuple{&k.value, "the value", false},
                                     std::tuple{&k.left_handle_value, "the left handle", true},
                                     std::tuple{&k.right_handle_value, "the right handle", true},
                                     std::tuple{&k.tangent_in, "tangent_in", true},
                                     std::tuple{&k.tangent_out, "tangent_out", true}}) {
      if (auto e = check(*v, what, optional)) return fail(*e);
    }
    if (!rotation_type &&
        (k.interpolation == Interpolation::kSquad || k.interpolation == Interpolation::kSpline)) {
      return fail(key_error(i, fmt::format("'{}' interpolates rotations; a {} track takes bezier, "
                                           "catmull_rom or another interpolation",
                                           to_string(k.interpolation), to_string(desc.type))));
    }
    const auto needs_handle = [](HandleType h) {
      return h == HandleType::kFree || h == HandleType::kAligned;
    };
    if (!spherical && k.interpolation == Interpolation::kBezier) {
      if (needs_handle(k.left_type) && k.left_handle_value.empty() && i > 0) {
        return fail(key_error(i, fmt::format("a {} left handle needs its position (handle_left)",
                                             to_string(k.left_type))));
      }
    }
    if (!spherical && needs_handle(k.right_type) && k.right_handle_value.empty() &&
        k.interpolation == Interpolation::kBezier && i + 1 < keys.size()) {
      return fail(key_error(i, fmt::format("a {} right handle needs its position (handle_right)",
                                           to_string(k.right_type))));
    }
  }
  if (desc.type == TrackType::kNormal && desc.extrapolation == Extrapolation::kCyclicOffset) {
    return fail(core::invalid_argument(
        "a normal track repeats with 'cyclic' but has no offset per cycle; use cyclic"));
  }

  auto impl = std::make_shared<Impl>();
  Track track;
  track.name_ = desc.name;
  track.type_ = desc.type;
  track.extrapolation_ = desc.extrapolation;
  track.width_ = width;
  for (const TrackKey& k : keys) track.times_.push_back(k.time);
  const std::size_t n = keys.size();

  switch (desc.type) {
    case TrackType::kNormal: {
      NormalCurve nc;
      for (std::size_t i = 0; i < n; ++i) {
        const Vec3 v(keys[i].value[0], keys[i].value[1], keys[i].value[2]);
        if (v.norm() < 1e-300) return fail(key_error(i, "a normal must not be the zero vector"));
        // Normalising is not idempotent in the last bit; leave unit vectors as given, so that
        // a track rebuilt from its own description is identical.
        nc.keys.push_back(std::abs(v.squaredNorm() - 1.0) <= 4 * kEpsilon ? v : v.normalized());
        keys[i].value = {nc.keys[i].x(), nc.keys[i].y(), nc.keys[i].z()};
        if (i > 0 && nc.keys[i].dot(nc.keys[i - 1]) < -1.0 + 1e-12) {
          return fail(
              key_error(i, "this normal is opposite the previous one: no shortest arc joins them"));
        }
      }
      nc.control.assign(2 * (n > 0 ? n - 1 : 0), Vec3::Zero());
      for (std::size_t i = 0; i + 1 < n; ++i) {
        const Interpolation rule = keys[i].interpolation;
        if (!is_spherical_cubic(rule)) continue;
        const Interpolation tangent_rule =
            rule == Interpolation::kBezier ? Interpolation::kCatmullRom : rule;
        const double third = (keys[i + 1].time - keys[i].time) / 3.0;
        nc.control[2 * i] =
            sphere_exp(nc.keys[i], normal_tangent(keys, nc.keys, i, tangent_rule, true) * third);
        nc.control[2 * i + 1] = sphere_exp(
            nc.keys[i + 1], -normal_tangent(keys, nc.keys, i + 1, tangent_rule, false) * third);
      }
      if (n >= 2) {
        const auto end_rate = [&](std::size_t a, std::size_t b, bool front) {
          const Interpolation rule = keys[a].interpolation;
          if (is_spherical_cubic(rule)) {
            const Interpolation tangent_rule =
                rule == Interpolation::kBezier ? Interpolation::kCatmullRom : rule;
            return normal_tangent(keys, nc.keys, front ? a : b, tangent_rule, front);
          }
          const Vec3 chord = sphere_log(nc.keys[a], nc.keys[b]) / (keys[b].time - keys[a].time);
          // The chord's rate, carried to the end key's tangent plane.
          return front ? chord
                       : Vec3(-sphere_log(nc.keys[b], nc.keys[a]) / (keys[b].time - keys[a].time));
        };
        nc.rate_front = end_rate(0, 1, true);
        nc.rate_back = end_rate(n - 2, n - 1, false);
      }
      impl->normal = std::move(nc);
      break;
    }
    case TrackType::kQuaternion:
    case TrackType::kTransform: {
      const std::size_t o = desc.type == TrackType::kTransform ? 3 : 0;
      RotationCurve rc;
      for (std::size_t i = 0; i < n; ++i) {
        const std::vector<double>& v = keys[i].value;
        Quat q(v[o], v[o + 1], v[o + 2], v[o + 3]);
        if (q.norm() < 1e-300) return fail(key_error(i, "a rotation quaternion must not be zero"));
        if (std::abs(q.squaredNorm() - 1.0) > 4 * kEpsilon) q.normalize();
        if (i > 0 && q.dot(rc.keys.back()) < 0.0) q.coeffs() = -q.coeffs();  // shortest arcs
        rc.keys.push_back(q);
        keys[i].value[o] = q.w(), keys[i].value[o + 1] = q.x(), keys[i].value[o + 2] = q.y(),
        keys[i].value[o + 3] = q.z();
      }
      for (std::size_t i = 0; i + 1 < n; ++i) {
        rc.slerp.push_back(
            prepare_slerp(rc.keys[i], rc.keys[i + 1], keys[i].time, keys[i + 1].time));
        rc.slerp.back().linear = keys[i].interpolation == Interpolation::kLinear;
      }
      rc.squad_inner.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        rc.squad_inner[i] = math::squad_control(rc.keys[i > 0 ? i - 1 : i], rc.keys[i],
                                                rc.keys[i + 1 < n ? i + 1 : i]);
      }
      const bool wants_c1 = std::any_of(keys.begin(), keys.end() - 1, [](const TrackKey& k) {
        return is_spherical_cubic(k.interpolation);
      });
      const bool wants_c2 = std::any_of(keys.begin(), keys.end() - 1, [](const TrackKey& k) {
        return k.interpolation == Interpolation::kSpline;
      });
      if (n >= 2 && (wants_c1 || wants_c2)) {
        std::vector<double> times(track.times_);
        for (auto [wanted, kind, slot] :
             {std::tuple{wants_c1, math::RotationSplineKind::kC1Hermite, &rc.c1},
              std::tuple{wants_c2, math::RotationSplineKind::kC2BSpline, &rc.c2}}) {
          if (!wanted) continue;
          auto spline = math::RotationSpline::build(times, rc.keys, {.kind = kind});
          if (!spline) return fail(spline.error());
          *slot = std::move(*spline);
        }
      }
      if (n >= 2) {
        rc.rate_front =
            math::angular_velocity_world(rc.keys[0], rc.keys[1], keys[1].time - keys[0].time);
        rc.rate_back = math::angular_velocity_world(rc.keys[n - 2], rc.keys[n - 1],
                                                    keys[n - 1].time - keys[n - 2].time);
      }
      impl->rotation = std::move(rc);
      if (desc.type == TrackType::kTransform) {
        auto curves = build_components(keys, 0, 3, desc.extrapolation,
                                       [](std::size_t, double v) { return v; });
        if (!curves) return fail(curves.error());
        impl->components = std::move(*curves);
      }
      break;
    }
    case TrackType::kColor: {
      const ColorOptions& options = desc.color;
      const bool space_encoded = options.interpolate_encoded;
      const bool keys_encoded = options.key_encoding == ColorEncoding::kSrgb;
      const auto to_space = [&](std::size_t c, double v) {
        if (c == 3 || keys_encoded == space_encoded) return v;  // alpha is never encoded
        return space_encoded ? srgb_encode(v) : srgb_decode(v);
      };
      const bool out_encoded = options.output_encoding == ColorEncoding::kSrgb;
      impl->decode_output = space_encoded && !out_encoded;
      impl->encode_output = !space_encoded && out_encoded;
      auto curves = build_components(keys, 0, width, desc.extrapolation, to_space);
      if (!curves) return fail(curves.error());
      impl->components = std::move(*curves);
      if (options.clamp_to_gamut) {
        impl->clamp_low.assign(width, 0.0);
        impl->clamp_high.assign(width, 1.0);
        for (std::size_t c = 0; c < width; ++c) {
          double lo = std::numeric_limits<double>::infinity(), hi = -lo;
          for (const TrackKey& k : keys) {
            lo = std::min(lo, to_space(c, k.value[c]));
            hi = std::max(hi, to_space(c, k.value[c]));
          }
          if (lo < 0.0 || hi > 1.0) impl->clamp_low[c] = lo, impl->clamp_high[c] = hi;
        }
      }
      break;
    }
    default: {
      auto curves = build_components(keys, 0, width, desc.extrapolation,
                                     [](std::size_t, double v) { return v; });
      if (!curves) return fail(curves.error());
      impl->components = std::move(*curves);
      break;
    }
  }
  impl->times = track.times_;
  impl->desc = std::move(desc);
  track.impl_ = std::move(impl);
  return track;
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
