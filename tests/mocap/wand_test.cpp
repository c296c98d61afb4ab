// Wand calibration on a synthetic 8-camera studio: the wand found among stray blobs, every
// camera's pose recovered within 1 mm / 0.05° and the wand length within 0.1 mm at 0.2 px noise,
// the L-frame setting the world frame; refusals of takes that cannot calibrate.
#include "kinema/mocap/calibrate/wand.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "kinema_test/synthetic_studio.hpp"

#include "kinema/math/axis_angle.hpp"
#include "kinema/math/rigid_transform.hpp"

namespace kinema::mocap {
namespace {

using math::Vec2;
using math::Vec3;

using test::film;
using test::nominal;
using test::studio;
using test::Take;

TEST(Wand, FindsTheWandAmongStrayBlobsAndOrdersItsEnds) {
  const auto rig = studio(1);
  const Wand wand{.a = 0.12, .b = 0.24};
  const Vec3 a(0.1, -0.2, 1.1);
  const Vec3 d = Vec3(0.3, 0.9, -0.2).normalized();
  std::vector<Vec2> blobs = {project(rig[0], a + 0.36 * d).pixel, Vec2(50, 60),
                             project(rig[0], a).pixel, project(rig[0], a + 0.12 * d).pixel,
                             Vec2(1000, 20)};
  const WandSighting s = find_wand(rig[0], blobs, wand);
  ASSERT_TRUE(s.found);
  EXPECT_EQ(s.abc[0], blobs[2]);
  EXPECT_EQ(s.abc[1], blobs[3]);
  EXPECT_EQ(s.abc[2], blobs[0]);
  // Three blobs that are not a wand: not collinear, or evenly spaced.
  const std::vector<Vec2> bent = {Vec2(100, 100), Vec2(150, 130), Vec2(250, 100)};
  EXPECT_FALSE(find_wand(rig[0], bent, wand).found);
  const std::vector<Vec2> even = {Vec2(100, 100), Vec2(200, 100), Vec2(300, 100)};
  EXPECT_FALSE(find_wand(rig[0], even, wand).found);
}

TEST(Wand, CalibratesEightCamerasWithinAMillimetreAndTheWandWithinATenth) {
  const auto truth = studio(8);
  const Wand wand{.a = 0.12, .b = 0.24};
  const Take take = film(truth, wand, 1500, 0.2, 42);
  const auto cal = calibrate_wand(nominal(truth), take.frames, wand, {}, take.layout, take.lframe);
  ASSERT_TRUE(cal) << cal.error().to_string();
  EXPECT_TRUE(cal->lframe_applied);
  EXPECT_LT(cal->lframe_rms_m, 1e-3);
  EXPECT_GT(cal->frames_used, 400);
  EXPECT_NEAR(cal->rms_px, 0.2 * std::sqrt(2.0), 0.05);
  EXPECT_LT(std::abs(cal->wand_length_mean_error_m), 1e-4);
  EXPECT_LT(cal->wand_length_rms_error_m, 1e-3);
  ASSERT_EQ(cal->cameras.size(), 8U);
  // The calibration itself, free of the gauge: the rig rigidly aligned onto the truth by its
  // camera centres (Kabsch; the wand fixed the scale); then the L-frame's world frame as it is,
  // limited by the L-frame's own noise.
  std::vector<Vec3> got_centres;
  std::vector<Vec3> true_centres;
  for (std::size_t c = 0; c < truth.size(); ++c) {
    got_centres.push_back(center_in_world(cal->cameras[c]));
    true_centres.push_back(center_in_world(truth[c]));
  }
  const math::RigidTransform true_from_got =
      math::fit_rigid_transform(got_centres, true_centres).b_from_a;
  double worst_position = 0.0;
  double worst_angle = 0.0;
  double worst_world_position = 0.0;
  double worst_world_angle = 0.0;
  for (std::size_t c = 0; c < truth.size(); ++c) {
    const Camera& got = cal->cameras[c];
    const math::RigidTransform aligned = got.cam_from_world * true_from_got.inverse();
    worst_position =
        std::max(worst_position, (true_from_got.apply(got_centres[c]) - true_centres[c]).norm());
    worst_angle =
        std::max(worst_angle, aligned.rotation.angularDistance(truth[c].cam_from_world.rotation));
    worst_world_position =
        std::max(worst_world_position, (got_centres[c] - true_centres[c]).norm());
    worst_world_angle =
        std::max(worst_world_angle,
                 got.cam_from_world.rotation.angularDistance(truth[c].cam_from_world.rotation));
    EXPECT_NEAR(got.intrinsics.fx, truth[c].intrinsics.fx, 2.0) << got.name;
    EXPECT_NEAR(std::get<BrownConrady>(got.distortion).k1,
                std::get<BrownConrady>(truth[c].distortion).k1, 0.01)
        << got.name;
    EXPECT_LT(cal->per_camera[c].rms_px, 0.4) << got.name;
    EXPECT_GT(cal->per_camera[c].frames, 100) << got.name;
  }
  std::cout << "[ kinema ] wand calibration of 8 cameras: worst centre " << worst_position * 1000.0
            << " mm, worst angle " << math::degrees(worst_angle)
            << " deg (rig aligned on the truth); in the L-frame's world "
            << worst_world_position * 1000.0 << " mm, " << math::degrees(worst_world_angle)
            << " deg; wand length error " << cal->wand_length_mean_error_m * 1000.0
            << " mm (RMS per frame " << cal->wand_length_rms_error_m * 1000.0 << " mm), RMS "
            << cal->rms_px << " px\n";
  EXPECT_LT(worst_position, 1e-3);
  EXPECT_LT(worst_angle, math::radians(0.05));
  EXPECT_LT(worst_world_position, 2e-3);
  EXPECT_LT(worst_world_angle, math::radians(0.05));
}

TEST(Wand, WithoutAnLFrameTheWorldIsTheFirstCamera) {
  const auto truth = studio(4);
  const Wand wand{.a = 0.15, .b = 0.25};
  const Take take = film(truth, wand, 200, 0.0, 3);
  const auto cal = calibrate_wand(nominal(truth), take.frames, wand);
  ASSERT_TRUE(cal) << cal.error().to_string();
  EXPECT_FALSE(cal->lframe_applied);
  EXPECT_LT(cal->cameras[0].cam_from_world.translation.norm(), 1e-12);
  EXPECT_LT(cal->rms_px, 1e-6);
  // Relative geometry is exact: camera 1 seen from camera 0.
  const math::RigidTransform truth_rel =
      truth[1].cam_from_world * truth[0].cam_from_world.inverse();
  const math::RigidTransform got_rel =
      cal->cameras[1].cam_from_world * cal->cameras[0].cam_from_world.inverse();
  EXPECT_LT((truth_rel.translation - got_rel.translation).norm(), 1e-6);
}

TEST(Wand, RefusesTakesThatCannotCalibrate) {
  const auto truth = studio(3);
  const Wand wand{.a = 0.12, .b = 0.24};
  const Take take = film(truth, wand, 100, 0.0, 5);
  EXPECT_EQ(calibrate_wand(nominal(truth), take.frames, Wand{.a = 0.2, .b = 0.2}).error().code,
            core::ErrorCode::kInvalidArgument);  // symmetric wand
  const std::vector<Camera> start = nominal(truth);
  EXPECT_FALSE(calibrate_wand(std::span(start).first(1), take.frames, wand));
  const std::vector<ObservationFrame> empty(50);
  const auto none = calibrate_wand(nominal(truth), empty, wand);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, core::ErrorCode::kNumerical);
  // A camera that never sees the wand with the others.
  auto frames = take.frames;
  for (auto& f : frames) std::erase_if(f, [](const Observation& o) { return o.camera == 2; });
  const auto lonely = calibrate_wand(nominal(truth), frames, wand);
  ASSERT_FALSE(lonely);
  EXPECT_NE(lonely.error().message.find("cam3"), std::string::npos) << lonely.error().message;
  // An L-frame nobody saw.
  const std::vector<ObservationFrame> unseen(3);
  const auto no_lframe = calibrate_wand(nominal(truth), take.frames, wand, {}, take.layout, unseen);
  ASSERT_FALSE(no_lframe);
  EXPECT_NE(no_lframe.error().message.find("L-frame"), std::string::npos);
  // Options out of range are refused, naming the field.
  const auto bad_options =
      calibrate_wand(nominal(truth), take.frames, wand, {.collinearity_px = 0});
  ASSERT_FALSE(bad_options);
  EXPECT_EQ(bad_options.error().code, core::ErrorCode::kInvalidArgument);
  EXPECT_NE(bad_options.error().message.find("collinearity_px"), std::string::npos);
  std::vector<Camera> rig = nominal(truth);
  const auto bad_matching = align_to_lframe(rig, take.layout, take.lframe, {.min_rays = 1});
  ASSERT_FALSE(bad_matching);
  EXPECT_NE(bad_matching.error().message.find("min_rays"), std::string::npos);
}

TEST(Wand, OptionsValidateNamesTheField) {
  EXPECT_TRUE(WandOptions{}.validate());
  const auto names = [](const WandOptions& o) {
    const auto v = o.validate();
    return v ? std::string() : v.error().message;
  };
  EXPECT_NE(names({.ratio_tolerance = -0.1}).find("ratio_tolerance"), std::string::npos);
  EXPECT_NE(names({.ransac = {.trials = 0}}).find("trials"), std::string::npos);
  EXPECT_NE(names({.ransac = {.threshold_px = std::nan("")}}).find("threshold_px"),
            std::string::npos);
  EXPECT_NE(names({.min_cameras_per_frame = 1}).find("min_cameras_per_frame"), std::string::npos);
  EXPECT_NE(names({.max_iterations = 0}).find("max_iterations"), std::string::npos);
}

}  // namespace
}  // namespace kinema::mocap
