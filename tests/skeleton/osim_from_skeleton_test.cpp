// A kinema skeleton as an OpenSim-style model: the model's FK must put every body where the
// skeleton's FK puts its joint, and every marker where the skeleton carries it (cross-checks of two
// independent FK implementations), on random skeletons of every articulation kind and on the
// bundled CMU walk with the studio's full marker set.
#include "kinema/skeleton/osim_from_skeleton.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "kinema_test/paths.hpp"
#include "random_skeleton.hpp"

#include "kinema/io/bvh.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/motion.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::skeleton {
namespace {

// Largest distance between the skeleton's joints and the model's bodies (positions and, through
// three points of each frame, orientations), metres.
double fk_mismatch(const SkeletonOsimModel& m, const Skeleton& s, std::span<const double> pose,
                   std::span<const double> coordinates) {
  std::vector<math::RigidTransform> world(s.joint_count());
  forward_kinematics(s, pose, world);
  std::vector<math::RigidTransform> bodies(m.model.bodies().size());
  osim_forward_kinematics(m.model, coordinates, bodies);
  double worst = 0.0;
  for (std::size_t j = 0; j < s.joint_count(); ++j) {
    const math::RigidTransform& a = world[j];
    const math::RigidTransform& b = bodies[m.body_of_joint[j].index()];
    for (const math::Vec3& p : {math::Vec3(0, 0, 0), math::Vec3(0.3, 0, 0), math::Vec3(0, 0.3, 0),
                                math::Vec3(0, 0, 0.3)}) {
      worst = std::max(worst, (a.apply(p) - b.apply(p)).norm());
    }
  }
  return worst;
}

TEST(OsimFromSkeleton, RandomSkeletonsOfEveryKindHaveTheSameFkAndRoundTripTheirPoses) {
  for (std::uint64_t seed = 1; seed <= 25; ++seed) {
    auto s = Skeleton::build(test::random_skeleton(seed, {.joints = 14}));
    ASSERT_TRUE(s) << s.error().to_string();
    // A marker on every third joint, at an offset in the joint's frame.
    std::vector<PlacedMarker> markers;
    for (std::size_t j = 0; j < s->joint_count(); j += 3) {
      markers.push_back({fmt::format("m{}", j), JointId{static_cast<std::int32_t>(j)},
                         math::Vec3(0.1, -0.05, 0.02 * static_cast<double>(j))});
    }
    auto m = osim_model_of(*s, markers);
    ASSERT_TRUE(m) << "seed " << seed << ": " << m.error().to_string();
    EXPECT_EQ(m->model.coordinates().size(), s->dof_count()) << seed;
    for (std::uint64_t k = 0; k < 4; ++k) {
      const std::vector<double> pose = test::random_pose(*s, seed * 100 + k);
      std::vector<double> q(m->model.coordinates().size());
      osim_coordinates_of_pose(*m, *s, pose, {}, q);
      EXPECT_LT(fk_mismatch(*m, *s, pose, q), 1e-12) << "seed " << seed;
      // Back to a pose: the same transforms (a ball's quaternion may change sign).
      std::vector<double> back(pose.size());
      pose_of_osim_coordinates(*m, *s, q, back);
      EXPECT_LT(fk_mismatch(*m, *s, back, q), 1e-12) << "seed " << seed;
      // Markers: the model's positions are the skeleton's joint frames applied to the offsets.
      std::vector<math::RigidTransform> world(s->joint_count());
      forward_kinematics(*s, pose, world);
      std::vector<math::RigidTransform> bodies(m->model.bodies().size());
      osim_forward_kinematics(m->model, q, bodies);
      std::vector<math::Vec3> at(markers.size());
      osim_marker_positions(m->model, bodies, at);
      for (std::size_t i = 0; i < markers.size(); ++i) {
        const math::Vec3 expected =
            world[markers[i].ride.index()].apply(markers[i].offset_in_joint);
        EXPECT_LT((at[i] - expected).norm(), 1e-12) << markers[i].name;
      }
    }
  }
}

TEST(OsimFromSkeleton, ContinuousAnglesFollowThePreviousFrame) {
  SkeletonDesc desc;
  desc.joints.push_back({.name = "root", .articulation = FreeJoint{}});
  desc.joints.push_back({.name = "arm", .parent = "root", .articulation = BallJoint{}});
  auto s = Skeleton::build(desc);
  ASSERT_TRUE(s);
  auto m = osim_model_of(*s, {});
  ASSERT_TRUE(m);
  EXPECT_EQ(m->model.coordinates()[0].name, "root_rx");
  EXPECT_EQ(m->model.coordinates()[5].name, "root_tz");
  EXPECT_EQ(m->model.coordinates()[8].name, "arm_rz");
  // A rotation of 3.1 rad about z, then 3.2: the principal angles wrap, the continuous ones go on.
  std::vector<double> previous(9, 0.0);
  std::vector<double> pose = rest_pose(*s);
  std::vector<double> q(9);
  for (const double angle : {3.1, 3.2}) {
    const math::Quat r(Eigen::AngleAxisd(angle, math::Vec3::UnitZ()));
    pose[7] = r.w();
    pose[8] = r.x();
    pose[9] = r.y();
    pose[10] = r.z();
    osim_coordinates_of_pose(*m, *s, pose, previous, q);
    EXPECT_NEAR(q[8], angle, 1e-12);
    EXPECT_NEAR(q[6], 0.0, 1e-12);
    previous = q;
  }
}

TEST(OsimFromSkeleton, RefusesWhatASpatialTransformCannotHold) {
  SkeletonDesc desc;
  ChannelJoint twice;
  twice.channels = {Channel::rotation(math::Vec3::UnitZ()),
                    Channel::rotation(-math::Vec3::UnitZ())};
  desc.joints.push_back({.name = "root", .articulation = twice});
  auto s = Skeleton::build(desc);
  ASSERT_TRUE(s);
  auto m = osim_model_of(*s, {});
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, core::ErrorCode::kUnsupported);
  EXPECT_NE(m.error().message.find("root"), std::string::npos);
  const std::vector<PlacedMarker> stray{{"X", JointId{5}, math::Vec3::Zero()}};
  desc.joints[0].articulation = BallJoint{};
  auto ball = Skeleton::build(desc);
  ASSERT_TRUE(ball);
  EXPECT_EQ(osim_model_of(*ball, stray).error().code, core::ErrorCode::kInvalidArgument);
}

TEST(OsimFromSkeleton, TheBundledCmuWalkWithTheFullMarkerSet) {
  auto motion = io::read_bvh(test::source_dir() / "examples/motions/cmu_walk.bvh");
  ASSERT_TRUE(motion) << motion.error().to_string();
  auto set = builtin_marker_set("full");
  ASSERT_TRUE(set);
  auto placed = place_markers(*set, *motion);
  ASSERT_TRUE(placed) << placed.error().to_string();
  const Skeleton& s = motion->skeleton;
  auto m = osim_model_of(s, placed->markers, math::Vec3::UnitY());
  ASSERT_TRUE(m) << m.error().to_string();
  EXPECT_EQ(m->model.markers().size(), 43U);
  EXPECT_NEAR(m->model.description().gravity.y(), -9.80665, 1e-12);
  std::vector<double> q(m->model.coordinates().size());
  std::vector<double> previous;
  for (std::size_t f = 0; f < motion->frame_count; f += 7) {
    osim_coordinates_of_pose(*m, s, motion->frame(f), previous, q);
    EXPECT_LT(fk_mismatch(*m, s, motion->frame(f), q), 1e-9) << "frame " << f;
    previous = q;
  }
}

}  // namespace
}  // namespace kinema::skeleton
