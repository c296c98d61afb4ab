// The path JSON format: every curve, frame method and COI mode; located errors.
#include "kinema/io/path_json.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "kinema_test/paths.hpp"

namespace kinema::io {
namespace {

const std::string kDir = kinema::test::source_dir().string() + "/examples/paths/";

TEST(PathJson, ReadsTheExamples) {
  const auto two = read_path_json(kDir + "two_circles.json");
  ASSERT_TRUE(two) << two.error().to_string();
  EXPECT_EQ(two->method, FrameMethod::kFrenet);
  EXPECT_NEAR(two->path.total(), 2 * (math::kHalfPi * 5.0),
              1e-12);  // two quarter circles of radius 5
  const auto frames = sample_frames(*two, 101).value();
  std::size_t flips = 0;
  for (const auto& f : frames) flips += (f.flags & path::kFrameFlip) != 0;
  EXPECT_EQ(flips, 1u);  // the lecture's two-circle path
  const auto flyby = read_path_json(kDir + "flyby_camera.json");
  ASSERT_TRUE(flyby) << flyby.error().to_string();
  EXPECT_EQ(flyby->method, FrameMethod::kCoi);
  ASSERT_TRUE(flyby->banking.has_value());
  EXPECT_EQ(sample_frames(*flyby, 50).value().size(), 50u);
}

TEST(PathJson, KeyedTracksForObjectCoiFocalLengthAndSpeed) {
  const std::string text = R"({
    "curve": {"type": "polyline", "points": [[0,0,0],[10,0,0]]},
    "frames": {"method": "coi",
               "coi": {"mode": "object", "track": {"type": "vec3", "keys": [{"t": 0, "value": [0,5,0], "interpolation": "linear"},
                                                                           {"t": 4, "value": [10,5,0]}]}},
               "focal_length": {"keys": [{"t": 0, "value": 0.035, "interpolation": "linear"}, {"t": 4, "value": 0.085}]}},
    "speed": {"profile": "keyed", "track": {"keys": [{"t": 0, "value": 0, "interpolation": "linear"}, {"t": 4, "value": 1}]}}
  })";
  const auto spec = parse_path_json(text, "keyed.json");
  ASSERT_TRUE(spec.has_value()) << spec.error().to_string();
  EXPECT_DOUBLE_EQ(spec->duration, 4.0);  // the speed track's last key
  ASSERT_TRUE(std::holds_alternative<path::CoiObject>(spec->camera.target));
  ASSERT_TRUE(spec->camera.focal_length_m.has_value());
  ASSERT_TRUE(std::holds_alternative<path::KeyedDistance>(spec->speed));
  // The camera keeps pace with the object beside it: at every sample it looks along +y.
  const auto frames = sample_frames(*spec, 9).value();
  for (const auto& f : frames) {
    EXPECT_NEAR((f.rotation * math::Vec3::UnitZ() - math::Vec3::UnitY()).norm(), 0.0, 1e-9) << f.s;
  }
  // Errors inside a keyed track point into this file, at the track's own field.
  std::string bad = text;
  const std::string good_key = "\"t\": 4, \"value\": [10,5,0]";
  bad.replace(bad.find(good_key), good_key.size(), "\"t\": 4, \"value\": [10,5]");
  const auto e = parse_path_json(bad, "keyed.json");
  ASSERT_FALSE(e.has_value());
  EXPECT_NE(e.error().message.find("/frames/coi/track/keys/1/value"), std::string::npos)
      << e.error().message;
  EXPECT_EQ(e.error().location.line, 5);
  const auto wrong_type =
      parse_path_json(R"({"curve": {"type": "polyline", "points": [[0,0,0],[1,0,0]]},
    "frames": {"method": "coi", "coi": {"mode": "object", "track": {"keys": [{"t": 0, "value": 1}]}}}})");
  ASSERT_FALSE(wrong_type.has_value());
  EXPECT_NE(wrong_type.error().message.find("must be of type vec3"), std::string::npos)
      << wrong_type.error().message;
}

TEST(PathJson, EveryCurveAndMode) {
  const std::vector<std::string> curves{
      R"({"type":"polyline","points":[[0,0,0],[1,0,0],[1,1,0]]})",
      R"({"type":"bezier","control":[[0,0,0],[1,0,0],[2,1,0],[3,1,0]]})",
      R"({"type":"catmull_rom","kind":"chordal","closed":true,"points":[[0,0,0],[1,0,0],[1,1,0]]})",
      R"({"type":"hermite","points":[[0,0,0],[1,0,0]],"tangents":[[1,0,0],[0,1,0]]})",
      R"({"type":"bspline","control":[[0,0,0],[1,0,0],[2,1,0],[3,1,1]]})",
      R"({"type":"arc","centre":[0,0,0],"radius":2,"x_axis":[1,0,0],"y_axis":[0,1,0],"angle":3})",
      R"({"type":"helix","centre":[0,0,0],"radius":2,"x_axis":[1,0,0],"y_axis":[0,1,0],"pitch":0.5,"angle":9})",
  };
  const std::vector<std::string> frames{
      R"({"method":"frenet","straight_curvature":1e-5,"jump_angle":0.4})",
      R"({"method":"rmf","initial_up":[0,0,1],"close_twist":false})",
      R"({"method":"coi","coi":{"mode":"fixed","point":[0,0,5]},"tilt":0.1})",
      R"({"method":"coi","coi":{"mode":"look_ahead","distance":0.5}})",
      R"({"method":"coi","coi":{"mode":"object","track":{"type":"vec3","keys":[{"t":0,"value":[0,0,5]},{"t":2,"value":[3,0,5]}]}},"focal_length":{"keys":[{"t":0,"value":0.035},{"t":2,"value":0.085}]}})",
      R"({"method":"coi","coi":{"mode":"barycentre","count":4,"spacing":0.2}})",
      R"({"method":"coi","coi":{"mode":"sequence","points":[[5,0,0],[0,5,0]],"switch_times":[0.5],"transition":0.2}})",
      R"({"method":"coi","coi":{"mode":"curves","coi":{"type":"polyline","points":[[0,0,3],[1,1,3]]},"up":{"type":"polyline","points":[[0,0,9],[1,1,9]]}}})",
  };
  for (const std::string& c : curves) {
    for (const std::string& f : frames) {
      const std::string text =
          R"({"curve":)" + c + R"(,"frames":)" + f + R"(,"speed":{"profile":"sine","duration":2}})";
      const auto spec = parse_path_json(text);
      ASSERT_TRUE(spec) << spec.error().to_string() << "\n" << text;
      const auto sampled = sample_frames(*spec, 20);
      ASSERT_TRUE(sampled);
      for (const auto& x : *sampled) EXPECT_TRUE(x.rotation.coeffs().allFinite()) << text;
    }
  }
}

TEST(PathJson, ErrorsNameThePathAndLine) {
  const std::vector<std::tuple<std::string, std::string, int>> cases{
      {"{\"curve\": {\"type\": \"spiral\"}}", "/curve/type: unknown curve type 'spiral'", 1},
      {"{\"curve\": {\"type\": \"polyline\",\n \"points\": [[0, 0, 0], [1, 0]]}}",
       "/curve/points/1: expected [x, y, z]", 2},
      {"{\"curve\": {\"type\": \"polyline\", \"points\": [[0, 0, 0]]}}",
       "/curve: a polyline needs at least 2 points", 1},
      {"{\"curve\": {\"type\": \"polyline\", \"points\": [[0,0,0],[1,0,0]]},\n \"frames\": "
       "{\"method\": \"spin\"}}",
       "unknown frame method 'spin'", 2},
      {"{\"curve\": {\"type\": \"polyline\", \"points\": [[0,0,0],[1,0,0]]}, \"speed\": "
       "{\"profile\": \"ramps\", \"duration\": 1, \"accelerate\": 1, \"decelerate\": 1}}",
       "do not fit", 1},
      {"{\"curve\": {\"type\": \"polyline\", \"points\": [[0,0,0],[1,0,0]]}, \"extra\": 1}",
       "unknown field 'extra'", 1},
      {"{\"curv\": 1}", "unknown field 'curv'", 1},
      {"{\"curve\": ", "not valid JSON", 1},
      {"{\"curve\": {\"type\": \"nurbs\", \"degree\": 2.5, \"control\": [], \"weights\": [], "
       "\"knots\": []}}",
       "whole number", 1},
  };
  for (const auto& [text, message, line] : cases) {
    const auto spec = parse_path_json(text, "bad.json");
    ASSERT_FALSE(spec) << text;
    EXPECT_NE(spec.error().message.find(message), std::string::npos) << spec.error().message;
    EXPECT_EQ(spec.error().location.line, line) << spec.error().to_string();
    EXPECT_EQ(spec.error().location.file, "bad.json");
  }
  EXPECT_EQ(read_path_json("/no/such/path.json").error().code, core::ErrorCode::kIo);
}

TEST(PathJson, FlagNames) {
  EXPECT_EQ(frame_flag_names(path::kFrameFlip | path::kFrameStraight),
            (std::vector<std::string_view>{"straight", "flip"}));
  EXPECT_TRUE(frame_flag_names(0).empty());
}

}  // namespace
}  // namespace kinema::io
