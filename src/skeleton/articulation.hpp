#pragma once
// Private helpers shared by the skeleton sources: the articulation transform of one joint from its
// values, and recognising channel joints whose rotation channels form an Euler triple.
#include <array>
#include <cmath>
#include <optional>

#include "kinema/core/detail/hot_clones.hpp"
#include "kinema/math/detail/fast_math.hpp"
#include "kinema/math/euler.hpp"
#include "kinema/math/rigid_transform.hpp"
#include "kinema/skeleton/skeleton.hpp"

// The hot loops (forward kinematics, Jacobians) carry KINEMA_HOT_CLONES
// (core/detail/hot_clones.hpp).

namespace kinema::skeleton::detail {

enum Kind : std::int32_t {
  kFixed = 0,
  kRevolute = 1,
  kPrismatic = 2,
  kBall = 3,
  kFree = 4,
  kChannels = 5
};

// Unit quaternion of a rotation by `angle` about the unit `axis`.
// (Polynomial sincos from math/detail/fast_math.hpp, ≤ 4e-16: libm's calls were most of the cost
// of forward kinematics from a pose.)
inline math::Quat axis_rotation(const math::Vec3& axis, double angle) noexcept {
  const math::detail::SinCos h = math::detail::sincos(0.5 * angle);
  return {h.cos, h.sin * axis.x(), h.sin * axis.y(), h.sin * axis.z()};
}

// q · rotation(angle about coordinate axis `code`): 0–2 = +x, +y, +z, 3–5 = −x, −y, −z. The
// product with an axis quaternion needs 8 multiplications instead of 16.
inline math::Quat times_axis_rotation(const math::Quat& q, int code, double angle) noexcept {
  const math::detail::SinCos h = math::detail::sincos(0.5 * (code >= 3 ? -angle : angle));
  const double c = h.cos;
  const double s = h.sin;
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  switch (code % 3) {
    case 0:
      return {w * c - x * s, x * c + w * s, y * c + z * s, z * c - y * s};
    case 1:
      return {w * c - y * s, x * c - z * s, y * c + w * s, z * c + x * s};
    default:
      return {w * c - z * s, x * c + y * s, y * c - x * s, z * c + w * s};
  }
}

// Normalised quaternion from (w, x, y, z) values; identity for a zero or non-finite one.
inline math::Quat quat_from_values(const double* v) noexcept {
  math::Quat q(v[0], v[1], v[2], v[3]);
  const double n = q.norm();
  if (!(n > 0.0) || !std::isfinite(n)) return math::Quat::Identity();
  q.coeffs() /= n;
  return q;
}

// The articulation's own motion A(values) of joint k.
inline math::RigidTransform articulation_transform(const Skeleton::Layout& L, std::size_t k,
                                                   const double* v) noexcept {
  math::RigidTransform a;
  switch (L.kind[k]) {
    case kRevolute:
      a.rotation = axis_rotation(L.axis[k], v[0]);
      break;
    case kPrismatic:
      a.translation = v[0] * L.axis[k];
      break;
    case kBall:
      a.rotation = quat_from_values(v);
      break;
    case kFree:
      a.translation = math::Vec3(v[0], v[1], v[2]);
      a.rotation = quat_from_values(v + 3);
      break;
    case kChannels: {
      const auto begin = static_cast<std::size_t>(L.channel_begin[k]);
      const auto end = static_cast<std::size_t>(L.channel_begin[k + 1]);
      for (std::size_t c = begin; c < end; ++c) {
        const Channel& ch = L.channels[c];
        const double value = v[c - begin];
        if (ch.kind == ChannelKind::kTranslation) {
          a.translation += value * ch.axis;
        } else if (const int code = L.channel_axis[c]; code >= 0) {
          a.rotation = times_axis_rotation(a.rotation, code, value);
        } else {
          a.rotation = a.rotation * axis_rotation(ch.axis, value);
        }
      }
      break;
    }
    default:
      break;
  }
  return a;
}

// c_from_a = c_from_b · b_from_a, inline and without the renormalisation RigidTransform's
// operator* does (inputs here are unit; the error stays at rounding level along a chain).
inline math::RigidTransform compose(const math::RigidTransform& c_from_b,
                                    const math::RigidTransform& b_from_a) noexcept {
  return {c_from_b.rotation * b_from_a.rotation,
          c_from_b.rotation * b_from_a.translation + c_from_b.translation};
}

// parent_from_joint = offset · A or A · offset. Most offsets (all of BVH's) are pure translations.
inline math::RigidTransform compose_local(const Skeleton::Layout& L, std::size_t k,
                                          const math::RigidTransform& a) noexcept;

// parent_from_joint of joint k for its values v. A revolute joint after its offset is the offset
// turned about the axis: (O.rotation · R(axis, θ), O.translation), with no general composition.
inline math::RigidTransform local_of(const Skeleton::Layout& L, std::size_t k,
                                     const double* v) noexcept {
  if (L.kind[k] == kRevolute && L.before_offset[k] == 0) {
    const math::RigidTransform& o = L.offset[k];
    const int code = L.revolute_axis[k];
    return {code >= 0 ? times_axis_rotation(o.rotation, code, v[0])
                      : o.rotation * axis_rotation(L.axis[k], v[0]),
            o.translation};
  }
  return compose_local(L, k, articulation_transform(L, k, v));
}

inline math::RigidTransform compose_local(const Skeleton::Layout& L, std::size_t k,
                                          const math::RigidTransform& a) noexcept {
  if (L.before_offset[k] != 0) return compose(a, L.offset[k]);
  if (L.offset_is_translation[k] != 0) return {a.rotation, L.offset[k].translation + a.translation};
  return compose(L.offset[k], a);
}

// A channel joint's rotation channels as an Euler triple: intrinsic convention over the channels'
// coordinate axes, the channel index (within the joint) of each angle and its sign (−1 for an
// axis like −y).
struct EulerTriple {
  math::EulerConvention convention;
  std::array<int, 3> channel{};
  std::array<double, 3> sign{};
};

inline std::optional<EulerTriple> euler_triple(const Skeleton::Layout& L, std::size_t k) {
  if (L.kind[k] != kChannels) return std::nullopt;
  const auto begin = static_cast<std::size_t>(L.channel_begin[k]);
  const auto end = static_cast<std::size_t>(L.channel_begin[k + 1]);
  EulerTriple t;
  t.convention.frame = math::EulerFrame::kIntrinsic;
  int found = 0;
  for (std::size_t c = begin; c < end; ++c) {
    const Channel& ch = L.channels[c];
    if (ch.kind != ChannelKind::kRotation) continue;
    if (found == 3) return std::nullopt;
    int axis = 0;
    ch.axis.cwiseAbs().maxCoeff(&axis);
    if (std::abs(std::abs(ch.axis[axis]) - 1.0) > 1e-12) return std::nullopt;
    t.convention.axes[static_cast<std::size_t>(found)] = static_cast<math::Axis>(axis);
    t.channel[static_cast<std::size_t>(found)] = static_cast<int>(c - begin);
    t.sign[static_cast<std::size_t>(found)] = ch.axis[axis] > 0 ? 1.0 : -1.0;
    ++found;
  }
  if (found != 3 || !t.convention.valid()) return std::nullopt;
  return t;
}

}  // namespace kinema::skeleton::detail
