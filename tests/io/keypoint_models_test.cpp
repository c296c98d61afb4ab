// OpenPose directories of any keypoint model: the automatic choice by keypoint count, generic
// names in index order, names given by the user, and the refusals (a count other than the
// model's, a bad list of names) at their file and line.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "kinema/io/observations.hpp"

namespace kinema::io {
namespace {

namespace fs = std::filesystem;

// An OpenPose file whose one person has `count` keypoints, keypoint k at (10 k + shift, 2 k)
// with likelihood 0.5 (0 for every keypoint in `unseen`).
std::string openpose_file(int count, double shift, const std::vector<int>& unseen = {}) {
  std::string keypoints;
  for (int k = 0; k < count; ++k) {
    const bool seen = std::find(unseen.begin(), unseen.end(), k) == unseen.end();
    keypoints +=
        fmt::format("{}{}, {}, {}", k ? ", " : "", 10.0 * k + shift, 2.0 * k, seen ? 0.5 : 0.0);
  }
  return fmt::format(R"({{"version": 1.3, "people": [{{"pose_keypoints_2d": [{}]}}]}})", keypoints);
}

fs::path openpose_directory(const char* name, int count, int frames) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  for (const char* camera : {"side_json", "front_json"}) {
    fs::create_directories(dir / camera);
    for (int f = 0; f < frames; ++f)
      std::ofstream(dir / camera / fmt::format("f{}.json", f))
          << openpose_file(count, f, {3});  // keypoint 3 never found
  }
  return dir;
}

TEST(KeypointModels, AutoChoosesByCountAndNamesOtherCountsInIndexOrder) {
  const auto b25 = choose_keypoint_model("auto", 25);
  ASSERT_TRUE(b25);
  EXPECT_EQ(b25->name, "body_25b");
  EXPECT_EQ(b25->marker_names.front(), "RHip");
  const auto coco = choose_keypoint_model("auto", 18);
  ASSERT_TRUE(coco);
  EXPECT_EQ(coco->name, "coco");
  for (const int count : {1, 15, 17, 26, 133}) {
    const auto m = choose_keypoint_model("auto", count);
    ASSERT_TRUE(m) << count;
    EXPECT_EQ(m->name, "generic");
    ASSERT_EQ(m->keypoint_count, count);
    ASSERT_EQ(m->marker_names.size(), static_cast<std::size_t>(count));
    for (int k = 0; k < count; ++k) {
      EXPECT_EQ(m->marker_names[static_cast<std::size_t>(k)], fmt::format("kp{}", k));
      EXPECT_EQ(m->keypoint_index[static_cast<std::size_t>(k)], k);
    }
  }
  // A named model is that model whatever the count (the files' count is checked on reading).
  const auto named = choose_keypoint_model("body_25", 15);
  ASSERT_TRUE(named);
  EXPECT_EQ(named->name, "body_25");
  EXPECT_EQ(named->marker_names.front(), "CHip");
  const auto unknown = choose_keypoint_model("halpe", 26);
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("auto"), std::string::npos) << unknown.error().message;
  EXPECT_TRUE(generic_keypoint_model(0).marker_names.empty());
}

TEST(KeypointModels, NamedModelsRefuseEmptyRepeatedAndUnwritableNames) {
  const auto ok = named_keypoint_model({"snout", "left_ear", "tail_base"});
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->keypoint_count, 3);
  EXPECT_EQ(ok->keypoint_index, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(ok->name, "names");
  const std::vector<std::pair<std::vector<std::string>, std::string>> bad = {
      {{}, "empty"},
      {{"a", ""}, "name 2 is empty"},
      {{"a", "b", "a"}, "'a' is listed twice"},
      {{"a\tb"}, "tab"},
  };
  for (const auto& [names, words] : bad) {
    const auto r = named_keypoint_model(names);
    ASSERT_FALSE(r) << words;
    EXPECT_EQ(r.error().code, core::ErrorCode::kInvalidArgument);
    EXPECT_NE(r.error().message.find(words), std::string::npos) << r.error().message;
  }
}

TEST(KeypointModels, ReadsADirectoryOf15KeypointsWithGenericOrGivenNames) {
  const fs::path dir = openpose_directory("kinema_openpose_15", 15, 3);
  const auto count = openpose_keypoint_count(dir);
  ASSERT_TRUE(count) << count.error().to_string();
  EXPECT_EQ(*count, 15);
  const auto model = choose_keypoint_model("auto", *count);
  ASSERT_TRUE(model);
  const auto obs = read_openpose_directory(dir, *model);
  ASSERT_TRUE(obs) << obs.error().to_string();
  ASSERT_TRUE(obs->validate());
  EXPECT_EQ(obs->cameras, (std::vector<std::string>{"front", "side"}));
  EXPECT_EQ(obs->markers.size(), 15u);
  EXPECT_EQ(obs->markers[14], "kp14");
  ASSERT_EQ(obs->frame_count(), 3u);
  // 14 keypoints seen per camera (kp3 has likelihood 0), in index order, at the file's pixels.
  ASSERT_EQ(obs->frames[2].size(), 28u);
  for (const mocap::Observation& p : obs->frames[2]) {
    EXPECT_NE(p.marker, 3);
    EXPECT_EQ(p.pixel, math::Vec2(10.0 * p.marker + 2.0, 2.0 * p.marker));
    EXPECT_EQ(p.weight, 0.5);
  }
  EXPECT_EQ(obs->frames[2][3].marker, 4);

  std::vector<std::string> names;
  for (int k = 0; k < 15; ++k) names.push_back(fmt::format("joint_{}", static_cast<char>('a' + k)));
  const auto named = named_keypoint_model(names);
  ASSERT_TRUE(named);
  const auto by_name = read_openpose_directory(dir, *named);
  ASSERT_TRUE(by_name) << by_name.error().to_string();
  EXPECT_EQ(by_name->markers, names);
  EXPECT_EQ(by_name->frames[1].size(), obs->frames[1].size());

  // Fourteen names for 15 keypoints, or the body_25b model: refused at the file and line.
  names.pop_back();
  const auto short_names = read_openpose_directory(dir, *named_keypoint_model(names));
  ASSERT_FALSE(short_names);
  EXPECT_EQ(short_names.error().code, core::ErrorCode::kParse);
  EXPECT_NE(short_names.error().message.find("15 keypoints; 14 keypoint names were given"),
            std::string::npos)
      << short_names.error().message;
  const auto b25 = read_openpose_directory(dir, *keypoint_model("body_25b"));
  ASSERT_FALSE(b25);
  EXPECT_EQ(b25.error().location.line, 1) << b25.error().to_string();
  EXPECT_NE(b25.error().location.file.find("f0.json"), std::string::npos);
  EXPECT_NE(b25.error().message.find("the body_25b model has 25"), std::string::npos);
  fs::remove_all(dir);
}

TEST(KeypointModels, CountSkipsEmptyPeopleAndRefusesDirectoriesWithoutKeypoints) {
  const fs::path dir = fs::temp_directory_path() / "kinema_openpose_count";
  fs::remove_all(dir);
  fs::create_directories(dir / "a_json");
  fs::create_directories(dir / "b_json");
  // Pose2Sim's {} (a person it could not associate) and a file with nobody come first.
  std::ofstream(dir / "a_json/0.json") << "{\"people\": [{}]}";
  std::ofstream(dir / "a_json/1.json") << "{\"people\": []}";
  std::ofstream(dir / "b_json/0.json") << openpose_file(133, 0.0);
  const auto count = openpose_keypoint_count(dir);
  ASSERT_TRUE(count) << count.error().to_string();
  EXPECT_EQ(*count, 133);
  const auto second = openpose_keypoint_count(dir, {.person = 1});
  ASSERT_FALSE(second);
  EXPECT_EQ(second.error().code, core::ErrorCode::kInvalidArgument);
  EXPECT_NE(second.error().message.find("person 1"), std::string::npos);
  EXPECT_FALSE(openpose_keypoint_count(dir, {.person = -1}));
  EXPECT_FALSE(openpose_keypoint_count(dir / "nowhere"));
  std::ofstream(dir / "a_json/0.json") << "{\"people\": [\n  {\"pose_keypoints_2d\": [1, 2]}]}";
  const auto broken = openpose_keypoint_count(dir);
  ASSERT_FALSE(broken);
  EXPECT_EQ(broken.error().location.line, 2) << broken.error().to_string();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace kinema::io
