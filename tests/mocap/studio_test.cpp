// The virtual capture studio: rigs, marker sets on a real CMU skeleton, occlusion, and images whose
// markers the detector finds where the studio put them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "kinema_test/paths.hpp"

#include "kinema/io/bvh.hpp"
#include "kinema/mocap/detect/detect.hpp"
#include "kinema/mocap/studio/rig_layout.hpp"
#include "kinema/mocap/studio/simulate.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/marker_set.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::mocap {
namespace {

using math::Vec2;
using math::Vec3;

const std::string kWalk = kinema::test::source_dir().string() + "/examples/motions/cmu_walk.bvh";

const StagedMotion& walk() {
  static const StagedMotion staged = [] {
    auto motion = io::read_bvh(kWalk);
    EXPECT_TRUE(motion) << motion.error().to_string();
    auto s = stage_motion(*motion);
    EXPECT_TRUE(s) << s.error().to_string();
    return *s;
  }();
  return staged;
}

TEST(Studio, StagesTheCmuWalkInMetresZUpOnTheFloor) {
  EXPECT_DOUBLE_EQ(walk().length_scale,
                   0.056444);  // the CMU database's unit, guessed from the height
  const auto& motion = walk().motion;
  std::vector<math::RigidTransform> world(motion.skeleton.joint_count());
  skeleton::forward_kinematics(motion.skeleton, motion.frame(0), world);
  double lo = 1e9, hi = -1e9;
  for (const auto& w : world) {
    lo = std::min(lo, w.translation.z());
    hi = std::max(hi, w.translation.z());
  }
  EXPECT_NEAR(lo, 0.0, 1e-9);
  EXPECT_GT(hi, 1.3);  // a standing adult (the highest joint is the head's)
  EXPECT_LT(hi, 2.0);
  auto tiny = io::read_bvh(kWalk, {.length_scale = 1e-4});
  ASSERT_TRUE(tiny);
  auto refused = stage_motion(*tiny);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("give the length scale"), std::string::npos);
}

TEST(Studio, RingCamerasAimAtTheVolumeCentre) {
  auto rig = ring_rig({.cameras = 8}, {}, 3);
  ASSERT_TRUE(rig);
  ASSERT_EQ(rig->size(), 8u);
  std::set<std::string> names;
  for (const Camera& c : *rig) {
    names.insert(c.name);
    const Projection p = project(c, Vec3(0.0, 0.0, 1.0));
    ASSERT_TRUE(p.in_front);
    EXPECT_NEAR(p.pixel.x(), 639.5, 8.0);
    EXPECT_NEAR(p.pixel.y(), 511.5, 8.0);
    EXPECT_NEAR(std::hypot(center_in_world(c).x(), center_in_world(c).y()), 4.5, 1e-9);
    EXPECT_NEAR(c.intrinsics.fx, 640.0 / std::tan(math::kPi / 6.0), 12.0);
  }
  EXPECT_EQ(names.size(), 8u);
  auto corners = rig_from_text("corners:4", {}, 3);
  ASSERT_TRUE(corners);
  for (const Camera& c : *corners) {
    const Vec3 eye = center_in_world(c);
    EXPECT_NEAR(std::abs(eye.x()), 3.5, 1e-9);
    EXPECT_NEAR(std::abs(eye.y()), 3.0, 1e-9);
    EXPECT_NEAR(eye.z(), 2.8, 1e-9);
  }
  auto custom = rig_from_text("ring:6:3.0:2.0", {}, 3);
  ASSERT_TRUE(custom);
  EXPECT_NEAR(std::hypot(center_in_world((*custom)[0]).x(), center_in_world((*custom)[0]).y()), 3.0,
              1e-9);
  for (const char* bad : {"ring", "ring:1", "ring:x", "ring:8:3", "dome:8", "ring:8.5"}) {
    auto r = rig_from_text(bad, {});
    ASSERT_FALSE(r) << bad;
    EXPECT_NE(r.error().message.find(bad), std::string::npos);
  }
}

TEST(Studio, MarkerSetsSitOnTheSkinNotOnTheJoints) {
  for (const auto& [name, count] : std::vector<std::pair<std::string, std::size_t>>{
           {"minimal", 14}, {"full", 43}, {"plug-in-gait", 39}}) {
    auto set = skeleton::builtin_marker_set(name);
    ASSERT_TRUE(set) << name;
    EXPECT_EQ(set->markers.size(), count) << name;
    auto placed = skeleton::place_markers(*set, walk().motion.skeleton);
    ASSERT_TRUE(placed) << placed.error().to_string();
    const auto& sk = walk().motion.skeleton;
    std::vector<math::RigidTransform> rest(sk.joint_count());
    skeleton::forward_kinematics(sk, skeleton::rest_pose(sk), rest);
    for (const skeleton::PlacedMarker& m : placed->markers) {
      const Vec3 p = rest[m.ride.index()].apply(m.offset_in_joint);
      double nearest = 1e9;
      for (const auto& w : rest) nearest = std::min(nearest, (w.translation - p).norm());
      EXPECT_GT(nearest, 0.02) << m.name << " sits on a joint";
      EXPECT_LT(nearest, 0.25) << m.name << " floats off the body";
    }
  }
  // Medial and lateral knee markers straddle the knee: their midpoint is near the joint centre.
  auto full =
      skeleton::place_markers(*skeleton::builtin_marker_set("full"), walk().motion.skeleton);
  ASSERT_TRUE(full);
  const auto& sk = walk().motion.skeleton;
  std::vector<math::RigidTransform> world(sk.joint_count());
  skeleton::forward_kinematics(sk, walk().motion.frame(100), world);
  const auto at = [&](const std::string& n) {
    for (const auto& m : full->markers)
      if (m.name == n) return world[m.ride.index()].apply(m.offset_in_joint);
    ADD_FAILURE() << n;
    return Vec3(Vec3::Zero());
  };
  const Vec3 knee = world[sk.find("LeftLeg").index()].translation;
  EXPECT_LT((0.5 * (at("LKNE") + at("LKNM")) - knee).norm(), 0.015);
  EXPECT_GT((at("LKNE") - at("LKNM")).norm(), 0.1);
  auto unknown = skeleton::builtin_marker_set("helen-hayes");
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("minimal"), std::string::npos);
  skeleton::MarkerSet odd{.markers = {{.name = "TAIL", .ride = "tail", .anchor = "tail"}}};
  auto refused = skeleton::place_markers(odd, sk);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("marker TAIL"), std::string::npos);
}

TEST(Studio, FilmsTheWalkWithBodyOcclusion) {
  auto rig = ring_rig({.cameras = 8}, {}, 3);
  ASSERT_TRUE(rig);
  auto placed =
      skeleton::place_markers(*skeleton::builtin_marker_set("full"), walk().motion.skeleton);
  ASSERT_TRUE(placed);
  auto take = simulate_take(walk().motion, *placed, *rig, {.noise_px = 0.2, .seed = 5});
  ASSERT_TRUE(take) << take.error().to_string();
  ASSERT_EQ(take->frame_count, walk().motion.frame_count);
  double visible = 0, occluded = 0, total = 0, in_two = 0, marker_frames = 0;
  double noise2 = 0.0;
  for (std::size_t f = 0; f < take->frame_count; ++f)
    for (std::size_t m = 0; m < take->marker_names.size(); ++m) {
      int seen = 0;
      for (std::size_t c = 0; c < rig->size(); ++c) {
        const MarkerView& v = take->view(f, c, m);
        ++total;
        if (v.visibility == Visibility::kVisible) {
          ++visible;
          ++seen;
          const Projection p = project((*rig)[c], take->marker(f, m));
          ASSERT_LT((p.pixel - v.pixel).norm(), 1e-9);
          noise2 += (v.observed - v.pixel).squaredNorm();
          EXPECT_GT(v.radius_px, 1.0);
          EXPECT_LT(v.radius_px, 3.0);
        }
        occluded += v.visibility == Visibility::kOccluded ? 1 : 0;
      }
      ++marker_frames;
      in_two += seen >= 2 ? 1 : 0;
    }
  // The body hides a good share of the markers from some cameras, never all from all.
  EXPECT_GT(occluded / total, 0.15);
  EXPECT_LT(occluded / total, 0.6);
  EXPECT_GT(in_two / marker_frames, 0.97);
  EXPECT_NEAR(std::sqrt(noise2 / (2.0 * visible)), 0.2, 0.01);
  // Same seed, same take.
  auto again = simulate_take(walk().motion, *placed, *rig, {.noise_px = 0.2, .seed = 5});
  ASSERT_TRUE(again);
  EXPECT_EQ(again->view(50, 3, 7).observed, take->view(50, 3, 7).observed);
}

TEST(Studio, DetectionFindsTheRenderedMarkersWhereTheStudioPutThem) {
  auto rig = ring_rig({.cameras = 8}, {}, 3);
  ASSERT_TRUE(rig);
  auto placed =
      skeleton::place_markers(*skeleton::builtin_marker_set("full"), walk().motion.skeleton);
  ASSERT_TRUE(placed);
  auto take = simulate_take(walk().motion, *placed, *rig, {.seed = 5});
  ASSERT_TRUE(take);
  core::Image8 image;
  DetectScratch scratch = make_detect_scratch(rig->front().width, rig->front().height);
  std::vector<Detection> found;
  int truth = 0, hit = 0, extra = 0;
  double error = 0.0;
  for (std::size_t f = 0; f < take->frame_count; f += 25) {
    for (std::size_t c = 0; c < rig->size(); ++c) {
      render_take_frame(*take, f, c, 0.0, {}, 11, image);
      (void)detect_markers(image.view(), {}, scratch, found);
      std::vector<char> used(found.size(), 0);
      for (std::size_t m = 0; m < take->marker_names.size(); ++m) {
        const MarkerView& v = take->view(f, c, m);
        if (v.visibility != Visibility::kVisible) continue;
        // Unmerged: no other visible disc within touching distance.
        bool alone = true;
        for (std::size_t o = 0; o < take->marker_names.size(); ++o) {
          const MarkerView& w = take->view(f, c, o);
          if (o != m && w.visibility == Visibility::kVisible &&
              (w.pixel - v.pixel).norm() < v.radius_px + w.radius_px + 2.0)
            alone = false;
        }
        int best = -1;
        double best_d = v.radius_px + 1.0;
        for (std::size_t d = 0; d < found.size(); ++d) {
          const double e = (found[d].centroid_px - v.pixel).norm();
          if (e < best_d) {
            best_d = e;
            best = static_cast<int>(d);
          }
        }
        if (best >= 0) used[best] = 1;
        if (!alone) continue;
        ++truth;
        if (best >= 0) {
          ++hit;
          error += best_d;
        }
      }
      for (std::size_t d = 0; d < found.size(); ++d) extra += !used[d];
    }
  }
  ASSERT_GT(truth, 1000);
  EXPECT_GE(static_cast<double>(hit) / truth, 0.995);
  EXPECT_GE(static_cast<double>(hit) / (hit + extra), 0.995);
  EXPECT_LE(error / hit, 0.05);
}

TEST(Studio, WandAndLFrameTakesSeeWhatTheCamerasSee) {
  auto rig = ring_rig({.cameras = 6}, {}, 2);
  ASSERT_TRUE(rig);
  const WandTake wand =
      film_wand(*rig, 0.12, 0.24, Vec3(0, 0, 1), Vec3(1.5, 1.5, 0.8), 300, 0.0, 9);
  ASSERT_EQ(wand.observations.frame_count(), 300u);
  ASSERT_EQ(wand.observations.cameras.size(), rig->size());
  EXPECT_EQ(wand.observations.cameras[0], (*rig)[0].name);
  ASSERT_TRUE(wand.observations.validate());
  EXPECT_FALSE(wand.observations.labelled());
  int full_views = 0;
  for (std::size_t f = 0; f < wand.observations.frame_count(); ++f) {
    const auto& abc = wand.markers_in_world[f];
    EXPECT_NEAR((abc[1] - abc[0]).norm(), 0.12, 1e-12);
    EXPECT_NEAR((abc[2] - abc[1]).norm(), 0.24, 1e-12);
    for (std::size_t c = 0; c < rig->size(); ++c) {
      const std::vector<Vec2> blobs =
          camera_pixels(wand.observations.frames[f], static_cast<int>(c));
      ASSERT_TRUE(blobs.empty() || blobs.size() == 3);
      full_views += blobs.size() == 3;
      for (const Vec2& b : blobs) {
        double nearest = 1e9;
        for (const Vec3& x : abc)
          nearest = std::min(nearest, (project((*rig)[c], x).pixel - b).norm());
        EXPECT_LT(nearest, 1e-9);
      }
    }
  }
  EXPECT_GT(full_views, 300 * 6 * 0.8);
  const auto lframe = film_static(*rig, default_lframe(), 5, 0.1, 3);
  ASSERT_EQ(lframe.frame_count(), 5u);
  for (const auto& frame : lframe.frames)
    for (std::size_t c = 0; c < rig->size(); ++c)
      EXPECT_EQ(camera_pixels(frame, static_cast<int>(c)).size(), 4u);
}

TEST(Studio, OptionsValidate) {
  EXPECT_TRUE(SimulateOptions{}.validate());
  EXPECT_FALSE(SimulateOptions{.noise_px = -0.1}.validate());
  EXPECT_FALSE(SimulateOptions{.noise_px = std::numeric_limits<double>::infinity()}.validate());
  EXPECT_FALSE(SimulateOptions{.skin_jitter_m = 0.2}.validate());
  EXPECT_TRUE(StageOptions{}.validate());
  EXPECT_FALSE(StageOptions{.length_scale = -1.0}.validate());
  EXPECT_TRUE(CameraSpec{}.validate());
  EXPECT_FALSE(CameraSpec{.width = 0}.validate());
  EXPECT_FALSE(CameraSpec{.horizontal_fov = 3.5}.validate());
  EXPECT_FALSE(CameraSpec{.fps = 0.0}.validate());
  EXPECT_FALSE(CameraSpec{.focal_spread = -0.1}.validate());
}

}  // namespace
}  // namespace kinema::mocap
