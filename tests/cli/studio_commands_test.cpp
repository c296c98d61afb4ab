// `kinema mocap simulate | detect | reconstruct`: a simulated 8-camera take of the bundled CMU walk
// reconstructed against its ground truth, the image path end to end, and the one-line errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "kinema_test/cli_runner.hpp"
#include "kinema_test/paths.hpp"

#include "kinema/io/observations.hpp"
#include "kinema/io/rig.hpp"
#include "kinema/io/take.hpp"
#include "kinema/io/trc.hpp"

namespace kinema::cli {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

const std::string kWalk = kinema::test::source_dir().string() + "/examples/motions/cmu_walk.bvh";

fs::path scratch_dir(const char* name) {
  const auto dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  return dir;
}

TEST(MocapStudio, ReconstructsASimulatedWalkToASubMillimetre) {
  const fs::path take = scratch_dir("kinema_studio_walk");
  auto sim = run_cli({"mocap", "simulate", "--motion", kWalk, "--rig", "ring:8", "--markers",
                      "full", "--noise", "0.2", "--seed", "3", "-o", take.string()});
  ASSERT_EQ(sim.code, 0) << sim.err;
  const auto summary = nlohmann::json::parse(sim.out);
  EXPECT_EQ(summary["frames"], 278);
  EXPECT_EQ(summary["markers"], 43);
  EXPECT_EQ(summary["cameras"], 8);
  EXPECT_DOUBLE_EQ(summary["length_scale"].get<double>(), 0.056444);
  for (const char* f :
       {"take.json", "cameras.json", "markers.trc", "joints.json", "projections.json",
        "visibility.json", "blobs.json", "calibration/cameras.json", "calibration/wand.json",
        "calibration/lframe.json", "calibration/lframe_observations.json", "scene.glb"})
    EXPECT_TRUE(fs::is_regular_file(take / f)) << f;
  auto manifest = io::read_take_manifest(take / "take.json");
  ASSERT_TRUE(manifest) << manifest.error().to_string();
  EXPECT_EQ(manifest->frames, 278);
  EXPECT_EQ(manifest->cameras.size(), 8u);
  auto truth = io::read_trc(take / "markers.trc");
  ASSERT_TRUE(truth);
  EXPECT_EQ(truth->trajectories.markers.size(), 43u);
  auto projections = io::read_observations_json(take / "projections.json");
  ASSERT_TRUE(projections);
  EXPECT_TRUE(projections->labelled());

  const fs::path out = scratch_dir("kinema_studio_walk_out");
  auto rec = run_cli({"mocap", "reconstruct", take.string(), "-o", out.string()});
  ASSERT_EQ(rec.code, 0) << rec.err;
  const auto report = nlohmann::json::parse(rec.out);
  EXPECT_EQ(report["source"], "blobs.json");
  EXPECT_LT(report["calibration"]["rms_px"].get<double>(), 0.3);
  for (const auto& c : report["cameras"])
    EXPECT_LT(c["position_error_mm"].get<double>(), 4.0) << c.dump();
  const auto& m = report["markers_3d"];
  EXPECT_LE(m["error_mm"]["mean"].get<double>(), 1.0) << m.dump();
  EXPECT_GE(m["completeness"].get<double>(), 0.999) << m.dump();
  EXPECT_LE(m["ghost_rate"].get<double>(), 0.001) << m.dump();
  EXPECT_TRUE(fs::is_regular_file(out / "report.json"));
  auto rig = io::read_rig(out / "cameras.json");
  ASSERT_TRUE(rig);
  EXPECT_EQ(rig->cameras.size(), 8u);
  auto points = io::read_trc(out / "markers.trc");
  ASSERT_TRUE(points);
  EXPECT_EQ(points->trajectories.frame_count(), 278u);
}

TEST(MocapStudio, DetectsAndReconstructsFromRenderedImages) {
  const fs::path take = scratch_dir("kinema_studio_images");
  auto sim = run_cli({"mocap", "simulate", "--motion", kWalk, "--frames", "100:112", "--images",
                      "--wand-frames", "400", "-o", take.string()});
  ASSERT_EQ(sim.code, 0) << sim.err;
  EXPECT_TRUE(fs::is_regular_file(take / "images/cam1/000000.png"));
  EXPECT_TRUE(fs::is_regular_file(take / "images/cam8/000011.png"));
  const fs::path detections = scratch_dir("kinema_studio_detections.json");
  auto det = run_cli({"mocap", "detect", (take / "images").string(), "-o", detections.string()});
  ASSERT_EQ(det.code, 0) << det.err;
  const auto summary = nlohmann::json::parse(det.out);
  EXPECT_EQ(summary["cameras"], 8);
  EXPECT_EQ(summary["frames"], 12);
  auto obs = io::read_observations_json(detections);
  ASSERT_TRUE(obs) << obs.error().to_string();
  EXPECT_FALSE(obs->labelled());

  const fs::path out = scratch_dir("kinema_studio_images_out");
  auto rec = run_cli({"mocap", "reconstruct", take.string(), "-o", out.string()});
  ASSERT_EQ(rec.code, 0) << rec.err;
  const auto report = nlohmann::json::parse(rec.out);
  EXPECT_EQ(report["source"], "images");
  const auto& d = report["detection"];
  EXPECT_GE(d["recall"].get<double>(), 0.995) << d.dump();
  EXPECT_GE(d["precision"].get<double>(), 0.995) << d.dump();
  EXPECT_LE(d["centroid_error_px"]["mean"].get<double>(), 0.05) << d.dump();
  EXPECT_LE(report["markers_3d"]["error_mm"]["mean"].get<double>(), 1.0)
      << report["markers_3d"].dump();
  EXPECT_TRUE(fs::is_regular_file(out / "detections.json"));
}

TEST(MocapStudio, RefusesBadArgumentsInOneLine) {
  const std::string out = scratch_dir("kinema_studio_bad").string();
  const auto expect_usage = [](const std::vector<std::string>& args, const std::string& words) {
    auto r = run_cli(args);
    EXPECT_EQ(r.code, 2) << args.back();
    EXPECT_NE(r.err.find(words), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  };
  expect_usage({"mocap", "simulate", "--motion", kWalk, "--resolution", "big", "-o", out},
               "WIDTHxHEIGHT");
  expect_usage({"mocap", "simulate", "--motion", kWalk, "--rig", "dome:3", "-o", out}, "dome:3");
  expect_usage({"mocap", "simulate", "--motion", kWalk, "--markers", "helen-hayes", "-o", out},
               "built-in sets");
  expect_usage({"mocap", "simulate", "--motion", kWalk, "--frames", "300:400", "-o", out},
               "--frames");
  expect_usage({"mocap", "simulate", "--motion", "/nonexistent.bvh", "-o", out},
               "/nonexistent.bvh");
  expect_usage({"mocap", "detect", "/nonexistent", "-o", out + "/d.json"}, "/nonexistent");
  expect_usage({"mocap", "detect", out, "--background", "mode", "-o", out + "/d.json"},
               "median, running or none");
  expect_usage({"mocap", "reconstruct", "/nonexistent", "-o", out}, "/nonexistent/take.json");
  expect_usage({"mocap", "reconstruct", "/nonexistent", "--merged", "keep", "-o", out},
               "split or drop");
  fs::create_directories(out);
  {
    std::ofstream bad(fs::path(out) / "set.json");
    bad << "{\"markers\": [\n  {\"name\": \"A\"}\n]}\n";
  }
  expect_usage({"mocap", "simulate", "--motion", kWalk, "--markers",
                (fs::path(out) / "set.json").string(), "-o", out},
               "set.json:2:");
  EXPECT_FALSE(fs::exists(fs::path(out) / "take.json"));
}

}  // namespace
}  // namespace kinema::cli
