// `kinema mocap triangulate`: Pose2Sim's demo (its TOML rig, OpenPose keypoints and settings)
// against Pose2Sim's own triangulation, a synthetic labelled take recovered exactly, and the
// one-line errors with exit status 2.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "kinema_test/cli_runner.hpp"
#include "kinema_test/draw.hpp"
#include "kinema_test/opencv_chessboard.hpp"
#include "kinema_test/shared_data.hpp"
#include "kinema_test/synthetic_studio.hpp"

#include "kinema/io/observations.hpp"
#include "kinema/io/rig.hpp"
#include "kinema/io/trc.hpp"
#include "kinema/mocap/camera/camera.hpp"

namespace kinema::cli {
namespace {

using test::run_cli;

std::filesystem::path scratch_dir(const char* name) {
  const auto dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Pose2Sim writes OpenSim's Y-up frame: (x, y, z)_trc = (y, z, x)_world.
math::Vec3 world_from_y_up(const math::Vec3& p) { return math::Vec3(p.z(), p.x(), p.y()); }

TEST(MocapTriangulate, Pose2SimDemoAgreesWithPose2SimAndReprojectsNoWorse) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto trial =
      data / "multicam/pose2sim_demo/S00_P00_SingleParticipant/S00_P00_T01_BalancingTrial";
  const auto rig_file = data / "multicam/pose2sim_demo/S00_Calibration/Calib_qualisys.toml";
  const auto dir = scratch_dir("kinema_mocap_pose2sim");
  const auto out = dir / "balancing.trc";
  // Pose2Sim's settings (its Config.toml): likelihood ≥ 0.3, 15 px, at least 2 cameras.
  const auto r = run_cli({"mocap", "triangulate", "--cameras", rig_file.string(), "--observations",
                          (trial / "pose-associated").string(), "--pose-model", "body_25b", "--fps",
                          "60", "--min-confidence", "0.3", "--max-reprojection", "15",
                          "--min-cameras", "2", "--y-up", "-o", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["frames"], 100);
  EXPECT_EQ(summary["markers"], 21);
  EXPECT_EQ(summary["camera_pairing"]["cam01"], "cam_01");
  EXPECT_EQ(summary["camera_pairing"]["cam04"], "cam_04");

  const auto ours = io::read_trc(out);
  ASSERT_TRUE(ours) << ours.error().to_string();
  const auto theirs = io::read_trc(trial / "pose-3d/S00_P00_T01_BalancingTrial_0-100.trc");
  ASSERT_TRUE(theirs) << theirs.error().to_string();
  ASSERT_EQ(ours->trajectories.markers, theirs->trajectories.markers);
  ASSERT_EQ(ours->trajectories.frame_count(), theirs->trajectories.frame_count());

  // Mean 3-D distance per marker where both reconstructed the point (Pose2Sim fills its gaps by
  // cubic interpolation; kinema leaves them empty).
  double worst_marker = 0.0;
  double all = 0.0;
  std::size_t all_count = 0;
  std::string report;
  for (std::size_t m = 0; m < ours->trajectories.markers.size(); ++m) {
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t f = 0; f < ours->trajectories.frame_count(); ++f) {
      const math::Vec3& a = ours->trajectories.at(f, m);
      const math::Vec3& b = theirs->trajectories.at(f, m);
      if (!a.allFinite() || !b.allFinite()) continue;
      sum += (a - b).norm();
      ++n;
    }
    ASSERT_GT(n, 80U) << ours->trajectories.markers[m];
    const double mean = sum / static_cast<double>(n);
    worst_marker = std::max(worst_marker, mean);
    all += sum;
    all_count += n;
    report += fmt::format(" {} {:.1f}", ours->trajectories.markers[m], mean * 1000.0);
  }
  std::cout << "[ kinema ] mean 3-D distance to Pose2Sim per marker (mm):" << report << "\n";
  std::cout << "[ kinema ] over all markers: " << all / static_cast<double>(all_count) * 1000.0
            << " mm\n";
  // Same keypoints, different estimators: Pose2Sim solves a likelihood-weighted DLT in distorted
  // pixels and drops cameras while the *mean* error exceeds 15 px (searching camera subsets);
  // kinema refines the reprojection error and drops single observations above 15 px. OpenPose's
  // keypoints disagree between views by several pixels, so the two land 1–5 cm apart (the Nose,
  // consistent in every view, agrees to ~1 mm).
  EXPECT_LT(all / static_cast<double>(all_count), 0.030);
  EXPECT_LT(worst_marker, 0.060);

  // Reprojection: both results projected into the same cameras, against the same kept 2-D
  // points (likelihood ≥ 0.3, within 15 px of kinema's point).
  const auto rig = io::read_rig(rig_file);
  ASSERT_TRUE(rig);
  const auto model = io::keypoint_model("body_25b");
  ASSERT_TRUE(model);
  const auto obs = io::read_openpose_directory(trial / "pose-associated", *model);
  ASSERT_TRUE(obs) << obs.error().to_string();
  double ours_error = 0.0;
  double theirs_error = 0.0;
  std::size_t count = 0;
  for (std::size_t f = 0; f < ours->trajectories.frame_count(); ++f) {
    for (std::size_t m = 0; m < ours->trajectories.markers.size(); ++m) {
      if (!ours->trajectories.at(f, m).allFinite() || !theirs->trajectories.at(f, m).allFinite())
        continue;
      const math::Vec3 a = world_from_y_up(ours->trajectories.at(f, m));
      const math::Vec3 b = world_from_y_up(theirs->trajectories.at(f, m));
      for (const mocap::Observation& p : obs->frames[f]) {
        if (p.marker != static_cast<int>(m) || p.weight < 0.3) continue;
        const auto& camera = rig->cameras[static_cast<std::size_t>(p.camera)];
        const double ea = (mocap::project(camera, a).pixel - p.pixel).norm();
        if (ea > 15.0) continue;
        ours_error += ea;
        theirs_error += (mocap::project(camera, b).pixel - p.pixel).norm();
        ++count;
      }
    }
  }
  ASSERT_GT(count, 4000U);
  ours_error /= static_cast<double>(count);
  theirs_error /= static_cast<double>(count);
  std::cout << "[ kinema ] mean reprojection error over " << count << " kept 2-D points: kinema "
            << ours_error << " px, Pose2Sim " << theirs_error << " px\n";
  EXPECT_LE(ours_error, theirs_error);
  EXPECT_NEAR(summary["mean_reprojection_px"].get<double>(), ours_error, 0.5);
  std::filesystem::remove_all(dir);
}

TEST(MocapTriangulate, RecoversASyntheticLabelledTakeExactly) {
  const auto dir = scratch_dir("kinema_mocap_synthetic");
  mocap::Rig rig;
  for (int i = 0; i < 6; ++i) {
    mocap::Camera c;
    c.name = fmt::format("c{}", i);
    c.width = 1280;
    c.height = 1024;
    c.intrinsics = {.fx = 1100.0 + 10.0 * i, .fy = 1100.0 + 10.0 * i, .cx = 639.5, .cy = 511.5};
    c.distortion = mocap::BrownConrady{.k1 = -0.05 * (i % 3), .k2 = 0.01};
    const double a = 2.0 * math::kPi * i / 6.0;
    c.cam_from_world = mocap::look_at(math::Vec3(4.0 * std::cos(a), 4.0 * std::sin(a), 2.0),
                                      math::Vec3(0, 0, 1), math::Vec3::UnitZ());
    rig.cameras.push_back(c);
  }
  ASSERT_TRUE(io::write_rig(dir / "rig.json", rig));
  mocap::TakeObservations obs;
  obs.frame_rate = 100.0;
  for (const auto& c : rig.cameras) obs.cameras.push_back(c.name);
  obs.markers = {"A", "B", "C"};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<math::Vec3> truth;
  for (int f = 0; f < 20; ++f) {
    mocap::ObservationFrame frame;
    for (int m = 0; m < 3; ++m) {
      const math::Vec3 r = kinema::test::draw_vec3(u, rng);
      const math::Vec3 x(r.x(), r.y(), 1.0 + r.z());
      truth.push_back(x);
      for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
        if ((f + m + static_cast<int>(c)) % 4 == 0) continue;  // occluded in some views
        frame.push_back({.camera = static_cast<int>(c),
                         .pixel = mocap::project(rig.cameras[c], x).pixel,
                         .weight = 0.9,
                         .marker = m});
      }
    }
    obs.frames.push_back(std::move(frame));
  }
  ASSERT_TRUE(io::write_observations_json(dir / "obs.json", obs));
  for (const char* method : {"nonlinear", "dlt", "midpoint"}) {
    const auto r = run_cli({"mocap", "triangulate", "--cameras", (dir / "rig.json").string(),
                            "--observations", (dir / "obs.json").string(), "--method", method, "-o",
                            (dir / "out.trc").string()});
    ASSERT_EQ(r.code, 0) << r.err;
    const auto summary = nlohmann::json::parse(r.out);
    EXPECT_EQ(summary["points"], 60) << method;
    EXPECT_EQ(summary["gaps"], 0) << method;
    EXPECT_LT(summary["mean_reprojection_px"].get<double>(), 1e-6) << method;
    const auto trc = io::read_trc(dir / "out.trc");
    ASSERT_TRUE(trc);
    EXPECT_EQ(trc->trajectories.frame_rate, 100.0);
    double worst = 0.0;
    for (std::size_t i = 0; i < truth.size(); ++i)
      worst = std::max(worst, (trc->trajectories.positions[i] - truth[i]).norm());
    EXPECT_LT(worst, 1.5e-6) << method;  // the TRC's 6 decimals (µm)
  }
  std::filesystem::remove_all(dir);
}

TEST(MocapTriangulate, BadInputIsOneLineAndExitTwo) {
  const auto dir = scratch_dir("kinema_mocap_bad");
  mocap::Rig rig;
  mocap::Camera c;
  c.name = "a";
  c.width = 10;
  c.height = 10;
  c.intrinsics = {.fx = 10.0, .fy = 10.0, .cx = 5.0, .cy = 5.0};
  rig.cameras = {c};
  ASSERT_TRUE(io::write_rig(dir / "rig.json", rig));
  std::ofstream(dir / "obs.json")
      << "{\"cameras\": [\"a\", \"zz\"], \"markers\": [\"m\"], \"frames\": []}";
  std::ofstream(dir / "blobs.json")
      << "{\"frame_rate\": 10, \"cameras\": [\"a\"], \"frames\": [{\"a\": [[1, 2]]}]}";
  std::ofstream(dir / "broken.json")
      << "{\"cameras\": [\"a\"],\n \"frames\": [{\"a\": [[1, \"x\"]]}]}";
  const std::string rig_file = (dir / "rig.json").string();
  const std::vector<std::vector<std::string>> cases = {
      {"--observations", (dir / "obs.json").string(), "-o",
       (dir / "o.trc").string()},  // unknown camera
      {"--observations", (dir / "blobs.json").string(), "-o", (dir / "o.trc").string(),
       "--min-cameras", "0"},
      {"--observations", (dir / "broken.json").string(), "-o",
       (dir / "o.trc").string()},  // parse error
      {"--observations", (dir / "obs.json").string(), "-o", (dir / "o.csv").string()},  // extension
      {"--observations", (dir / "obs.json").string(), "-o", (dir / "o.trc").string(), "--method",
       "best"},
      {"--observations", (dir / "obs.json").string(), "-o", (dir / "o.trc").string(),
       "--min-cameras", "1"},
      {"--observations", (dir / "none").string(), "-o", (dir / "o.trc").string()},  // missing file
  };
  for (const auto& extra : cases) {
    std::vector<std::string> args = {"mocap", "triangulate", "--cameras", rig_file};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = run_cli(args);
    EXPECT_EQ(r.code, 2) << extra[1];
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind("kinema mocap triangulate: ", 0), 0U) << r.err;
  }
  const auto broken = run_cli({"mocap", "triangulate", "--cameras", rig_file, "--observations",
                               (dir / "broken.json").string(), "-o", (dir / "o.trc").string()});
  EXPECT_NE(broken.err.find("broken.json:2:"), std::string::npos) << broken.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "o.trc"));
  std::filesystem::remove_all(dir);
}

TEST(MocapCalibrate, PlanarOnOpenCvsCornersWritesTheCameraAndMatchesOpenCv) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto chessboard = test::load_opencv_chessboard(data);
  ASSERT_TRUE(chessboard);
  const auto& corners = chessboard->corners;
  const auto& results = chessboard->left;
  using Board = test::OpenCvChessboard;
  nlohmann::json views = {
      {"camera", "left"},
      {"width", 640},
      {"height", 480},
      {"board", {{"columns", Board::kColumns}, {"rows", Board::kRows}, {"square", Board::kSquare}}},
      {"views", nlohmann::json::array()}};
  for (const auto& image : results["images_used"])
    views["views"].push_back({{"name", image}, {"pixels", corners[image.get<std::string>()]}});
  const auto dir = scratch_dir("kinema_mocap_planar");
  std::ofstream(dir / "views.json") << views.dump();
  const auto r = run_cli({"mocap", "calibrate", "planar", "--views", (dir / "views.json").string(),
                          "--fix-aspect", "-o", (dir / "left.toml").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  const auto& run = results["runs"]["fix_aspect_ratio"];
  EXPECT_NEAR(summary["rms_px"].get<double>(), run["rms_reprojection_error_px"].get<double>(),
              1e-4);
  EXPECT_EQ(summary["views"].size(), 13U);
  EXPECT_EQ(summary["cameras"][0]["name"], "left");
  const auto rig = io::read_rig(dir / "left.toml");
  ASSERT_TRUE(rig) << rig.error().to_string();
  EXPECT_NEAR(rig->cameras[0].intrinsics.fx, run["camera_matrix"][0][0].get<double>(), 0.3);
  EXPECT_EQ(rig->cameras[0].intrinsics.fx, rig->cameras[0].intrinsics.fy);
  EXPECT_EQ(rig->cameras[0].width, 640);
  std::filesystem::remove_all(dir);
}

TEST(MocapCalibrate, PointsRecoversASyntheticCameraAndRefusesBadInput) {
  mocap::Camera truth;
  truth.width = 1920;
  truth.height = 1080;
  truth.intrinsics = {.fx = 1400.0, .fy = 1400.0, .cx = 960.0, .cy = 540.0};
  truth.distortion = mocap::BrownConrady{.k1 = -0.1, .k2 = 0.02};
  truth.cam_from_world =
      mocap::look_at(math::Vec3(2.0, 3.0, 1.5), math::Vec3(0.0, 0.0, 1.0), math::Vec3::UnitZ());
  nlohmann::json input = {
      {"camera", "wall"}, {"width", 1920}, {"height", 1080}, {"points", nlohmann::json::array()}};
  for (int i = 0; i < 60; ++i) {
    const math::Vec3 x(-0.6 + 0.2 * (i % 7), -0.5 + 0.25 * ((i / 7) % 5), 0.4 + 0.3 * (i % 5));
    const auto p = mocap::project(truth, x);
    ASSERT_TRUE(p.in_front);
    input["points"].push_back(
        {{"world", {x.x(), x.y(), x.z()}}, {"pixel", {p.pixel.x(), p.pixel.y()}}});
  }
  const auto dir = scratch_dir("kinema_mocap_points");
  std::ofstream(dir / "points.json") << input.dump();
  const auto r = run_cli({"mocap", "calibrate", "points", "--correspondences",
                          (dir / "points.json").string(), "-o", (dir / "wall.json").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_LT(summary["rms_px"].get<double>(), 1e-6);
  EXPECT_NEAR(summary["camera"]["center_in_world"][0].get<double>(), 2.0, 1e-7);
  const auto rig = io::read_rig(dir / "wall.json");
  ASSERT_TRUE(rig);
  EXPECT_NEAR(rig->cameras[0].intrinsics.fx, 1400.0, 1e-5);
  EXPECT_EQ(rig->cameras[0].name, "wall");
  // Bad input: one line, exit 2, no file.
  std::ofstream(dir / "few.json")
      << R"({"width": 10, "height": 10, "points": [{"world": [0, 0, 1], "pixel": [1, 2]}]})";
  std::ofstream(dir / "typo.json") << "{\"width\": 10, \"height\": 10,\n \"pointz\": []}";
  for (const char* bad : {"few.json", "typo.json", "missing.json"}) {
    const auto e = run_cli({"mocap", "calibrate", "points", "--correspondences",
                            (dir / bad).string(), "-o", (dir / "out.json").string()});
    EXPECT_EQ(e.code, 2) << bad;
    EXPECT_EQ(std::count(e.err.begin(), e.err.end(), '\n'), 1) << e.err;
  }
  const auto typo = run_cli({"mocap", "calibrate", "points", "--correspondences",
                             (dir / "typo.json").string(), "-o", (dir / "out.json").string()});
  EXPECT_NE(typo.err.find("typo.json:2:"), std::string::npos) << typo.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.json"));
  std::filesystem::remove_all(dir);
}

// Blob frames of `rig` → unlabelled observations at 100 Hz, for kinema's observation JSON.
mocap::TakeObservations unlabelled(const std::vector<mocap::Camera>& rig,
                                   const std::vector<mocap::ObservationFrame>& frames) {
  mocap::TakeObservations obs;
  obs.frame_rate = 100.0;
  for (const auto& c : rig) obs.cameras.push_back(c.name);
  obs.frames = frames;
  return obs;
}

TEST(MocapCalibrate, WandCalibratesASyntheticStudioAndSetsTheLFramesWorld) {
  const auto truth = test::studio(6);
  const mocap::Wand wand{.a = 0.12, .b = 0.24};
  const test::Take take = test::film(truth, wand, 400, 0.1, 17);
  const auto dir = scratch_dir("kinema_mocap_wand");
  mocap::Rig start;
  start.cameras = test::nominal(truth);
  ASSERT_TRUE(io::write_rig(dir / "cameras.json", start));
  ASSERT_TRUE(io::write_observations_json(dir / "wand.json", unlabelled(truth, take.frames)));
  ASSERT_TRUE(
      io::write_observations_json(dir / "lframe_blobs.json", unlabelled(truth, take.lframe)));
  std::ofstream(dir / "lframe.json")
      << R"({"markers_in_world": [[0, 0, 0], [0.3, 0, 0], [0.6, 0, 0], [0, 0.4, 0]], "observations": "lframe_blobs.json"})";
  const auto r = run_cli({"mocap", "calibrate", "wand", "--observations", dir.string(),
                          "--wand-lengths", "0.12,0.24", "--lframe", (dir / "lframe.json").string(),
                          "-o", (dir / "rig.toml").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["cameras"].size(), 6U);
  EXPECT_TRUE(summary["lframe"]["applied"].get<bool>());
  EXPECT_LT(std::abs(summary["wand_length_error_mm"]["mean"].get<double>()), 0.1);
  EXPECT_LT(summary["rms_px"].get<double>(), 0.3);
  const auto rig = io::read_rig(dir / "rig.toml");
  ASSERT_TRUE(rig) << rig.error().to_string();
  for (std::size_t c = 0; c < truth.size(); ++c)
    EXPECT_LT((mocap::center_in_world(rig->cameras[c]) - mocap::center_in_world(truth[c])).norm(),
              0.01)
        << c;

  // The calibrated rig triangulates an unlabelled take of 12 markers.
  std::vector<mocap::ObservationFrame> frames;
  for (int f = 0; f < 5; ++f) {
    mocap::ObservationFrame frame;
    for (std::size_t c = 0; c < truth.size(); ++c)
      for (int m = 0; m < 12; ++m) {
        const math::Vec3 x(-0.6 + 0.1 * m, 0.3 * std::sin(m + f), 0.5 + 0.08 * m);
        frame.push_back(
            {.camera = static_cast<int>(c), .pixel = mocap::project(truth[c], x).pixel});
      }
    frames.push_back(std::move(frame));
  }
  ASSERT_TRUE(io::write_observations_json(dir / "markers.json", unlabelled(truth, frames)));
  const auto t =
      run_cli({"mocap", "triangulate", "--cameras", (dir / "rig.toml").string(), "--observations",
               (dir / "markers.json").string(), "-o", (dir / "markers.trc").string()});
  ASSERT_EQ(t.code, 0) << t.err;
  const auto tri = nlohmann::json::parse(t.out);
  EXPECT_EQ(tri["points"], 60);
  EXPECT_EQ(tri["markers"], 12);
  EXPECT_TRUE(tri["unlabelled"].get<bool>());
  EXPECT_EQ(tri["unmatched_blobs"], 0);
  const auto trc = io::read_trc(dir / "markers.trc");
  ASSERT_TRUE(trc);
  EXPECT_EQ(trc->trajectories.markers.front(), "U1");
  EXPECT_NEAR(trc->trajectories.at(0, 0).x(), -0.6, 0.01);  // sorted by x
  // A bad wand: one line, exit 2.
  const auto bad = run_cli({"mocap", "calibrate", "wand", "--observations", dir.string(),
                            "--wand-lengths", "0.2", "-o", (dir / "x.json").string()});
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  const auto no_dir =
      run_cli({"mocap", "calibrate", "wand", "--observations", (dir / "nothing").string(),
               "--wand-lengths", "0.12,0.24", "-o", (dir / "x.json").string()});
  EXPECT_EQ(no_dir.code, 2);
  EXPECT_NE(no_dir.err.find("cameras.json"), std::string::npos) << no_dir.err;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace kinema::cli
