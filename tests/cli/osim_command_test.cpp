// `kinema osim info`, in process: the test model's text and JSON summaries, a broken file's
// one-line error, and (with ../shared/data) the scaled gait2354 model.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "kinema_test/cli_runner.hpp"
#include "kinema_test/paths.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/core/file.hpp"

namespace kinema::cli {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

fs::path test_model() { return test::source_dir() / "tests" / "data" / "osim" / "test_leg.osim"; }

TEST(OsimCommand, InfoPrintsBodiesJointsCoordinatesAndMarkers) {
  const auto r = run_cli({"osim", "info", test_model().string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_NE(r.out.find("model 'test_leg', 11 bodies (ground included, 23.600 kg), 10 joints, 21 "
                       "coordinates, 1 couplers, 6 markers"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("  knee             CustomJoint    thigh -> shank\n"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("    translation1  knee_angle (1, 0, 0) SimmSpline x 1.1\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("  hip_flexion        rotational    [-114.59 deg, 114.59 deg] default "
                       "0.00 deg clamped\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("  pelvis_ty          translational [-1.0000 m, 2.0000 m] default 1.0000 m"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("coupler patella_follows_knee: patella_angle = 0.5 x "
                       "PolynomialFunction(knee_angle)"),
            std::string::npos)
      << r.out;
  EXPECT_NE(
      r.out.find("  ANKLE            /jointset/ankle/shank_offset (0.0000, 0.0000, 0.0500) m"),
      std::string::npos)
      << r.out;
}

TEST(OsimCommand, InfoJsonHoldsTheSameModel) {
  const auto r = run_cli({"osim", "info", test_model().string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["name"], "test_leg");
  ASSERT_EQ(doc["bodies"].size(), 11U);
  EXPECT_DOUBLE_EQ(doc["mass_kg"].get<double>(), 23.6);
  ASSERT_EQ(doc["joints"].size(), 10U);
  EXPECT_EQ(doc["joints"][0]["name"], "ground_pelvis");
  EXPECT_EQ(doc["joints"][0]["type"], "FreeJoint");
  const auto& coordinates = doc["coordinates"];
  ASSERT_EQ(coordinates.size(), 21U);
  const auto knee = std::find_if(coordinates.begin(), coordinates.end(),
                                 [](const auto& c) { return c["name"] == "knee_angle"; });
  ASSERT_NE(knee, coordinates.end());
  EXPECT_EQ((*knee)["motion"], "rotational");
  EXPECT_DOUBLE_EQ((*knee)["range"][0].get<double>(), -2.0);
  EXPECT_DOUBLE_EQ((*knee)["range"][1].get<double>(), 0.2);
  const auto shoulder = std::find_if(coordinates.begin(), coordinates.end(),
                                     [](const auto& c) { return c["name"] == "shoulder_x"; });
  ASSERT_NE(shoulder, coordinates.end());
  EXPECT_DOUBLE_EQ((*shoulder)["range"][1].get<double>(), 3.141592653589793);  // OpenSim's default
  ASSERT_EQ(doc["markers"].size(), 6U);
  EXPECT_EQ(doc["markers"][0]["fixed"], true);
  EXPECT_EQ(doc["markers"][3]["body"], "shank");
  EXPECT_EQ(doc["couplers"][0]["dependent"], "patella_angle");
}

TEST(OsimCommand, ABrokenModelIsOneLineOnStderr) {
  const fs::path dir = test::binary_dir() / "test-output" / "cli-osim";
  fs::create_directories(dir);
  const fs::path file = dir / "old.osim";
  ASSERT_TRUE(core::write_file_atomic(
      file,
      "<?xml version=\"1.0\"?>\n<OpenSimDocument Version=\"20302\">\n<Model/>\n"
      "</OpenSimDocument>\n"));
  const auto r = run_cli({"osim", "info", file.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "kinema osim info: " + file.string() +
                       ":2: <OpenSimDocument Version=\"20302\"> is an OpenSim format before 3.0; "
                       "kinema reads 3.x and 4.x models (Version 30000 and later): open and save "
                       "the model in OpenSim 4 to convert it\n");
  EXPECT_TRUE(r.out.empty());
  const auto missing = run_cli({"osim", "info"});
  EXPECT_EQ(missing.code, 2);
}

TEST(OsimCommandSharedData, InfoOnTheScaledGait2354Model) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const fs::path model =
      data / "opensim" / "gait2354_subject01_walk" / "reference" / "subject01_simbody.osim";
  const auto r = run_cli({"osim", "info", model.string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["name"], "subject01");
  EXPECT_EQ(doc["joints"].size(), 12U);
  EXPECT_EQ(doc["coordinates"].size(), 23U);
  EXPECT_EQ(doc["markers"].size(), 39U);
  // The knee's range as in the file: −120° to 10°.
  const auto& coordinates = doc["coordinates"];
  const auto knee = std::find_if(coordinates.begin(), coordinates.end(),
                                 [](const auto& c) { return c["name"] == "knee_angle_r"; });
  ASSERT_NE(knee, coordinates.end());
  EXPECT_DOUBLE_EQ((*knee)["range"][0].get<double>(), -2.0943950999999998);
  EXPECT_DOUBLE_EQ((*knee)["range"][1].get<double>(), 0.17453293);
}

}  // namespace
}  // namespace kinema::cli
