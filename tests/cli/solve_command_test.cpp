// `kinema mocap solve`, in process: a simulated take of the bundled walk (blobs, 8 cameras, the
// full marker set, 2 mm skin jitter) solved from its frames to a moving skeleton — the files, the
// skeleton's frame count, the report's skeleton section against the take's truth, the feet on
// the floor — and its one-line errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "kinema_test/cli_runner.hpp"
#include "kinema_test/paths.hpp"
#include "kinema_test/reduced.hpp"

#include "kinema/io/bvh.hpp"

namespace kinema::cli {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

const std::string kWalk = (test::source_dir() / "examples/motions/cmu_walk.bvh").string();

fs::path scratch(const char* name) {
  const fs::path dir = test::binary_dir() / "solve_command_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  return dir;
}

TEST(MocapSolve, FilmsTheWalkAndSolvesItToASkeleton) {
  // The whole optical pipeline and two fits: a minute under the sanitizers' 35× (Release only).
  if (test::reduced()) GTEST_SKIP() << "Release only (KINEMA_TEST_REDUCED): the full pipeline";
  const fs::path take = scratch("take");
  auto sim = run_cli({"mocap", "simulate", "--motion", kWalk, "--frames", "0:160", "--wand-frames",
                      "300", "--lframe-frames", "60", "--seed", "4", "-o", take.string()});
  ASSERT_EQ(sim.code, 0) << sim.err;
  const fs::path out = scratch("out");
  auto r = run_cli({"mocap", "solve", take.string(), "--skeleton", kWalk, "-o", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f :
       {"skeleton.bvh", "markers.trc", "points.trc", "cameras.json", "report.json"}) {
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  }
  auto bvh = io::read_bvh(out / "skeleton.bvh");
  ASSERT_TRUE(bvh) << bvh.error().to_string();
  EXPECT_EQ(bvh->frame_count, 160U);
  const auto report = nlohmann::json::parse(r.out);
  ASSERT_TRUE(report.contains("skeleton")) << r.out;
  const auto& s = report["skeleton"];
  std::printf("[ solve ] studio walk, 160 frames from blobs: %s\n", s.dump().c_str());
  EXPECT_EQ(s["joints"], 24);
  // Measured: MPJPE about 25 mm mean, bones 10 mm (the labelling names 90 % of the samples
  // right on this take: its wrong names pull the fit; docs/mocap.md).
  EXPECT_LT(s["mpjpe_mm"]["mean"].get<double>(), 40.0);
  EXPECT_LT(s["bone_length_error_mm"]["mean"].get<double>(), 20.0);
  EXPECT_LT(s["floor_penetration_mm"]["max"].get<double>(), 1.0);
}

TEST(MocapSolve, ErrorsAreOneLine) {
  const fs::path out = scratch("bad");
  auto missing = run_cli(
      {"mocap", "solve", (test::binary_dir() / "no_such_take").string(), "-o", out.string()});
  EXPECT_EQ(missing.code, 2);
  EXPECT_EQ(std::count(missing.err.begin(), missing.err.end(), '\n'), 1) << missing.err;
  auto floor = run_cli({"mocap", "solve", "x", "--floor", "low", "-o", out.string()});
  EXPECT_EQ(floor.code, 2);
  EXPECT_NE(floor.err.find("--floor"), std::string::npos) << floor.err;
  auto unit = run_cli({"mocap", "solve", "x", "--skeleton", kWalk, "--skeleton-unit", "furlong",
                       "-o", out.string()});
  EXPECT_EQ(unit.code, 2);
  EXPECT_NE(unit.err.find("--skeleton-unit"), std::string::npos) << unit.err;
  EXPECT_FALSE(fs::exists(out / "skeleton.bvh"));
}

}  // namespace
}  // namespace kinema::cli
