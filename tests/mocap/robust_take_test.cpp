// Robust take triangulation by default: a deliberately miscalibrated camera in a seeded 6-camera
// studio is left out by the automatic threshold, named in a warning, and the points come out as
// good as without that camera — while no threshold lets it spoil every point. Judged against the
// true 3-D points.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "kinema_test/draw.hpp"
#include "kinema_test/synthetic_studio.hpp"

#include "kinema/mocap/pipeline/triangulate_take.hpp"

namespace kinema::mocap {
namespace {

using math::Vec3;

struct Scene {
  std::vector<Camera> truth;
  TakeObservations observations;
  std::vector<Vec3> points;  // frame-major, marker-minor
};

// 12 markers over 40 frames in the studio's volume, seen by every camera with 0.5 px noise.
Scene scene() {
  Scene s;
  s.truth = test::studio(6);
  s.observations.frame_rate = 100.0;
  for (const Camera& c : s.truth) s.observations.cameras.push_back(c.name);
  for (int m = 0; m < 12; ++m) s.observations.markers.emplace_back(1, static_cast<char>('A' + m));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  std::normal_distribution<double> noise(0.0, 0.5);
  for (int f = 0; f < 40; ++f) {
    ObservationFrame frame;
    for (int m = 0; m < 12; ++m) {
      const Vec3 r = test::draw_vec3(u, rng);
      const Vec3 x(r.x(), r.y(), 1.0 + 0.6 * r.z());
      s.points.push_back(x);
      for (std::size_t c = 0; c < s.truth.size(); ++c) {
        const Projection p = project(s.truth[c], x);
        frame.push_back({.camera = static_cast<int>(c),
                         .pixel = p.pixel + test::draw_vec2(noise, rng),
                         .marker = m});
      }
    }
    s.observations.frames.push_back(std::move(frame));
  }
  return s;
}

// One line per camera: observations, median error, dropped fraction.
void print_cameras(const char* what, const TriangulatedTake& t) {
  std::cout << "[ kinema ] " << what << ": threshold " << t.threshold_px << " px after "
            << t.threshold_passes << " passes;";
  for (const CameraUse& c : t.cameras)
    std::cout << " " << c.observations << "/" << c.median_reprojection_px << " px/"
              << c.dropped_fraction();
  std::cout << "\n";
}

// Mean 3-D error (metres) of the reconstructed points; every point must be there.
double mean_error(const TriangulatedTake& t, const std::vector<Vec3>& truth) {
  EXPECT_EQ(t.points(), truth.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < truth.size(); ++i) sum += (t.markers.positions[i] - truth[i]).norm();
  return sum / static_cast<double>(truth.size());
}

TEST(RobustTake, TheAutomaticThresholdLeavesOutAMiscalibratedCameraAndNamesIt) {
  const Scene s = scene();
  // cam3's calibration is off by 1.5° (about 27 px at its focal length).
  std::vector<Camera> rig = s.truth;
  // Turned about its own centre: cam_from_world ← Q · cam_from_world.
  const math::Quat q(Eigen::AngleAxisd(0.026, Vec3(0.3, 1.0, 0.1).normalized()));
  rig[2].cam_from_world.rotation = q * rig[2].cam_from_world.rotation;
  rig[2].cam_from_world.translation = q * rig[2].cam_from_world.translation;

  const auto robust = triangulate_take(rig, s.observations);
  ASSERT_TRUE(robust) << robust.error().to_string();
  print_cameras("automatic", *robust);
  EXPECT_TRUE(robust->threshold_automatic);
  EXPECT_GE(robust->threshold_passes, 2);
  EXPECT_GT(robust->threshold_px, 1.0);
  EXPECT_LT(robust->threshold_px, 4.0);
  ASSERT_EQ(robust->warnings.size(), 1u);
  EXPECT_EQ(robust->warnings[0].rfind("camera cam3: median ", 0), 0u) << robust->warnings[0];
  EXPECT_NE(robust->warnings[0].find("check its calibration"), std::string::npos);
  EXPECT_GT(robust->cameras[2].median_reprojection_px, 15.0);
  EXPECT_GT(robust->cameras[2].dropped_fraction(), 0.9);
  for (const std::size_t c : {0u, 1u, 3u, 4u, 5u}) {
    EXPECT_LT(robust->cameras[c].median_reprojection_px, 1.0) << c;
    EXPECT_LT(robust->cameras[c].dropped_fraction(), 0.03) << c;
    EXPECT_EQ(robust->cameras[c].observations, 480u) << c;
  }

  // The oracle: the same take without cam3's observations.
  TakeObservations without = s.observations;
  for (ObservationFrame& frame : without.frames)
    std::erase_if(frame, [](const Observation& o) { return o.camera == 2; });
  const auto oracle = triangulate_take(rig, without, {.automatic_threshold = false});
  ASSERT_TRUE(oracle);
  const auto none = triangulate_take(rig, s.observations, {.automatic_threshold = false});
  ASSERT_TRUE(none);
  EXPECT_FALSE(none->threshold_automatic);
  EXPECT_TRUE(std::isinf(none->threshold_px));
  EXPECT_EQ(none->cameras[2].dropped_fraction(), 0.0);
  const double e_robust = mean_error(*robust, s.points);
  const double e_oracle = mean_error(*oracle, s.points);
  const double e_none = mean_error(*none, s.points);
  std::cout << "[ kinema ] mean 3-D error: automatic " << e_robust * 1e3 << " mm (threshold "
            << robust->threshold_px << " px), without cam3 " << e_oracle * 1e3
            << " mm, no threshold " << e_none * 1e3 << " mm\n";
  EXPECT_LT(e_robust, 1.1 * e_oracle);
  EXPECT_GT(e_none, 4.0 * e_robust);
  EXPECT_GT(none->median_reprojection_px(), 3.0 * robust->median_reprojection_px());
  // A fixed threshold overrides the automatic one and still names the camera.
  const auto fixed =
      triangulate_take(rig, s.observations, {.triangulation = {.max_reprojection_px = 5.0}});
  ASSERT_TRUE(fixed);
  EXPECT_FALSE(fixed->threshold_automatic);
  EXPECT_EQ(fixed->threshold_px, 5.0);
  ASSERT_EQ(fixed->warnings.size(), 1u);
  EXPECT_NE(fixed->warnings[0].find("cam3"), std::string::npos);
  // RANSAC over pairs, its inlier threshold the automatic one: the same verdict.
  const auto ransac = triangulate_take(rig, s.observations,
                                       {.triangulation = {.selection = RobustSelection::kRansac}});
  ASSERT_TRUE(ransac) << ransac.error().to_string();
  EXPECT_LT(mean_error(*ransac, s.points), 1.1 * e_oracle);
  EXPECT_EQ(ransac->warnings.size(), 1u);
}

TEST(RobustTake, AGoodRigKeepsNearlyEveryObservationAndWarnsOfNothing) {
  const Scene s = scene();
  const auto t = triangulate_take(s.truth, s.observations);
  ASSERT_TRUE(t) << t.error().to_string();
  print_cameras("good rig", *t);
  EXPECT_TRUE(t->warnings.empty()) << t->warnings.front();
  const auto none = triangulate_take(s.truth, s.observations, {.automatic_threshold = false});
  ASSERT_TRUE(none);
  for (const CameraUse& c : t->cameras) {
    EXPECT_LT(c.dropped_fraction(), 0.03);
    EXPECT_GT(c.median_reprojection_px, 0.2);
    EXPECT_LT(c.median_reprojection_px, 0.8);
  }
  // Dropping the Rayleigh tail of the noise changes the points by a fraction of the noise.
  EXPECT_LT(mean_error(*t, s.points), 1.05 * mean_error(*none, s.points));
  // Options out of range are refused.
  EXPECT_FALSE(triangulate_take(s.truth, s.observations, {.automatic = {.factor = -1.0}}));
}

}  // namespace
}  // namespace kinema::mocap
