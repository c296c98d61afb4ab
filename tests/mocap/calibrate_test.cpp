// Calibration: the DLT and its decomposition exact on noiseless cameras; calibration from known
// points recovering a synthetic camera (exactly without noise, within its reported standard
// deviations with noise); Zhang's planar calibration on OpenCV's own chessboard corners matching
// OpenCV 4.6's calibrateCamera under three flag sets, and beating OpenCV's shipped result.
#include "kinema/mocap/calibrate/calibrate.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <random>

#include <nlohmann/json.hpp>

#include "kinema_test/draw.hpp"
#include "kinema_test/opencv_chessboard.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/math/axis_angle.hpp"

namespace kinema::mocap {
namespace {

using math::Vec2;
using math::Vec3;

Camera synthetic_camera() {
  Camera c;
  c.name = "synthetic";
  c.width = 1280;
  c.height = 1024;
  c.intrinsics = {.fx = 1150.0, .fy = 1148.0, .cx = 645.0, .cy = 508.0};
  c.distortion = BrownConrady{.k1 = -0.12, .k2 = 0.04, .p1 = 5e-4, .p2 = -3e-4, .k3 = 0.0};
  c.cam_from_world = look_at(Vec3(3.0, -2.5, 1.8), Vec3(0.1, 0.2, 0.9), Vec3::UnitZ());
  return c;
}

// Points filling the camera's view between 2 and 5 m, in front of it.
std::vector<PointCorrespondence> known_points(const Camera& c, int n, double noise_px,
                                              std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, noise_px);
  std::vector<PointCorrespondence> out;
  const math::RigidTransform world_from_cam = c.cam_from_world.inverse();
  while (static_cast<int>(out.size()) < n) {
    const Vec2 r = kinema::test::draw_vec2(u, rng);
    const Vec2 pixel(r.x() * (c.width - 1), r.y() * (c.height - 1));
    const double depth = 2.0 + 3.0 * u(rng);
    const Vec3 ray((pixel.x() - c.intrinsics.cx) / c.intrinsics.fx,
                   (pixel.y() - c.intrinsics.cy) / c.intrinsics.fy, 1.0);
    const Vec3 world = world_from_cam.apply(ray * depth);
    const Projection p = project(c, world);
    if (!p.in_front || p.pixel.x() < 0 || p.pixel.y() < 0 || p.pixel.x() > c.width - 1 ||
        p.pixel.y() > c.height - 1)
      continue;
    out.push_back({world, p.pixel + kinema::test::draw_vec2(noise, rng)});
  }
  return out;
}

TEST(Calibrate, DltAndRqDecompositionAreExactWithoutNoise) {
  Camera c = synthetic_camera();
  c.distortion = BrownConrady{};
  c.intrinsics.skew = 2.5;
  const auto points = known_points(c, 40, 0.0, 3);
  const auto P = projection_dlt(points);
  ASSERT_TRUE(P) << P.error().to_string();
  const auto d = decompose_projection(*P);
  ASSERT_TRUE(d) << d.error().to_string();
  EXPECT_NEAR(d->intrinsics.fx, 1150.0, 1e-7);
  EXPECT_NEAR(d->intrinsics.fy, 1148.0, 1e-7);
  EXPECT_NEAR(d->intrinsics.cx, 645.0, 1e-7);
  EXPECT_NEAR(d->intrinsics.cy, 508.0, 1e-7);
  EXPECT_NEAR(d->intrinsics.skew, 2.5, 1e-7);
  EXPECT_LT(d->cam_from_world.rotation.angularDistance(c.cam_from_world.rotation), 1e-11);
  EXPECT_LT((d->cam_from_world.translation - c.cam_from_world.translation).norm(), 1e-9);
  // −P is the same camera.
  const auto negated = decompose_projection(-*P);
  ASSERT_TRUE(negated);
  EXPECT_LT((negated->cam_from_world.translation - c.cam_from_world.translation).norm(), 1e-9);
}

TEST(Calibrate, FromKnownPointsRecoversTheCameraExactly) {
  const Camera truth = synthetic_camera();
  const auto points = known_points(truth, 80, 0.0, 5);
  const auto cal = calibrate_from_points(points, truth.width, truth.height, {}, "cam");
  ASSERT_TRUE(cal) << cal.error().to_string();
  EXPECT_TRUE(cal->converged);
  EXPECT_LT(cal->rms_px, 1e-8);
  EXPECT_GT(cal->initial_rms_px, 0.5);  // the DLT ignores distortion; the refinement removes it
  EXPECT_NEAR(cal->camera.intrinsics.fx, 1150.0, 1e-6);
  EXPECT_NEAR(cal->camera.intrinsics.fy, 1148.0, 1e-6);
  EXPECT_NEAR(cal->camera.intrinsics.cx, 645.0, 1e-6);
  EXPECT_NEAR(cal->camera.intrinsics.cy, 508.0, 1e-6);
  const auto& d = std::get<BrownConrady>(cal->camera.distortion);
  EXPECT_NEAR(d.k1, -0.12, 1e-9);
  EXPECT_NEAR(d.k2, 0.04, 1e-8);
  EXPECT_NEAR(d.p1, 5e-4, 1e-10);
  EXPECT_LT(cal->camera.cam_from_world.rotation.angularDistance(truth.cam_from_world.rotation),
            1e-10);
  EXPECT_LT((cal->camera.cam_from_world.translation - truth.cam_from_world.translation).norm(),
            1e-9);
  EXPECT_EQ(cal->camera.name, "cam");
  EXPECT_EQ(cal->error_px.size(), points.size());
}

TEST(Calibrate, FromKnownPointsWithNoiseLiesWithinItsStandardDeviations) {
  const Camera truth = synthetic_camera();
  // Over seeded trials the estimate's spread matches the reported σ (within 35 %), and each
  // estimate lies within 4 σ of the truth.
  std::vector<double> fx_errors;
  double mean_sigma_fx = 0.0;
  const int trials = 40;
  for (int trial = 0; trial < trials; ++trial) {
    const auto points = known_points(truth, 150, 0.2, 100 + static_cast<std::uint64_t>(trial));
    const auto cal =
        calibrate_from_points(points, truth.width, truth.height, {.flags = {.fix_k3 = true}});
    ASSERT_TRUE(cal) << cal.error().to_string();
    EXPECT_NEAR(cal->rms_px, 0.2 * std::sqrt(2.0), 0.04);  // ‖e‖ of 2-D noise of 0.2 px per axis
    EXPECT_GT(cal->sigmas.fx, 0.0);
    EXPECT_EQ(cal->sigmas.k3, 0.0);  // fixed
    EXPECT_LT(std::abs(cal->camera.intrinsics.fx - 1150.0), 4.0 * cal->sigmas.fx);
    EXPECT_LT(std::abs(cal->camera.intrinsics.cx - 645.0), 4.0 * cal->sigmas.cx);
    fx_errors.push_back(cal->camera.intrinsics.fx - 1150.0);
    mean_sigma_fx += cal->sigmas.fx / trials;
  }
  double spread = 0.0;
  for (double e : fx_errors) spread += e * e / trials;
  spread = std::sqrt(spread);
  EXPECT_NEAR(spread / mean_sigma_fx, 1.0, 0.35)
      << "spread " << spread << " px, mean σ " << mean_sigma_fx << " px";
}

TEST(Calibrate, FromKnownPointsRefusesDegenerateInput) {
  const Camera truth = synthetic_camera();
  auto points = known_points(truth, 5, 0.0, 9);
  EXPECT_EQ(calibrate_from_points(points, 1280, 1024).error().code,
            core::ErrorCode::kInvalidArgument);
  // Coplanar: a wall.
  std::vector<PointCorrespondence> wall;
  for (int i = 0; i < 30; ++i) {
    const Vec3 x(0.1 * (i % 6), 0.0, 0.2 * (i / 6));
    wall.push_back({x, project(truth, x).pixel});
  }
  const auto coplanar = calibrate_from_points(wall, 1280, 1024);
  ASSERT_FALSE(coplanar);
  EXPECT_EQ(coplanar.error().code, core::ErrorCode::kNumerical);
  EXPECT_NE(coplanar.error().message.find("coplanar"), std::string::npos);
  points = known_points(truth, 20, 0.0, 9);
  EXPECT_FALSE(calibrate_from_points(points, 0, 1024));
  points[3].pixel.x() = std::nan("");
  EXPECT_FALSE(calibrate_from_points(points, 1280, 1024));
}

TEST(Calibrate, PlanarRecoversASyntheticCameraExactly) {
  Camera truth = synthetic_camera();
  truth.cam_from_world = {};
  std::vector<PlanarView> views;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int v = 0; v < 8; ++v) {
    // A 9 × 6 board of 30 mm squares, 0.8–1.4 m away, tilted up to ±35°.
    const Vec3 w = kinema::test::draw_vec3(u, rng);
    const Vec3 t = kinema::test::draw_vec3(u, rng);
    const math::RigidTransform cam_from_board{
        math::quat_from_rotvec(Vec3(0.6 * w.x(), 0.6 * w.y(), 0.3 * w.z())),
        Vec3(-0.12 + 0.1 * t.x(), -0.075 + 0.1 * t.y(), 1.1 + 0.3 * t.z())};
    PlanarView view;
    for (int i = 0; i < 54; ++i) {
      const Vec3 p(0.03 * (i % 9), 0.03 * (i / 9), 0.0);
      view.points_in_board.push_back(p);
      view.pixels.push_back(project(truth, cam_from_board.apply(p)).pixel);
    }
    views.push_back(view);
  }
  const auto cal = calibrate_planar(views, truth.width, truth.height);
  ASSERT_TRUE(cal) << cal.error().to_string();
  EXPECT_LT(cal->rms_px, 1e-8);
  EXPECT_NEAR(cal->camera.intrinsics.fx, 1150.0, 1e-5);
  EXPECT_NEAR(cal->camera.intrinsics.cy, 508.0, 1e-5);
  EXPECT_NEAR(std::get<BrownConrady>(cal->camera.distortion).k1, -0.12, 1e-8);
  ASSERT_EQ(cal->cam_from_board.size(), 8U);
  // Too few views, a collinear view, a non-planar board: refused.
  EXPECT_FALSE(calibrate_planar(std::span(views).first(1), 1280, 1024));
  auto bad = views;
  bad[2].points_in_board[5].z() = 0.01;
  EXPECT_FALSE(calibrate_planar(bad, 1280, 1024));
  bad = views;
  for (auto& p : bad[1].points_in_board) p.y() = 0.0;
  const auto collinear = calibrate_planar(bad, 1280, 1024);
  ASSERT_FALSE(collinear);
  EXPECT_NE(collinear.error().message.find("view 1"), std::string::npos)
      << collinear.error().message;
}

// OpenCV's chessboard corners and calibration results (../shared/data).
struct ChessboardData {
  std::vector<PlanarView> views;
  std::vector<std::string> images;
  nlohmann::json runs;
};

std::optional<ChessboardData> load_chessboard(const std::filesystem::path& data) {
  const auto chessboard = test::load_opencv_chessboard(data);
  if (!chessboard) return std::nullopt;
  ChessboardData out;
  out.runs = chessboard->left["runs"];
  for (const auto& image : chessboard->left["images_used"]) {
    PlanarView view;
    const auto& detected = chessboard->corners[image.get<std::string>()];
    for (std::size_t i = 0; i < detected.size(); ++i) {
      view.points_in_board.push_back(test::OpenCvChessboard::board_point(i));
      view.pixels.emplace_back(detected[i][0].get<double>(), detected[i][1].get<double>());
    }
    out.views.push_back(view);
    out.images.push_back(image);
  }
  return out;
}

void expect_matches_opencv(const PlanarCalibration& cal, const nlohmann::json& run,
                           const ChessboardData& board) {
  const auto& K = run["camera_matrix"];
  const double rms = run["rms_reprojection_error_px"];
  EXPECT_LE(
      cal.rms_px,
      rms +
          1e-5);  // the same optimum: OpenCV reports 2e-6 px less, its intrinsics agree to 1e-4 px
  EXPECT_NEAR(cal.rms_px, rms, 1e-4);
  EXPECT_NEAR(cal.camera.intrinsics.fx, K[0][0].get<double>(), 0.3);
  EXPECT_NEAR(cal.camera.intrinsics.fy, K[1][1].get<double>(), 0.3);
  EXPECT_NEAR(cal.camera.intrinsics.cx, K[0][2].get<double>(), 0.3);
  EXPECT_NEAR(cal.camera.intrinsics.cy, K[1][2].get<double>(), 0.3);
  const auto& d = std::get<BrownConrady>(cal.camera.distortion);
  const auto& dist = run["dist_coeffs_k1_k2_p1_p2_k3"];
  EXPECT_NEAR(d.k1, dist[0].get<double>(), 2e-3);
  EXPECT_NEAR(d.p1, dist[2].get<double>(), 1e-4);
  EXPECT_NEAR(d.p2, dist[3].get<double>(), 1e-4);
  for (std::size_t v = 0; v < board.images.size(); ++v) {
    EXPECT_NEAR(cal.view_rms_px[v], run["per_view_rms_px"][board.images[v]].get<double>(), 2e-3)
        << board.images[v];
    const auto& t = run["tvecs_m"][board.images[v]];
    EXPECT_LT((cal.cam_from_board[v].translation - Vec3(t[0], t[1], t[2])).norm(), 2e-4)
        << board.images[v];
  }
}

TEST(Calibrate, PlanarMatchesOpenCvOnItsChessboard) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto board = load_chessboard(data);
  ASSERT_TRUE(board);
  const auto cal = calibrate_planar(board->views, 640, 480, {}, "left");
  ASSERT_TRUE(cal) << cal.error().to_string();
  std::cout << std::setprecision(9) << "[ kinema ] chessboard RMS " << cal->rms_px << " after "
            << cal->iterations << " iterations (converged " << cal->converged << ")"
            << " px (OpenCV 0.408774), fx " << cal->camera.intrinsics.fx << " fy "
            << cal->camera.intrinsics.fy << " cx " << cal->camera.intrinsics.cx << " cy "
            << cal->camera.intrinsics.cy << ", σ(fx) " << cal->sigmas.fx << " px\n";
  expect_matches_opencv(*cal, board->runs["default_flags0"], *board);
  EXPECT_GT(cal->sigmas.fx, 0.0);
  EXPECT_LT(cal->sigmas.fx, 5.0);
}

TEST(Calibrate, PlanarWithOpenCvFlagsMatchesOpenCv) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto board = load_chessboard(data);
  ASSERT_TRUE(board);
  const auto aspect =
      calibrate_planar(board->views, 640, 480, {.flags = {.fix_aspect_ratio = true}});
  ASSERT_TRUE(aspect) << aspect.error().to_string();
  EXPECT_EQ(aspect->camera.intrinsics.fx, aspect->camera.intrinsics.fy);
  expect_matches_opencv(*aspect, board->runs["fix_aspect_ratio"], *board);
  const auto k3 = calibrate_planar(board->views, 640, 480,
                                   {.flags = {.fix_aspect_ratio = true, .fix_k3 = true}});
  ASSERT_TRUE(k3) << k3.error().to_string();
  EXPECT_EQ(std::get<BrownConrady>(k3->camera.distortion).k3, 0.0);
  expect_matches_opencv(
      *k3, board->runs["fix_aspect_ratio+fix_k3+use_lu (current calibration.cpp sample)"], *board);
  // Principal point fixed at the centre, no tangential terms: the flags hold.
  const auto fixed = calibrate_planar(
      board->views, 640, 480, {.flags = {.fix_principal_point = true, .zero_tangential = true}});
  ASSERT_TRUE(fixed);
  EXPECT_EQ(fixed->camera.intrinsics.cx, 319.5);
  EXPECT_EQ(fixed->camera.intrinsics.cy, 239.5);
  EXPECT_EQ(std::get<BrownConrady>(fixed->camera.distortion).p1, 0.0);
  EXPECT_GT(fixed->rms_px, aspect->rms_px);
}

TEST(Calibrate, PlanarWithFixedAspectBeatsOpenCvsShippedCalibration) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto board = load_chessboard(data);
  ASSERT_TRUE(board);
  // OpenCV's shipped left_intrinsics.yml (fixed aspect; RMS 0.3926 px on the corners of its day):
  // its camera and per-view poses, evaluated on today's corners, against kinema's calibration.
  const YAML::Node yml = YAML::LoadFile(
      (data / "calibration/opencv_chessboard_stereo/reference/left_intrinsics.yml").string());
  const auto K = yml["camera_matrix"]["data"].as<std::vector<double>>();
  const auto D = yml["distortion_coefficients"]["data"].as<std::vector<double>>();
  const auto E = yml["extrinsic_parameters"]["data"].as<std::vector<double>>();
  ASSERT_EQ(E.size(), 6 * board->views.size());
  Camera shipped;
  shipped.width = 640;
  shipped.height = 480;
  shipped.intrinsics = {.fx = K[0], .fy = K[4], .cx = K[2], .cy = K[5]};
  shipped.distortion = BrownConrady{.k1 = D[0], .k2 = D[1], .p1 = D[2], .p2 = D[3], .k3 = D[4]};
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t v = 0; v < board->views.size(); ++v) {
    shipped.cam_from_world = {math::quat_from_rotvec(Vec3(E[6 * v], E[6 * v + 1], E[6 * v + 2])),
                              Vec3(E[6 * v + 3], E[6 * v + 4], E[6 * v + 5])};
    for (std::size_t i = 0; i < board->views[v].pixels.size(); ++i) {
      sum +=
          (project(shipped, board->views[v].points_in_board[i]).pixel - board->views[v].pixels[i])
              .squaredNorm();
      ++n;
    }
  }
  const double shipped_rms = std::sqrt(sum / static_cast<double>(n));
  const auto cal = calibrate_planar(board->views, 640, 480, {.flags = {.fix_aspect_ratio = true}});
  ASSERT_TRUE(cal);
  std::cout << "[ kinema ] fixed aspect: kinema " << cal->rms_px
            << " px; OpenCV's shipped calibration on the same corners " << shipped_rms << " px\n";
  EXPECT_LE(cal->rms_px, shipped_rms);
  EXPECT_NEAR(cal->camera.intrinsics.fx, shipped.intrinsics.fx, 0.3);
  EXPECT_NEAR(cal->camera.intrinsics.cx, shipped.intrinsics.cx, 0.3);
  EXPECT_NEAR(cal->camera.intrinsics.cy, shipped.intrinsics.cy, 0.3);
}

}  // namespace
}  // namespace kinema::mocap
