// Triangulation on seeded synthetic rigs: exact recovery without noise for every method, the
// lecture's two-ray midpoint, noise statistics, the predicted covariance against Monte Carlo
// scatter, parallel rays reported, an outlier camera dropped (greedy and RANSAC), weights.
#include "kinema/mocap/triangulate/triangulate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "kinema/math/random_rotation.hpp"
#include "kinema/mocap/camera/camera.hpp"

namespace kinema::mocap {
namespace {

using math::Vec2;
using math::Vec3;

// n cameras on a ring of radius 4 m at 2.5 m height, looking at (0, 0, 1), Z up, with distortion.
std::vector<Camera> ring(int n) {
  std::vector<Camera> rig;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * math::kPi * i / n;
    Camera c;
    c.name = std::string("cam").append(std::to_string(i));
    c.width = 1280;
    c.height = 1024;
    c.intrinsics = {.fx = 1000.0 + 10 * i, .fy = 1000.0 + 10 * i, .cx = 640.0, .cy = 512.0};
    c.distortion = BrownConrady{-0.1, 0.02, 0.0005, -0.0003, 0.0};
    c.cam_from_world =
        look_at(Vec3(4 * std::cos(a), 4 * std::sin(a), 2.5), Vec3(0, 0, 1), Vec3::UnitZ());
    rig.push_back(c);
  }
  return rig;
}

std::vector<Observation> observe(const std::vector<Camera>& rig, const Vec3& x,
                                 math::SplitMix64* rng = nullptr, double noise = 0.0) {
  std::vector<Observation> obs;
  for (std::size_t i = 0; i < rig.size(); ++i) {
    const Projection p = project(rig[i], x);
    if (!p.in_front) continue;
    Vec2 pixel = p.pixel;
    if (rng) {
      // Box–Muller, seeded.
      const double u1 = std::max(rng->uniform(), 1e-300);
      const double u2 = rng->uniform();
      const double r = noise * std::sqrt(-2.0 * std::log(u1));
      pixel += Vec2(r * std::cos(2 * math::kPi * u2), r * std::sin(2 * math::kPi * u2));
    }
    obs.push_back({static_cast<int>(i), pixel, 1.0});
  }
  return obs;
}

TEST(Triangulate, LookAtPointsTheOpticalAxisAndKeepsTheImageUpright) {
  const math::RigidTransform pose = look_at(Vec3(4, 0, 2.5), Vec3(0, 0, 1), Vec3::UnitZ());
  const Vec3 axis = pose.inverse().apply_vector(Vec3::UnitZ());
  EXPECT_LT((axis - (Vec3(0, 0, 1) - Vec3(4, 0, 2.5)).normalized()).norm(), 1e-15);
  EXPECT_LT(pose.inverse().apply_vector(Vec3::UnitY()).z(), 0.0);  // image down is world down
  EXPECT_LT((pose.apply(Vec3(4, 0, 2.5))).norm(), 1e-15);
}

TEST(Triangulate, TheLecturesMidpointOfTwoSkewRays) {
  // Ray a along +x at z = 0, ray b along +y at z = 1: the common perpendicular joins (0,0,0) and
  // (0,0,1); its midpoint is (0, 0, 0.5), the gap 1.
  const Ray a{Vec3(-3, 0, 0), Vec3::UnitX(), true};
  const Ray b{Vec3(0, -2, 1), Vec3::UnitY(), true};
  const RayPair p = closest_points(a, b);
  EXPECT_FALSE(p.parallel);
  EXPECT_LT((p.midpoint - Vec3(0, 0, 0.5)).norm(), 1e-15);
  EXPECT_NEAR(p.gap_m, 1.0, 1e-15);
  EXPECT_NEAR(p.s, 3.0, 1e-15);
  EXPECT_NEAR(p.t, 2.0, 1e-15);
  const RayPair parallel = closest_points(a, Ray{Vec3(0, 1, 0), Vec3::UnitX(), true});
  EXPECT_TRUE(parallel.parallel);
  EXPECT_NEAR(parallel.gap_m, 1.0, 1e-15);
}

TEST(Triangulate, EveryMethodRecoversPointsExactlyWithoutNoise) {
  const auto rig = ring(8);
  math::SplitMix64 rng(3);
  for (const auto method : {TriangulationMethod::kMidpoint, TriangulationMethod::kDlt,
                            TriangulationMethod::kNonlinear}) {
    for (int trial = 0; trial < 200; ++trial) {
      const Vec3 x(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0, 2));
      const auto obs = observe(rig, x);
      const TriangulatedPoint t = triangulate(rig, obs, {.method = method});
      ASSERT_EQ(t.status, TriangulationStatus::kOk);
      EXPECT_LT((t.point_in_world - x).norm(), 1e-9) << static_cast<int>(method);
      EXPECT_EQ(t.cameras_used(), 8);
      EXPECT_LT(t.mean_reprojection_px, 1e-6);
    }
    // Two views suffice.
    const Vec3 x(0.3, -0.2, 1.1);
    const std::vector<Camera> two(rig.begin(), rig.begin() + 2);
    EXPECT_LT((triangulate(two, observe(two, x), {.method = method}).point_in_world - x).norm(),
              1e-9);
  }
}

TEST(Triangulate, NoiseStatisticsAndThePredictedCovariance) {
  const auto rig = ring(8);
  math::SplitMix64 rng(17);
  const Vec3 x(0.2, 0.1, 1.2);
  double squared[3] = {0, 0, 0};
  std::vector<Vec3> nonlinear;
  const int trials = 2000;
  math::Mat3 predicted = math::Mat3::Zero();
  for (int trial = 0; trial < trials; ++trial) {
    const auto obs = observe(rig, x, &rng, 0.2);
    int m = 0;
    for (const auto method : {TriangulationMethod::kMidpoint, TriangulationMethod::kDlt,
                              TriangulationMethod::kNonlinear}) {
      const TriangulatedPoint t = triangulate(rig, obs, {.method = method, .pixel_sigma_px = 0.2});
      ASSERT_EQ(t.status, TriangulationStatus::kOk);
      squared[m++] += (t.point_in_world - x).squaredNorm();
      if (method == TriangulationMethod::kNonlinear) {
        nonlinear.push_back(t.point_in_world);
        predicted = t.covariance;
      }
    }
  }
  const double rms_midpoint = std::sqrt(squared[0] / trials);
  const double rms_dlt = std::sqrt(squared[1] / trials);
  const double rms_nonlinear = std::sqrt(squared[2] / trials);
  std::printf("[ noise 0.2 px ] 3-D RMS error: midpoint %.3f mm, DLT %.3f mm, nonlinear %.3f mm\n",
              1e3 * rms_midpoint, 1e3 * rms_dlt, 1e3 * rms_nonlinear);
  EXPECT_LT(rms_nonlinear, 1e-3);            // sub-millimetre at 0.2 px with 8 cameras
  EXPECT_LE(rms_nonlinear, rms_dlt * 1.01);  // the maximum-likelihood estimate is no worse
  // Monte Carlo covariance of the nonlinear estimate against σ² (JᵀJ)⁻¹.
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : nonlinear) mean += p / trials;
  math::Mat3 empirical = math::Mat3::Zero();
  for (const Vec3& p : nonlinear) empirical += (p - mean) * (p - mean).transpose() / (trials - 1);
  EXPECT_NEAR(empirical.trace() / predicted.trace(), 1.0, 0.1);
  EXPECT_LT((mean - x).norm(), 3.0 * std::sqrt(predicted.trace() / trials) + 1e-9);
}

TEST(Triangulate, ParallelRaysAndTooFewCamerasAreReportedNotReturnedAsGarbage) {
  // Two cameras at the same place looking the same way: identical rays.
  std::vector<Camera> rig = ring(1);
  rig.push_back(rig[0]);
  const auto obs = observe(rig, Vec3(0, 0, 1));
  for (const auto method : {TriangulationMethod::kMidpoint, TriangulationMethod::kDlt,
                            TriangulationMethod::kNonlinear}) {
    EXPECT_EQ(triangulate(rig, obs, {.method = method}).status, TriangulationStatus::kParallelRays);
  }
  const auto eight = ring(8);
  auto one = observe(eight, Vec3(0, 0, 1));
  one.resize(1);
  EXPECT_EQ(triangulate(eight, one).status, TriangulationStatus::kTooFewCameras);
  auto all = observe(eight, Vec3(0, 0, 1));
  EXPECT_EQ(triangulate(eight, all, {.min_cameras = 9}).status,
            TriangulationStatus::kTooFewCameras);
  // Low-confidence observations are ignored.
  for (auto& o : all) o.weight = 0.1;
  EXPECT_EQ(triangulate(eight, all, {.min_weight = 0.3}).status,
            TriangulationStatus::kTooFewCameras);
}

TEST(Triangulate, AnOutlierCameraIsDroppedGreedilyOrByRansac) {
  const auto rig = ring(8);
  math::SplitMix64 rng(23);
  for (const bool ransac : {false, true}) {
    for (int trial = 0; trial < 100; ++trial) {
      const Vec3 x(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0, 2));
      auto obs = observe(rig, x, &rng, 0.2);
      // Two cameras see a ghost 40 px away (a swapped or reflected marker).
      obs[2].pixel += Vec2(40, -25);
      obs[5].pixel += Vec2(-30, 35);
      const TriangulatedPoint t =
          triangulate(rig, obs,
                      {.max_reprojection_px = 2.0,
                       .selection = ransac ? RobustSelection::kRansac : RobustSelection::kGreedy,
                       .ransac = {.trials = 64, .threshold_px = 2.0, .seed = 7}});
      ASSERT_EQ(t.status, TriangulationStatus::kOk);
      EXPECT_EQ(t.cameras_used(), 6) << (ransac ? "ransac" : "greedy");
      EXPECT_EQ(std::count(t.used.begin(), t.used.end(), 2), 0);
      EXPECT_EQ(std::count(t.used.begin(), t.used.end(), 5), 0);
      EXPECT_LT((t.point_in_world - x).norm(), 2e-3);
      for (const double e : t.reprojection_px) EXPECT_LE(e, 2.0);
    }
  }
  // Without rejection the ghosts pull the point off.
  const Vec3 x(0.1, 0.2, 1.0);
  auto obs = observe(rig, x);
  obs[2].pixel += Vec2(40, -25);
  EXPECT_GT((triangulate(rig, obs).point_in_world - x).norm(), 2e-3);
}

TEST(Triangulate, EnumsRoundTripThroughTheirNames) {
  for (const auto m :
       {TriangulationMethod::kMidpoint, TriangulationMethod::kDlt, TriangulationMethod::kNonlinear})
    EXPECT_EQ(*parse_triangulation_method(to_string(m)), m);
  EXPECT_EQ(to_string(TriangulationMethod::kDlt), "dlt");
  for (const auto s : {TriangulationStatus::kOk, TriangulationStatus::kTooFewCameras,
                       TriangulationStatus::kParallelRays, TriangulationStatus::kBehindCamera})
    EXPECT_EQ(*parse_triangulation_status(to_string(s)), s);
  for (const auto r : {RobustSelection::kGreedy, RobustSelection::kRansac})
    EXPECT_EQ(*parse_robust_selection(to_string(r)), r);
  const auto bad = parse_triangulation_method("svd");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, core::ErrorCode::kParse);
  EXPECT_NE(bad.error().message.find("midpoint, dlt, nonlinear"), std::string::npos)
      << bad.error().message;
  EXPECT_FALSE(parse_robust_selection("Ransac"));
  EXPECT_FALSE(parse_triangulation_status(""));
}

TEST(Triangulate, OptionsValidateNamesTheField) {
  EXPECT_TRUE(TriangulationOptions{}.validate());
  const auto names = [](const TriangulationOptions& o) {
    const auto v = o.validate();
    return v ? std::string() : v.error().message;
  };
  EXPECT_NE(names({.min_cameras = 1}).find("min_cameras"), std::string::npos);
  EXPECT_NE(names({.max_reprojection_px = 0.0}).find("max_reprojection_px"), std::string::npos);
  EXPECT_NE(names({.max_reprojection_px = std::nan("")}).find("max_reprojection_px"),
            std::string::npos);
  EXPECT_TRUE(TriangulationOptions{.max_reprojection_px = 15.0}.validate());
  EXPECT_NE(names({.min_weight = -1.0}).find("min_weight"), std::string::npos);
  EXPECT_NE(names({.parallel_angle_rad = 2.0}).find("parallel_angle_rad"), std::string::npos);
  EXPECT_NE(names({.pixel_sigma_px = std::nan("")}).find("pixel_sigma_px"), std::string::npos);
  // The RANSAC options count only when RANSAC selects.
  EXPECT_TRUE(TriangulationOptions{.ransac = {.trials = 0}}.validate());
  EXPECT_NE(names({.selection = RobustSelection::kRansac, .ransac = {.trials = 0}}).find("trials"),
            std::string::npos);
}

TEST(Triangulate, LinearBatchPathIsExactAndAsAccurateAsTheRefinement) {
  auto rig = ring(8);
  for (Camera& c : rig) c.distortion = BrownConrady{};  // the linear path is for pinhole views
  std::vector<Eigen::Matrix<double, 3, 4>> P;
  for (const Camera& c : rig) P.push_back(projection_matrix(c));
  math::SplitMix64 rng(5);
  double linear_error = 0.0;
  double refined_error = 0.0;
  for (int k = 0; k < 500; ++k) {
    const Vec3 x(rng.uniform() - 0.5, rng.uniform() - 0.5, 0.5 + rng.uniform());
    std::vector<Vec2> exact;
    for (const Camera& c : rig) exact.push_back(project(c, x).pixel);
    const LinearTriangulation e = triangulate_linear(P, exact);
    ASSERT_TRUE(e.ok);
    EXPECT_LT((e.point_in_world - x).norm(), 1e-9);
    const auto obs = observe(rig, x, &rng, 0.2);
    std::vector<Vec2> noisy;
    for (const auto& o : obs) noisy.push_back(o.pixel);
    const LinearTriangulation l = triangulate_linear(P, noisy);
    ASSERT_TRUE(l.ok);
    linear_error += (l.point_in_world - x).squaredNorm();
    refined_error += (triangulate(rig, obs).point_in_world - x).squaredNorm();
  }
  EXPECT_LT(std::sqrt(linear_error), 1.02 * std::sqrt(refined_error));  // within 2 % of the optimum
  // Too few views, parallel rays, a point behind a camera.
  const std::vector<Vec2> one = {Vec2(640, 512)};
  EXPECT_FALSE(triangulate_linear(std::span(P).first(1), one).ok);
  const std::vector<Eigen::Matrix<double, 3, 4>> same = {P[0], P[0]};
  const std::vector<Vec2> twice = {Vec2(600, 500), Vec2(600, 500)};
  EXPECT_FALSE(triangulate_linear(same, twice).ok);
}

}  // namespace
}  // namespace kinema::mocap
