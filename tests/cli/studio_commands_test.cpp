// `kinema mocap simulate | detect | reconstruct`: short smoke runs of the commands on the bundled
// CMU walk — the files they write, their summaries and reports, the one-line errors. The
// pipeline's accuracy on the whole walk is tested in memory (tests/mocap/pipeline_test.cpp).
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
#include "kinema/skeleton/marker_set.hpp"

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

TEST(MocapStudio, SimulatesATakeAndReconstructsItsBlobs) {
  const fs::path take = scratch_dir("kinema_studio_walk");
  auto sim =
      run_cli({"mocap", "simulate", "--motion", kWalk, "--frames", "100:120", "--wand-frames",
               "200", "--lframe-frames", "20", "--seed", "3", "-o", take.string()});
  ASSERT_EQ(sim.code, 0) << sim.err;
  const auto summary = nlohmann::json::parse(sim.out);
  EXPECT_EQ(summary["frames"], 20);
  EXPECT_EQ(summary["markers"], 43);
  EXPECT_EQ(summary["cameras"], 8);
  EXPECT_EQ(summary["images"], 0);
  EXPECT_DOUBLE_EQ(summary["length_scale"].get<double>(), 0.056444);
  for (const char* f :
       {"take.json", "cameras.json", "markers.trc", "joints.json", "projections.json",
        "visibility.json", "blobs.json", "calibration/cameras.json", "calibration/wand.json",
        "calibration/lframe.json", "calibration/lframe_observations.json", "scene.glb"})
    EXPECT_TRUE(fs::is_regular_file(take / f)) << f;
  // The directory reads back whole.
  auto read = io::read_take(take);
  ASSERT_TRUE(read) << read.error().to_string();
  EXPECT_EQ(read->manifest.frames, 20);
  EXPECT_EQ(read->manifest.first_frame, 100);
  EXPECT_EQ(read->capture.nominal_rig.size(), 8u);
  EXPECT_EQ(read->capture.blobs.frame_count(), 20u);
  EXPECT_EQ(read->capture.wand_observations.frame_count(), 200u);
  EXPECT_EQ(read->capture.lframe.markers_in_world.size(), 4u);
  EXPECT_FALSE(read->capture.images);
  EXPECT_EQ(read->truth.markers.markers.size(), 43u);
  EXPECT_TRUE(read->truth.projections.labelled());
  EXPECT_EQ(read->truth.joints.frame_count(), 20u);
  EXPECT_EQ(read->visibility.frame_count(), 20u);

  const fs::path out = scratch_dir("kinema_studio_walk_out");
  auto rec = run_cli({"mocap", "reconstruct", take.string(), "-o", out.string()});
  ASSERT_EQ(rec.code, 0) << rec.err;
  EXPECT_NE(rec.err.find("kinema mocap reconstruct: matching and triangulating"), std::string::npos)
      << rec.err;
  const auto report = nlohmann::json::parse(rec.out);
  EXPECT_EQ(report["source"], "blobs.json");
  EXPECT_EQ(report["frames"], 20);
  EXPECT_LT(report["calibration"]["rms_px"].get<double>(), 0.3);
  EXPECT_EQ(report["cameras"].size(), 8u);
  for (const auto& c : report["cameras"])
    EXPECT_LT(c["position_error_mm"].get<double>(), 10.0) << c.dump();
  const auto& m = report["markers_3d"];
  EXPECT_LE(m["error_mm"]["mean"].get<double>(), 1.5) << m.dump();
  EXPECT_GE(m["completeness"].get<double>(), 0.99) << m.dump();
  // report.json holds what was printed (pretty, not on one line).
  std::ifstream file(out / "report.json");
  const auto written = nlohmann::json::parse(file);
  EXPECT_EQ(written["markers_3d"]["expected"], m["expected"]);
  EXPECT_EQ(written["take"], take.string());
  auto rig = io::read_rig(out / "cameras.json");
  ASSERT_TRUE(rig);
  EXPECT_EQ(rig->cameras.size(), 8u);
  // The take names its marker set ("full"): markers.trc has the set's names, points.trc the
  // unlabelled points; the report's tracking block judges the names against the truth.
  auto markers = io::read_trc(out / "markers.trc");
  ASSERT_TRUE(markers);
  EXPECT_EQ(markers->trajectories.frame_count(), 20u);
  auto set = skeleton::builtin_marker_set("full");
  ASSERT_TRUE(set);
  ASSERT_GE(markers->trajectories.markers.size(), set->markers.size());
  for (std::size_t i = 0; i < set->markers.size(); ++i)
    EXPECT_EQ(markers->trajectories.markers[i], set->markers[i].name);
  auto points = io::read_trc(out / "points.trc");
  ASSERT_TRUE(points);
  EXPECT_EQ(points->trajectories.markers.front(), "U1");
  const auto& t = report["tracking"];
  ASSERT_TRUE(t.is_object()) << rec.out;
  EXPECT_GE(t["named"].get<int>(), 38) << t.dump();
  EXPECT_GE(t["label_accuracy"].get<double>(), 0.8) << t.dump();
  EXPECT_GT(t["samples"].get<int>(), 20 * 38) << t.dump();
  EXPECT_EQ(written["tracking"]["correct"], t["correct"]);
  EXPECT_FALSE(fs::exists(out / "detections.json"));

  // --no-track: the unlabelled points only, no tracking block.
  const fs::path plain = scratch_dir("kinema_studio_walk_plain");
  auto untracked =
      run_cli({"mocap", "reconstruct", take.string(), "-o", plain.string(), "--no-track"});
  ASSERT_EQ(untracked.code, 0) << untracked.err;
  EXPECT_FALSE(nlohmann::json::parse(untracked.out).contains("tracking"));
  auto unlabelled = io::read_trc(plain / "markers.trc");
  ASSERT_TRUE(unlabelled);
  EXPECT_EQ(unlabelled->trajectories.markers.front(), "U1");
  EXPECT_FALSE(fs::exists(plain / "points.trc"));
  // An unknown marker set is refused in one line.
  auto bad = run_cli(
      {"mocap", "reconstruct", take.string(), "-o", plain.string(), "--marker-set", "nonesuch"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--marker-set"), std::string::npos) << bad.err;
}

TEST(MocapStudio, DetectsAndReconstructsFromRenderedImages) {
  const fs::path take = scratch_dir("kinema_studio_images");
  auto sim = run_cli({"mocap", "simulate", "--motion", kWalk, "--frames", "100:103", "--images",
                      "--wand-frames", "200", "--lframe-frames", "20", "-o", take.string()});
  ASSERT_EQ(sim.code, 0) << sim.err;
  EXPECT_NE(sim.err.find("kinema mocap simulate: images 24/24"), std::string::npos) << sim.err;
  EXPECT_TRUE(fs::is_regular_file(take / "images/cam1/000000.png"));
  EXPECT_TRUE(fs::is_regular_file(take / "images/cam8/000002.png"));
  EXPECT_TRUE(fs::is_regular_file(take / "background/cam8/000009.png"));
  const fs::path detections = scratch_dir("kinema_studio_detections.json");
  auto det = run_cli({"mocap", "detect", (take / "images").string(), "--empty-volume",
                      (take / "background").string(), "-o", detections.string()});
  ASSERT_EQ(det.code, 0) << det.err;
  const auto summary = nlohmann::json::parse(det.out);
  EXPECT_EQ(summary["cameras"], 8);
  EXPECT_EQ(summary["frames"], 3);
  EXPECT_GT(summary["mean_per_image"].get<double>(), 20.0);
  auto obs = io::read_observations_json(detections);
  ASSERT_TRUE(obs) << obs.error().to_string();
  EXPECT_FALSE(obs->labelled());

  const fs::path out = scratch_dir("kinema_studio_images_out");
  auto rec = run_cli({"mocap", "reconstruct", take.string(), "-o", out.string()});
  ASSERT_EQ(rec.code, 0) << rec.err;
  const auto report = nlohmann::json::parse(rec.out);
  EXPECT_EQ(report["source"], "images");
  const auto& d = report["detection"];
  EXPECT_GE(d["recall"].get<double>(), 0.99) << d.dump();
  EXPECT_GE(d["precision"].get<double>(), 0.99) << d.dump();
  EXPECT_LE(d["centroid_error_px"]["mean"].get<double>(), 0.05) << d.dump();
  EXPECT_LE(report["markers_3d"]["error_mm"]["mean"].get<double>(), 1.5)
      << report["markers_3d"].dump();
  EXPECT_TRUE(fs::is_regular_file(out / "detections.json"));
}

TEST(MocapStudio, ReportsNoGroundTruthForARecordedTake) {
  // A take without the truth files: calibrated and reconstructed, nothing compared.
  const fs::path take = scratch_dir("kinema_studio_recorded");
  ASSERT_EQ(run_cli({"mocap", "simulate", "--motion", kWalk, "--frames", "100:105", "--wand-frames",
                     "200", "--lframe-frames", "10", "-o", take.string()})
                .code,
            0);
  for (const char* f : {"cameras.json", "markers.trc", "projections.json"}) fs::remove(take / f);
  const fs::path out = scratch_dir("kinema_studio_recorded_out");
  auto rec = run_cli({"mocap", "reconstruct", take.string(), "-o", out.string()});
  ASSERT_EQ(rec.code, 0) << rec.err;
  const auto report = nlohmann::json::parse(rec.out);
  EXPECT_FALSE(report.contains("markers_3d"));
  EXPECT_NE(report["ground_truth"].get<std::string>().find("not found"), std::string::npos);
  EXPECT_FALSE(report["cameras"][0].contains("position_error_mm"));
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
  expect_usage({"mocap", "simulate", "--motion", kWalk, "--wand-frames", "10", "-o", out},
               "wand_frames");
  expect_usage({"mocap", "simulate", "--motion", kWalk, "--skin-jitter", "0.5", "-o", out},
               "skin jitter");
  expect_usage({"mocap", "simulate", "--motion", "/nonexistent.bvh", "-o", out},
               "/nonexistent.bvh");
  expect_usage({"mocap", "detect", "/nonexistent", "-o", out + "/d.json"}, "/nonexistent");
  expect_usage({"mocap", "detect", out, "--background", "mode", "-o", out + "/d.json"},
               "median, running or none");
  expect_usage({"mocap", "detect", out, "--threshold", "300", "-o", out + "/d.json"}, "threshold");
  expect_usage({"mocap", "reconstruct", "/nonexistent", "-o", out}, "/nonexistent/take.json");
  expect_usage({"mocap", "reconstruct", "/nonexistent", "--merged", "keep", "-o", out},
               "split or drop");
  expect_usage({"mocap", "reconstruct", "/nonexistent", "--min-cameras", "1", "-o", out},
               "min_cameras");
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
