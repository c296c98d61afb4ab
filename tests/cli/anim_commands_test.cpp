// `kinema anim sample` and `kinema anim reduce`, in process.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "kinema_test/cli_runner.hpp"
#include "kinema_test/paths.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/io/clip_json.hpp"
#include "kinema/math/types.hpp"

namespace kinema::cli {
namespace {

using Outcome = test::CliOutcome;
using test::run_cli;

const std::string kBall =
    kinema::test::source_dir().string() + "/examples/clips/bouncing_ball.json";

std::vector<nlohmann::json> lines_of(const std::string& text) {
  std::vector<nlohmann::json> lines;
  std::istringstream s(text);
  std::string line;
  while (std::getline(s, line)) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

TEST(AnimSample, PrintsOneJsonObjectPerTime) {
  const Outcome o = run_cli({"anim", "sample", kBall, "--times", "0, 0.75,2.5"});
  ASSERT_EQ(o.code, 0) << o.err;
  const auto lines = lines_of(o.out);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1]["t"], 0.75);
  // Bounce easing out from 1 to 0 over 1.5 s at 0.75 s: 1 − 7.5625 (0.5 − 1.5/2.75)² − 0.75.
  const double u = 0.5 - 1.5 / 2.75;
  EXPECT_NEAR(lines[1]["values"]["ball.height"].get<double>(), 1.0 - (7.5625 * u * u + 0.75),
              1e-12);
  EXPECT_EQ(lines[0]["values"]["ball.rotation"],
            (nlohmann::json{1.0, 0.0, 0.0, 0.0}));  // [w, x, y, z]
  EXPECT_EQ(lines[0]["values"]["material.base_color"], (nlohmann::json{1.0, 0.0, 0.0}));
  EXPECT_EQ(lines[2]["values"]["ball.position"],
            (nlohmann::json{2.0, 0.0, 0.0}));  // held after the end
  // The clip's frame grid.
  const Outcome grid = run_cli({"anim", "sample", kBall, "--rate", "24"});
  ASSERT_EQ(grid.code, 0) << grid.err;
  EXPECT_EQ(lines_of(grid.out).size(), 49u);
  const Outcome part =
      run_cli({"anim", "sample", kBall, "--rate", "10", "--from", "0.5", "--to", "1.05"});
  const auto part_lines = lines_of(part.out);
  ASSERT_EQ(part_lines.size(), 7u);
  EXPECT_EQ(part_lines.back()["t"], 1.05);
}

TEST(AnimSample, BadArgumentsAndFilesAreOneLineAndExitTwo) {
  const std::vector<std::vector<std::string>> bad{
      {"anim", "sample", kBall},
      {"anim", "sample", kBall, "--times", "0,x"},
      {"anim", "sample", kBall, "--times", "0", "--rate", "5"},
      {"anim", "sample", kBall, "--rate", "-1"},
      {"anim", "sample", "/no/such/clip.json", "--rate", "1"},
      {"anim", "reduce", kBall, "--tolerance", "0", "-o", "/tmp/kinema_never_written.json"},
      {"anim", "reduce", kBall, "--tolerance", "1e-3"},
  };
  for (const auto& args : bad) {
    const Outcome o = run_cli(args);
    EXPECT_EQ(o.code, kExitUsage) << args.back();
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  }
  EXPECT_FALSE(std::filesystem::exists("/tmp/kinema_never_written.json"));
}

TEST(AnimReduce, WritesAReducedClipWithinTolerance) {
  // A dense clip (120 Hz samples of smooth motion) written by the library, reduced by the CLI.
  curve::ClipDesc d;
  d.frame_rate = 120;
  curve::TrackDesc t;
  t.name = "hip.x";
  for (int i = 0; i <= 240; ++i) {
    curve::TrackKey k;
    k.time = i / 120.0;
    k.value = {std::sin(3.0 * k.time)};
    k.interpolation = curve::Interpolation::kLinear;
    t.keys.push_back(k);
  }
  d.tracks.push_back(t);
  const auto dir = std::filesystem::temp_directory_path() / "kinema_anim_reduce_test";
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(io::write_clip_json(dir / "dense.json", d));
  const Outcome o = run_cli({"anim", "reduce", (dir / "dense.json").string(), "--tolerance", "1e-4",
                             "-o", (dir / "reduced.json").string()});
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.out.find("241 keys ->"), std::string::npos) << o.out;
  const auto reduced = io::read_clip_json(dir / "reduced.json").value();
  EXPECT_LT(reduced.tracks()[0].times().size(), 30u);
  for (const curve::TrackKey& k : t.keys) {
    double v = 0;
    reduced.evaluate(k.time, {&v, 1});
    EXPECT_NEAR(v, k.value[0], 1e-4);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace kinema::cli

namespace kinema::cli {
namespace {

TEST(PathFrames, PrintsOneFramePerLineWithTheExactKeys) {
  const std::string file = kinema::test::source_dir().string() + "/examples/paths/two_circles.json";
  const Outcome o = run_cli({"path", "frames", file, "--samples", "11"});
  ASSERT_EQ(o.code, 0) << o.err;
  const auto lines = lines_of(o.out);
  ASSERT_EQ(lines.size(), 11u);
  for (const auto& line : lines) {
    std::vector<std::string> keys;
    for (const auto& [k, v] : line.items()) keys.push_back(k);
    EXPECT_EQ(keys, (std::vector<std::string>{"flags", "position", "rotation", "s",
                                              "u"}));  // nlohmann sorts
    EXPECT_EQ(line["rotation"].size(), 4u);
    double norm = 0;
    for (const auto& c : line["rotation"]) norm += c.get<double>() * c.get<double>();
    EXPECT_NEAR(norm, 1.0, 1e-12);
  }
  EXPECT_EQ(lines[5]["flags"], (nlohmann::json{"curvature_jump", "flip"}));  // the join, halfway
  EXPECT_NEAR(lines.back()["s"].get<double>(), 5.0 * math::kPi, 1e-9);
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"path", "frames", file, "--samples", "1"}, {"path", "frames", "/no/such.json"}}) {
    const Outcome bad = run_cli(args);
    EXPECT_EQ(bad.code, kExitUsage);
    EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  }
}

// On the bundled unit icosphere the three methods join (1, 0, 0) to (0, 0, 1); the geodesic is the
// shortest and close to the great circle's π/2 (the mesh is inscribed, so slightly shorter).
TEST(PathSurface, PrintsPointsWithNormalsAndTheTotalLength) {
  const std::string mesh = kinema::test::source_dir().string() + "/examples/meshes/icosphere.ply";
  double geodesic = 0.0, plane = 0.0;
  for (const char* method : {"geodesic", "plane", "valley"}) {
    const Outcome o =
        run_cli({"path", "surface", mesh, "--from", "1,0,0", "--to", "0,0,1", "--method", method});
    ASSERT_EQ(o.code, 0) << method << ": " << o.err;
    const auto lines = lines_of(o.out);
    ASSERT_GE(lines.size(), 3u);
    const auto& summary = lines.back();
    EXPECT_EQ(summary["method"], method);
    EXPECT_EQ(summary["points"].get<std::size_t>(), lines.size() - 1);
    const double length = summary["length"].get<double>();
    EXPECT_NEAR(lines[lines.size() - 2]["s"].get<double>(), length, 1e-12);
    for (std::size_t i = 0; i + 1 < lines.size(); ++i) {
      std::vector<std::string> keys;
      for (const auto& [k, v] : lines[i].items()) keys.push_back(k);
      EXPECT_EQ(keys, (std::vector<std::string>{"normal", "position", "rotation", "s"}));
      math::Vec3 p(lines[i]["position"][0].get<double>(), lines[i]["position"][1].get<double>(),
                   lines[i]["position"][2].get<double>());
      EXPECT_NEAR(p.norm(), 1.0, 0.02);  // on the sphere mesh
    }
    if (std::string(method) == "geodesic") geodesic = length;
    if (std::string(method) == "plane") plane = length;
  }
  EXPECT_NEAR(geodesic, math::kPi / 2, 0.02);
  EXPECT_LT(geodesic, math::kPi / 2);
  EXPECT_LE(geodesic, plane + 1e-12);
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"path", "surface", mesh, "--from", "1,0", "--to", "0,0,1"},
           {"path", "surface", mesh, "--from", "1,0,0", "--to", "0,0,1", "--method", "straight"},
           {"path", "surface", "/no/such.obj", "--from", "1,0,0", "--to", "0,0,1"},
           {"path", "surface", mesh + ".stl", "--from", "1,0,0", "--to", "0,0,1"}}) {
    const Outcome bad = run_cli(args);
    EXPECT_EQ(bad.code, kExitUsage);
    EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  }
}

}  // namespace
}  // namespace kinema::cli
