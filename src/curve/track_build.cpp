// Building tracks: validating a TrackDesc and preparing its interpolants (per-component F-curves,
// spherical curves for normals, rotation curves for quaternions and transforms, colour spaces).
// track.cpp evaluates what this builds.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "hermite.hpp"
#include "track_impl.hpp"

#include "kinema/curve/track.hpp"
#include "kinema/math/interpolation.hpp"
#include "kinema/math/quaternion.hpp"
#include "kinema/math/rotation_spline.hpp"

namespace kinema::curve {
namespace {

using detail::is_spherical_cubic;
using detail::NormalCurve;
using detail::RotationCurve;
using detail::SlerpSegment;
using detail::sphere_exp;
using detail::sphere_log;
using detail::srgb_decode;
using detail::srgb_encode;
using math::Quat;
using math::Vec3;

constexpr double kEpsilon = std::numeric_limits<double>::epsilon();

core::Error key_error(std::size_t i, const std::string& what) {
  return core::invalid_argument(fmt::format("key {}: {}", i, what));
}

bool all_finite(std::span<const double> v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// ---- Per-component F-curves (scalar, vectors, points, colour, transform translation) ----------

// Builds one F-curve per component c in [offset, offset + dimension) of the keys' values, with
// `encode` applied to each value (colour decoding) and the track's extrapolation and smoothing.
// Hermite-family tangents are computed over the whole vector and handed to the components as
// explicit Hermite tangents.
template <class Encode>
core::Result<std::vector<FCurve>> build_components(const std::vector<TrackKey>& keys,
                                                   std::size_t offset, std::size_t dimension,
                                                   const TrackDesc& desc, Encode encode) {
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
    d.extrapolation = desc.extrapolation;
    d.auto_smoothing = desc.auto_smoothing;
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

// ---- Normals ------------------------------------------------------------------------------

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

// ---- Quaternions --------------------------------------------------------------------------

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

// ---- Validation ---------------------------------------------------------------------------

// The width of a value: fixed by the type, or (colour, points) taken from the first key.
core::Result<std::size_t> track_width(const TrackDesc& desc) {
  const std::vector<TrackKey>& keys = desc.keys;
  std::size_t width = fixed_width(desc.type);
  if (desc.type == TrackType::kColor) {
    width = keys.front().value.size();
    if (width != 3 && width != 4) {
      return key_error(0,
                       fmt::format("a colour has 3 (RGB) or 4 (RGBA) components, not {}", width));
    }
  }
  if (desc.type == TrackType::kPoints) {
    width = keys.front().value.size();
    if (width == 0 || width % 3 != 0) {
      return key_error(
          0,
          fmt::format("a point array has 3 numbers per point; {} is not a positive multiple of 3",
                      width));
    }
  }
  return width;
}

// Each key: a finite time after the previous key's, values, handles and tangents of the track's
// width and finite, an interpolation the type takes, and the handle positions that free and
// aligned Bézier handles need; then the extrapolation the type takes.
core::Result<void> check_keys(const TrackDesc& desc, std::size_t width) {
  const std::vector<TrackKey>& keys = desc.keys;
  const bool spherical = desc.type == TrackType::kNormal || desc.type == TrackType::kQuaternion ||
                         desc.type == TrackType::kTransform;
  const bool rotation_type =
      desc.type == TrackType::kQuaternion || desc.type == TrackType::kTransform;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const TrackKey& k = keys[i];
    if (!std::isfinite(k.time)) return key_error(i, "time must be finite");
    if (i > 0 && !(k.time > keys[i - 1].time)) {
      return key_error(i, fmt::format("time {} does not come after the previous key's {}", k.time,
                                      keys[i - 1].time));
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
      if (auto e = check(*v, what, optional)) return *e;
    }
    if (!rotation_type &&
        (k.interpolation == Interpolation::kSquad || k.interpolation == Interpolation::kSpline)) {
      return key_error(i, fmt::format("'{}' interpolates rotations; a {} track takes bezier, "
                                      "catmull_rom or another interpolation",
                                      to_string(k.interpolation), to_string(desc.type)));
    }
    const auto needs_handle = [](HandleType h) {
      return h == HandleType::kFree || h == HandleType::kAligned;
    };
    if (!spherical && k.interpolation == Interpolation::kBezier) {
      if (needs_handle(k.left_type) && k.left_handle_value.empty() && i > 0) {
        return key_error(i, fmt::format("a {} left handle needs its position (handle_left)",
                                        to_string(k.left_type)));
      }
    }
    if (!spherical && needs_handle(k.right_type) && k.right_handle_value.empty() &&
        k.interpolation == Interpolation::kBezier && i + 1 < keys.size()) {
      return key_error(i, fmt::format("a {} right handle needs its position (handle_right)",
                                      to_string(k.right_type)));
    }
  }
  if ((desc.type == TrackType::kNormal || desc.type == TrackType::kQuaternion) &&
      desc.auto_smoothing != AutoSmoothing::kNone) {
    return core::invalid_argument(fmt::format(
        "auto_smoothing '{}' applies to curves with Bézier handles; a {} track interpolates on "
        "the sphere without them (leave it 'none')",
        to_string(desc.auto_smoothing), to_string(desc.type)));
  }
  if (desc.type == TrackType::kNormal && desc.extrapolation == Extrapolation::kCyclicOffset) {
    return core::invalid_argument(
        "a normal track repeats with 'cyclic' but has no offset per cycle; use cyclic");
  }
  return core::ok();
}

// ---- The interpolants of each type --------------------------------------------------------

// Unit keys (written back into `keys`), the inner control points of the spherical cubic
// segments, and the end rates that linear extrapolation continues.
core::Result<NormalCurve> build_normal_curve(std::vector<TrackKey>& keys) {
  const std::size_t n = keys.size();
  NormalCurve nc;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 v(keys[i].value[0], keys[i].value[1], keys[i].value[2]);
    if (v.norm() < 1e-300) return key_error(i, "a normal must not be the zero vector");
    // Normalising is not idempotent in the last bit; leave unit vectors as given, so that a track
    // rebuilt from its own description is identical.
    nc.keys.push_back(std::abs(v.squaredNorm() - 1.0) <= 4 * kEpsilon ? v : v.normalized());
    keys[i].value = {nc.keys[i].x(), nc.keys[i].y(), nc.keys[i].z()};
    if (i > 0 && nc.keys[i].dot(nc.keys[i - 1]) < -1.0 + 1e-12) {
      return key_error(i, "this normal is opposite the previous one: no shortest arc joins them");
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
  return nc;
}

// Unit, sign-aligned keys (the quaternion at value offset `o`, written back into `keys`), the
// prepared slerp segments, squad's inner points, the C¹ and C² rotation splines where keys ask for
// them, and the end rates (world angular velocity).
core::Result<RotationCurve> build_rotation_curve(std::vector<TrackKey>& keys, std::size_t o,
                                                 const std::vector<double>& key_times) {
  const std::size_t n = keys.size();
  RotationCurve rc;
  for (std::size_t i = 0; i < n; ++i) {
    const std::vector<double>& v = keys[i].value;
    Quat q(v[o], v[o + 1], v[o + 2], v[o + 3]);
    if (q.norm() < 1e-300) return key_error(i, "a rotation quaternion must not be zero");
    if (std::abs(q.squaredNorm() - 1.0) > 4 * kEpsilon) q.normalize();
    if (i > 0 && q.dot(rc.keys.back()) < 0.0) q.coeffs() = -q.coeffs();  // shortest arcs
    rc.keys.push_back(q);
    keys[i].value[o] = q.w(), keys[i].value[o + 1] = q.x(), keys[i].value[o + 2] = q.y(),
    keys[i].value[o + 3] = q.z();
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    rc.slerp.push_back(prepare_slerp(rc.keys[i], rc.keys[i + 1], keys[i].time, keys[i + 1].time));
    rc.slerp.back().linear = keys[i].interpolation == Interpolation::kLinear;
  }
  rc.squad_inner.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    rc.squad_inner[i] =
        math::squad_control(rc.keys[i > 0 ? i - 1 : i], rc.keys[i], rc.keys[i + 1 < n ? i + 1 : i]);
  }
  const bool wants_c1 = std::any_of(keys.begin(), keys.end() - 1, [](const TrackKey& k) {
    return is_spherical_cubic(k.interpolation);
  });
  const bool wants_c2 = std::any_of(keys.begin(), keys.end() - 1, [](const TrackKey& k) {
    return k.interpolation == Interpolation::kSpline;
  });
  if (n >= 2 && (wants_c1 || wants_c2)) {
    std::vector<double> times(key_times);
    for (auto [wanted, kind, slot] :
         {std::tuple{wants_c1, math::RotationSplineKind::kC1Hermite, &rc.c1},
          std::tuple{wants_c2, math::RotationSplineKind::kC2BSpline, &rc.c2}}) {
      if (!wanted) continue;
      auto spline = math::RotationSpline::build(times, rc.keys, {.kind = kind});
      if (!spline) return spline.error();
      *slot = std::move(*spline);
    }
  }
  if (n >= 2) {
    rc.rate_front =
        math::angular_velocity_world(rc.keys[0], rc.keys[1], keys[1].time - keys[0].time);
    rc.rate_back = math::angular_velocity_world(rc.keys[n - 2], rc.keys[n - 1],
                                                keys[n - 1].time - keys[n - 2].time);
  }
  return rc;
}

// Colour: per-component curves in the interpolation space, the output conversion and the gamut
// clamp, into `impl`.
core::Result<void> build_color(const TrackDesc& desc, std::size_t width, Track::Impl& impl) {
  const std::vector<TrackKey>& keys = desc.keys;
  const ColorOptions& options = desc.color;
  const bool space_encoded = options.interpolate_encoded;
  const bool keys_encoded = options.key_encoding == ColorEncoding::kSrgb;
  const auto to_space = [&](std::size_t c, double v) {
    if (c == 3 || keys_encoded == space_encoded) return v;  // alpha is never encoded
    return space_encoded ? srgb_encode(v) : srgb_decode(v);
  };
  const bool out_encoded = options.output_encoding == ColorEncoding::kSrgb;
  impl.decode_output = space_encoded && !out_encoded;
  impl.encode_output = !space_encoded && out_encoded;
  auto curves = build_components(keys, 0, width, desc, to_space);
  if (!curves) return curves.error();
  impl.components = std::move(*curves);
  if (options.clamp_to_gamut) {
    impl.clamp_low.assign(width, 0.0);
    impl.clamp_high.assign(width, 1.0);
    for (std::size_t c = 0; c < width; ++c) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const TrackKey& k : keys) {
        lo = std::min(lo, to_space(c, k.value[c]));
        hi = std::max(hi, to_space(c, k.value[c]));
      }
      if (lo < 0.0 || hi > 1.0) impl.clamp_low[c] = lo, impl.clamp_high[c] = hi;
    }
  }
  return core::ok();
}

}  // namespace

core::Result<Track> Track::build(TrackDesc desc) {
  const auto fail = [&](const core::Error& e) {
    core::Error out = e;
    if (!desc.name.empty()) out.message = fmt::format("track '{}': {}", desc.name, e.message);
    return out;
  };
  std::vector<TrackKey>& keys = desc.keys;
  if (keys.empty()) return fail(core::invalid_argument("a track needs at least one key"));
  const auto width = track_width(desc);
  if (!width) return fail(width.error());
  if (auto checked = check_keys(desc, *width); !checked) return fail(checked.error());

  auto impl = std::make_shared<Impl>();
  Track track;
  track.name_ = desc.name;
  track.type_ = desc.type;
  track.extrapolation_ = desc.extrapolation;
  track.width_ = *width;
  for (const TrackKey& k : keys) track.times_.push_back(k.time);
  const auto identity = [](std::size_t, double v) { return v; };
  switch (desc.type) {
    case TrackType::kNormal: {
      auto normal = build_normal_curve(keys);
      if (!normal) return fail(normal.error());
      impl->normal = std::move(*normal);
      break;
    }
    case TrackType::kQuaternion:
    case TrackType::kTransform: {
      const bool transform = desc.type == TrackType::kTransform;
      auto rotation = build_rotation_curve(keys, transform ? 3 : 0, track.times_);
      if (!rotation) return fail(rotation.error());
      impl->rotation = std::move(*rotation);
      if (transform) {
        auto curves = build_components(keys, 0, 3, desc, identity);
        if (!curves) return fail(curves.error());
        impl->components = std::move(*curves);
      }
      break;
    }
    case TrackType::kColor:
      if (auto built = build_color(desc, *width, *impl); !built) return fail(built.error());
      break;
    default: {
      auto curves = build_components(keys, 0, *width, desc, identity);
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

}  // namespace kinema::curve
