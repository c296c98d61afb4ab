// Functional joint centres (SCoRE) and axes (SARA) on synthetic segments whose joint is known —
// exact without noise, within a few millimetres / tenths of a degree with 1 mm marker noise — and
// on the OpenSim walk, against the hip centres of OpenSim's own IK result.
#include "kinema/fit/functional_joint.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "kinema_test/shared_data.hpp"

#include "kinema/io/osim.hpp"
#include "kinema/io/sto.hpp"
#include "kinema/io/trc.hpp"
#include "kinema/math/random_rotation.hpp"
#include "kinema/skeleton/osim_model.hpp"

namespace kinema::fit {
namespace {

using math::Vec3;

struct TwoSegments {
  mocap::MarkerTrajectories markers;
  std::vector<Vec3> centre_in_world;  // the true joint centre per frame
  Vec3 axis_in_world_at_0 = Vec3::Zero();
  std::vector<math::Quat> parent_rotation;
};

// A parent segment tumbling through space and a child joined to it at `centre` (parent frame,
// metres) by a ball joint (random relative rotations up to ~60°) or a hinge about `axis`
// (parent frame). Four markers each, 8–15 cm from their segment's origin; Gaussian-ish noise.
TwoSegments simulate(bool hinge, double noise_m, std::uint64_t seed, std::size_t frames = 200) {
  math::SplitMix64 rng(seed);
  const Vec3 centre(0.05, -0.02, -0.12);
  const Vec3 axis = Vec3(0.2, 1.0, 0.1).normalized();
  const Vec3 child_origin_from_centre(0.0, 0.01, -0.2);
  const std::vector<Vec3> parent_markers{
      {0.1, 0.0, 0.02}, {-0.1, 0.03, 0.0}, {0.0, 0.12, -0.03}, {0.02, -0.09, 0.08}};
  const std::vector<Vec3> child_markers{
      {0.06, 0.0, 0.05}, {-0.07, 0.02, -0.04}, {0.0, 0.08, 0.0}, {0.01, -0.06, -0.1}};
  std::vector<std::string> names;
  for (int i = 0; i < 4; ++i) names.push_back(fmt::format("P{}", i));
  for (int i = 0; i < 4; ++i) names.push_back(fmt::format("C{}", i));
  TwoSegments out{mocap::make_trajectories(names, frames, 100.0), {}, Vec3::Zero(), {}};
  const auto noise = [&] {
    // Sum of uniforms: roughly normal, s.d. noise_m per axis.
    Vec3 n;
    for (int a = 0; a < 3; ++a) {
      double s = 0.0;
      for (int k = 0; k < 12; ++k) s += rng.uniform(-0.5, 0.5);
      n[a] = s * noise_m;
    }
    return n;
  };
  for (std::size_t f = 0; f < frames; ++f) {
    const double t = static_cast<double>(f) / static_cast<double>(frames);
    const math::Quat rp(Eigen::AngleAxisd(2.0 * t, Vec3(0.3, 0.2, 1.0).normalized()));
    const Vec3 tp(0.5 * t, 1.0 - 0.3 * t, 0.9 + 0.1 * std::sin(6.0 * t));
    math::Quat rel;
    if (hinge) {
      rel = math::Quat(Eigen::AngleAxisd(1.2 * std::sin(9.0 * t), axis));
    } else {
      rel = math::Quat(Eigen::AngleAxisd(0.8 * std::sin(7.0 * t), Vec3::UnitX())) *
            math::Quat(Eigen::AngleAxisd(0.6 * std::sin(11.0 * t + 1.0), Vec3::UnitY())) *
            math::Quat(Eigen::AngleAxisd(0.5 * std::sin(5.0 * t + 2.0), Vec3::UnitZ()));
    }
    const math::RigidTransform world_from_parent{rp, tp};
    const Vec3 c_world = world_from_parent.apply(centre);
    const math::Quat rc = rp * rel;
    for (std::size_t i = 0; i < 4; ++i) {
      out.markers.at(f, i) = world_from_parent.apply(parent_markers[i]) + noise();
      out.markers.at(f, 4 + i) =
          c_world + rc * (child_origin_from_centre + child_markers[i]) + noise();
    }
    out.centre_in_world.push_back(c_world);
    out.parent_rotation.push_back(rp);
    if (f == 0) out.axis_in_world_at_0 = rp * axis;
  }
  return out;
}

const std::vector<std::size_t> kParent{0, 1, 2, 3};
const std::vector<std::size_t> kChild{4, 5, 6, 7};

double mean_centre_error(const TwoSegments& s, const SegmentPoses& p,
                         const FunctionalJointCentre& c) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t f = 0; f < s.centre_in_world.size(); ++f) {
    if (!p.valid[f]) continue;
    sum += (p.world_from_segment[f].apply(c.in_parent) - s.centre_in_world[f]).norm();
    ++n;
  }
  return sum / static_cast<double>(n);
}

TEST(FunctionalJoint, ScoreFindsABallJointsCentre) {
  for (const double noise : {0.0, 0.001}) {
    const TwoSegments s = simulate(false, noise, 7);
    auto p = segment_poses(s.markers, kParent);
    auto c = segment_poses(s.markers, kChild);
    ASSERT_TRUE(p && c);
    auto centre = score_joint_centre(*p, *c);
    ASSERT_TRUE(centre) << centre.error().to_string();
    EXPECT_EQ(centre->frames, 200U);
    EXPECT_TRUE(centre->determined) << centre->conditioning;
    const double error = mean_centre_error(s, *p, *centre);
    if (noise == 0.0) {
      EXPECT_LT(error, 1e-9);
      EXPECT_LT(centre->rms_m, 1e-9);
    } else {
      EXPECT_LT(error, 0.003);
      EXPECT_GT(centre->rms_m, 0.0005);  // the noise shows in the residual
    }
  }
}

TEST(FunctionalJoint, SaraFindsAHingesAxisWhereScoreIsUndetermined) {
  for (const double noise : {0.0, 0.001}) {
    const TwoSegments s = simulate(true, noise, 11);
    auto p = segment_poses(s.markers, kParent);
    auto c = segment_poses(s.markers, kChild);
    ASSERT_TRUE(p && c);
    auto centre = score_joint_centre(*p, *c);
    ASSERT_TRUE(centre);
    EXPECT_FALSE(centre->determined) << centre->conditioning;
    auto axis = sara_joint_axis(*p, *c);
    ASSERT_TRUE(axis) << axis.error().to_string();
    const Vec3 in_world = p->world_from_segment[0].rotation * axis->in_parent;
    const double angle = std::acos(std::min(1.0, std::abs(in_world.dot(s.axis_in_world_at_0))));
    EXPECT_LT(angle, noise == 0.0 ? 1e-7 : 0.025) << "noise " << noise;  // 1.4°
    EXPECT_LT(axis->hinge_ratio, noise == 0.0 ? 1e-6 : 0.2);
    // The point found lies on the true axis: its distance from the axis through the centre.
    for (std::size_t f = 0; f < 200; f += 50) {
      const Vec3 q = p->world_from_segment[f].apply(axis->point_in_parent) - s.centre_in_world[f];
      const Vec3 a =
          s.parent_rotation[f] * (s.parent_rotation[0].conjugate() * s.axis_in_world_at_0);
      EXPECT_LT((q - q.dot(a) * a).norm(), noise == 0.0 ? 1e-9 : 0.004) << f;
    }
  }
  // A ball joint is no hinge.
  const TwoSegments ball = simulate(false, 0.0, 3);
  auto p = segment_poses(ball.markers, kParent);
  auto c = segment_poses(ball.markers, kChild);
  ASSERT_TRUE(p && c);
  EXPECT_GT(sara_joint_axis(*p, *c)->hinge_ratio, 0.3);
}

TEST(FunctionalJoint, GapsAndBadInput) {
  TwoSegments s = simulate(false, 0.0, 5);
  // One parent marker hidden on half the frames, another on a few: poses from the other three.
  for (std::size_t f = 0; f < 200; f += 2) s.markers.at(f, 1) = Vec3::Constant(NAN);
  for (std::size_t f = 2; f < 200; f += 10) s.markers.at(f, 2) = Vec3::Constant(NAN);
  auto p = segment_poses(s.markers, kParent);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->reference_frame, 1U);
  EXPECT_EQ(std::count(p->valid.begin(), p->valid.end(), true), 180);
  auto c = segment_poses(s.markers, kChild);
  auto centre = score_joint_centre(*p, *c);
  ASSERT_TRUE(centre);
  EXPECT_EQ(centre->frames, 180U);
  EXPECT_LT(mean_centre_error(s, *p, *centre), 1e-9);
  // Bad input.
  EXPECT_FALSE(segment_poses(s.markers, std::vector<std::size_t>{0, 1}));
  EXPECT_FALSE(segment_poses(s.markers, std::vector<std::size_t>{0, 1, 1}));
  EXPECT_FALSE(segment_poses(s.markers, std::vector<std::size_t>{0, 1, 99}));
  mocap::MarkerTrajectories blind = s.markers;
  for (std::size_t f = 0; f < 200; ++f) blind.at(f, 3) = Vec3::Constant(NAN);
  const auto no_reference = segment_poses(blind, kParent);
  ASSERT_FALSE(no_reference);
  EXPECT_NE(no_reference.error().message.find("P3"), std::string::npos);
  EXPECT_FALSE(score_joint_centre(*p, *c, {.min_frames = 500}));
  SegmentPoses still = *p;
  std::fill(still.valid.begin(), still.valid.end(), false);
  EXPECT_FALSE(score_joint_centre(still, *c));
}

// The OpenSim walk: the hips from the pelvis (ASIS, sacrum) and thigh clusters, against the femur
// origins of OpenSim's IK result on its scaled model (where OpenSim's Scale put the hips: not a
// measured truth, but independent). Walking turns the hip mostly about one medio-lateral axis, so
// the centre is determined across that axis and not along it: SCoRE says so (conditioning below
// the threshold), and the functional axis (SARA) passes near OpenSim's hip centres.
TEST(FunctionalJoint, HipsOfTheOpenSimWalkAgainstOpenSimsModel) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto dir = data / "opensim" / "gait2354_subject01_walk";
  const auto trial = io::read_trc(dir / "subject01_walk1.trc");
  ASSERT_TRUE(trial) << trial.error().to_string();
  const auto model = io::read_osim(dir / "reference" / "subject01_simbody.osim");
  ASSERT_TRUE(model) << model.error().to_string();
  const auto mot = io::read_sto(dir / "reference" / "subject01_walk1_ik.mot");
  ASSERT_TRUE(mot) << mot.error().to_string();
  const io::OsimMotion motion = io::osim_motion_from_table(*model, *mot);
  const mocap::MarkerTrajectories& t = trial->trajectories;
  const auto column = [&](const std::string& name) {
    const auto it = std::find(t.markers.begin(), t.markers.end(), name);
    EXPECT_NE(it, t.markers.end()) << name;
    return static_cast<std::size_t>(it - t.markers.begin());
  };
  const std::vector<std::size_t> pelvis{column("R.ASIS"), column("L.ASIS"), column("V.Sacral")};
  auto p = segment_poses(t, pelvis);
  ASSERT_TRUE(p) << p.error().to_string();
  const std::size_t nq = model->coordinates().size();
  for (const char side : {'R', 'L'}) {
    const std::vector<std::size_t> thigh{column(fmt::format("{}.Thigh.Upper", side)),
                                         column(fmt::format("{}.Thigh.Front", side)),
                                         column(fmt::format("{}.Thigh.Rear", side))};
    auto c = segment_poses(t, thigh);
    ASSERT_TRUE(c) << c.error().to_string();
    auto centre = score_joint_centre(*p, *c);
    ASSERT_TRUE(centre) << centre.error().to_string();
    EXPECT_FALSE(centre->determined) << side << " " << centre->conditioning;
    auto axis = sara_joint_axis(*p, *c);
    ASSERT_TRUE(axis) << axis.error().to_string();
    const auto femur = model->find_body(side == 'R' ? "femur_r" : "femur_l");
    ASSERT_TRUE(femur.valid());
    std::vector<math::RigidTransform> bodies(model->bodies().size());
    double off_axis = 0.0;
    double lateral = 0.0;  // the axis' direction against the world's medio-lateral z
    std::size_t n = 0;
    for (std::size_t k = 0; k < motion.times.size(); ++k) {
      // The trial's frame at the .mot row's time.
      const double half_frame = 0.5 / t.frame_rate;
      const auto it =
          std::lower_bound(t.times.begin(), t.times.end(), motion.times[k] - half_frame);
      if (it == t.times.end() || std::abs(*it - motion.times[k]) > half_frame) continue;
      const auto f = static_cast<std::size_t>(it - t.times.begin());
      if (!p->valid[f]) continue;
      skeleton::osim_forward_kinematics(
          *model, std::span<const double>(motion.q).subspan(k * nq, nq), bodies);
      const Vec3 hip = p->world_from_segment[f].inverse().apply(bodies[femur.index()].translation);
      const Vec3 d = hip - axis->point_in_parent;
      off_axis += (d - d.dot(axis->in_parent) * axis->in_parent).norm();
      lateral += std::abs((p->world_from_segment[f].rotation * axis->in_parent).z());
      ++n;
    }
    ASSERT_GT(n, 60U);
    off_axis /= static_cast<double>(n);
    lateral /= static_cast<double>(n);
    std::printf(
        "[ fit ] %c hip, OpenSim walk: SCoRE over %zu frames, conditioning %.3f (not "
        "determined along the axis); SARA hinge ratio %.2f, axis within %.0f deg of "
        "medio-lateral, passing %.1f mm from OpenSim's hip centres\n",
        side, centre->frames, centre->conditioning, axis->hinge_ratio,
        std::acos(std::min(1.0, lateral)) * 180.0 / 3.14159265358979, 1000.0 * off_axis);
    EXPECT_GT(lateral, std::cos(0.35)) << side;  // within 20° of medio-lateral
    // 58 and 77 mm measured: the thigh markers' soft-tissue motion and a walk's small range in
    // abduction and rotation (why gait labs use regression hip centres for walking and keep
    // SCoRE for a range-of-motion trial); the bound catches a wrong frame or sign (> 0.2 m).
    EXPECT_LT(off_axis, 0.09) << side;
  }
}

}  // namespace
}  // namespace kinema::fit
