// Forward kinematics (flat pass vs the lecture's matrix stack), poses, limits, Jacobians (vs finite
// differences), centre of mass, motions.
#include <gtest/gtest.h>

#include <cmath>

#include "kinema_test/matchers.hpp"
#include "random_skeleton.hpp"

#include "kinema/math/euler.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/jacobian.hpp"
#include "kinema/skeleton/motion.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::skeleton {
namespace {

Skeleton built(const SkeletonDesc& d) {
  auto s = Skeleton::build(d);
  KINEMA_ASSERT(s.has_value(), "test skeleton must build");
  return *s;
}

std::vector<math::RigidTransform> fk(const Skeleton& s, std::span<const double> q) {
  std::vector<math::RigidTransform> w(s.joint_count());
  forward_kinematics(s, q, w);
  return w;
}

TEST(ForwardKinematics, FlatPassMatchesTheMatrixStack) {
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const Skeleton s = built(test::random_skeleton(seed, {.joints = 25}));
    const auto q = test::random_pose(s, seed * 31);
    const auto world = fk(s, q);
    std::vector<math::Mat4> stack(s.joint_count());
    forward_kinematics_stack(s, q, stack);
    for (std::size_t k = 0; k < world.size(); ++k) {
      EXPECT_LT((world[k].matrix() - stack[k]).cwiseAbs().maxCoeff(), 1e-12)
          << "seed " << seed << " joint " << k;
    }
    // Via local transforms.
    std::vector<math::RigidTransform> local(s.joint_count()), world2(s.joint_count());
    local_transforms(s, q, local);
    local_to_world(s, local, world2);
    for (std::size_t k = 0; k < world.size(); ++k) {
      EXPECT_LT(math::translation_distance(world[k], world2[k]), 1e-14);
      EXPECT_LT(math::rotation_distance(world[k], world2[k]), 1e-14);
    }
  }
}

TEST(ForwardKinematics, TwoLinkArmClosedForm) {
  // Planar arm in the xy plane: shoulder at the origin turning about z, links of 0.7 and 0.4.
  SkeletonDesc d;
  d.joints.push_back({.name = "shoulder", .articulation = RevoluteJoint{math::Vec3::UnitZ()}});
  JointDesc elbow{
      .name = "elbow", .parent = "shoulder", .articulation = RevoluteJoint{math::Vec3::UnitZ()}};
  elbow.offset.translation = {0.7, 0, 0};
  d.joints.push_back(elbow);
  JointDesc hand{.name = "hand", .parent = "elbow", .is_site = true};
  hand.offset.translation = {0.4, 0, 0};
  d.joints.push_back(hand);
  const Skeleton s = built(d);
  const double t1 = 0.3, t2 = -1.1;
  const auto w = fk(s, std::vector<double>{t1, t2});
  EXPECT_VECTOR_NEAR(w[2].translation,
                     math::Vec3(0.7 * std::cos(t1) + 0.4 * std::cos(t1 + t2),
                                0.7 * std::sin(t1) + 0.4 * std::sin(t1 + t2), 0),
                     1e-15);
}

TEST(ForwardKinematics, SubtreeUpdateEqualsFullPass) {
  const Skeleton s = built(test::random_skeleton(3, {.joints = 30}));
  auto q = test::random_pose(s, 5);
  std::vector<math::RigidTransform> local(s.joint_count()), world(s.joint_count());
  local_transforms(s, q, local);
  local_to_world(s, local, world);
  const JointId j{7};
  const auto end = static_cast<std::size_t>(s.subtree_end(j).value());
  for (std::size_t k = j.index(); k < end; ++k)
    local[k] = local[k] * math::RigidTransform{math::Quat(0.8, 0.6, 0, 0), {0.1, 0, 0}};
  const auto before = world;
  update_subtree(s, j, local, world);
  std::vector<math::RigidTransform> full(s.joint_count());
  local_to_world(s, local, full);
  for (std::size_t k = 0; k < world.size(); ++k) {
    EXPECT_LT(math::translation_distance(world[k], full[k]), 1e-14) << k;
    if (k < j.index() || k >= end) {
      EXPECT_EQ(world[k].translation, before[k].translation) << k;
    }
  }
}

TEST(Pose, LocalTransformsRoundTripThroughThePoseVector) {
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    auto desc = test::random_skeleton(seed, {.joints = 20});
    // Only recoverable channel sets: drop the 2-rotation ones.
    for (auto& j : desc.joints) {
      if (auto* c = std::get_if<ChannelJoint>(&j.articulation); c && c->channels.size() == 2)
        c->channels.pop_back();
    }
    const Skeleton s = built(desc);
    auto q = test::random_pose(s, seed + 100);
    std::vector<math::RigidTransform> local(s.joint_count()), again(s.joint_count());
    local_transforms(s, q, local);
    std::vector<double> q2(q.size());
    ASSERT_TRUE(pose_from_local_transforms(s, local, q2, q).has_value());
    local_transforms(s, q2, again);
    for (std::size_t k = 0; k < local.size(); ++k) {
      EXPECT_LT(math::translation_distance(local[k], again[k]), 1e-12) << seed << " " << k;
      EXPECT_LT(math::rotation_distance(local[k], again[k]), 1e-12) << seed << " " << k;
    }
    // With `previous` = q the values themselves come back (angles here are within ±1.5 rad).
    for (std::size_t k = 0; k < s.joint_count(); ++k) {
      const JointId j{static_cast<int>(k)};
      if (std::holds_alternative<BallJoint>(s.joint(j).articulation) ||
          std::holds_alternative<FreeJoint>(s.joint(j).articulation))
        continue;
      for (int i = 0; i < s.position_count(j); ++i) {
        const auto at = static_cast<std::size_t>(s.position_begin(j) + i);
        EXPECT_NEAR(q2[at], q[at], 1e-10) << seed << " " << s.dof_name(s.dof_begin(j) + i);
      }
    }
  }
  // Two rotation channels cannot be recovered from an arbitrary rotation.
  SkeletonDesc d;
  d.joints.push_back({.name = "a",
                      .articulation = ChannelJoint{{Channel::rotation(math::Vec3::UnitX()),
                                                    Channel::rotation(math::Vec3::UnitY())}}});
  const Skeleton s = built(d);
  std::vector<math::RigidTransform> local(1);
  std::vector<double> q(2);
  const auto r = pose_from_local_transforms(s, local, q);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, core::ErrorCode::kUnsupported);
}

TEST(Pose, BvhChannelOrderIsIntrinsic) {
  // "Zrotation Xrotation Yrotation" with values (a, b, c) is R = Rz(a) Rx(b) Ry(c): intrinsic ZXY.
  SkeletonDesc d;
  d.joints.push_back({.name = "hips",
                      .articulation = ChannelJoint{{Channel::rotation(math::Vec3::UnitZ()),
                                                    Channel::rotation(math::Vec3::UnitX()),
                                                    Channel::rotation(math::Vec3::UnitY())}}});
  const Skeleton s = built(d);
  const std::vector<double> q{0.3, -0.7, 1.2};
  const auto w = fk(s, q);
  const auto convention = math::parse_euler_convention("ZXY");
  ASSERT_TRUE(convention.has_value());
  EXPECT_ROTATION_NEAR(w[0].rotation,
                       math::quat_from_euler(math::Vec3(0.3, -0.7, 1.2), *convention), 1e-15);
}

TEST(Pose, LimitsClampAndCones) {
  SkeletonDesc d;
  d.joints.push_back({.name = "knee",
                      .articulation = RevoluteJoint{math::Vec3::UnitX()},
                      .limits = {DofLimit{0.0, 2.5}}});
  JointDesc hip{.name = "hip", .parent = "knee", .articulation = BallJoint{}};
  hip.cone = ConeLimit{
      .twist_axis = math::Vec3::UnitY(), .max_swing = 0.5, .min_twist = -0.2, .max_twist = 0.3};
  d.joints.push_back(hip);
  const Skeleton s = built(d);
  const math::Quat inside =
      Eigen::AngleAxisd(0.4, math::Vec3::UnitX()) * Eigen::AngleAxisd(0.1, math::Vec3::UnitY());
  std::vector<double> q{1.0, inside.w(), inside.x(), inside.y(), inside.z()};
  EXPECT_TRUE(within_limits(s, q));
  EXPECT_FALSE(clamp_to_limits(s, q));
  q[0] = 3.0;
  EXPECT_FALSE(within_limits(s, q));
  const math::Quat outside =
      Eigen::AngleAxisd(1.2, math::Vec3::UnitZ()) * Eigen::AngleAxisd(0.9, math::Vec3::UnitY());
  q[1] = outside.w();
  q[2] = outside.x();
  q[3] = outside.y();
  q[4] = outside.z();
  EXPECT_TRUE(clamp_to_limits(s, q));
  EXPECT_DOUBLE_EQ(q[0], 2.5);
  EXPECT_TRUE(within_limits(s, q, 1e-12));
  // The clamped rotation: swing 0.5 about z (its direction kept), twist 0.3 about y.
  const math::Quat expected =
      Eigen::AngleAxisd(0.5, math::Vec3::UnitZ()) * Eigen::AngleAxisd(0.3, math::Vec3::UnitY());
  EXPECT_ROTATION_NEAR(math::Quat(q[1], q[2], q[3], q[4]), expected, 1e-12);
  q[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(clamp_to_limits(s, q));
  EXPECT_DOUBLE_EQ(q[0], 0.0);
}

TEST(Jacobian, MatchesCentralDifferencesForEveryKind) {
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const Skeleton s = built(test::random_skeleton(seed, {.joints = 15}));
    const auto q = test::random_pose(s, seed * 7);
    const auto world = fk(s, q);
    const JointId j{static_cast<int>(s.joint_count()) - 1};
    const math::Vec3 point(0.2, -0.1, 0.3);
    Jacobian J(6, s.dof_count());
    jacobian(s, q, world, j, point, J);
    const double h = 1e-6;
    std::vector<double> v(s.dof_count(), 0.0), qp(q.size()), qm(q.size());
    for (std::size_t d = 0; d < s.dof_count(); ++d) {
      v.assign(v.size(), 0.0);
      v[d] = 1.0;
      integrate(s, q, v, h, qp);
      integrate(s, q, v, -h, qm);
      const auto wp = fk(s, qp);
      const auto wm = fk(s, qm);
      const math::Vec3 dp = (wp[j.index()].apply(point) - wm[j.index()].apply(point)) / (2 * h);
      const math::Quat dq = wp[j.index()].rotation * wm[j.index()].rotation.conjugate();
      const math::Vec3 omega =
          Eigen::AngleAxisd(dq).axis() * Eigen::AngleAxisd(dq).angle() / (2 * h);
      const math::Vec3 dp_expected = J.col(static_cast<Eigen::Index>(d)).head<3>();
      const math::Vec3 omega_expected = J.col(static_cast<Eigen::Index>(d)).tail<3>();
      EXPECT_LT((dp - dp_expected).norm(), 1e-7)
          << "seed " << seed << " dof " << s.dof_name(static_cast<int>(d));
      EXPECT_LT((omega - omega_expected).norm(), 1e-7)
          << "seed " << seed << " dof " << s.dof_name(static_cast<int>(d));
    }
    // Subset columns equal the full Jacobian's (to rounding: the full one may run the FMA clone).
    std::vector<int> dofs;
    for (int d = static_cast<int>(s.dof_count()) - 1; d >= 0; d -= 2) dofs.push_back(d);
    Jacobian sub(6, static_cast<Eigen::Index>(dofs.size()));
    jacobian(s, q, world, j, point, dofs, sub);
    for (std::size_t c = 0; c < dofs.size(); ++c) {
      EXPECT_LT((sub.col(static_cast<Eigen::Index>(c)) - J.col(dofs[c])).norm(), 1e-13);
    }
  }
}

TEST(CenterOfMass, WeightedMeanAndErrors) {
  SkeletonDesc d;
  d.joints.push_back({.name = "a", .articulation = RevoluteJoint{math::Vec3::UnitZ()}});
  JointDesc b{.name = "b", .parent = "a"};
  b.offset.translation = {1, 0, 0};
  d.joints.push_back(b);
  const Skeleton s = built(d);
  const auto w = fk(s, std::vector<double>{math::kHalfPi});
  const std::vector<SegmentMass> masses{{JointId{0}, 3.0, {0.5, 0, 0}},
                                        {JointId{1}, 1.0, {0, 0, 0}}};
  const auto com = center_of_mass(s, w, masses);
  ASSERT_TRUE(com.has_value());
  EXPECT_VECTOR_NEAR(*com, math::Vec3(0, (3 * 0.5 + 1 * 1.0) / 4, 0), 1e-15);
  EXPECT_FALSE(
      center_of_mass(s, w, std::vector<SegmentMass>{{JointId{0}, -1.0, math::Vec3::Zero()}})
          .has_value());
  EXPECT_FALSE(center_of_mass(s, w, std::vector<SegmentMass>{{JointId{5}, 1.0, math::Vec3::Zero()}})
                   .has_value());
  EXPECT_FALSE(center_of_mass(s, w, std::vector<SegmentMass>{}).has_value());
}

Motion random_motion(std::uint64_t seed, std::size_t frames) {
  const Skeleton s = built(test::random_skeleton(seed, {.joints = 12}));
  Motion m{s, 0.1, frames, {}};
  for (std::size_t f = 0; f < frames; ++f) {
    const auto q = test::random_pose(s, seed * 1000 + f);
    m.positions.insert(m.positions.end(), q.begin(), q.end());
  }
  return m;
}

TEST(Motion, ScalingAndBasisChangeMoveEveryJointAsPromised) {
  const Motion m = random_motion(11, 3);
  const auto scaled = scale_lengths(m, 0.01);
  ASSERT_TRUE(scaled.has_value());
  const Motion turned = change_basis(m, y_up_to_z_up());
  const math::Mat3 R = y_up_to_z_up().toRotationMatrix();
  for (std::size_t f = 0; f < m.frame_count; ++f) {
    const auto w = fk(m.skeleton, m.frame(f));
    const auto ws = fk(scaled->skeleton, scaled->frame(f));
    const auto wt = fk(turned.skeleton, turned.frame(f));
    for (std::size_t k = 0; k < w.size(); ++k) {
      EXPECT_VECTOR_NEAR(ws[k].translation, 0.01 * w[k].translation, 1e-14);
      EXPECT_ROTATION_NEAR(ws[k].rotation, w[k].rotation, 1e-14);
      EXPECT_VECTOR_NEAR(wt[k].translation, R * w[k].translation, 1e-12);
      EXPECT_ROTATION_NEAR(wt[k].rotation,
                           y_up_to_z_up() * w[k].rotation * y_up_to_z_up().conjugate(), 1e-12);
    }
  }
  EXPECT_FALSE(scale_lengths(m, 0.0).has_value());
  EXPECT_FALSE(scale_lengths(m, std::nan("")).has_value());
  // Y-up (0, 1, 0) becomes Z-up (0, 0, 1).
  EXPECT_VECTOR_NEAR(math::Vec3(R * math::Vec3::UnitY()), math::Vec3::UnitZ(), 1e-15);
}

TEST(Motion, ResampleKeepsCommonFramesAndSlerpsBetween) {
  const Motion m = random_motion(5, 4);  // 10 fps, 0.3 s
  const auto up = resample(m, 20.0);
  ASSERT_TRUE(up.has_value());
  EXPECT_EQ(up->frame_count, 7u);
  EXPECT_DOUBLE_EQ(up->frame_time, 0.05);
  for (std::size_t f = 0; f < m.frame_count; ++f) {
    const auto a = fk(m.skeleton, m.frame(f));
    const auto b = fk(up->skeleton, up->frame(2 * f));
    for (std::size_t k = 0; k < a.size(); ++k)
      EXPECT_LT(math::translation_distance(a[k], b[k]), 1e-12);
  }
  // Between frames: each ball joint's rotation is the slerp midpoint.
  const auto& s = m.skeleton;
  for (std::size_t k = 0; k < s.joint_count(); ++k) {
    const JointId j{static_cast<int>(k)};
    if (!std::holds_alternative<BallJoint>(s.joint(j).articulation)) continue;
    const auto at = static_cast<std::size_t>(s.position_begin(j));
    const auto quat = [&](std::span<const double> q) {
      return math::Quat(q[at], q[at + 1], q[at + 2], q[at + 3]).normalized();
    };
    EXPECT_ROTATION_NEAR(quat(up->frame(1)), quat(m.frame(0)).slerp(0.5, quat(m.frame(1))), 1e-12);
  }
  const auto down = resample(m, 4.0);
  ASSERT_TRUE(down.has_value());
  EXPECT_EQ(down->frame_count, 2u);  // t = 0 and 0.25 s
  EXPECT_FALSE(resample(m, -1.0).has_value());
}

}  // namespace
}  // namespace kinema::skeleton
