// The observation type's containers: validation, the one camera-name lookup, rig order.
#include "kinema/mocap/camera/observation.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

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

}  // namespace
}  // namespace kinema::mocap
