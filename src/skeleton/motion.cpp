#include "kinema/skeleton/motion.hpp"

#include <fmt/format.h>

#include <cmath>

#include "articulation.hpp"

#include "kinema/skeleton/pose.hpp"

namespace kinema::skeleton {
namespace {

using namespace detail;

// Entry i of a rotation matrix snapped to 0 or ±1 when within 1e-12, so axis-aligned basis changes
// map coordinate axes to coordinate axes exactly.
math::Mat3 snapped(const math::Mat3& m) {
  math::Mat3 out = m;
  for (Eigen::Index i = 0; i < 9; ++i) {
    double& x = out.data()[i];
    if (std::abs(x) < 1e-12) x = 0.0;
    if (std::abs(std::abs(x) - 1.0) < 1e-12) x = x > 0 ? 1.0 : -1.0;
  }
  return out;
}

math::Quat conjugated(const math::Quat& r, const math::Quat& q) {
  if (q.vec().isZero(0.0)) return q;
  return (r * q * r.conjugate()).normalized();
}

}  // namespace

std::span<const double> Motion::frame(std::size_t i) const {
  KINEMA_ASSERT(i < frame_count, "Motion::frame: index out of range");
  const std::size_t n = skeleton.position_count();
  return {positions.data() + i * n, n};
}

std::span<double> Motion::frame(std::size_t i) {
  KINEMA_ASSERT(i < frame_count, "Motion::frame: index out of range");
  const std::size_t n = skeleton.position_count();
  return {positions.data() + i * n, n};
}

double Motion::duration() const noexcept {
  return frame_count < 2 ? 0.0 : static_cast<double>(frame_count - 1) * frame_time;
}

core::Result<Motion> scale_lengths(const Motion& motion, double factor) {
  if (!std::isfinite(factor) || !(factor > 0.0)) {
    return core::invalid_argument(fmt::format("a length scale must be positive, not {}", factor));
  }
  SkeletonDesc desc = motion.skeleton.description();
  std::vector<bool> is_length(motion.skeleton.position_count(), false);
  for (std::size_t k = 0; k < desc.joints.size(); ++k) {
    JointDesc& joint = desc.joints[k];
    joint.offset.translation *= factor;
    const JointId j{static_cast<std::int32_t>(k)};
    const auto at = static_cast<std::size_t>(motion.skeleton.position_begin(j));
    if (std::holds_alternative<PrismaticJoint>(joint.articulation)) is_length[at] = true;
    if (std::holds_alternative<FreeJoint>(joint.articulation))
      is_length[at] = is_length[at + 1] = is_length[at + 2] = true;
    if (const auto* c = std::get_if<ChannelJoint>(&joint.articulation)) {
      for (std::size_t i = 0; i < c->channels.size(); ++i)
        is_length[at + i] = c->channels[i].kind == ChannelKind::kTranslation;
    }
    for (std::size_t d = 0; d < joint.limits.size(); ++d) {
      if (is_length[at + d]) {
        joint.limits[d].lower *= factor;
        joint.limits[d].upper *= factor;
      }
    }
  }
  auto skeleton = Skeleton::build(desc);
  if (!skeleton) return skeleton.error();
  Motion out{*skeleton, motion.frame_time, motion.frame_count, motion.positions};
  const std::size_t n = is_length.size();
  for (std::size_t i = 0; i < out.positions.size(); ++i) {
    if (is_length[i % n]) out.positions[i] *= factor;
  }
  return out;
}

math::Quat y_up_to_z_up() noexcept { return math::Quat(std::sqrt(0.5), std::sqrt(0.5), 0.0, 0.0); }

Motion change_basis(const Motion& motion, const math::Quat& new_from_old) {
  const math::Quat r = new_from_old.normalized();
  const math::Mat3 m = snapped(r.toRotationMatrix());
  const auto turn = [&](const math::Vec3& v) { return math::Vec3(m * v); };
  SkeletonDesc desc = motion.skeleton.description();
  for (JointDesc& joint : desc.joints) {
    joint.offset.translation = turn(joint.offset.translation);
    joint.offset.rotation = conjugated(r, joint.offset.rotation);
    if (auto* a = std::get_if<RevoluteJoint>(&joint.articulation)) a->axis = turn(a->axis);
    if (auto* a = std::get_if<PrismaticJoint>(&joint.articulation)) a->axis = turn(a->axis);
    if (auto* c = std::get_if<ChannelJoint>(&joint.articulation)) {
      for (Channel& ch : c->channels) ch.axis = turn(ch.axis);
    }
    if (joint.cone) joint.cone->twist_axis = turn(joint.cone->twist_axis);
  }
  auto skeleton = Skeleton::build(desc);
  KINEMA_ASSERT(skeleton.has_value(), "change_basis: a rotated valid skeleton must build");
  Motion out{*skeleton, motion.frame_time, motion.frame_count, motion.positions};
  const auto& L = motion.skeleton.layout();
  for (std::size_t f = 0; f < out.frame_count; ++f) {
    std::span<double> q = out.frame(f);
    for (std::size_t k = 0; k < motion.skeleton.joint_count(); ++k) {
      const auto at = static_cast<std::size_t>(
          motion.skeleton.position_begin(JointId{static_cast<std::int32_t>(k)}));
      std::size_t rot = at;
      if (L.kind[k] == kFree) {
        const math::Vec3 t = turn(math::Vec3(q[at], q[at + 1], q[at + 2]));
        q[at] = t.x();
        q[at + 1] = t.y();
        q[at + 2] = t.z();
        rot = at + 3;
      } else if (L.kind[k] != kBall) {
        continue;
      }
      const math::Quat turned = conjugated(r, quat_from_values(q.data() + rot));
      q[rot] = turned.w();
      q[rot + 1] = turned.x();
      q[rot + 2] = turned.y();
      q[rot + 3] = turned.z();
    }
  }
  return out;
}

core::Result<Motion> resample(const Motion& motion, double fps) {
  if (!std::isfinite(fps) || !(fps > 0.0)) {
    return core::invalid_argument(fmt::format("a frame rate must be positive, not {}", fps));
  }
  if (motion.frame_count == 0)
    return core::invalid_argument("a motion without frames cannot be resampled");
  const double step = 1.0 / fps;
  const double span = motion.duration();
  const auto count = static_cast<std::size_t>(std::floor(span / step + 1e-9)) + 1;
  if (count > (std::size_t{1} << 26)) {
    return core::invalid_argument(
        fmt::format("resampling to {} fps would make {} frames", fps, count));
  }
  const std::size_t n = motion.skeleton.position_count();
  Motion out{motion.skeleton, step, count, std::vector<double>(count * n)};
  for (std::size_t i = 0; i < count; ++i) {
    const double x =
        motion.frame_time > 0 ? static_cast<double>(i) * step / motion.frame_time : 0.0;
    auto a = static_cast<std::size_t>(std::floor(x));
    double f = x - static_cast<double>(a);
    if (a + 1 >= motion.frame_count) {
      a = motion.frame_count - 1;
      f = 0.0;
    }
    const std::size_t b = std::min(a + 1, motion.frame_count - 1);
    interpolate_pose(motion.skeleton, motion.frame(a), motion.frame(b), f, out.frame(i));
  }
  return out;
}

}  // namespace kinema::skeleton
