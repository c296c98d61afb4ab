// Marker-set JSON: every built-in set round-trips, a lab's own set (roles and joint names) places
// on the CMU skeleton, and malformed files are refused at their line.
#include <gtest/gtest.h>

#include <string>

#include "kinema_test/paths.hpp"

#include "kinema/io/bvh.hpp"
#include "kinema/io/marker_set_json.hpp"

namespace kinema::io {
namespace {

TEST(MarkerSetJson, BuiltInSetsRoundTrip) {
  for (const char* name : {"minimal", "full", "plug-in-gait"}) {
    auto set = skeleton::builtin_marker_set(name);
    ASSERT_TRUE(set);
    auto back = parse_marker_set_json(format_marker_set_json(*set), name);
    ASSERT_TRUE(back) << back.error().to_string();
    ASSERT_EQ(back->markers.size(), set->markers.size());
    EXPECT_EQ(back->name, set->name);
    for (std::size_t i = 0; i < set->markers.size(); ++i) {
      EXPECT_EQ(back->markers[i].name, set->markers[i].name);
      EXPECT_EQ(back->markers[i].ride, set->markers[i].ride);
      EXPECT_EQ(back->markers[i].toward, set->markers[i].toward);
      EXPECT_EQ(back->markers[i].along, set->markers[i].along);
      EXPECT_EQ(back->markers[i].offset_in_body, set->markers[i].offset_in_body);
    }
  }
}

TEST(MarkerSetJson, ALabsSetPlacesOnTheCmuSkeleton) {
  auto set = read_marker_set_json(kinema::test::source_dir().string() +
                                  "/tests/data/fuzz/fuzz_marker_set/lab.json");
  ASSERT_TRUE(set) << set.error().to_string();
  EXPECT_EQ(set->diameter_m, 0.012);
  auto motion = read_bvh(kinema::test::source_dir().string() + "/examples/motions/cmu_walk.bvh",
                         {.length_scale = 0.056444});
  ASSERT_TRUE(motion);
  auto placed = skeleton::place_markers(*set, motion->skeleton);
  ASSERT_TRUE(placed) << placed.error().to_string();
  EXPECT_EQ(placed->markers.size(), 3u);
  EXPECT_EQ(motion->skeleton.name(placed->markers[2].ride), "Head");  // a joint name, not a role
}

TEST(MarkerSetJson, RefusesMalformedSetsAtTheirLine) {
  const auto expect_error = [](const std::string& text, int line, const std::string& words) {
    auto r = parse_marker_set_json(text, "set.json");
    ASSERT_FALSE(r) << text;
    EXPECT_EQ(r.error().code, core::ErrorCode::kParse);
    EXPECT_EQ(r.error().location.line, line) << r.error().to_string();
    EXPECT_NE(r.error().message.find(words), std::string::npos) << r.error().to_string();
  };
  const std::string a =
      R"({"name": "A", "ride": "pelvis", "anchor": "pelvis", "offset": [0, 0, 0]})";
  expect_error("{\"markers\": [\n" + a + ",\n" + a + "\n]}", 3, "listed twice");
  expect_error(
      "{\"markers\": [\n{\"name\": \"A\", \"ride\": \"pelvis\", \"anchor\": \"pelvis\"}\n]}", 2,
      "\"offset\"");
  expect_error(
      "{\"markers\": [\n{\"name\": \"A\", \"ride\": \"pelvis\", \"anchor\": \"pelvis\", \"along\": "
      "2, "
      "\"offset\": [0, 0, 0]}\n]}",
      2, "0 … 1");
  expect_error(
      "{\"markers\": [\n{\"name\": \"A\", \"ride\": \"pelvis\", \"anchor\": \"pelvis\", "
      "\"offset\": [0, 0]}\n]}",
      2, "[x, y, z]");
  expect_error("{\"diameter_m\": -1,\n\"markers\": [" + a + "]}", 1, "diameter");
  expect_error("{\"markers\": []\n}", 1, "non-empty");
  expect_error("{\"markers\": [" + a + "],\n\"colour\": 1}", 2, "unknown field");
}

}  // namespace
}  // namespace kinema::io
