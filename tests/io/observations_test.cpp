// 2-D observations (kinema JSON, OpenPose files and directories) and take manifests: round trips
// and every malformed input refused at its line with a sentence.
#include "kinema/io/observations.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "kinema/io/take.hpp"

namespace kinema::io {
namespace {

namespace fs = std::filesystem;

void expect_parse_error(const core::Result<mocap::TakeObservations>& r, int line,
                        const std::string& words) {
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, core::ErrorCode::kParse);
  EXPECT_EQ(r.error().location.line, line) << r.error().to_string();
  EXPECT_NE(r.error().message.find(words), std::string::npos) << r.error().to_string();
}

TEST(Observations, RoundTripsLabelledAndUnlabelledFiles) {
  mocap::TakeObservations labelled;
  labelled.frame_rate = 60;
  labelled.cameras = {"c1", "c2"};
  labelled.markers = {"A", "B"};
  // Camera c1 sees A, camera c2 sees B (given out of camera order: the reader restores it).
  labelled.frames = {{{.camera = 1, .pixel = math::Vec2(3, 4), .marker = 1},
                      {.camera = 0, .pixel = math::Vec2(1.5, 2.25), .weight = 0.5, .marker = 0}}};
  auto text = format_observations_json(labelled);
  ASSERT_TRUE(text) << text.error().to_string();
  EXPECT_NE(text->find("\"c1\": [[1.5, 2.25, 0.5], null]"), std::string::npos) << *text;
  auto back = parse_observations_json(*text);
  ASSERT_TRUE(back) << back.error().to_string();
  EXPECT_EQ(back->markers, labelled.markers);
  ASSERT_EQ(back->frames[0].size(), 2u);
  const mocap::Observation& a = back->frames[0][0];
  EXPECT_EQ(a.camera, 0);
  EXPECT_EQ(a.marker, 0);
  EXPECT_EQ(a.pixel, math::Vec2(1.5, 2.25));
  EXPECT_EQ(a.weight, 0.5);
  const mocap::Observation& b = back->frames[0][1];
  EXPECT_EQ(b.camera, 1);
  EXPECT_EQ(b.marker, 1);
  EXPECT_EQ(b.pixel, math::Vec2(3, 4));
  EXPECT_EQ(b.weight, 1.0);
  mocap::TakeObservations blobs = labelled;
  blobs.markers.clear();
  blobs.frames = {
      {{.pixel = math::Vec2(7, 8)}, {.pixel = math::Vec2(9, 10)}, {.pixel = math::Vec2(11, 12)}}};
  auto blob_text = format_observations_json(blobs);
  ASSERT_TRUE(blob_text);
  auto blob_back = parse_observations_json(*blob_text);
  ASSERT_TRUE(blob_back);
  EXPECT_FALSE(blob_back->labelled());
  ASSERT_EQ(blob_back->frames[0].size(), 3u);
  EXPECT_EQ(blob_back->frames[0][2].pixel, math::Vec2(11, 12));
  EXPECT_EQ(mocap::camera_pixels(blob_back->frames[0], 1).size(), 0u);
  // What the writer refuses (TakeObservations::validate): a label among blobs, a camera out of
  // range, one marker twice in one camera, a pixel that is not finite.
  mocap::TakeObservations bad = blobs;
  bad.frames[0][0].marker = 0;
  EXPECT_FALSE(format_observations_json(bad));
  bad = blobs;
  bad.frames[0][0].camera = 2;
  EXPECT_FALSE(format_observations_json(bad));
  bad = labelled;
  bad.frames[0][1].camera = 1;
  bad.frames[0][1].marker = 1;
  EXPECT_FALSE(format_observations_json(bad));
  bad = blobs;
  bad.frames[0][1].pixel.x() = std::numeric_limits<double>::quiet_NaN();
  const auto refused = format_observations_json(bad);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("not finite"), std::string::npos);
}

TEST(Observations, RefusesMalformedFilesAtTheirLine) {
  expect_parse_error(parse_observations_json(
                         "{\n  \"cameras\": [\"a\"],\n  \"frames\": [\n    {\"b\": []}\n  ]\n}"),
                     4, "not one of the listed cameras");
  expect_parse_error(
      parse_observations_json("{\n  \"cameras\": [\"a\"],\n  \"markers\": [\"M\", \"N\"],\n"
                              "  \"frames\": [\n    {\"a\": [[1, 2]]}\n  ]\n}"),
      5, "one point per marker");
  expect_parse_error(
      parse_observations_json(
          "{\n  \"cameras\": [\"a\"],\n  \"frames\": [\n    {\"a\": [[1, \"x\"]]}\n  ]\n}"),
      4, "expected a number");
  expect_parse_error(
      parse_observations_json(
          "{\n  \"cameras\": [\"a\"],\n  \"frames\": [\n    {\"a\": [[1, 2, -1]]}\n  ]\n}"),
      4, "must not be negative");
  expect_parse_error(
      parse_observations_json("{\n  \"cameras\": [\"a\", \"a\"],\n  \"frames\": []\n}"), 2,
      "listed twice");
  expect_parse_error(parse_observations_json("{\n  \"cameras\": [\"a\"],\n  \"frame\": []\n}"), 3,
                     "unknown field");
  expect_parse_error(parse_observations_json("{\n  \"cameras\": [\"a\"]\n}"), 1,
                     "missing field \"frames\"");
  expect_parse_error(
      parse_observations_json("{\n  \"cameras\": [\"a\"],\n  \"frames\": [1, 2,]\n}"), 3, "");
  auto missing = read_observations_json("/nonexistent/obs.json");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, core::ErrorCode::kIo);
}

TEST(OpenPose, ReadsPeopleAndRefusesBrokenFilesAtTheirLine) {
  auto people = parse_openpose_json(
      "{\"version\": 1.3, \"people\": [{\"pose_keypoints_2d\": [10, 20, 0.9, 0, 0, 0]}, {}]}",
      "f.json");
  ASSERT_TRUE(people) << people.error().to_string();
  ASSERT_EQ(people->size(), 2u);
  EXPECT_EQ((*people)[0].keypoint_count, 2);
  ASSERT_EQ((*people)[0].keypoints.size(), 1u);  // the second has likelihood 0: not found
  EXPECT_EQ((*people)[0].keypoints[0].pixel, math::Vec2(10, 20));
  EXPECT_EQ((*people)[0].keypoints[0].weight, 0.9);
  EXPECT_EQ((*people)[0].keypoints[0].marker, 0);
  EXPECT_EQ((*people)[1].keypoint_count, 0);
  EXPECT_TRUE((*people)[1].keypoints.empty());
  auto no_people = parse_openpose_json("{\n  \"version\": 1.3\n}", "f.json");
  ASSERT_FALSE(no_people);
  EXPECT_NE(no_people.error().message.find("\"people\" array"), std::string::npos);
  auto odd = parse_openpose_json("{\"people\": [\n  {\"pose_keypoints_2d\": [1, 2]}\n]}", "f.json");
  ASSERT_FALSE(odd);
  EXPECT_EQ(odd.error().location.line, 2) << odd.error().to_string();
  EXPECT_NE(odd.error().message.find("triples"), std::string::npos);
  auto person = parse_openpose_json("{\"people\": [\n  3\n]}", "f.json");
  ASSERT_FALSE(person);
  EXPECT_EQ(person.error().location.line, 2);
}

TEST(OpenPose, DirectoriesNeedTheSameFramesInEveryCameraAndTheModelsKeypoints) {
  const fs::path dir = fs::temp_directory_path() / "kinema_openpose_dir";
  fs::remove_all(dir);
  fs::create_directories(dir / "cam01_json");
  fs::create_directories(dir / "cam02_json");
  std::string keypoints;
  for (int k = 0; k < 25; ++k) keypoints += (k ? ", " : "") + std::to_string(10 + k) + ", 5, 0.8";
  const std::string frame = "{\"people\": [{\"pose_keypoints_2d\": [" + keypoints + "]}]}";
  for (const char* f : {"cam01_json/f000.json", "cam01_json/f001.json", "cam02_json/f000.json",
                        "cam02_json/f001.json"})
    std::ofstream(dir / f) << frame;
  auto model = keypoint_model("body_25");
  ASSERT_TRUE(model);
  auto obs = read_openpose_directory(dir, *model);
  ASSERT_TRUE(obs) << obs.error().to_string();
  EXPECT_EQ(obs->cameras, (std::vector<std::string>{"cam01", "cam02"}));
  EXPECT_EQ(obs->frame_count(), 2u);
  EXPECT_EQ(obs->markers.size(), model->marker_names.size());
  ASSERT_TRUE(obs->validate());
  // Every keypoint the model names, in both cameras, marker by marker: "CHip" is keypoint 8, at
  // x = 10 + 8.
  ASSERT_EQ(obs->frames[0].size(), 2 * model->marker_names.size());
  EXPECT_EQ(obs->frames[0][0].marker, 0);
  EXPECT_EQ(obs->frames[0][0].pixel, math::Vec2(18, 5));
  EXPECT_EQ(obs->frames[0][0].weight, 0.8);
  EXPECT_EQ(obs->frames[0].back().camera, 1);
  std::ofstream(dir / "cam02_json/f002.json") << frame;
  auto uneven = read_openpose_directory(dir, *model);
  ASSERT_FALSE(uneven);
  EXPECT_EQ(uneven.error().code, core::ErrorCode::kInvalidArgument);
  fs::remove(dir / "cam02_json/f002.json");
  std::ofstream(dir / "cam02_json/f001.json")
      << "{\"people\": [\n{\"pose_keypoints_2d\": [1, 2, 0.5]}]}";
  auto short_person = read_openpose_directory(dir, *model);
  ASSERT_FALSE(short_person);
  EXPECT_EQ(short_person.error().code, core::ErrorCode::kParse);
  EXPECT_NE(short_person.error().location.file.find("f001.json"), std::string::npos)
      << short_person.error().to_string();
  EXPECT_FALSE(keypoint_model("body_135"));
  EXPECT_FALSE(read_openpose_directory(dir / "nope", *model));
}

TEST(TakeManifest, RoundTripsAndRefusesBadFieldsAtTheirLine) {
  TakeManifest m;
  m.motion = "walk.bvh";
  m.frame_rate = 120;
  m.frames = 278;
  m.marker_set = "full";
  m.noise_px = 0.2;
  m.seed = 7;
  m.images = true;
  m.cameras = {"cam1", "cam2"};
  m.wand_a_m = 0.12;
  m.wand_b_m = 0.24;
  m.lframe = {math::Vec3(0, 0, 0), math::Vec3(0.3, 0, 0), math::Vec3(0, 0.4, 0)};
  auto text = format_take_manifest(m);
  ASSERT_TRUE(text);
  auto back = parse_take_manifest(*text, "take.json");
  ASSERT_TRUE(back) << back.error().to_string();
  EXPECT_EQ(back->frames, 278);
  EXPECT_EQ(back->seed, 7u);
  EXPECT_TRUE(back->images);
  EXPECT_EQ(back->cameras, m.cameras);
  EXPECT_EQ(back->lframe[1], m.lframe[1]);
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string t = *text;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  };
  const auto expect_error = [&](const std::string& bad, const std::string& words) {
    auto r = parse_take_manifest(bad, "take.json");
    ASSERT_FALSE(r) << words;
    EXPECT_EQ(r.error().code, core::ErrorCode::kParse);
    EXPECT_GT(r.error().location.line, 1) << r.error().to_string();
    EXPECT_NE(r.error().message.find(words), std::string::npos) << r.error().to_string();
  };
  expect_error(with("\"frame_rate\": 120", "\"frame_rate\": -1"), "positive");
  expect_error(with("\"frames\": 278", "\"frames\": 0"), "whole number");
  expect_error(with("\"kinema-take\"", "\"other\""), "kinema-take");
  expect_error(with("\"version\": 1", "\"version\": 2"), "version 1");
  expect_error(with("\"a\": 0.12", "\"a\": 0"), "positive");
  expect_error(with("\"images\": true", "\"images\": 1"), "true or false");
  expect_error(with("\"seed\": 7", "\"seeds\": 7"), "unknown field");
  auto empty = parse_take_manifest("[]", "take.json");
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().message.find("an object"), std::string::npos);
  m.wand_b_m = -1;
  EXPECT_FALSE(format_take_manifest(m));
}

}  // namespace
}  // namespace kinema::io
