// The capture's last step on labelled markers: a subject (the bundled CMU walk's figure with its
// bones rescaled: legs, arms and trunk differently) filmed as markers with noise, fitted from the
// generic figure — calibration on the first second, marker IK with the floor on every frame — and
// judged against the subject's true joint centres.
#include "kinema/mocap/pipeline/solve_take.hpp"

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

namespace kinema::mocap {
namespace {

struct Filmed {
  skeleton::Motion subject;
  MarkerTrajectories markers;
  MarkerTrajectories joints;
};

Filmed film(const skeleton::Motion& generic, std::size_t frames, double noise_m) {
  skeleton::SkeletonDesc desc = generic.skeleton.description();
  for (auto& j : desc.joints) j.offset.translation *= test::subject_bone_factor(j.name);
  auto figure = skeleton::Skeleton::build(desc);
  EXPECT_TRUE(figure);
  Filmed out{skeleton::Motion{*figure,
                              generic.frame_time,
                              frames,
                              {generic.positions.begin(),
                               generic.positions.begin() +
                                   static_cast<std::ptrdiff_t>(frames * figure->position_count())}},
             {},
             {}};
  auto placed = skeleton::place_markers(*skeleton::builtin_marker_set("full"), *figure);
  EXPECT_TRUE(placed);
  std::vector<std::string> names;
  for (const auto& m : placed->markers) names.push_back(m.name);
  std::vector<std::string> joint_names;
  for (std::size_t j = 0; j < figure->joint_count(); ++j) {
    joint_names.push_back(figure->name(skeleton::JointId{static_cast<std::int32_t>(j)}));
  }
  out.markers = make_trajectories(names, frames, 1.0 / generic.frame_time);
  out.joints = make_trajectories(joint_names, frames, 1.0 / generic.frame_time);
  math::SplitMix64 rng(5);
  std::vector<math::RigidTransform> world(figure->joint_count());
  for (std::size_t f = 0; f < frames; ++f) {
    skeleton::forward_kinematics(*figure, out.subject.frame(f), world);
    // Lift the figure so its lowest joint stays on the floor's side as filmed (the staged walk
    // stands on z = 0).
    for (std::size_t m = 0; m < names.size(); ++m) {
      math::Vec3 n;
      for (int a = 0; a < 3; ++a) n[a] = noise_m * std::sqrt(3.0) * rng.uniform(-1.0, 1.0);
      out.markers.at(f, m) =
          world[placed->markers[m].ride.index()].apply(placed->markers[m].offset_in_joint) + n;
    }
    for (std::size_t j = 0; j < figure->joint_count(); ++j)
      out.joints.at(f, j) = world[j].translation;
  }
  return out;
}

TEST(SolveMarkers, FitsTheStudioWalkFromTheGenericFigure) {
  auto file = io::read_bvh(test::source_dir() / "examples/motions/cmu_walk.bvh");
  ASSERT_TRUE(file);
  auto staged = stage_motion(*file);
  ASSERT_TRUE(staged);
  const skeleton::Motion& generic = staged->motion;
  // Under the sanitizers (KINEMA_TEST_REDUCED) the first 60 frames, with the same bounds.
  const std::size_t frames = kinema::test::reduced() ? 60 : generic.frame_count;
  const Filmed filmed = film(generic, frames, 0.002);
  auto solved =
      solve_markers(filmed.markers, generic.skeleton, *skeleton::builtin_marker_set("full"));
  ASSERT_TRUE(solved) << solved.error().to_string();
  EXPECT_EQ(solved->motion.frame_count, frames);
  const auto e = evaluate_skeleton(*solved, filmed.joints);
  ASSERT_TRUE(e);
  std::printf(
      "[ solve ] %zu frames in %.2f s: marker RMS %.2f mm, %zu restarts; joints (%zu): MPJPE "
      "mean %.1f mm, p95 %.1f, max %.1f; bone direction mean %.2f deg, p95 %.2f; bone length mean "
      "%.1f mm, max %.1f; floor %.1f mm below at worst (contacts: %zu markers, floor z %.4f m)\n",
      frames, solved->seconds, 1e3 * solved->marker_rms_m, solved->restarts, e->joints,
      1e3 * e->joint_position_m.mean, 1e3 * e->joint_position_m.p95, 1e3 * e->joint_position_m.max,
      e->bone_direction_rad.mean * 180 / 3.14159265, e->bone_direction_rad.p95 * 180 / 3.14159265,
      1e3 * e->bone_length_m.mean, 1e3 * e->bone_length_m.max, 1e3 * e->floor_penetration_m,
      solved->contact_markers.size(), solved->floor_height_m);
  // Measured: marker RMS 2.9 mm, MPJPE 6.1 mm (hips, knees, ankles, shoulders, elbows, wrists
  // 1.5–4.6 mm; the head 11, the finger role 22–28: no marker on them), bones 1.8 mm, 5.5°;
  // the first 60 frames (the sanitizers' run) 6.8 mm, 6.5°.
  EXPECT_LT(solved->marker_rms_m, 0.004);
  EXPECT_LT(e->joint_position_m.mean, 0.007);
  EXPECT_LT(e->bone_length_m.mean, 0.0025);
  EXPECT_LT(e->bone_direction_rad.mean, 7.0 * 3.14159265 / 180);
  EXPECT_LT(e->floor_penetration_m, 0.001);
  EXPECT_EQ(e->joints, 24U);
}

}  // namespace
}  // namespace kinema::mocap
