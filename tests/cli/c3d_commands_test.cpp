// `kinema c3d info`, `kinema c3d analog` and `kinema convert` for marker files, on real C3D files.
#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "kinema_test/cli_runner.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/core/file.hpp"
#include "kinema/io/c3d.hpp"
#include "kinema/io/trc.hpp"

namespace {

using kinema::test::run_cli;
using nlohmann::json;

TEST(C3dCommands, InfoJsonHasTheDocumentedKeys) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto r = run_cli(
      {"c3d", "info", "--json", (data / "c3d/c3d_org_samples/sample01/Eb015vr.c3d").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const json doc = json::parse(r.out);
  EXPECT_EQ(doc["processor"], "dec");
  EXPECT_EQ(doc["storage"], "float");
  EXPECT_EQ(doc["points"]["count"], 26);
  EXPECT_EQ(doc["points"]["frames"], 450);
  EXPECT_EQ(doc["points"]["first_frame"], 1);
  EXPECT_EQ(doc["points"]["rate"], 50.0);
  EXPECT_EQ(doc["points"]["units"], "mm");
  EXPECT_EQ(doc["points"]["labels"][0], "RFT1");
  EXPECT_EQ(doc["analog"]["count"], 16);
  EXPECT_EQ(doc["analog"]["rate"], 200.0);
  EXPECT_EQ(doc["analog"]["samples_per_frame"], 4);
  ASSERT_EQ(doc["events"].size(), 3u);
  EXPECT_EQ(doc["events"][1]["label"], "RHS");
  EXPECT_NEAR(doc["events"][1]["time"].get<double>(), 5.40, 1e-4);
  ASSERT_EQ(doc["force_platforms"].size(), 2u);
  EXPECT_EQ(doc["force_platforms"][0]["type"], 2);
  EXPECT_EQ(doc["force_platforms"][0]["corners"].size(), 4u);
  EXPECT_EQ(doc["force_platforms"][0]["channels"].size(), 6u);
  // Numbers as numbers, CHAR arrays as lists of strings, multi-dimensional arrays nested.
  EXPECT_EQ(doc["parameters"]["POINT:USED"], 26);
  EXPECT_EQ(doc["parameters"]["POINT:UNITS"], "mm");
  EXPECT_EQ(doc["parameters"]["POINT:LABELS"][0], "RFT1");
  EXPECT_EQ(doc["parameters"]["FORCE_PLATFORM:CORNERS"].size(), 2u);     // platforms
  EXPECT_EQ(doc["parameters"]["FORCE_PLATFORM:CORNERS"][0].size(), 4u);  // corners
  EXPECT_EQ(doc["parameters"]["FORCE_PLATFORM:CORNERS"][0][0].size(), 3u);
}

// The ROTATION group of Theia3D's example (ezc3d's test file): 21 bodies at 85 Hz; the labels as
// Kinetics Toolkit's test lists them.
TEST(C3dCommands, InfoJsonHasTheRotations) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  auto r = run_cli(
      {"c3d", "info", "--json", (data / "c3d/ezc3d_testfiles/C3DRotationExample.c3d").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const json doc = json::parse(r.out);
  EXPECT_EQ(doc["rotations"]["count"], 21);
  EXPECT_EQ(doc["rotations"]["rate"], 85.0);
  ASSERT_EQ(doc["rotations"]["labels"].size(), 21u);
  EXPECT_EQ(doc["rotations"]["labels"][0], "worldbody_4X4");
  EXPECT_EQ(doc["rotations"]["labels"][11], "l_clavicle_4X4");
  EXPECT_EQ(doc["rotations"]["labels"][20], "head_4X4");
  EXPECT_EQ(doc["points"]["frames"], 340);
  // A file without a ROTATION group: the key is there, with no bodies.
  r = run_cli(
      {"c3d", "info", "--json", (data / "c3d/c3d_org_samples/sample01/Eb015pi.c3d").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const json plain = json::parse(r.out);
  EXPECT_EQ(plain["rotations"]["count"], 0);
  EXPECT_TRUE(plain["rotations"]["labels"].empty());
}

TEST(C3dCommands, AnalogCsvHasTheLabelsThenOneRowPerSample) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto out = std::filesystem::path(testing::TempDir()) / "eb015pi_analog.csv";
  const auto r =
      run_cli({"c3d", "analog", (data / "c3d/c3d_org_samples/sample01/Eb015pi.c3d").string(), "-o",
               out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto text = kinema::core::read_file(out);
  ASSERT_TRUE(text.has_value());
  EXPECT_TRUE(text->starts_with("FX1,FY1,FZ1,MX1,MY1,MZ1,CH7,CH8,"));
  EXPECT_EQ(std::count(text->begin(), text->end(), '\n'), 1 + 450 * 4);
  // BTK: analog 0, samples 0 and 1.
  const auto second = text->substr(text->find('\n') + 1);
  EXPECT_NEAR(std::stod(second), -26.6599, 1e-3);
  EXPECT_NEAR(std::stod(second.substr(second.find('\n') + 1)), -25.8, 1e-4);
}

TEST(C3dCommands, ConvertC3dToTrcAndBackKeepsTheMarkers) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto dir = std::filesystem::path(testing::TempDir());
  const auto source = data / "c3d/cmu_mocaprecovery/85_12.c3d";
  const auto trc = dir / "85_12.trc";
  const auto c3d = dir / "85_12_integer.c3d";
  auto r = run_cli({"convert", source.string(), "-o", trc.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_cli({"convert", trc.string(), "-o", c3d.string(), "--integer"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto original = kinema::io::read_c3d(source);
  const auto text = kinema::io::read_trc(trc);
  const auto back = kinema::io::read_c3d(c3d);
  ASSERT_TRUE(original && text && back);
  EXPECT_EQ(text->units, "mm");
  EXPECT_EQ(back->storage, kinema::io::C3dStorage::kInteger);
  EXPECT_EQ(back->point_labels, original->point_labels);
  ASSERT_EQ(back->points.size(), original->points.size());
  for (std::size_t i = 0; i < back->points.size(); ++i) {
    ASSERT_EQ(back->points[i].hasNaN(), original->points[i].hasNaN()) << i;
    if (!back->points[i].hasNaN()) {  // TRC's 5 decimals, then the integer scale
      ASSERT_LE((back->points[i] - original->points[i]).cwiseAbs().maxCoeff(),
                0.5 * back->point_scale + 1e-5)
          << i;
    }
  }
}

TEST(C3dCommands, BadInputIsOneLineAndExitTwo) {
  const auto dir = std::filesystem::path(testing::TempDir());
  const auto junk = dir / "junk.c3d";
  ASSERT_TRUE(kinema::core::write_file_atomic(junk, std::string(600, 'x')).has_value());
  auto r = run_cli({"c3d", "info", junk.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "kinema c3d info: " + junk.string() +
                       ": byte 1: not a C3D file: its second byte is 120, not 80\n");
  r = run_cli({"convert", junk.string(), "-o", (dir / "out.bvh").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("marker input converts to .c3d or .trc"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.bvh"));
}

}  // namespace
