// `kinema trc info` and `kinema trc convert`, in process: strict by default, --tolerant for
// files whose counts disagree (a synthetic one here, BTK's Gait.trc from ../shared/data).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "kinema_test/cli_runner.hpp"
#include "kinema_test/paths.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/core/file.hpp"
#include "kinema/io/trc.hpp"

namespace kinema::cli {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

fs::path scratch(const std::string& name) {
  const fs::path dir = kinema::test::binary_dir() / "test-output" / "cli-trc";
  fs::create_directories(dir);
  return dir / name;
}

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// Announces 3 markers, names 1, and its second row carries a second marker's columns.
constexpr const char* kDisagreeing =
    "PathFileType\t4\t(X/Y/Z)\tbad.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
    "50\t50\t2\t3\tmm\n"
    "Frame#\tTime\tHEAD\t\t\n"
    "\t\tX1\tY1\tZ1\n"
    "\n"
    "1\t0.00\t1\t2\t3\n"
    "2\t0.02\t4\t5\t6\t70\t80\t90\n";

TEST(TrcCommands, StrictRefusesDisagreeingCountsAndTolerantNamesTheColumns) {
  const fs::path file = scratch("disagreeing.trc");
  ASSERT_TRUE(core::write_file_atomic(file, kDisagreeing));
  const auto strict = run_cli({"trc", "info", file.string()});
  EXPECT_EQ(strict.code, 2);
  EXPECT_EQ(lines(strict.err), 1) << strict.err;
  EXPECT_NE(strict.err.find(":4:"), std::string::npos) << strict.err;
  EXPECT_NE(strict.err.find("NumMarkers says 3 but the name row has 1"), std::string::npos);
  const auto text = run_cli({"trc", "info", file.string(), "--tolerant"});
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("2 markers, 2 frames at 50 Hz (0 s to 0.02 s), unit mm"),
            std::string::npos)
      << text.out;
  EXPECT_NE(text.out.find("unnamed_2: seen in 50.0 % of frames"), std::string::npos) << text.out;
  ASSERT_EQ(lines(text.err), 1) << text.err;
  EXPECT_EQ(
      text.err.rfind("kinema trc info: warning: " + file.string() + ":4: NumMarkers says 3", 0), 0U)
      << text.err;
  const auto json = run_cli({"trc", "info", file.string(), "--tolerant", "--json"});
  ASSERT_EQ(json.code, 0) << json.err;
  const auto doc = nlohmann::json::parse(json.out);
  EXPECT_EQ(doc["markers"], 2);
  EXPECT_EQ(doc["frames"], 2);
  EXPECT_EQ(doc["units"], "mm");
  EXPECT_EQ(doc["marker_list"][1]["name"], "unnamed_2");
  EXPECT_EQ(doc["marker_list"][0]["seen"], 1.0);
  EXPECT_EQ(doc["marker_list"][1]["seen"], 0.5);
  ASSERT_EQ(doc["warnings"].size(), 1U);
  EXPECT_NE(doc["warnings"][0].get<std::string>().find("unnamed_2"), std::string::npos);

  // convert: strict refuses too; tolerant writes a consistent file, here in metres.
  const fs::path out = scratch("consistent.trc");
  fs::remove(out);
  EXPECT_EQ(run_cli({"trc", "convert", file.string(), "-o", out.string()}).code, 2);
  EXPECT_FALSE(fs::exists(out));
  const auto converted = run_cli({"trc", "convert", file.string(), "-o", out.string(), "--tolerant",
                                  "--units", "m", "--decimals", "6"});
  ASSERT_EQ(converted.code, 0) << converted.err;
  EXPECT_EQ(converted.out, out.string() + ": 2 markers, 2 frames at 50 Hz, unit m\n");
  const auto back = io::read_trc(out);
  ASSERT_TRUE(back) << back.error().to_string();
  EXPECT_EQ(back->units, "m");
  EXPECT_EQ(back->trajectories.markers, (std::vector<std::string>{"HEAD", "unnamed_2"}));
  EXPECT_NEAR(back->trajectories.at(1, 1).y(), 0.080, 1e-12);
  EXPECT_FALSE(back->trajectories.at(0, 1).allFinite());
  const auto bad_unit = run_cli(
      {"trc", "convert", file.string(), "-o", out.string(), "--units", "furlong", "--tolerant"});
  EXPECT_EQ(bad_unit.code, 2);
  EXPECT_EQ(lines(bad_unit.err), 1);
  EXPECT_NE(bad_unit.err.find("--units must be mm, cm, m, in or ft"), std::string::npos);
}

TEST(TrcCommands, GaitConvertsTolerantToAFileAStrictReaderTakes) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const fs::path gait = data / "trc" / "btk_trc_samples" / "Gait.trc";
  const fs::path out = scratch("gait.trc");
  const auto converted =
      run_cli({"trc", "convert", gait.string(), "-o", out.string(), "--tolerant"});
  ASSERT_EQ(converted.code, 0) << converted.err;
  EXPECT_NE(converted.err.find("warning: "), std::string::npos);
  EXPECT_NE(converted.out.find("105 markers, 487 frames at 100 Hz, unit mm"), std::string::npos)
      << converted.out;
  const auto info = run_cli({"trc", "info", out.string(), "--json"});
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_TRUE(info.err.empty()) << info.err;
  const auto doc = nlohmann::json::parse(info.out);
  EXPECT_EQ(doc["markers"], 105);
  EXPECT_EQ(doc["marker_list"][0]["name"], "R.Shoulder");
  EXPECT_EQ(doc["marker_list"][104]["name"], "unnamed_105");
  // Same values as the tolerant read of the original, at its five decimals of millimetres.
  const auto original = io::read_trc(gait, {.tolerant = true}).value();
  const auto back = io::read_trc(out).value();
  ASSERT_EQ(back.trajectories.positions.size(), original.trajectories.positions.size());
  for (std::size_t i = 0; i < back.trajectories.positions.size(); ++i) {
    const auto& a = original.trajectories.positions[i];
    const auto& b = back.trajectories.positions[i];
    ASSERT_EQ(a.allFinite(), b.allFinite()) << i;
    if (a.allFinite()) {
      EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 0.5e-8 + 1e-15) << i;
    }
  }
}

}  // namespace
}  // namespace kinema::cli
