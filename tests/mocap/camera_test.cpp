// The camera model: known projections, project ↔ unproject round trips, analytic Jacobians against
// central differences, field of view, frustum, validation — and OpenCV 4.6's own calibration of
// ../shared/data/calibration/opencv_chessboard_stereo: projecting its board with its intrinsics,
// distortion and per-view poses reproduces its per-view RMS against its detected corners.
#include "kinema/mocap/camera/camera.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>

#include "kinema_test/opencv_chessboard.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/math/axis_angle.hpp"
#include "kinema/math/random_rotation.hpp"
#include "kinema/mocap/camera/ransac.hpp"

namespace kinema::mocap {
namespace {

using math::Vec2;
using math::Vec3;

Camera test_camera(const Distortion& distortion) {
  Camera c;
  c.name = "test";
  c.width = 1280;
  c.height = 1024;
  c.intrinsics = {.fx = 1100.0, .fy = 1090.0, .cx = 650.0, .cy = 500.0, .skew = 0.7};
  c.distortion = distortion;
  c.cam_from_world = {math::Quat(Eigen::AngleAxisd(0.3, Vec3(0.2, 1.0, -0.1).normalized())),
                      Vec3(0.1, -0.2, 3.0)};
  return c;
}

const Distortion kLenses[] = {BrownConrady{}, BrownConrady{-0.26, 0.08, 0.0012, -0.0008, -0.01},
                              Fisheye{0.05, -0.01, 0.002, -0.0003}};

TEST(Camera, AnIdealPinholeProjectsByTheTextbookFormula) {
  Camera c;
  c.width = 1280;
  c.height = 1024;
  c.intrinsics = {.fx = 1000.0, .fy = 1000.0, .cx = 640.0, .cy = 512.0};
  const Projection p = project(c, Vec3(0.1, 0.2, 2.0));
  EXPECT_TRUE(p.in_front);
  EXPECT_NEAR(p.pixel.x(), 690.0, 1e-12);
  EXPECT_NEAR(p.pixel.y(), 612.0, 1e-12);
  EXPECT_FALSE(project(c, Vec3(0.1, 0.2, -2.0)).in_front);
  // Field of view: 2 atan(w/2 / f) for the pixel-edge borders.
  const FieldOfView fov = field_of_view(c);
  EXPECT_NEAR(fov.horizontal, std::atan(640.5 / 1000.0) + std::atan(639.5 / 1000.0), 1e-12);
  EXPECT_NEAR(fov.vertical, std::atan(512.5 / 1000.0) + std::atan(511.5 / 1000.0), 1e-12);
  EXPECT_TRUE(in_frustum(c, Vec3(0.0, 0.0, 5.0)));
  EXPECT_TRUE(in_frustum(c, Vec3(0.63 * 5.0, 0.0, 5.0)));
  EXPECT_FALSE(in_frustum(c, Vec3(0.65 * 5.0, 0.0, 5.0)));
  EXPECT_FALSE(in_frustum(c, Vec3(0.0, 0.0, 5.0), 0.0, 4.0));
  EXPECT_FALSE(in_frustum(c, Vec3(0.0, 0.0, -5.0)));
}

TEST(Camera, ProjectThenUnprojectReturnsTheRayThroughThePoint) {
  math::SplitMix64 rng(12);
  for (const Distortion& lens : kLenses) {
    const Camera c = test_camera(lens);
    const Vec3 centre = center_in_world(c);
    int checked = 0;
    for (int trial = 0; trial < 2000; ++trial) {
      // Points inside the image (sampled by pixel and depth, then projected back and forth).
      const Vec2 pixel(rng.uniform(0, 1280), rng.uniform(0, 1024));
      const Ray ray = unproject(c, pixel);
      ASSERT_TRUE(ray.converged) << pixel.transpose();
      EXPECT_NEAR(ray.direction_in_world.norm(), 1.0, 1e-14);
      EXPECT_LT((ray.origin_in_world - centre).norm(), 1e-14);
      const Vec3 point = ray.origin_in_world + rng.uniform(0.5, 10.0) * ray.direction_in_world;
      const Projection p = project(c, point);
      ASSERT_TRUE(p.in_front);
      EXPECT_LT((p.pixel - pixel).norm(), 1e-9) << pixel.transpose();
      ++checked;
    }
    EXPECT_EQ(checked, 2000);
  }
}

TEST(Camera, UndistortInvertsDistortAndJacobiansMatchFiniteDifferences) {
  math::SplitMix64 rng(5);
  for (const Distortion& lens : kLenses) {
    const Camera c = test_camera(lens);
    for (int trial = 0; trial < 300; ++trial) {
      const Vec2 normalized(rng.uniform(-0.5, 0.5), rng.uniform(-0.4, 0.4));
      Eigen::Matrix2d jacobian;
      const Vec2 distorted = distort(lens, normalized, &jacobian);
      const Undistorted back = undistort(lens, distorted);
      ASSERT_TRUE(back.converged);
      EXPECT_LT((back.normalized - normalized).norm(), 1e-12);
      const double h = 1e-7;
      for (int i = 0; i < 2; ++i) {
        Vec2 step = Vec2::Zero();
        step[i] = h;
        const Vec2 numeric =
            (distort(lens, normalized + step) - distort(lens, normalized - step)) / (2 * h);
        EXPECT_LT((jacobian.col(i) - numeric).norm(), 1e-7);
      }
      // Projection Jacobians: with respect to the world point and to the camera pose.
      const Vec3 point = c.cam_from_world.inverse().apply(
          Vec3(normalized.x(), normalized.y(), 1.0) * rng.uniform(1, 6));
      Eigen::Matrix<double, 2, 3> d_point;
      Eigen::Matrix<double, 2, 6> d_pose;
      const Projection p = project(c, point, &d_point, &d_pose);
      ASSERT_TRUE(p.in_front);
      for (int i = 0; i < 3; ++i) {
        Vec3 step = Vec3::Zero();
        step[i] = 1e-6;
        const Vec2 numeric =
            (project(c, point + step).pixel - project(c, point - step).pixel) / 2e-6;
        EXPECT_LT((d_point.col(i) - numeric).norm(), 1e-5 * (1.0 + numeric.norm()));
      }
      for (int i = 0; i < 6; ++i) {
        Eigen::Matrix<double, 6, 1> xi = Eigen::Matrix<double, 6, 1>::Zero();
        xi[i] = 1e-7;
        auto moved = [&](double sign) {
          Camera m = c;
          const math::RigidTransform delta{math::quat_from_rotvec(sign * xi.head<3>()),
                                           sign * xi.tail<3>()};
          m.cam_from_world = delta * c.cam_from_world;
          return project(m, point).pixel;
        };
        const Vec2 numeric = (moved(1.0) - moved(-1.0)) / 2e-7;
        EXPECT_LT((d_pose.col(i) - numeric).norm(), 1e-4 * (1.0 + numeric.norm()))
            << "pose column " << i;
      }
    }
  }
}

TEST(Camera, ValidateNamesWhatIsWrong) {
  Camera c = test_camera(BrownConrady{});
  EXPECT_TRUE(c.validate());
  c.width = 0;
  auto r = c.validate();
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("image size"), std::string::npos);
  c = test_camera(BrownConrady{});
  c.intrinsics.fx = -1;
  EXPECT_FALSE(c.validate());
  c = test_camera(Fisheye{std::nan(""), 0, 0, 0});
  EXPECT_FALSE(c.validate());
  c = test_camera(BrownConrady{});
  c.cam_from_world.rotation = math::Quat(2, 0, 0, 0);
  EXPECT_FALSE(c.validate());
  // Undistorting garbage does not crash and says it did not converge.
  EXPECT_FALSE(undistort(BrownConrady{}, Vec2(std::nan(""), 0)).converged);
}

TEST(Camera, NormalizedFromPixelInvertsTheIntrinsicsAndTheLens) {
  math::SplitMix64 rng(17);
  for (const Distortion& lens : kLenses) {
    const Camera c = test_camera(lens);
    for (int i = 0; i < 200; ++i) {
      const Vec3 p_in_cam(rng.uniform(-0.6, 0.6), rng.uniform(-0.5, 0.5), rng.uniform(1.0, 4.0));
      const Vec3 p_in_world = c.cam_from_world.inverse().apply(p_in_cam);
      const Undistorted n = normalized_from_pixel(c, project(c, p_in_world).pixel);
      ASSERT_TRUE(n.converged);
      EXPECT_LT((n.normalized - p_in_cam.head<2>() / p_in_cam.z()).norm(), 1e-12);
    }
    const Undistorted bad =
        normalized_from_pixel(c, Vec2(std::numeric_limits<double>::quiet_NaN(), 3.0));
    EXPECT_FALSE(bad.converged);
    EXPECT_TRUE(bad.normalized.allFinite());
  }
}

TEST(Ransac, ValidateNamesTheField) {
  EXPECT_TRUE(RansacOptions{}.validate());
  const auto no_trials = RansacOptions{.trials = 0}.validate();
  ASSERT_FALSE(no_trials);
  EXPECT_NE(no_trials.error().message.find("trials"), std::string::npos);
  for (const double t : {0.0, -1.0, std::numeric_limits<double>::infinity(),
                         std::numeric_limits<double>::quiet_NaN()}) {
    const auto bad = RansacOptions{.threshold_px = t}.validate();
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.error().code, core::ErrorCode::kInvalidArgument);
    EXPECT_NE(bad.error().message.find("threshold_px"), std::string::npos);
  }
}

TEST(CameraOracle, OpenCvsChessboardCalibrationReprojectsToItsOwnPerViewRms) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto chessboard = test::load_opencv_chessboard(data);
  ASSERT_TRUE(chessboard);
  const auto& corners = chessboard->corners;
  const auto& left = chessboard->left;
  int runs = 0;
  for (const auto& [run_name, run] : left["runs"].items()) {
    const auto& k = run["camera_matrix"];
    const auto& d = run["dist_coeffs_k1_k2_p1_p2_k3"];
    Camera c;
    c.width = left["image_size"][0];
    c.height = left["image_size"][1];
    c.intrinsics = {.fx = k[0][0], .fy = k[1][1], .cx = k[0][2], .cy = k[1][2], .skew = k[0][1]};
    c.distortion = BrownConrady{d[0], d[1], d[2], d[3], d[4]};
    double total = 0.0;
    std::size_t count = 0;
    for (const auto& [image, rms] : run["per_view_rms_px"].items()) {
      const auto& r = run["rvecs"][image];
      const auto& t = run["tvecs_m"][image];
      c.cam_from_world = {math::quat_from_rotvec(Vec3(r[0], r[1], r[2])), Vec3(t[0], t[1], t[2])};
      double squared = 0.0;
      const auto& detected = corners[image];
      for (std::size_t i = 0; i < detected.size(); ++i) {
        const Projection p = project(c, test::OpenCvChessboard::board_point(i));
        ASSERT_TRUE(p.in_front);
        squared += (p.pixel - Vec2(detected[i][0], detected[i][1])).squaredNorm();
      }
      // OpenCV's per-view RMS is sqrt(Σ|e|² / n) over the corners of the view, computed from
      // float32 projections (5e-5 px is float precision at these coordinates).
      EXPECT_NEAR(std::sqrt(squared / static_cast<double>(detected.size())), rms.get<double>(),
                  5e-5)
          << run_name << " " << image;
      total += squared;
      count += detected.size();
    }
    EXPECT_NEAR(std::sqrt(total / static_cast<double>(count)),
                run["rms_reprojection_error_px"].get<double>(), 5e-5)
        << run_name;
    ++runs;
  }
  EXPECT_EQ(runs, 3);
}

}  // namespace
}  // namespace kinema::mocap
