#pragma once
// Private helpers shared by the skeleton sources: the articulation transform of one joint from its
// values, and recognising channel joints whose rotation channels form an Euler triple.
#include <array>
#include <cmath>
#include <optional>

#include "kinema/math/euler.hpp"
#include "kinema/math/rigid_transform.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::skeleton::detail {

enum Kind : std::int32_t { kFixed = 0, kRevolute = 1, kPrismatic = 2, kBall = 3, kFree = 4, kChannels = 5 };

// Unit quaternion of a rotation by `angle` about the unit `axis`.
inline math::Quat axis_rotation(const math::Vec3& axis, double angle) noexcept {
  const double h = 0.5 * angle;
  const double s = std::sin(h);
  return {std::cos(h), s * axis.x(), s * axis.y(), s * axis.z()};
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
    case kRevolute: a.rotation = axis_rotation(L.axis[k], v[0]); break;
    case kPrismatic: a.translation = v[0] * L.axis[k]; break;
    case kBall: a.rotation = quat_from_values(v); break;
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
        } else {
          a.rotation = a.rotation * axis_rotation(ch.axis, value);
        }
      }
      break;
    }
    default: break;
  }
  return a;
}

// parent_from_joint = offset · A or A · offset.
inline math::RigidTransform compose_local(const Skeleton::Layout& L, std::size_t k,
                                          const math::RigidTransform& a) noexcept {
  return L.before_offset[k] != 0 ? a * L.offset[k] : L.offset[k] * a;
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
