// The clip JSON format: reading, located errors, and write → read round trips.
#include "kinema/io/clip_json.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

#include "kinema_test/paths.hpp"

#include "kinema/core/file.hpp"
#include "kinema/curve/fcurve.hpp"
#include "kinema/math/random_rotation.hpp"

namespace kinema::io {
namespace {

using curve::TrackType;

TEST(ClipJson, ReadsTheMinimalFormOfTheIssue) {
  const std::string text =
      R"({"tracks":[{"name":"x","type":"scalar","extrapolation":"constant","keys":[
    {"t":0,"value":1,"interpolation":"bezier","easing":"auto","handle_left_type":"auto_clamped",
     "handle_right_type":"auto_clamped","handle_left":[-0.3,1],"handle_right":[0.3,1]},
    {"t":1,"value":3}]}]})";
  const auto clip = build_clip_json(text);
  ASSERT_TRUE(clip) << clip.error().to_string();
  double v = 0;
  clip->evaluate(0.5, {&v, 1});
  EXPECT_NEAR(v, 2.0, 1e-12);  // flat ends, symmetric: the midpoint
  EXPECT_DOUBLE_EQ(clip->duration(), 1.0);
}

curve::ClipDesc every_kind_of_track() {
  curve::ClipDesc d;
  d.name = "every \"kind\"";
  d.frame_rate = 24;
  d.duration = 3;
  math::SplitMix64 rng(42);
  const auto track = [&](std::string name, TrackType type, std::size_t width,
                         curve::Interpolation ipo) {
    curve::TrackDesc t;
    t.name = std::move(name);
    t.type = type;
    for (int i = 0; i < 4; ++i) {
      curve::TrackKey k;
      k.time = 0.7 * i + rng.uniform(0.0, 0.3);
      for (std::size_t c = 0; c < width; ++c) k.value.push_back(rng.uniform(-1.0, 1.0));
      if (type == TrackType::kQuaternion) {
        const math::Quat q = math::random_rotation(rng);
        k.value = {q.w(), q.x(), q.y(), q.z()};
      }
      k.interpolation = ipo;
      t.keys.push_back(std::move(k));
    }
    return t;
  };
  d.tracks.push_back(track("a.scalar", TrackType::kScalar, 1, curve::Interpolation::kBezier));
  d.tracks.back().extrapolation = curve::Extrapolation::kCyclicOffset;
  d.tracks.back().auto_smoothing = curve::AutoSmoothing::kContinuousAcceleration;
  d.tracks.back().keys[1].left_type = d.tracks.back().keys[1].right_type = curve::HandleType::kFree;
  d.tracks.back().keys[1].left_handle_time = d.tracks.back().keys[1].time - 0.1;
  d.tracks.back().keys[1].left_handle_value = {0.25};
  d.tracks.back().keys[1].right_handle_time = d.tracks.back().keys[1].time + 0.2;
  d.tracks.back().keys[1].right_handle_value = {-0.5};
  d.tracks.back().keys[2].interpolation = curve::Interpolation::kElastic;
  d.tracks.back().keys[2].easing = curve::EasingMode::kInOut;
  d.tracks.back().keys[2].easing_parameters = {.back = 2.0, .amplitude = 0.3, .period = 0.1};
  d.tracks.push_back(track("b.vec2", TrackType::kVec2, 2, curve::Interpolation::kKochanekBartels));
  d.tracks.back().keys[1].tension = 0.3, d.tracks.back().keys[1].continuity = -0.2,
  d.tracks.back().keys[1].bias = 0.1;
  d.tracks.push_back(track("c.vec3", TrackType::kVec3, 3, curve::Interpolation::kHermite));
  d.tracks.back().keys[0].tangent_out = {1, 2, 3};
  d.tracks.back().keys[1].tangent_in = {-1, 0.5, 0};
  d.tracks.push_back(track("d.vec4", TrackType::kVec4, 4, curve::Interpolation::kCentripetal));
  d.tracks.push_back(
      track("material.base_color", TrackType::kColor, 3, curve::Interpolation::kLinear));
  d.tracks.back().color = {.key_encoding = curve::ColorEncoding::kSrgb,
                           .output_encoding = curve::ColorEncoding::kSrgb,
                           .interpolate_encoded = true,
                           .clamp_to_gamut = false};
  d.tracks.push_back(track("f.normal", TrackType::kNormal, 3, curve::Interpolation::kCatmullRom));
  d.tracks.push_back(
      track("LeftArm.rotation", TrackType::kQuaternion, 4, curve::Interpolation::kSquad));
  d.tracks.push_back(track("h.transform", TrackType::kTransform, 7, curve::Interpolation::kSpline));
  for (auto& k : d.tracks.back().keys) k.value[3] += 2.0;  // a rotation part away from zero
  d.tracks.back().auto_smoothing = curve::AutoSmoothing::kContinuousAcceleration;
  d.tracks.push_back(track("path.points", TrackType::kPoints, 9, curve::Interpolation::kCardinal));
  return d;
}

TEST(ClipJson, WriteThenReadGivesTheSameClip) {
  const curve::Clip original = curve::Clip::build(every_kind_of_track()).value();
  const std::string text = format_clip_json(original.desc());
  const auto back = build_clip_json(text, "roundtrip.json");
  ASSERT_TRUE(back) << back.error().to_string() << "\n" << text;
  ASSERT_EQ(back->tracks().size(), original.tracks().size());
  EXPECT_EQ(back->name(), original.name());
  EXPECT_EQ(back->frame_rate(), original.frame_rate());
  EXPECT_EQ(back->duration(), original.duration());
  std::vector<double> a(original.layout().size()), b(back->layout().size());
  for (double t = -1.0; t < 4.0; t += 0.0137) {
    original.evaluate(t, a);
    back->evaluate(t, b);
    EXPECT_EQ(a, b) << "t = " << t;  // bit-identical: numbers are written to round-trip
  }
  // And the text is stable through a second round.
  EXPECT_EQ(format_clip_json(back->desc()), text);
}

struct Case {
  const char* text;
  const char* message;  // expected substring
  int line;
};

TEST(ClipJson, ErrorsNameThePathAndLine) {
  const Case cases[] = {
      {"{\"tracks\": [\n  {\"name\": \"x\", \"keys\": [\n    {\"t\": 0, \"value\": 1},\n    "
       "{\"t\": \"1\", \"value\": 2}]}]}",
       "/tracks/0/keys/1/t: expected a number, found the string \"1\"", 4},
      {"{\"tracks\": [\n  {\"name\": \"x\", \"keys\": [\n    {\"t\": 1, \"value\": 1},\n    "
       "{\"t\": 0.5, \"value\": 2}]}]}",
       "/tracks/0/keys/1/t: time 0.5 does not come after", 4},
      {"{\"tracks\": [{\"name\": \"x\",\n \"keys\": [{\"t\": 0, \"valu\": 1}]}]}",
       "unknown field 'valu'", 2},
      {"{\"tracks\": [{\"name\": \"x\", \"type\": \"vec3\",\n \"keys\": [{\"t\": 0,\n \"value\": "
       "[1, 2]}]}]}",
       "/tracks/0/keys/0/value: a vec3 value has 3 numbers, found 2", 3},
      {"{\"tracks\": [{\"name\": \"x\", \"type\": \"matrix\", \"keys\": []}]}",
       "unknown track type 'matrix'", 1},
      {"{\"tracks\": [\n{\"name\": \"x\", \"keys\": [{\"t\": 0, \"value\": 1, \"interpolation\": "
       "\"squad\"}]}]}",
       "/tracks/0: track 'x': key 0: 'squad' interpolates rotations", 2},
      {"{\"tracks\": [{\"name\": \"x\", \"keys\": [{\"t\": 0, \"value\": 1}]},\n {\"name\": \"x\", "
       "\"keys\": [{\"t\": 0, \"value\": 1}]}]}",
       "/tracks/1/name: target 'x' is already driven by track 0", 2},
      {"{\"tracks\": [{\"name\": \"x\", \"keys\": [{\"t\": 0, \"value\": 1}]}\n\n  ",
       "not valid JSON", 3},
      {"[1, 2]", "/: a clip is a JSON object", 1},
      {"{\"format\": \"kinema-rig\", \"tracks\": []}", "not a kinema-clip", 1},
      {"{\"tracks\": [{\"name\": \"n\", \"type\": \"normal\", \"keys\": [\n{\"t\": 0, \"value\": "
       "[0, 0, 0]}]}]}",
       "must not be the zero vector", 1},
      {"{\"tracks\": [{\"name\": \"p\", \"type\": \"points\", \"keys\": [{\"t\": 0, \"value\": "
       "[[0, 0]]}]}]}",
       "a point is an array of 3 numbers", 1},
      {"{\"tracks\": [{\"name\": \"x\", \"keys\": [{\"t\": 0, \"value\": 1e999}]}]}",
       "not valid JSON", 1},
      {"{\"tracks\": [{\"name\": \"x\",\n \"auto_smoothing\": \"CONT_ACCEL\", \"keys\": []}]}",
       "/tracks/0/auto_smoothing: unknown auto_smoothing 'CONT_ACCEL'; use one of none, "
       "continuous_acceleration",
       2},
      {"{\"tracks\": [{\"name\": \"q\", \"type\": \"quaternion\",\n\"auto_smoothing\": "
       "\"continuous_acceleration\", \"keys\": [{\"t\": 0, \"value\": [1, 0, 0, 0]}]}]}",
       "/tracks/0/auto_smoothing: a quaternion track interpolates on the sphere", 2},
  };
  for (const Case& c : cases) {
    const auto clip = build_clip_json(c.text, "bad.json");
    ASSERT_FALSE(clip) << c.text;
    EXPECT_EQ(clip.error().code, core::ErrorCode::kParse);
    EXPECT_NE(clip.error().message.find(c.message), std::string::npos) << clip.error().message;
    EXPECT_EQ(clip.error().location.file, "bad.json");
    EXPECT_EQ(clip.error().location.line, c.line) << clip.error().to_string();
    EXPECT_EQ(clip.error().to_string().find('\n'), std::string::npos);
  }
}

// "auto_smoothing" reaches the curves: the same keys read with continuous_acceleration evaluate
// as an F-curve built directly with that mode, and differ from the default ("none") between keys.
TEST(ClipJson, AutoSmoothingSelectsBlendersMode) {
  const std::string keys =
      R"("keys": [{"t": 0, "value": 0, "handle_left_type": "auto", "handle_right_type": "auto"},
                  {"t": 1, "value": 3, "handle_left_type": "auto", "handle_right_type": "auto"},
                  {"t": 4, "value": -1, "handle_left_type": "auto", "handle_right_type": "auto"},
                  {"t": 4.5, "value": 2, "handle_left_type": "auto", "handle_right_type": "auto"}])";
  const auto read = [&](const std::string& field) {
    return build_clip_json(
        R"({"tracks": [{"name": "x", "extrapolation": "linear", )" + field + keys + "}]}",
        "smoothing.json");
  };
  const auto smoothed = read(R"("auto_smoothing": "continuous_acceleration", )");
  const auto plain = read("");
  ASSERT_TRUE(smoothed) << smoothed.error().to_string();
  ASSERT_TRUE(plain) << plain.error().to_string();
  EXPECT_EQ(smoothed->tracks()[0].desc().auto_smoothing,
            curve::AutoSmoothing::kContinuousAcceleration);
  EXPECT_EQ(plain->tracks()[0].desc().auto_smoothing, curve::AutoSmoothing::kNone);
  curve::FCurveDesc direct;
  direct.extrapolation = curve::Extrapolation::kLinear;
  direct.auto_smoothing = curve::AutoSmoothing::kContinuousAcceleration;
  for (auto [t, v] :
       {std::pair{0.0, 0.0}, std::pair{1.0, 3.0}, std::pair{4.0, -1.0}, std::pair{4.5, 2.0}}) {
    curve::Key k;
    k.time = t, k.value = v, k.left_type = k.right_type = curve::HandleType::kAuto;
    direct.keys.push_back(k);
  }
  const curve::FCurve reference = curve::FCurve::build(direct).value();
  double a = 0.0, b = 0.0, largest_difference = 0.0;
  for (double t = -0.5; t <= 5.0; t += 0.01) {
    smoothed->tracks()[0].evaluate(t, {&a, 1});
    plain->tracks()[0].evaluate(t, {&b, 1});
    EXPECT_EQ(a, reference.evaluate(t)) << "t = " << t;
    largest_difference = std::max(largest_difference, std::abs(a - b));
  }
  EXPECT_GT(largest_difference, 0.1);
}

TEST(ClipJson, FilesAreReadAndWrittenAtomically) {
  const auto dir = std::filesystem::temp_directory_path() / "kinema_clip_json_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const curve::ClipDesc desc = curve::Clip::build(every_kind_of_track()).value().desc();
  ASSERT_TRUE(write_clip_json(dir / "clip.json", desc));
  const auto back = read_clip_json(dir / "clip.json");
  ASSERT_TRUE(back) << back.error().to_string();
  EXPECT_EQ(back->tracks().size(), desc.tracks.size());
  // Only the file itself is left (the temporary was renamed).
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir),
                          std::filesystem::directory_iterator()),
            1);
  const auto missing = read_clip_json(dir / "missing.json");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, core::ErrorCode::kIo);
  EXPECT_FALSE(write_clip_json(dir / "no" / "such" / "folder.json", desc));
  EXPECT_FALSE(read_clip_json(dir));  // a directory
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace kinema::io

namespace kinema::io {
namespace {

std::vector<std::filesystem::path> clip_files(const char* kind) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(kinema::test::source_dir() /
                                                           "tests/data/clips" / kind)) {
    files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The same files tests/oracle/clip_schema.py checks against docs/clip.schema.json.
TEST(ClipSchema, ReaderAgreesWithTheSchemaOnTheCorpus) {
  const auto valid = clip_files("valid");
  const auto invalid = clip_files("invalid");
  ASSERT_GE(valid.size(), 3u);
  ASSERT_GE(invalid.size(), 10u);
  for (const auto& path : valid) {
    const auto clip = read_clip_json(path);
    EXPECT_TRUE(clip) << path << ": " << (clip ? "" : clip.error().to_string());
  }
  for (const auto& path : invalid) {
    const auto clip = read_clip_json(path);
    ASSERT_FALSE(clip) << path;
    EXPECT_EQ(clip.error().location.file, path.string());
    EXPECT_GE(clip.error().location.line, 1);
  }
}

// Writes a clip of every track type for the schema oracle (oracle.clip_schema validates it).
TEST(ClipSchema, WritesASampleForTheSchemaOracle) {
  const auto dir = kinema::test::binary_dir() / "oracle";
  std::filesystem::create_directories(dir);
  const curve::ClipDesc desc = curve::Clip::build(every_kind_of_track()).value().desc();
  ASSERT_TRUE(write_clip_json(dir / "written_clip.json", desc));
}

}  // namespace
}  // namespace kinema::io
