// BVH reading and writing: structure, tolerance, strict errors with line:column, three.js'
// forward kinematics on real files, write → read round trips.
#include "kinema/io/bvh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "kinema_test/matchers.hpp"
#include "kinema_test/paths.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/core/file.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"

namespace kinema::io {
namespace {

using skeleton::JointId;

// Two roots, CRLF on some lines, tabs, scientific notation, a name with a space and a colon,
// position channels on a child joint, channels in an unusual order, a blank line between frames.
constexpr std::string_view kSmall =
    "HIERARCHY\r\n"
    "ROOT mixamorig:Hips\r\n"
    "{\r\n"
    "\tOFFSET 0 1e1 -0.5\r\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\r\n"
    "\tJOINT Left Leg\n"
    "\t{\n"
    "\t\tOFFSET 1.5 -4 0\n"
    "\t\tCHANNELS 4 Yrotation Xrotation Zrotation Xposition\n"
    "\t\tEnd Site\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0 -4 0\n"
    "\t\t}\n"
    "\t}\n"
    "}\n"
    "ROOT prop\n"
    "{\n"
    "  OFFSET 3 0 0\n"
    "  CHANNELS 1 Yrotation\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.0333333\n"
    "1 2 3 90 0 0 10 20 30 0.25 45\n"
    "\n"
    "-1.5e0 +2 3 0 -90 0 0 0 0 0 0\r\n";

TEST(Bvh, ReadsStructureChannelsAndValues) {
  const auto m = parse_bvh(kSmall, "small.bvh");
  ASSERT_TRUE(m.has_value()) << m.error().to_string();
  const auto& s = m->skeleton;
  ASSERT_EQ(s.joint_count(), 4u);
  EXPECT_EQ(s.name(JointId{0}), "mixamorig:Hips");
  EXPECT_EQ(s.name(JointId{1}), "Left Leg");
  EXPECT_EQ(s.name(JointId{2}), "Left Leg_End");
  EXPECT_TRUE(s.joint(JointId{2}).is_site);
  EXPECT_EQ(s.name(JointId{3}), "prop");
  EXPECT_EQ(s.roots().size(), 2u);
  EXPECT_EQ(s.position_count(), 11u);
  EXPECT_EQ(m->frame_count, 2u);
  EXPECT_DOUBLE_EQ(m->frame_time, 0.0333333);
  EXPECT_VECTOR_NEAR(s.joint(JointId{0}).offset.translation, math::Vec3(0, 10, -0.5), 0.0);
  EXPECT_EQ(s.dof_name(6), "Left Leg/Yrotation");
  EXPECT_EQ(s.dof_name(9), "Left Leg/Xposition");
  const auto f0 = m->frame(0);
  EXPECT_DOUBLE_EQ(f0[3], math::kHalfPi);  // degrees → radians
  EXPECT_DOUBLE_EQ(f0[9], 0.25);           // a position stays in file units
  EXPECT_DOUBLE_EQ(m->frame(1)[0], -1.5);
  EXPECT_DOUBLE_EQ(m->frame(1)[1], 2.0);
  // FK of frame 0: hips at offset + position, turned 90° about z.
  std::vector<math::RigidTransform> w(s.joint_count());
  skeleton::forward_kinematics(s, f0, w);
  EXPECT_VECTOR_NEAR(w[0].translation, math::Vec3(1, 12, 2.5), 1e-15);
  // The leg's translation channel (0.25 along x) acts before its rotations, in the hips frame.
  const math::Vec3 leg = w[0].apply(math::Vec3(1.5 + 0.25, -4, 0));
  EXPECT_VECTOR_NEAR(w[1].translation, leg, 1e-14);
  // Scaling at read time.
  const auto cm = parse_bvh(kSmall, "small.bvh", {.length_scale = 0.01});
  ASSERT_TRUE(cm.has_value());
  EXPECT_DOUBLE_EQ(cm->frame(0)[0], 0.01);
  EXPECT_DOUBLE_EQ(cm->skeleton.joint(JointId{1}).offset.translation.x(), 0.015);
  EXPECT_DOUBLE_EQ(cm->frame(0)[3], math::kHalfPi);
  // Position channels replacing the OFFSET: the leg's x offset goes, its y and z stay.
  const auto replace =
      parse_bvh(kSmall, "small.bvh", {.position_channels = BvhPositionChannels::kReplaceOffset});
  ASSERT_TRUE(replace.has_value());
  EXPECT_VECTOR_NEAR(replace->skeleton.joint(JointId{1}).offset.translation, math::Vec3(0, -4, 0),
                     0.0);
  EXPECT_VECTOR_NEAR(replace->skeleton.joint(JointId{0}).offset.translation, math::Vec3::Zero(),
                     0.0);
}

struct BadCase {
  std::string_view what;
  std::string text;
  std::string message_part;
  std::int64_t line;
  std::int64_t column;
};

std::string replaced(std::string_view text, std::string_view from, std::string_view to) {
  std::string s(text);
  const auto at = s.find(from);
  KINEMA_ASSERT(at != std::string::npos, "test text not found");
  s.replace(at, from.size(), to);
  return s;
}

TEST(Bvh, RejectsMalformedFilesWithLineAndColumn) {
  const std::vector<BadCase> cases = {
      {"missing brace", replaced(kSmall, "\t\t}\n\t}\n}\n", "\t\t}\n\t}\n"),
       "expected JOINT, End Site or '}' in joint 'mixamorig:Hips', found 'ROOT'", 15, 1},
      {"wrong count", replaced(kSmall, "0.25 45\n", "0.25\n"),
       "frame 0 has 10 values; the hierarchy declares 11", 24, 27},
      {"too many", replaced(kSmall, "0.25 45\n", "0.25 45 7\n"), "more values than the 11 channels",
       24, 31},
      {"not a number", replaced(kSmall, "10 20 30", "10 abc 30"),
       "frame 0, channel 8: 'abc' is not a number", 24, 17},
      {"nan", replaced(kSmall, "10 20 30", "10 nan 30"), "'nan' is not a number", 24, 17},
      {"truncated", std::string(kSmall.substr(0, kSmall.find("\n\n-1.5") + 1)),
       "ends after 1 of the 2 frames", 25, 1},
      {"extra frame", std::string(kSmall) + "1 2 3 4 5 6 7 8 9 10 11\n",
       "text after the last of the 2 frames", 27, 1},
      {"bad channel",
       replaced(kSmall, "Yrotation Xrotation Zrotation", "Yrotation Wrotation Zrotation"),
       "'Wrotation' is not a channel name", 9, 24},
      {"bad offset", replaced(kSmall, "OFFSET 1.5 -4 0", "OFFSET 1.5 -4"),
       "OFFSET of joint 'Left Leg' needs three numbers", 8, 16},
      {"no hierarchy", "MOTION\n", "expected HIERARCHY", 1, 1},
      {"empty", "", "expected HIERARCHY", 1, 1},
      {"frame time", replaced(kSmall, "Frame Time: 0.0333333", "Frame Time: -1"),
       "positive number of seconds", 23, 13},
      {"frames", replaced(kSmall, "Frames: 2", "Frames: two"), "whole number of frames", 22, 9},
      {"frames glued", replaced(kSmall, "Frames: 2", "Frames:x"), "whole number of frames", 22, 8},
      {"no frames", replaced(kSmall, "Frames: 2", "Count: 2"),
       "expected 'Frames:' after MOTION, found 'Count:'", 22, 1},
      {"no frame time", replaced(kSmall, "Frame Time:", "Frame Step:"),
       "expected 'Frame Time:' after the frame count, found 'Step:'", 23, 7},
      {"duplicate", replaced(kSmall, "ROOT prop", "ROOT Left Leg"),
       "a second joint is called 'Left Leg'", 16, 6},
      {"brace in a name", replaced(kSmall, "JOINT Left Leg\n\t{", "JOINT Left Leg{ {\n"),
       "the joint name 'Left Leg{' contains a brace", 6, 8},
      {"stray keyword", replaced(kSmall, "\t\tEnd Site\n", "\t\tBone Site\n"),
       "expected JOINT, End Site or '}'", 10, 3},
  };
  for (const BadCase& c : cases) {
    const auto m = parse_bvh(c.text, "bad.bvh");
    ASSERT_FALSE(m.has_value()) << c.what;
    EXPECT_EQ(m.error().code, core::ErrorCode::kParse) << c.what;
    EXPECT_NE(m.error().message.find(c.message_part), std::string::npos)
        << c.what << ": " << m.error().message;
    EXPECT_EQ(m.error().location.file, "bad.bvh") << c.what;
    EXPECT_EQ(m.error().location.line, c.line) << c.what << ": " << m.error().to_string();
    EXPECT_EQ(m.error().location.column, c.column) << c.what << ": " << m.error().to_string();
  }
}

TEST(Bvh, EveryTruncationAndByteFlipFailsCleanly) {
  // Made here: every prefix of a valid file, and every byte replaced by garbage. Each either parses
  // or fails with a location inside the text — never crashes (ASan runs this too).
  const std::string text(kSmall);
  int failures = 0;
  for (std::size_t n = 0; n < text.size(); ++n) {
    const auto m = parse_bvh(std::string_view(text).substr(0, n));
    if (!m) {
      ++failures;
      EXPECT_GE(m.error().location.line, 1);
    }
  }
  EXPECT_GT(failures,
            static_cast<int>(text.size()) -
                20);  // only prefixes ending inside the last frame's trailing blanks parse
  for (std::size_t i = 0; i < text.size(); ++i) {
    for (const char g : {'{', '}', 'x', '\n', '\0'}) {
      std::string t = text;
      t[i] = g;
      const auto m = parse_bvh(t);
      if (!m) {
        EXPECT_GE(m.error().location.line, 1);
      }
    }
  }
}

skeleton::Motion must_parse(std::string_view text) {
  auto m = parse_bvh(text);
  KINEMA_ASSERT(m.has_value(), "test BVH must parse");
  return std::move(*m);
}

void expect_same_structure(const skeleton::Skeleton& a, const skeleton::Skeleton& b,
                           double offset_tolerance) {
  ASSERT_EQ(a.joint_count(), b.joint_count());
  for (std::size_t k = 0; k < a.joint_count(); ++k) {
    const JointId j{static_cast<int>(k)};
    EXPECT_EQ(a.name(j), b.name(j));
    EXPECT_EQ(a.parent(j), b.parent(j));
    EXPECT_EQ(a.joint(j).is_site, b.joint(j).is_site);
    EXPECT_EQ(a.joint(j).articulation, b.joint(j).articulation) << a.name(j);
    EXPECT_LE((a.joint(j).offset.translation - b.joint(j).offset.translation).cwiseAbs().maxCoeff(),
              offset_tolerance);
  }
}

TEST(Bvh, WriteReadRoundTrips) {
  const auto m = must_parse(kSmall);
  const auto lossless = format_bvh(m, {.lossless = true});
  ASSERT_TRUE(lossless.has_value());
  const auto back = must_parse(*lossless);
  expect_same_structure(m.skeleton, back.skeleton, 0.0);
  EXPECT_EQ(back.positions, m.positions);  // bit for bit
  EXPECT_EQ(back.frame_time, m.frame_time);
  const auto six = format_bvh(m);
  ASSERT_TRUE(six.has_value());
  EXPECT_NE(six->find("CHANNELS 4 Yrotation Xrotation Zrotation Xposition"), std::string::npos);
  EXPECT_NE(six->find("\tEnd Site\n"), std::string::npos);
  const auto back6 = must_parse(*six);
  for (std::size_t i = 0; i < m.positions.size(); ++i)
    EXPECT_NEAR(back6.positions[i], m.positions[i], 1e-8);
  // A joint BVH cannot hold is refused, naming it.
  skeleton::SkeletonDesc desc;
  desc.joints.push_back({.name = "ball", .articulation = skeleton::BallJoint{}});
  const skeleton::Motion ball{*skeleton::Skeleton::build(desc), 0.1, 0, {}};
  const auto refused = format_bvh(ball);
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().message, "joint 'ball' is a ball or free joint; BVH cannot store it");
}

// ---- real files

std::vector<std::filesystem::path> shared_bvh_files(const std::filesystem::path& data) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(data / "bvh")) {
    if (e.path().extension() == ".bvh") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(BvhSharedData, EveryFileLoadsWithTheSummarisedShape) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  std::ifstream in(data / "bvh" / "summary_helper.dev.json");
  const auto summary = nlohmann::json::parse(in);
  std::size_t checked = 0;
  for (const auto& entry : summary) {
    const auto file = data / entry["file"].get<std::string>();
    const auto m = read_bvh(file);
    ASSERT_TRUE(m.has_value()) << m.error().to_string();
    std::size_t joints = 0, sites = 0;
    for (std::size_t k = 0; k < m->skeleton.joint_count(); ++k) {
      (m->skeleton.joint(JointId{static_cast<int>(k)}).is_site ? sites : joints) += 1;
    }
    EXPECT_EQ(joints, entry["joints"].get<std::size_t>()) << file;
    EXPECT_EQ(sites, entry["end_sites"].get<std::size_t>()) << file;
    EXPECT_EQ(m->skeleton.position_count(), entry["channels_per_frame"].get<std::size_t>()) << file;
    EXPECT_EQ(m->frame_count, entry["frames_header"].get<std::size_t>()) << file;
    EXPECT_NEAR(m->frame_time, entry["frame_time"].get<double>(), 1e-6) << file;
    EXPECT_EQ(m->skeleton.name(JointId{0}), entry["root"].get<std::string>()) << file;
    ++checked;
  }
  EXPECT_EQ(checked, shared_bvh_files(data).size());
}

TEST(BvhSharedData, ForwardKinematicsMatchesThreeJs) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto dir = data / "bvh" / "reference" / "threejs-0.187.0_fk";
  std::size_t files = 0;
  double worst = 0.0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(e.path());
    const auto ref = nlohmann::json::parse(in);
    const auto m = read_bvh(data / ref["file"].get<std::string>());
    ASSERT_TRUE(m.has_value()) << m.error().to_string();
    const auto& s = m->skeleton;
    const auto& names = ref["joints"];
    ASSERT_EQ(names.size(), s.joint_count()) << e.path();
    std::vector<math::RigidTransform> w(s.joint_count());
    for (const auto& [frame_key, frame] : ref["frames"].items()) {
      skeleton::forward_kinematics(s, m->frame(std::stoul(frame_key)), w);
      double size = 0.0;
      for (const auto& p : frame["world_position"])
        size = std::max(size, math::Vec3(p[0], p[1], p[2]).norm());
      for (std::size_t k = 0; k < names.size(); ++k) {
        std::string name = names[k].get<std::string>();
        if (const auto slash = name.find("/EndSite"); slash != std::string::npos)
          name = name.substr(0, slash) + "_End";
        const JointId j = s.find(name);
        ASSERT_TRUE(j.valid()) << name;
        const auto& p = frame["world_position"][k];
        const auto& qv = frame["world_quaternion_xyzw"][k];
        const double dp = (w[j.index()].translation - math::Vec3(p[0], p[1], p[2])).norm() / size;
        const math::Quat qr(qv[3], qv[0], qv[1], qv[2]);
        const double dq = std::min((w[j.index()].rotation.coeffs() - qr.coeffs()).norm(),
                                   (w[j.index()].rotation.coeffs() + qr.coeffs()).norm());
        worst = std::max({worst, dp, dq});
        EXPECT_LT(dp, 1e-6) << e.path().filename() << " frame " << frame_key << " " << name;
        EXPECT_LT(dq, 1e-6) << e.path().filename() << " frame " << frame_key << " " << name;
      }
    }
    ++files;
  }
  EXPECT_GE(files, 20u);
  std::cout << "worst difference from three.js (relative position / quaternion): " << worst << "\n";
}

TEST(BvhSharedData, MatchesBvhPythonExpectations) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  std::ifstream in(data / "bvh" / "reference" / "bvh-python_unit_test_expectations.json");
  const auto ref = nlohmann::json::parse(in);
  for (const auto& [file, facts] : ref["files"].items()) {
    const auto m = read_bvh(data / "bvh" / file);
    ASSERT_TRUE(m.has_value()) << m.error().to_string();
    const auto& s = m->skeleton;
    EXPECT_EQ(s.name(JointId{0}), facts["root"].get<std::string>());
    EXPECT_EQ(m->frame_count, facts["frames"].get<std::size_t>());
    for (const auto& [joint, offset] : facts["joint_offset"].items()) {
      EXPECT_VECTOR_NEAR(s.joint(s.find(joint)).offset.translation,
                         math::Vec3(offset[0], offset[1], offset[2]), 1e-12);
    }
    for (const auto& v : facts["frame_channel_values"]) {
      const JointId j = s.find(v["joint"].get<std::string>());
      ASSERT_TRUE(j.valid());
      bool found = false;
      for (int d = 0; d < s.dof_count(j); ++d) {
        if (s.dof_name(s.dof_begin(j) + d) ==
            v["joint"].get<std::string>() + "/" + v["channel"].get<std::string>()) {
          const double value = m->frame(
              v["frame"].get<std::size_t>())[static_cast<std::size_t>(s.position_begin(j) + d)];
          EXPECT_NEAR(value, math::radians(v["value"].get<double>()), 1e-12);
          found = true;
        }
      }
      EXPECT_TRUE(found) << v.dump();
    }
  }
}

TEST(BvhSharedData, EveryFileRoundTrips) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  for (const auto& file : shared_bvh_files(data)) {
    const auto m = read_bvh(file);
    ASSERT_TRUE(m.has_value()) << m.error().to_string();
    const auto lossless = format_bvh(*m, {.lossless = true});
    ASSERT_TRUE(lossless.has_value());
    const auto back = must_parse(*lossless);
    expect_same_structure(m->skeleton, back.skeleton, 0.0);
    EXPECT_EQ(back.positions, m->positions) << file;
    // At the precision of the file (the files carry at most 6 decimals), values come back equal.
    const auto six = format_bvh(*m, {.decimals = 6});
    ASSERT_TRUE(six.has_value());
    const auto back6 = must_parse(*six);
    expect_same_structure(m->skeleton, back6.skeleton, 5e-7);
    // Half a unit of the sixth decimal: of a degree for rotations, of a file unit for positions.
    const std::size_t n = m->skeleton.position_count();
    double worst = 0.0;
    for (std::size_t i = 0; i < m->positions.size(); ++i) {
      const bool rotation = m->skeleton.dof_name(static_cast<int>(i % n)).ends_with("rotation");
      const double written_units = rotation ? math::degrees(1.0) : 1.0;
      worst = std::max(worst, std::abs(back6.positions[i] - m->positions[i]) * written_units);
    }
    EXPECT_LE(worst, 5.0001e-7) << file;
  }
}

// The reference tests/oracle/blender_bvh.py holds Blender's BVH importer to: world positions of
// every joint at the first, middle and last frame of the bundled walk and, where ../shared/data is
// present, of files with other rotation orders and six channels on every joint.
TEST(BvhOracle, WritesReferenceForBlender) {
  std::vector<std::filesystem::path> files{kinema::test::source_dir() /
                                           "examples/motions/cmu_walk.bvh"};
  if (const auto data = test::shared_data_dir()) {
    files.push_back(*data / "bvh/cmu_bvh11/131_03.bvh");  // ZYX and ZXY mixed, CRLF
    files.push_back(*data /
                    "bvh/bandai_namco/dataset-1_walk_normal_002.bvh");  // 6 channels per joint
    files.push_back(*data / "bvh/misc_origins/mocapbank_test_mocapbank.bvh");  // ZXY
  }
  nlohmann::json ref;
  for (const auto& file : files) {
    // Blender lets position channels replace the OFFSET (three.js adds them; docs/io.md).
    const auto m = read_bvh(file, {.position_channels = BvhPositionChannels::kReplaceOffset});
    ASSERT_TRUE(m.has_value()) << m.error().to_string();
    const auto& s = m->skeleton;
    std::vector<math::RigidTransform> w(s.joint_count());
    nlohmann::json positions;
    double lo = 1e300, hi = -1e300;
    for (const std::size_t f : {std::size_t{0}, m->frame_count / 2, m->frame_count - 1}) {
      skeleton::forward_kinematics(s, m->frame(f), w);
      nlohmann::json joints;
      for (std::size_t k = 0; k < s.joint_count(); ++k) {
        lo = std::min(lo, w[k].translation.y());
        hi = std::max(hi, w[k].translation.y());
        if (s.joint(JointId{static_cast<int>(k)}).is_site) continue;
        joints[s.name(JointId{static_cast<int>(k)})] = {w[k].translation.x(), w[k].translation.y(),
                                                        w[k].translation.z()};
      }
      positions[std::to_string(f)] = joints;
    }
    ref["files"].push_back({{"bvh", file.string()}, {"positions", positions}, {"height", hi - lo}});
  }
  const auto dir = kinema::test::binary_dir() / "oracle";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "bvh_fk.json") << ref.dump(1);
}

}  // namespace
}  // namespace kinema::io
