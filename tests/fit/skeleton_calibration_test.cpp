// Subject calibration of a kinema skeleton from labelled markers: the studio's CMU walk on a
// figure whose bones are scaled by known factors (legs, arms, trunk differently), markers placed on
// that figure and filmed with noise; the calibration starts from the unscaled figure and its own
// placement and must find the bone lengths and fit the joints, the truth used only to score.
#include "kinema/fit/skeleton_calibration.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "kinema_test/paths.hpp"
#include "kinema_test/reduced.hpp"
#include "kinema_test/subject.hpp"

#include "kinema/io/bvh.hpp"
#include "kinema/math/random_rotation.hpp"
#include "kinema/mocap/studio/simulate.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/humanoid.hpp"
#include "kinema/skeleton/marker_set.hpp"

namespace kinema::fit {
namespace {

using skeleton::JointId;

skeleton::Motion staged_walk() {
  auto file = io::read_bvh(test::source_dir() / "examples/motions/cmu_walk.bvh");
  EXPECT_TRUE(file) << file.error().to_string();
  auto staged = mocap::stage_motion(*file);
  EXPECT_TRUE(staged) << staged.error().to_string();
  return staged->motion;
}

struct Subject {
  skeleton::Motion motion;           // the subject's figure and poses
  skeleton::PlacedMarkerSet placed;  // on the subject
  mocap::MarkerTrajectories markers;
};

Subject film_subject(const skeleton::Motion& generic, double noise_m, std::size_t frames) {
  skeleton::SkeletonDesc desc = generic.skeleton.description();
  for (auto& j : desc.joints) j.offset.translation *= test::subject_bone_factor(j.name);
  auto figure = skeleton::Skeleton::build(desc);
  EXPECT_TRUE(figure);
  Subject s{skeleton::Motion{
                *figure,
                generic.frame_time,
                frames,
                {generic.positions.begin(),
                 generic.positions.begin() +
                     static_cast<std::ptrdiff_t>(frames * generic.skeleton.position_count())}},
            {},
            {}};
  auto set = skeleton::builtin_marker_set("full");
  EXPECT_TRUE(set);
  auto placed = skeleton::place_markers(*set, s.motion.skeleton);
  EXPECT_TRUE(placed) << placed.error().to_string();
  s.placed = *placed;
  std::vector<std::string> names;
  for (const auto& m : s.placed.markers) names.push_back(m.name);
  s.markers = mocap::make_trajectories(names, frames, 1.0 / generic.frame_time);
  math::SplitMix64 rng(17);
  std::vector<math::RigidTransform> world(figure->joint_count());
  for (std::size_t f = 0; f < frames; ++f) {
    skeleton::forward_kinematics(*figure, s.motion.frame(f), world);
    for (std::size_t m = 0; m < names.size(); ++m) {
      math::Vec3 n;
      for (int a = 0; a < 3; ++a) n[a] = noise_m * std::sqrt(3.0) * rng.uniform(-1.0, 1.0);
      s.markers.at(f, m) =
          world[s.placed.markers[m].ride.index()].apply(s.placed.markers[m].offset_in_joint) + n;
    }
  }
  return s;
}

TEST(SkeletonCalibration, MirroredNames) {
  EXPECT_EQ(mirrored_name("LeftUpLeg"), "RightUpLeg");
  EXPECT_EQ(mirrored_name("RightHand"), "LeftHand");
  EXPECT_EQ(mirrored_name("LHipJoint"), "RHipJoint");
  EXPECT_EQ(mirrored_name("femur_l"), "femur_r");
  EXPECT_EQ(mirrored_name("thigh.R"), "thigh.L");
  EXPECT_EQ(mirrored_name("left_knee"), "right_knee");
  EXPECT_EQ(mirrored_name("Spine"), "");
  EXPECT_EQ(mirrored_name("Lx"), "");
}

TEST(SkeletonCalibration, FindsTheSubjectsBonesOnTheStudioWalk) {
  const skeleton::Motion generic = staged_walk();
  const Subject subject = film_subject(generic, 0.002, 120);  // 1 s at 120 Hz, 2 mm noise
  auto set = skeleton::builtin_marker_set("full");
  ASSERT_TRUE(set);
  auto placed = skeleton::place_markers(*set, generic.skeleton);  // on the generic figure
  ASSERT_TRUE(placed);
  auto roles = skeleton::map_humanoid(generic);
  ASSERT_TRUE(roles);
  const std::vector<std::string> locked = pelvis_internal_joints(generic.skeleton, *roles);
  EXPECT_EQ(locked, (std::vector<std::string>{"LHipJoint", "RHipJoint"}));
  // Under the sanitizers (KINEMA_TEST_REDUCED) 16 frames and no second, unlocked solve.
  const std::size_t frames = kinema::test::reduced() ? 16 : 40;
  auto cal = calibrate_skeleton(generic.skeleton, placed->markers, subject.markers,
                                {.max_frames = frames, .locked_joints = locked});
  ASSERT_TRUE(cal) << cal.error().to_string();
  EXPECT_EQ(cal->matched_markers, 43U);
  EXPECT_EQ(cal->frames.size(), frames);
  // The bones the markers span: thigh, shank, foot, upper arm, forearm, both sides.
  const skeleton::Skeleton& truth = subject.motion.skeleton;
  double worst = 0.0;
  double before = 0.0;
  for (const char* bone : {"LeftUpLeg", "LeftLeg", "LeftFoot", "RightLeg", "RightFoot",
                           "LeftForeArm", "LeftHand", "RightForeArm", "RightHand", "LeftToeBase"}) {
    const JointId j = truth.find(bone);
    ASSERT_TRUE(j.valid()) << bone;
    const double t = truth.bone_length(j);
    const double found = cal->skeleton.bone_length(cal->skeleton.find(bone));
    const double generic_length = generic.skeleton.bone_length(generic.skeleton.find(bone));
    std::printf("[ fit ] %-12s truth %.1f mm, generic %.1f, calibrated %.1f\n", bone, 1e3 * t,
                1e3 * generic_length, 1e3 * found);
    worst = std::max(worst, std::abs(found - t));
    before = std::max(before, std::abs(generic_length - t));
  }
  std::printf(
      "[ fit ] calibration: marker RMS %.2f mm, common scale %.3f, worst bone %.1f mm "
      "(generic %.1f)\n",
      1e3 * cal->rms_m, cal->common_scale, 1e3 * worst, 1e3 * before);
  EXPECT_LT(cal->rms_m, 0.004);
  EXPECT_LT(worst, 0.006);
  EXPECT_GT(before, 0.03);
  // The joints at the fitted poses against the subject's: the humanoid's role joints (pelvis,
  // hips, knees, ankles, toes, spine, chest, neck, head, clavicles, shoulders, elbows, wrists,
  // fingers), which the marker set spans.
  std::vector<math::RigidTransform> a(truth.joint_count());
  std::vector<math::RigidTransform> b(truth.joint_count());
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < cal->frames.size(); ++k) {
    skeleton::forward_kinematics(truth, subject.motion.frame(cal->frames[k]), a);
    skeleton::forward_kinematics(cal->skeleton, cal->poses[k], b);
    for (const JointId j : roles->joints) {
      if (!j.valid()) continue;
      sum += (a[j.index()].translation - b[j.index()].translation).norm();
      ++n;
    }
  }
  const double mpjpe = sum / static_cast<double>(n);
  std::printf("[ fit ] role joints at the fitted poses: %.1f mm mean from the subject's\n",
              1e3 * mpjpe);
  // The rest is the neck chain (Neck1 turns the head against the chest markers) and the finger
  // role, which no marker sees.
  EXPECT_LT(mpjpe, 0.012);
  if (kinema::test::reduced()) return;
  // Unlocked, the hip centres wander against the pelvis markers (53 mm measured).
  auto loose = calibrate_skeleton(generic.skeleton, placed->markers, subject.markers);
  ASSERT_TRUE(loose);
  const JointId hip = truth.find("LeftUpLeg");
  double hip_error = 0.0;
  for (std::size_t k = 0; k < loose->frames.size(); ++k) {
    skeleton::forward_kinematics(truth, subject.motion.frame(loose->frames[k]), a);
    skeleton::forward_kinematics(loose->skeleton, loose->poses[k], b);
    hip_error += (a[hip.index()].translation - b[hip.index()].translation).norm();
  }
  EXPECT_GT(hip_error / static_cast<double>(loose->frames.size()), 0.02);
}

TEST(SkeletonCalibration, BadInput) {
  const skeleton::Motion generic = staged_walk();
  auto placed = skeleton::place_markers(*skeleton::builtin_marker_set("minimal"), generic.skeleton);
  ASSERT_TRUE(placed);
  mocap::MarkerTrajectories none = mocap::make_trajectories({"A", "B"}, 5, 100.0);
  const auto unnamed = calibrate_skeleton(generic.skeleton, placed->markers, none);
  ASSERT_FALSE(unnamed);
  EXPECT_NE(unnamed.error().message.find("named"), std::string::npos);
  EXPECT_FALSE(calibrate_skeleton(generic.skeleton, placed->markers, none, {.iterations = 0}));
  std::vector<std::string> names;
  for (const auto& m : placed->markers) names.push_back(m.name);
  const mocap::MarkerTrajectories blind = mocap::make_trajectories(names, 5, 100.0);  // all NaN
  const auto unseen = calibrate_skeleton(generic.skeleton, placed->markers, blind);
  ASSERT_FALSE(unseen);
  EXPECT_NE(unseen.error().message.find("no frame"), std::string::npos);
}

}  // namespace
}  // namespace kinema::fit
