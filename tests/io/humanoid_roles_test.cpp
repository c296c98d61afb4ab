// Humanoid role files: overrides and the printed map read back, and malformed files are refused at
// their line.
#include <gtest/gtest.h>

#include <string>

#include "kinema_test/paths.hpp"

#include "kinema/io/bvh.hpp"
#include "kinema/io/humanoid_roles_json.hpp"

namespace kinema::io {
namespace {

using skeleton::HumanoidRole;

TEST(RoleFiles, OverridesAndThePrintedMapReadBack) {
  auto o = parse_role_overrides_json("{\"left_hip\": \"Bip01 L Thigh\",\n \"left_finger\": null}",
                                     "roles.json");
  ASSERT_TRUE(o) << o.error().to_string();
  ASSERT_EQ(o->roles.size(), 2u);
  const auto find = [&](HumanoidRole role) {
    for (const auto& [r, joint] : o->roles)
      if (r == role) return joint;
    ADD_FAILURE() << to_string(role);
    return std::optional<std::string>();
  };
  EXPECT_EQ(find(HumanoidRole::kLeftHip), std::optional<std::string>("Bip01 L Thigh"));
  EXPECT_FALSE(find(HumanoidRole::kLeftFinger));
  auto again = parse_role_overrides_json(format_role_overrides_json(*o));
  ASSERT_TRUE(again);
  EXPECT_EQ(again->roles, o->roles);

  // The map of the bundled CMU walk, printed, reads back as overrides giving the same map.
  auto motion = read_bvh(kinema::test::source_dir() / "examples/motions/cmu_walk.bvh");
  ASSERT_TRUE(motion);
  auto map = skeleton::map_humanoid(*motion);
  ASSERT_TRUE(map);
  const std::string printed = format_humanoid_map_json(*map, motion->skeleton);
  EXPECT_NE(printed.find("\"left_hip\": \"LeftUpLeg\""), std::string::npos) << printed;
  auto back = parse_role_overrides_json(printed, "printed.json");
  ASSERT_TRUE(back) << back.error().to_string();
  EXPECT_EQ(back->roles.size(), skeleton::kHumanoidRoleCount);
  auto remapped = skeleton::map_humanoid(*motion, *back);
  ASSERT_TRUE(remapped);
  EXPECT_EQ(remapped->joints, map->joints);
  for (HumanoidRole r : skeleton::humanoid_roles())
    EXPECT_EQ(remapped->source(r), skeleton::RoleSource::kOverride);
}

TEST(RoleFiles, RefusesMalformedFilesAtTheirLine) {
  const auto expect_error = [](const std::string& text, int line, const std::string& words) {
    auto r = parse_role_overrides_json(text, "roles.json");
    ASSERT_FALSE(r) << text;
    EXPECT_EQ(r.error().code, core::ErrorCode::kParse);
    EXPECT_EQ(r.error().location.line, line) << r.error().to_string();
    EXPECT_NE(r.error().message.find(words), std::string::npos) << r.error().to_string();
  };
  expect_error("[\"left_hip\"]", 1, "an object");
  expect_error("{\"head\": \"Head\",\n\"left_kneecap\": \"LeftLeg\"}", 2, "left_knee");
  expect_error("{\"head\": \"Head\",\n\"left_knee\": 3}", 2, "string");
  expect_error("{\"head\": \"Head\",\n\"left_knee\": \"\"}", 2, "empty");
  expect_error("{\"roles\": {\"head\": \"Head\"},\n\"colour\": 1}", 2, "unknown field");
  expect_error("{\"roles\": {\"head\": \"Head\"},\n\"found_by\": {\"head\": \"guess\"}}", 2,
               "guess");
  expect_error("{\"roles\": [1]}", 1, "object");
  expect_error("{\"head\": \"Head\"", 1, "");
}

}  // namespace
}  // namespace kinema::io
