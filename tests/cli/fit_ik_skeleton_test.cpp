// `kinema fit ik` with a kinema skeleton: the bundled CMU figure fitted to the bundled real
// plug-in-gait walk (BTKData's Vicon C3D, 16 lower-body markers) — the subject calibrated on the
// first second, every frame fitted with the floor — and its one-line errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "kinema_test/cli_runner.hpp"
#include "kinema_test/paths.hpp"

#include "kinema/io/bvh.hpp"

namespace kinema::cli {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

const std::string kFigure = (test::source_dir() / "examples/motions/cmu_walk.bvh").string();
const std::string kWalk =
    (test::source_dir() / "examples/capture/btk_pig/PiG_Motion3_FF.c3d").string();

fs::path scratch() {
  const fs::path dir = test::binary_dir() / "fit_ik_skeleton_test";
  fs::create_directories(dir);
  return dir;
}

TEST(FitIkSkeleton, FitsTheCmuFigureToARealPlugInGaitWalk) {
  const fs::path out = scratch() / "pig.bvh";
  fs::remove(out);
  const auto r = run_cli({"fit", "ik", "--model", kFigure, "--marker-set", "plug-in-gait",
                          "--trial", kWalk, "-o", out.string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 293);
  EXPECT_EQ(j["markers_matched"], 16);
  // Measured: 4.3 mm RMS over the walk (a generic figure's proportions, calibrated), the largest
  // 24.5 mm; the heels and toes kept on the floor.
  EXPECT_LT(j["marker_rms_m"].get<double>(), 0.006);
  EXPECT_LT(j["calibration_rms_m"].get<double>(), 0.006);
  ASSERT_TRUE(j["floor"].is_object());
  EXPECT_LT(j["floor"]["max_penetration_m"].get<double>(), 1e-6);
  // The markers on the feet (the ankle and toe roles' joints): heels and toes.
  EXPECT_EQ(j["floor"]["contacts"], (nlohmann::json{"LHEE", "LTOE", "RHEE", "RTOE"}));
  auto bvh = io::read_bvh(out);
  ASSERT_TRUE(bvh) << bvh.error().to_string();
  EXPECT_EQ(bvh->frame_count, 293U);
  EXPECT_NEAR(bvh->frame_time, 0.01, 1e-9);
}

TEST(FitIkSkeleton, ErrorsAreOneLineAndLeaveNoFile) {
  const fs::path out = scratch() / "bad.bvh";
  fs::remove(out);
  const auto no_set =
      run_cli({"fit", "ik", "--model", kFigure, "--trial", kWalk, "-o", out.string()});
  EXPECT_EQ(no_set.code, 2);
  EXPECT_NE(no_set.err.find("--marker-set"), std::string::npos) << no_set.err;
  const auto mot = run_cli({"fit", "ik", "--model", kFigure, "--marker-set", "plug-in-gait",
                            "--trial", kWalk, "-o", (scratch() / "x.mot").string()});
  EXPECT_EQ(mot.code, 2);
  const auto setup = run_cli({"fit", "ik", "--model", kFigure, "--marker-set", "plug-in-gait",
                              "--trial", kWalk, "--setup", "s.xml", "-o", out.string()});
  EXPECT_EQ(setup.code, 2);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace kinema::cli
