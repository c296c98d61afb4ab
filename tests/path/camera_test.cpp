// Centre-of-interest cameras: aiming, fallbacks, smoothness and the speed limit.
#include "kinema/path/camera.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "kinema_test/matchers.hpp"

namespace kinema::path {
namespace {

using math::Vec3;

ArcLength line_path() {
  return ArcLength::build(Curve::polyline({{0, -5, 1}, {0, 5, 1}}).value()).value();
}

ArcLength wiggly_path() {
  std::vector<Vec3> p;
  for (int i = 0; i <= 20; ++i) p.emplace_back(i * 1.0, (i % 2 == 0 ? 0.4 : -0.4), 1.5);
  return ArcLength::build(Curve::catmull_rom(p, CatmullRomKind::kCentripetal).value()).value();
}

std::vector<double> times(double duration, std::size_t n) {
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i)
    t[i] = duration * static_cast<double>(i) / static_cast<double>(n - 1);
  return t;
}

Vec3 axis(const CameraFrame& c, int i) { return c.frame.rotation.toRotationMatrix().col(i); }

TEST(Camera, OptionsValidateAndCameraFramesRefuseWhatValidateRefuses) {
  EXPECT_TRUE(CameraOptions{}.validate());
  const std::vector<CameraOptions> bad{
      {.target = CoiBarycentre{.count = 0}},
      {.target = CoiBarycentre{.spacing = 0.0}},
      {.target = CoiSequence{.points = {{0, 0, 0}, {1, 0, 0}}}},
      {.target = CoiSequence{.points = {{0, 0, 0}}, .transition_s = -1.0}},
      {.up = Vec3::Zero()},
      {.max_angular_speed_rad_s = 0.0},
  };
  const ArcLength path = line_path();
  for (const CameraOptions& options : bad) {
    const auto valid = options.validate();
    ASSERT_FALSE(valid);
    EXPECT_EQ(valid.error().code, core::ErrorCode::kInvalidArgument);
    const auto frames = camera_frames(path, times(1.0, 3), ConstantSpeed{}, options);
    ASSERT_FALSE(frames);
    EXPECT_EQ(frames.error().message, valid.error().message);
  }
}

TEST(Camera, AimsAtAFixedPointWithWorldUp) {
  const ArcLength path = line_path();
  const Vec3 target(3, 0, 0);
  const auto frames =
      camera_frames(path, times(2, 21), ConstantSpeed{.duration = 2}, {.target = CoiFixed{target}})
          .value();
  for (const CameraFrame& c : frames) {
    EXPECT_VECTOR_NEAR(axis(c, 2), (target - c.frame.position).normalized(), 1e-12);
    EXPECT_GT(axis(c, 1).z(), 0.0);                                         // up is up
    EXPECT_NEAR(axis(c, 0).cross(axis(c, 1)).dot(axis(c, 2)), 1.0, 1e-12);  // right-handed
    EXPECT_EQ(c.frame.flags, 0u);
    EXPECT_NEAR(c.horizontal_fov_rad, 2 * std::atan(0.036 / 0.1), 1e-12);
  }
  EXPECT_VECTOR_NEAR(frames.back().frame.position, Vec3(0, 5, 1), 1e-12);
}

TEST(Camera, DegenerateAimsNeverGiveNaN) {
  const ArcLength path = line_path();
  // Passing right under the COI (view along up) and through it (COI at the camera).
  for (const Vec3& target : {Vec3(0, 0, 5), Vec3(0, 0, 1)}) {
    const auto frames = camera_frames(path, times(2, 21), ConstantSpeed{.duration = 2},
                                      {.target = CoiFixed{target}})
                            .value();
    std::uint32_t seen = 0;
    for (const CameraFrame& c : frames) {
      EXPECT_TRUE(c.frame.rotation.coeffs().allFinite());
      EXPECT_NEAR(c.frame.rotation.norm(), 1.0, 1e-12);
      seen |= c.frame.flags;
    }
    EXPECT_NE(seen & (target.z() > 1 ? kFrameViewAlongUp : kFrameCoiAtCamera), 0u);
  }
}

TEST(Camera, BarycentreLookAheadIsSmootherThanOnePoint) {
  // The lecture: looking at one point ahead follows every wiggle; the barycentre of the next
  // points averages them out.
  const ArcLength path = wiggly_path();
  const auto t = times(10, 400);
  const auto one =
      camera_frames(path, t, ConstantSpeed{.duration = 10}, {.target = CoiLookAhead{1.0}}).value();
  const auto many = camera_frames(path, t, ConstantSpeed{.duration = 10},
                                  {.target = CoiBarycentre{.count = 8, .spacing = 0.25}})
                        .value();
  std::vector<PathFrame> a, b;
  for (const auto& c : one) a.push_back(c.frame);
  for (const auto& c : many) b.push_back(c.frame);
  EXPECT_LT(measure_frames(b).max_angular_speed, 0.7 * measure_frames(a).max_angular_speed);
}

TEST(Camera, SeparateCoiAndUpCurves) {
  // COI curve = the path shifted by +x; up curve = the path shifted by +z: a constant frame.
  const ArcLength path = line_path();
  const ArcLength coi = ArcLength::build(Curve::polyline({{2, -5, 1}, {2, 5, 1}}).value()).value();
  const ArcLength up = ArcLength::build(Curve::polyline({{0, -5, 3}, {0, 5, 3}}).value()).value();
  const auto frames = camera_frames(path, times(1, 11), ConstantSpeed{.duration = 1},
                                    {.target = CoiCurves{coi, up}})
                          .value();
  for (const CameraFrame& c : frames) {
    EXPECT_VECTOR_NEAR(axis(c, 2), Vec3::UnitX(), 1e-12);
    EXPECT_VECTOR_NEAR(axis(c, 1), Vec3::UnitZ(), 1e-12);
  }
}

TEST(Camera, SequencesEaseBetweenFixedPoints) {
  const ArcLength path = line_path();
  const CoiSequence seq{
      .points = {{5, 0, 1}, {-5, 0, 1}}, .switch_times = {1.0}, .transition_s = 0.5};
  const std::vector<double> t{0.9, 1.0, 1.25, 1.5, 2.0};
  const auto frames = camera_frames(path, t, ConstantSpeed{.duration = 2}, {.target = seq}).value();
  EXPECT_VECTOR_NEAR(frames[0].centre_of_interest, Vec3(5, 0, 1), 1e-15);
  EXPECT_VECTOR_NEAR(frames[1].centre_of_interest, Vec3(5, 0, 1), 1e-15);
  EXPECT_VECTOR_NEAR(frames[2].centre_of_interest, Vec3(0, 0, 1), 1e-12);  // sine ease: halfway
  EXPECT_VECTOR_NEAR(frames[3].centre_of_interest, Vec3(-5, 0, 1), 1e-15);
  EXPECT_FALSE(
      camera_frames(path, std::vector<double>{0.0}, ConstantSpeed{},
                    {.target = CoiSequence{.points = {{0, 0, 0}}, .switch_times = {1.0}}}));
}

TEST(Camera, AngularSpeedLimitAndTiltAndFocalTrack) {
  // Flying close past a fixed point: unlimited, the camera whips round.
  const ArcLength path =
      ArcLength::build(Curve::polyline({{-5, 0.2, 0}, {5, 0.2, 0}}).value()).value();
  const auto t = times(2, 201);
  curve::TrackDesc focal;
  focal.keys.resize(2);
  focal.keys[0].time = 0, focal.keys[0].value = {0.035},
  focal.keys[0].interpolation = curve::Interpolation::kLinear;
  focal.keys[1].time = 2, focal.keys[1].value = {0.085};
  CameraOptions options{.target = CoiFixed{Vec3::Zero()}};
  const auto free = camera_frames(path, t, ConstantSpeed{.duration = 2}, options).value();
  options.max_angular_speed_rad_s = 2.0;
  options.tilt_rad = 0.1;
  options.focal_length_m = curve::Track::build(focal).value();
  const auto limited = camera_frames(path, t, ConstantSpeed{.duration = 2}, options).value();
  double fastest_free = 0.0, fastest_limited = 0.0;
  bool flagged = false;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double dt = t[i] - t[i - 1];
    fastest_free = std::max(
        fastest_free, free[i - 1].frame.rotation.angularDistance(free[i].frame.rotation) / dt);
    fastest_limited =
        std::max(fastest_limited,
                 limited[i - 1].frame.rotation.angularDistance(limited[i].frame.rotation) / dt);
    flagged = flagged || (limited[i].frame.flags & kFrameSpeedLimited) != 0;
  }
  EXPECT_GT(fastest_free, 10.0);
  EXPECT_LE(fastest_limited, 2.0 + 1e-9);
  EXPECT_TRUE(flagged);
  EXPECT_NEAR(limited[100].focal_length_m, 0.06, 1e-12);
  // Tilt: the first frame (not yet limited) is the untilted one rolled by 0.1 about the view.
  EXPECT_NEAR(free[0].frame.rotation.angularDistance(limited[0].frame.rotation), 0.1, 1e-12);
}

}  // namespace
}  // namespace kinema::path
