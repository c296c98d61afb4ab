#pragma once
// Seeded random skeletons with every articulation kind, for cross-checks between algorithms.
#include <string>
#include <vector>

#include "kinema/math/random_rotation.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::test {

struct RandomSkeletonOptions {
  int joints = 12;
  bool balls = true;          // ball and free joints (not re-rootable)
  bool before_offset = true;  // some joints articulated before their offset
};

inline math::Vec3 random_unit(math::SplitMix64& rng) {
  return math::random_rotation(rng) * math::Vec3::UnitX();
}

inline int random_int(math::SplitMix64& rng, int lo, int hi) {  // [lo, hi]
  return lo + static_cast<int>(rng.next() % static_cast<std::uint64_t>(hi - lo + 1));
}

inline skeleton::SkeletonDesc random_skeleton(std::uint64_t seed,
                                              RandomSkeletonOptions options = {}) {
  using namespace skeleton;
  math::SplitMix64 rng(seed);
  const auto u = [&](math::SplitMix64& r) { return r.uniform(-1.0, 1.0); };
  SkeletonDesc desc;
  for (int i = 0; i < options.joints; ++i) {
    JointDesc j;
    // (std::string("j").append: GCC 12 at -O3 warns falsely on "j" + std::string, bug 105329.)
    j.name = std::string("j").append(std::to_string(i));
    if (i > 0) j.parent = std::string("j").append(std::to_string(random_int(rng, 0, i - 1)));
    // Drawn z, y, x: the order g++ evaluated Vec3(u(rng), u(rng), u(rng)) in (an unspecified
    // order, left to right in clang), so that a seed gives the same skeleton on every compiler.
    const double z = u(rng), y = u(rng), x = u(rng);
    j.offset.translation = math::Vec3(x, y, z);
    j.offset.rotation = math::random_rotation(rng);
    const int kind = random_int(rng, 0, options.balls ? 6 : 3);
    switch (kind) {
      case 0:
        j.articulation = RevoluteJoint{random_unit(rng)};
        break;
      case 1:
        j.articulation = PrismaticJoint{random_unit(rng)};
        break;
      case 2: {
        ChannelJoint c;
        c.channels = {
            Channel::translation(math::Vec3::UnitX()), Channel::rotation(math::Vec3::UnitZ()),
            Channel::rotation(-math::Vec3::UnitX()), Channel::rotation(math::Vec3::UnitY())};
        j.articulation = c;
        break;
      }
      case 3: {
        ChannelJoint c;
        c.channels = {Channel::rotation(math::Vec3::UnitY()), Channel::rotation(random_unit(rng))};
        j.articulation = c;
        break;
      }
      case 4:
        j.articulation = BallJoint{};
        break;
      case 5:
        j.articulation = FreeJoint{};
        break;
      default:
        j.articulation = FixedJoint{};
        break;
    }
    if (options.before_offset && random_int(rng, 0, 3) == 0) {
      j.placement = ArticulationPlacement::kBeforeOffset;
    }
    desc.joints.push_back(j);
  }
  return desc;
}

// A random pose: scalar values in [-1.5, 1.5], random unit quaternions.
inline std::vector<double> random_pose(const skeleton::Skeleton& s, std::uint64_t seed) {
  math::SplitMix64 rng(seed);
  std::vector<double> q(s.position_count());
  for (auto& x : q) x = rng.uniform(-1.5, 1.5);
  for (std::size_t k = 0; k < s.joint_count(); ++k) {
    const skeleton::JointId j{static_cast<std::int32_t>(k)};
    const auto at = static_cast<std::size_t>(s.position_begin(j));
    std::size_t r = at;
    if (std::holds_alternative<skeleton::FreeJoint>(s.joint(j).articulation))
      r = at + 3;
    else if (!std::holds_alternative<skeleton::BallJoint>(s.joint(j).articulation))
      continue;
    const math::Quat qr = math::random_rotation(rng);
    q[r] = qr.w();
    q[r + 1] = qr.x();
    q[r + 2] = qr.y();
    q[r + 3] = qr.z();
  }
  return q;
}

}  // namespace kinema::test
