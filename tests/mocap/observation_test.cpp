// The capture data types of mocap/camera: observations (validation, the one camera-name lookup,
// rig order), rigs and marker trajectories.
#include "kinema/mocap/camera/observation.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "kinema/mocap/camera/marker_trajectories.hpp"
#include "kinema/mocap/camera/rig.hpp"

namespace kinema::mocap {
namespace {

std::vector<Camera> three_cameras() {
  std::vector<Camera> rig(3);
  rig[0].name = "left";
  rig[1].name = "middle";
  rig[2].name = "right";
  return rig;
}

TEST(Observations, OneCameraLookupAndRigOrder) {
  const std::vector<Camera> rig = three_cameras();
  auto found = find_camera(rig, "right");
  ASSERT_TRUE(found);
  EXPECT_EQ(*found, 2);
  auto missing = find_camera(rig, "top", {.file = "obs.json"});
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, core::ErrorCode::kInvalidArgument);
  EXPECT_EQ(missing.error().to_string(),
            "obs.json: camera 'top' is not in the rig (left, middle, right)");
  // Observations of two of the rig's cameras, in another order: rig order, camera by camera.
  TakeObservations obs;
  obs.cameras = {"right", "left"};
  obs.frames = {{{.camera = 0, .pixel = math::Vec2(1, 1)},
                 {.camera = 1, .pixel = math::Vec2(2, 2)},
                 {.camera = 0, .pixel = math::Vec2(3, 3)}}};
  auto ordered = to_rig_order(obs, rig);
  ASSERT_TRUE(ordered) << ordered.error().to_string();
  EXPECT_EQ(ordered->cameras, (std::vector<std::string>{"left", "middle", "right"}));
  ASSERT_EQ(ordered->frames[0].size(), 3u);
  EXPECT_EQ(ordered->frames[0][0].camera, 0);
  EXPECT_EQ(ordered->frames[0][0].pixel, math::Vec2(2, 2));
  EXPECT_EQ(ordered->frames[0][1].camera, 2);
  EXPECT_EQ(ordered->frames[0][1].pixel, math::Vec2(1, 1));
  EXPECT_EQ(ordered->frames[0][2].pixel, math::Vec2(3, 3));
  obs.cameras[1] = "top";
  auto refused = to_rig_order(obs, rig, {.file = "obs.json"});
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().to_string().find("obs.json: camera 'top'"), std::string::npos);
}

TEST(Observations, ValidateNamesWhatIsWrong) {
  TakeObservations obs;
  obs.cameras = {"a", "b"};
  obs.markers = {"M", "N"};
  obs.frames = {{{.camera = 0, .pixel = math::Vec2(1, 2), .marker = 0},
                 {.camera = 1, .pixel = math::Vec2(3, 4), .marker = 0},
                 {.camera = 0, .pixel = math::Vec2(5, 6), .marker = 1}}};
  ASSERT_TRUE(obs.validate());
  const auto refused = [&](TakeObservations bad, const std::string& words) {
    const auto r = bad.validate();
    ASSERT_FALSE(r) << words;
    EXPECT_EQ(r.error().code, core::ErrorCode::kInvalidArgument);
    EXPECT_NE(r.error().message.find(words), std::string::npos) << r.error().message;
  };
  TakeObservations bad = obs;
  bad.cameras[1] = "a";
  refused(bad, "listed twice");
  bad = obs;
  bad.markers[0].clear();
  refused(bad, "name is empty");
  bad = obs;
  bad.frame_rate = -1.0;
  refused(bad, "frame rate");
  bad = obs;
  bad.frames[0][1].camera = 2;
  refused(bad, "not one of the 2 cameras");
  bad = obs;
  bad.frames[0][1].marker = 2;
  refused(bad, "not one of the 2 markers");
  bad = obs;
  bad.frames[0][2].marker = 0;
  refused(bad, "'M' is observed twice");
  bad = obs;
  bad.frames[0][0].weight = -0.5;
  refused(bad, "confidence");
  bad = obs;
  bad.frames[0][0].pixel.y() = std::numeric_limits<double>::infinity();
  refused(bad, "not finite");
  bad = obs;
  bad.markers.clear();
  refused(bad, "labelled observation among unlabelled");
  EXPECT_EQ(camera_pixels(obs.frames[0], 0), (std::vector<math::Vec2>{{1, 2}, {5, 6}}));
}

TEST(Rig, ValidateNamesTheCameraAndRefusesRepeatedNames) {
  Rig rig;
  EXPECT_FALSE(rig.validate());  // no camera
  Camera c;
  c.width = 640;
  c.height = 480;
  c.intrinsics = {.fx = 500, .fy = 500, .cx = 320, .cy = 240};
  rig.cameras = {c};
  EXPECT_FALSE(rig.validate());  // no name
  rig.cameras[0].name = "a";
  EXPECT_TRUE(rig.validate());
  rig.cameras.push_back(rig.cameras[0]);
  const auto twice = rig.validate();
  ASSERT_FALSE(twice);
  EXPECT_NE(twice.error().message.find("two cameras are named 'a'"), std::string::npos);
  rig.cameras[1].name = "b";
  rig.cameras[1].intrinsics.fx = -1.0;
  const auto focal = rig.validate();
  ASSERT_FALSE(focal);
  EXPECT_NE(focal.error().message.find("'b'"), std::string::npos) << focal.error().message;
}

TEST(MarkerTrajectories, MadeEmptyAndValidated) {
  MarkerTrajectories t = make_trajectories({"A", "B"}, 4, 50.0);
  ASSERT_TRUE(t.validate());
  EXPECT_EQ(t.frame_count(), 4u);
  EXPECT_DOUBLE_EQ(t.times[3], 0.06);
  EXPECT_EQ(t.positions.size(), 8u);
  t.at(3, 1) = math::Vec3(1, 2, 3);
  EXPECT_EQ(t.positions[7], math::Vec3(1, 2, 3));
  EXPECT_FALSE(t.at(3, 0).allFinite());
  MarkerTrajectories bad = t;
  bad.positions.pop_back();
  EXPECT_FALSE(bad.validate());
  bad = t;
  bad.frame_rate = 0.0;
  EXPECT_FALSE(bad.validate());
  bad = t;
  bad.markers[1] = "A";
  EXPECT_FALSE(bad.validate());
}

}  // namespace
}  // namespace kinema::mocap
