// OpenCV as a second oracle (tests/oracle/opencv_capture.py writes the reference with Debian's
// python3-opencv): projectPoints, calibrateCamera on the same synthetic views, triangulatePoints.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "kinema_test/oracle.hpp"

#include "kinema/math/axis_angle.hpp"
#include "kinema/mocap/calibrate/calibrate.hpp"
#include "kinema/mocap/triangulate/triangulate.hpp"

namespace kinema::mocap {
namespace {

using math::Vec2;
using math::Vec3;

std::optional<nlohmann::json> reference() {
  const auto file = std::filesystem::path(test::oracle_dir()) / "opencv_capture.json";
  std::ifstream in(file);
  if (test::oracle_dir().empty() || !in) return std::nullopt;
  return nlohmann::json::parse(in);
}

#define KINEMA_REQUIRE_OPENCV(var)                                                               \
  const auto var##_optional = reference();                                                       \
  if (!var##_optional) GTEST_SKIP() << "no OpenCV reference (python3-opencv missing): skipping"; \
  const nlohmann::json& var = *var##_optional

Vec3 vec3(const nlohmann::json& j) {
  return Vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}
Vec2 vec2(const nlohmann::json& j) { return Vec2(j[0].get<double>(), j[1].get<double>()); }

TEST(OpenCvOracle, ProjectMatchesProjectPoints) {
  KINEMA_REQUIRE_OPENCV(ref);
  const auto& p = ref["projection"];
  Camera c;
  c.width = 1280;
  c.height = 1024;
  c.intrinsics = {.fx = p["K"][0][0], .fy = p["K"][1][1], .cx = p["K"][0][2], .cy = p["K"][1][2]};
  const auto& d = p["dist"];
  c.distortion = BrownConrady{.k1 = d[0], .k2 = d[1], .p1 = d[2], .p2 = d[3], .k3 = d[4]};
  c.cam_from_world = {math::quat_from_rotvec(vec3(p["rvec"])), vec3(p["tvec"])};
  double worst = 0.0;
  for (std::size_t i = 0; i < p["points"].size(); ++i)
    worst = std::max(worst, (project(c, vec3(p["points"][i])).pixel - vec2(p["pixels"][i])).norm());
  EXPECT_LT(worst, 1e-9);
}

TEST(OpenCvOracle, PlanarCalibrationMatchesCalibrateCamera) {
  KINEMA_REQUIRE_OPENCV(ref);
  const auto& cal = ref["calibration"];
  std::vector<PlanarView> views;
  std::vector<Vec3> board;
  for (const auto& b : cal["board"]) board.push_back(vec3(b));
  for (const auto& v : cal["views"]) {
    PlanarView view;
    view.points_in_board = board;
    for (const auto& px : v) view.pixels.push_back(vec2(px));
    views.push_back(view);
  }
  const auto got = calibrate_planar(views, cal["width"], cal["height"]);
  ASSERT_TRUE(got) << got.error().to_string();
  const double rms = cal["rms"];
  EXPECT_LE(got->rms_px, rms + 1e-5);
  EXPECT_NEAR(got->rms_px, rms, 1e-4);
  EXPECT_NEAR(got->camera.intrinsics.fx, cal["K"][0][0].get<double>(), 0.05);
  EXPECT_NEAR(got->camera.intrinsics.fy, cal["K"][1][1].get<double>(), 0.05);
  EXPECT_NEAR(got->camera.intrinsics.cx, cal["K"][0][2].get<double>(), 0.05);
  EXPECT_NEAR(got->camera.intrinsics.cy, cal["K"][1][2].get<double>(), 0.05);
  EXPECT_NEAR(std::get<BrownConrady>(got->camera.distortion).k1, cal["dist"][0].get<double>(),
              1e-3);
}

TEST(OpenCvOracle, TriangulationAgreesWithTriangulatePointsAndReprojectsNoWorse) {
  KINEMA_REQUIRE_OPENCV(ref);
  const auto& t = ref["triangulation"];
  std::vector<Camera> rig(2);
  for (int i = 0; i < 2; ++i) {
    Camera& c = rig[static_cast<std::size_t>(i)];
    c.width = 1280;
    c.height = 1024;
    c.intrinsics = {.fx = t["K"][0][0], .fy = t["K"][1][1], .cx = t["K"][0][2], .cy = t["K"][1][2]};
    c.cam_from_world = {math::quat_from_rotvec(vec3(t[i == 0 ? "rvec1" : "rvec2"])),
                        vec3(t[i == 0 ? "t1" : "t2"])};
  }
  double ours_error = 0.0;
  double theirs_error = 0.0;
  double ours_truth = 0.0;
  double theirs_truth = 0.0;
  double dlt_gap = 0.0;
  const std::size_t n = t["truth"].size();
  for (std::size_t i = 0; i < n; ++i) {
    const Observation obs[2] = {{0, vec2(t["pixels1"][i]), 1.0}, {1, vec2(t["pixels2"][i]), 1.0}};
    const TriangulatedPoint dlt = triangulate(rig, obs, {.method = TriangulationMethod::kDlt});
    const TriangulatedPoint best = triangulate(rig, obs);
    ASSERT_EQ(best.status, TriangulationStatus::kOk);
    const Vec3 cv = vec3(t["opencv"][i]);
    dlt_gap = std::max(dlt_gap, (dlt.point_in_world - cv).norm());
    for (int k = 0; k < 2; ++k) {
      ours_error +=
          (project(rig[static_cast<std::size_t>(k)], best.point_in_world).pixel - obs[k].pixel)
              .squaredNorm();
      theirs_error +=
          (project(rig[static_cast<std::size_t>(k)], cv).pixel - obs[k].pixel).squaredNorm();
    }
    ours_truth += (best.point_in_world - vec3(t["truth"][i])).norm() / static_cast<double>(n);
    theirs_truth += (cv - vec3(t["truth"][i])).norm() / static_cast<double>(n);
  }
  std::cout << "[ kinema ] two-view triangulation: reprojection RMS kinema "
            << std::sqrt(ours_error / (2.0 * static_cast<double>(n))) << " px, OpenCV "
            << std::sqrt(theirs_error / (2.0 * static_cast<double>(n)))
            << " px; mean error to the truth kinema " << ours_truth * 1000.0 << " mm, OpenCV "
            << theirs_truth * 1000.0 << " mm; DLTs differ by ≤ " << dlt_gap * 1000.0 << " mm\n";
  EXPECT_LE(ours_error, theirs_error);
  EXPECT_LT(dlt_gap, 5e-4);  // both linear: pixel rows (OpenCV) vs normalised rows (kinema)
  EXPECT_LE(ours_truth, theirs_truth * 1.01);
}

}  // namespace
}  // namespace kinema::mocap
