// `kinema mocap fill` and `kinema mocap filter`, in process: TRC and C3D in and out, the JSON
// summaries, outputs equal to the library's, and one-line errors with exit code 2.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>

#include "kinema_test/cli_runner.hpp"
#include "kinema_test/paths.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/io/c3d.hpp"
#include "kinema/io/trc.hpp"
#include "kinema/mocap/track/fill.hpp"
#include "kinema/mocap/track/filter.hpp"

namespace kinema::cli {
namespace {

namespace fs = std::filesystem;
using test::run_cli;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

fs::path scratch(const std::string& name) {
  const fs::path dir = kinema::test::binary_dir() / "test-output" / "cli-fill-filter";
  fs::create_directories(dir);
  return dir / name;
}

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// Four markers of a rigid body moving for 2 s at 60 Hz (mm in the file); marker D misses frames
// 40–59 in the gapped copy.
mocap::MarkerTrajectories body_take() {
  mocap::MarkerTrajectories t = mocap::make_trajectories({"A", "B", "C", "D"}, 120, 60.0);
  const std::vector<math::Vec3> body{{0.1, 0, 0}, {0, 0.12, 0}, {0, 0, 0.09}, {0.05, 0.05, 0.05}};
  for (std::size_t f = 0; f < 120; ++f) {
    const double s = static_cast<double>(f) / 60.0;
    const Eigen::AngleAxisd turn(1.1 * s, math::Vec3(0.3, 0.5, 0.8).normalized());
    const math::Vec3 origin(0.8 * s, 0.2 * std::sin(4 * s), 1.0);
    for (std::size_t m = 0; m < 4; ++m) t.at(f, m) = origin + turn * body[m];
  }
  return t;
}

fs::path gapped_trc(const std::string& name) {
  mocap::MarkerTrajectories t = body_take();
  for (std::size_t f = 40; f < 60; ++f) t.at(f, 3) = math::Vec3(kNaN, kNaN, kNaN);
  io::TrcData trc = io::trc_of(t, name);
  trc.units = "mm";
  const fs::path file = scratch(name);
  EXPECT_TRUE(io::write_trc(file, trc));
  return file;
}

TEST(FillCommand, FillsATrcAndSaysHow) {
  const fs::path in = gapped_trc("gapped.trc");
  const fs::path out = scratch("filled.trc");
  const auto r = run_cli({"mocap", "fill", in.string(), "-o", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["gaps"], 1);
  EXPECT_EQ(doc["filled"], 1);
  // auto: on a rigid body the rigid fill validates better than PCA beside the gap, and is exact
  // (to the file's 5 decimals of a mm).
  EXPECT_EQ(doc["by_method"]["rigid"], 1);
  EXPECT_EQ(doc["by_method"]["linear"], 0);
  EXPECT_TRUE(doc["unfilled"].empty());
  const auto filled = io::read_trc(out);
  ASSERT_TRUE(filled) << filled.error().message;
  EXPECT_EQ(filled->units, "mm");
  const mocap::MarkerTrajectories truth = body_take();
  for (std::size_t f = 40; f < 60; ++f)
    EXPECT_LT((filled->trajectories.at(f, 3) - truth.at(f, 3)).norm(), 1e-7) << f;
  const auto pca = run_cli({"mocap", "fill", in.string(), "-o", out.string(), "--method", "pca"});
  ASSERT_EQ(pca.code, 0) << pca.err;
  EXPECT_EQ(nlohmann::json::parse(pca.out)["by_method"]["pca"], 1);
  const auto by_pca = io::read_trc(out);
  ASSERT_TRUE(by_pca);
  for (std::size_t f = 40; f < 60; ++f)
    EXPECT_LT((by_pca->trajectories.at(f, 3) - truth.at(f, 3)).norm(), 0.002) << f;
}

TEST(FillCommand, MaxGapLeavesLongGapsAndSaysWhy) {
  const fs::path in = gapped_trc("gapped_max.trc");
  const fs::path out = scratch("unfilled.trc");
  const auto r = run_cli(
      {"mocap", "fill", in.string(), "-o", out.string(), "--method", "linear", "--max-gap", "10"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["filled"], 0);
  ASSERT_EQ(doc["unfilled"].size(), 1U);
  EXPECT_EQ(doc["unfilled"][0]["marker"], "D");
  EXPECT_EQ(doc["unfilled"][0]["first"], 40);
  EXPECT_EQ(doc["unfilled"][0]["frames"], 20);
  EXPECT_EQ(doc["unfilled"][0]["reason"],
            "20 frames: longer than the longest gap filled (10 frames)");
  const auto kept = io::read_trc(out);
  ASSERT_TRUE(kept);
  EXPECT_FALSE(kept->trajectories.at(45, 3).allFinite());
}

TEST(FillCommand, C3dInAndOutKeepsTheFileAndMarksFilledSamples) {
  mocap::MarkerTrajectories t = body_take();
  for (std::size_t f = 40; f < 60; ++f) t.at(f, 3) = math::Vec3(kNaN, kNaN, kNaN);
  const fs::path in = scratch("gapped.c3d");
  ASSERT_TRUE(io::write_c3d(in, io::c3d_of(t, "mm")));
  const fs::path out = scratch("filled.c3d");
  const auto r = run_cli({"mocap", "fill", in.string(), "-o", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto c3d = io::read_c3d(out);
  ASSERT_TRUE(c3d) << c3d.error().message;
  EXPECT_EQ(c3d->point_units, "mm");
  ASSERT_EQ(c3d->point_count(), 4U);
  EXPECT_TRUE(c3d->point(50, 3).allFinite());
  EXPECT_EQ(c3d->residuals[50 * 4 + 3], 0.0F);
  const mocap::MarkerTrajectories truth = body_take();
  EXPECT_LT((c3d->point(50, 3) / 1000.0 - truth.at(50, 3)).norm(), 0.002);
  // C3D in, TRC out (in the C3D's unit).
  const fs::path trc = scratch("filled_from_c3d.trc");
  ASSERT_EQ(run_cli({"mocap", "fill", in.string(), "-o", trc.string()}).code, 0);
  const auto read = io::read_trc(trc);
  ASSERT_TRUE(read);
  EXPECT_EQ(read->units, "mm");
  EXPECT_TRUE(read->trajectories.at(50, 3).allFinite());
}

TEST(FillCommand, ErrorsAreOneLine) {
  const fs::path in = gapped_trc("gapped_err.trc");
  const auto bad =
      run_cli({"mocap", "fill", in.string(), "-o", scratch("x.trc").string(), "--method", "cubic"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(bad.err,
            "kinema mocap fill: unknown fill method 'cubic' (auto, linear, spline, pattern, rigid "
            "or pca)\n");
  const auto missing =
      run_cli({"mocap", "fill", scratch("absent.trc").string(), "-o", scratch("x.trc").string()});
  EXPECT_EQ(missing.code, 2);
  EXPECT_EQ(lines(missing.err), 1) << missing.err;
  const auto ext = run_cli({"mocap", "fill", in.string(), "-o", scratch("x.csv").string()});
  EXPECT_EQ(ext.code, 2);
  EXPECT_NE(ext.err.find("the output must be a .trc or .c3d file"), std::string::npos) << ext.err;
}

TEST(FilterCommand, LowpassEqualsTheLibraryAndSkipsNothingLongEnough) {
  const fs::path in = gapped_trc("to_filter.trc");
  const fs::path out = scratch("lowpassed.trc");
  const auto r = run_cli(
      {"mocap", "filter", in.string(), "-o", out.string(), "--lowpass", "6", "--order", "4"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["runs"], 5);  // A, B, C one run each; D two
  EXPECT_EQ(doc["filtered"], 5);
  EXPECT_EQ(doc["method"], "butterworth order 4 at 6 Hz (zero lag)");
  auto expected = io::read_trc(in);
  ASSERT_TRUE(expected);
  ASSERT_TRUE(mocap::lowpass_filter(expected->trajectories, {.cutoff_hz = 6.0, .order = 4}));
  const auto got = io::read_trc(out);
  ASSERT_TRUE(got);
  for (std::size_t i = 0; i < got->trajectories.positions.size(); ++i) {
    const math::Vec3& a = got->trajectories.positions[i];
    const math::Vec3& b = expected->trajectories.positions[i];
    if (!b.allFinite()) {
      EXPECT_FALSE(a.allFinite());
      continue;
    }
    EXPECT_LT((a - b).norm(), 1e-8);  // the file's 5 decimals of a mm
  }
  for (const char* flag : {"--gcv", "--kalman"}) {
    const auto s = run_cli({"mocap", "filter", in.string(), "-o", out.string(), flag});
    ASSERT_EQ(s.code, 0) << flag << ": " << s.err;
    EXPECT_EQ(nlohmann::json::parse(s.out)["filtered"], 5) << flag;
  }
}

TEST(FilterCommand, ErrorsAreOneLine) {
  const fs::path in = gapped_trc("to_filter_err.trc");
  const fs::path out = scratch("x.trc");
  const auto none = run_cli({"mocap", "filter", in.string(), "-o", out.string()});
  EXPECT_EQ(none.code, 2);
  EXPECT_EQ(none.err, "kinema mocap filter: choose one filter: --lowpass HZ, --gcv or --kalman\n");
  const auto two =
      run_cli({"mocap", "filter", in.string(), "-o", out.string(), "--gcv", "--kalman"});
  EXPECT_EQ(two.code, 2);
  EXPECT_EQ(lines(two.err), 1);
  const auto nyquist =
      run_cli({"mocap", "filter", in.string(), "-o", out.string(), "--lowpass", "30"});
  EXPECT_EQ(nyquist.code, 2);
  EXPECT_EQ(lines(nyquist.err), 1) << nyquist.err;
  EXPECT_NE(nyquist.err.find("Nyquist rate 30 Hz"), std::string::npos) << nyquist.err;
  const auto order = run_cli(
      {"mocap", "filter", in.string(), "-o", out.string(), "--lowpass", "6", "--order", "0"});
  EXPECT_EQ(order.code, 2);
  EXPECT_EQ(order.err, "kinema mocap filter: --order must be 1 to 16, not 0\n");
}

TEST(FillCommand, FillsTheRealGapsOfAPlugInGaitWalk) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const fs::path in = data / "c3d" / "btk_pig" / "PiG_Motion3_FF.c3d";
  const fs::path out = scratch("pig_filled.c3d");
  const auto r = run_cli({"mocap", "fill", in.string(), "-o", out.string(), "--max-gap", "30"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_GT(doc["gaps"].get<int>(), 0);
  EXPECT_GT(doc["filled"].get<int>(), 0);
  // `blended` counts the gaps the library's report says auto mixed from two methods.
  auto original_points = io::read_c3d(in);
  ASSERT_TRUE(original_points);
  auto t = io::trajectories_of(*original_points);
  ASSERT_TRUE(t);
  const auto report = mocap::fill_gaps(*t, {.max_gap = 30});
  ASSERT_TRUE(report);
  std::size_t blended = 0;
  for (const mocap::GapFill& g : report->gaps)
    blended += g.filled() && g.blended_with != mocap::FillMethod::kNone ? 1U : 0U;
  EXPECT_EQ(doc["blended"].get<std::size_t>(), blended);
  EXPECT_EQ(doc["filled"].get<std::size_t>(), report->filled_count());
  const auto filled = io::read_c3d(out);
  ASSERT_TRUE(filled) << filled.error().message;
  const auto original = io::read_c3d(in);
  ASSERT_TRUE(original);
  EXPECT_EQ(filled->point_labels, original->point_labels);
  EXPECT_EQ(filled->analog.size(), original->analog.size());
}

}  // namespace
}  // namespace kinema::cli
