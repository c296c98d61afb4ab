// `kinema mocap triangulate` on keypoints of any model and on DeepLabCut's CSV, and its robust
// default: Pose2Sim's demo (real OpenPose BODY_25B keypoints) rewritten as a 15-keypoint model, as
// DeepLabCut files and with one camera deliberately miscalibrated; generated keypoint sets on a
// synthetic rig recovered exactly; the one-line errors.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "kinema_test/cli_runner.hpp"
#include "kinema_test/draw.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/io/observations.hpp"
#include "kinema/io/rig.hpp"
#include "kinema/io/trc.hpp"
#include "kinema/mocap/camera/camera.hpp"

namespace kinema::cli {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

fs::path scratch_dir(const char* name) {
  const auto dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Labelled observations as OpenPose output: one "<camera>_json" directory per camera, one file
// per frame, keypoint k of the person = marker keypoint_of[k] (-1: never seen; likelihood 0).
void write_openpose(const fs::path& dir, const mocap::TakeObservations& obs,
                    const std::vector<int>& keypoint_of) {
  for (std::size_t c = 0; c < obs.cameras.size(); ++c) {
    fs::create_directories(dir / (obs.cameras[c] + "_json"));
    for (std::size_t f = 0; f < obs.frame_count(); ++f) {
      std::vector<double> flat(3 * keypoint_of.size(), 0.0);
      for (const mocap::Observation& p : obs.frames[f]) {
        if (p.camera != static_cast<int>(c)) continue;
        for (std::size_t k = 0; k < keypoint_of.size(); ++k) {
          if (keypoint_of[k] != p.marker) continue;
          flat[3 * k] = p.pixel.x();
          flat[3 * k + 1] = p.pixel.y();
          flat[3 * k + 2] = p.weight;
        }
      }
      const nlohmann::json file = {{"version", 1.3}, {"people", {{{"pose_keypoints_2d", flat}}}}};
      std::ofstream(dir / (obs.cameras[c] + "_json") / fmt::format("frame.{:05}.json", f))
          << file.dump();
    }
  }
}

// Labelled observations as DeepLabCut CSV files, one per camera named `names[c]`.csv.
void write_deeplabcut(const fs::path& dir, const mocap::TakeObservations& obs,
                      const std::vector<std::string>& names) {
  fs::create_directories(dir);
  for (std::size_t c = 0; c < obs.cameras.size(); ++c) {
    std::string scorer = "scorer", parts = "bodyparts", coords = "coords";
    for (const std::string& m : obs.markers)
      for (const char* coord : {"x", "y", "likelihood"}) {
        scorer += ",DLC_resnet50_kinema";
        parts += fmt::format(",{}", m);
        coords += fmt::format(",{}", coord);
      }
    std::ofstream out(dir / (names[c] + ".csv"));
    out << scorer << '\n' << parts << '\n' << coords << '\n';
    for (std::size_t f = 0; f < obs.frame_count(); ++f) {
      std::vector<std::string> cells(3 * obs.markers.size(), "");
      for (const mocap::Observation& p : obs.frames[f]) {
        if (p.camera != static_cast<int>(c)) continue;
        const auto m = static_cast<std::size_t>(p.marker);
        cells[3 * m] = fmt::format("{}", p.pixel.x());
        cells[3 * m + 1] = fmt::format("{}", p.pixel.y());
        cells[3 * m + 2] = fmt::format("{}", p.weight);
      }
      out << f;
      for (const std::string& cell : cells) out << ',' << cell;
      out << '\n';
    }
  }
}

struct Outcome {
  nlohmann::json summary;
  io::TrcData trc;
  std::string err;
};

// Runs the command with `args` after the observations, writing `out`; fails the test on error.
Outcome triangulate(const fs::path& rig, const fs::path& observations, const fs::path& out,
                    std::vector<std::string> args = {}) {
  std::vector<std::string> all = {"mocap",      "triangulate",    "--cameras",
                                  rig.string(), "--observations", observations.string(),
                                  "-o",         out.string()};
  all.insert(all.end(), args.begin(), args.end());
  const auto r = run_cli(all);
  EXPECT_EQ(r.code, 0) << r.err;
  Outcome run;
  if (r.code != 0) return run;
  run.summary = nlohmann::json::parse(r.out);
  run.err = r.err;
  auto trc = io::read_trc(out);
  EXPECT_TRUE(trc) << trc.error().to_string();
  if (trc) run.trc = std::move(*trc);
  return run;
}

// Largest distance between marker `a` of one TRC and marker `b` of another where both exist;
// fails the test when one has a point the other lacks.
double worst_difference(const io::TrcData& x, std::size_t a, const io::TrcData& y, std::size_t b) {
  double worst = 0.0;
  EXPECT_EQ(x.trajectories.frame_count(), y.trajectories.frame_count());
  for (std::size_t f = 0; f < x.trajectories.frame_count(); ++f) {
    const math::Vec3& p = x.trajectories.at(f, a);
    const math::Vec3& q = y.trajectories.at(f, b);
    EXPECT_EQ(p.allFinite(), q.allFinite()) << f;
    if (p.allFinite() && q.allFinite()) worst = std::max(worst, (p - q).norm());
  }
  return worst;
}

struct Pose2Sim {
  fs::path rig;
  fs::path openpose;
  mocap::TakeObservations obs;  // BODY_25B's 21 markers, the OpenPose directory's cameras
};

Pose2Sim pose2sim(const fs::path& data) {
  const auto root = data / "multicam/pose2sim_demo";
  Pose2Sim p{
      .rig = root / "S00_Calibration/Calib_qualisys.toml",
      .openpose = root / "S00_P00_SingleParticipant/S00_P00_T01_BalancingTrial/pose-associated",
      .obs = {}};
  auto obs = io::read_openpose_directory(p.openpose, *io::keypoint_model("body_25b"));
  EXPECT_TRUE(obs) << obs.error().to_string();
  if (obs) p.obs = std::move(*obs);
  return p;
}

TEST(TriangulateAnyModel, Pose2SimsKeypointsAs15KeypointsAndAsDeepLabCutGiveTheSamePoints) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const Pose2Sim demo = pose2sim(data);
  ASSERT_EQ(demo.obs.markers.size(), 21u);
  const auto dir = scratch_dir("kinema_any_model");
  const std::vector<std::string> settings = {
      "--fps", "60", "--min-confidence", "0.3", "--max-reprojection", "15"};
  // The real directory, its model chosen automatically (25 keypoints: body_25b).
  const Outcome real = triangulate(demo.rig, demo.openpose, dir / "real.trc", settings);
  EXPECT_EQ(real.summary["keypoint_model"], "body_25b");
  EXPECT_EQ(real.summary["observations_format"], "openpose");
  EXPECT_EQ(real.summary["trc_unit"], "m");
  EXPECT_EQ(real.summary["threshold"], "given");
  ASSERT_EQ(real.trc.trajectories.markers, demo.obs.markers);

  // A 15-keypoint model (the first 15 of the 21 markers; keypoint k is marker k): read with no
  // model named, written kp0 … kp14 in index order.
  std::vector<int> first15(15);
  for (int k = 0; k < 15; ++k) first15[static_cast<std::size_t>(k)] = k;
  write_openpose(dir / "openpose15", demo.obs, first15);
  const Outcome generic = triangulate(demo.rig, dir / "openpose15", dir / "generic.trc", settings);
  EXPECT_EQ(generic.summary["keypoint_model"], "generic");
  ASSERT_EQ(generic.trc.trajectories.markers.size(), 15u);
  EXPECT_EQ(generic.trc.trajectories.markers[14], "kp14");
  for (std::size_t k = 0; k < 15; ++k)
    EXPECT_LT(worst_difference(generic.trc, k, real.trc, k), 2e-6) << demo.obs.markers[k];
  // The same with the names given (a file, one name a line): the TRC's columns.
  {
    std::ofstream names(dir / "names.txt");
    for (std::size_t k = 0; k < 15; ++k) names << demo.obs.markers[k] << "\n";
  }
  std::vector<std::string> named_args = settings;
  named_args.insert(named_args.end(),
                    {"--keypoint-names", fmt::format("@{}", (dir / "names.txt").string())});
  const Outcome named = triangulate(demo.rig, dir / "openpose15", dir / "named.trc", named_args);
  EXPECT_EQ(std::vector<std::string>(named.trc.trajectories.markers),
            std::vector<std::string>(demo.obs.markers.begin(), demo.obs.markers.begin() + 15));
  // And with nothing but the rig and the frame rate (the automatic threshold).
  const Outcome bare = triangulate(demo.rig, dir / "openpose15", dir / "bare.trc", {"--fps", "60"});
  EXPECT_EQ(bare.summary["threshold"], "automatic");
  EXPECT_GT(bare.summary["points"].get<int>(), 1400);

  // DeepLabCut files of the same keypoints, named as the rig's cameras (cam01 → cam_01).
  std::vector<std::string> rig_names;
  for (const auto& c : demo.obs.cameras) rig_names.push_back(fmt::format("cam_{}", c.substr(3)));
  write_deeplabcut(dir / "dlc", demo.obs, rig_names);
  const Outcome dlc = triangulate(demo.rig, dir / "dlc", dir / "dlc.trc", settings);
  EXPECT_EQ(dlc.summary["observations_format"], "deeplabcut");
  EXPECT_EQ(dlc.summary["camera_pairing"]["cam_02"], "cam_02");
  ASSERT_EQ(dlc.trc.trajectories.markers, demo.obs.markers);
  for (std::size_t m = 0; m < 21; ++m)
    EXPECT_LT(worst_difference(dlc.trc, m, real.trc, m), 2e-6) << demo.obs.markers[m];
  fs::remove_all(dir);
}

// The rig with camera `name` turned by `angle_rad` about its own y axis.
fs::path miscalibrated(const fs::path& rig_file, const std::string& name, double angle_rad,
                       const fs::path& out) {
  auto rig = io::read_rig(rig_file);
  EXPECT_TRUE(rig) << rig.error().to_string();
  const math::Quat q(Eigen::AngleAxisd(angle_rad, math::Vec3::UnitY()));
  for (mocap::Camera& c : rig->cameras) {
    if (c.name != name) continue;
    c.cam_from_world.rotation = q * c.cam_from_world.rotation;  // about the camera's centre
    c.cam_from_world.translation = q * c.cam_from_world.translation;
  }
  EXPECT_TRUE(io::write_rig(out, *rig));
  return out;
}

double median_of_good_cameras(const nlohmann::json& summary, const std::string& bad) {
  std::vector<double> v;
  for (const auto& c : summary["cameras"])
    if (c["name"] != bad) v.push_back(c["median_reprojection_px"].get<double>());
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Mean 3-D distance (metres) to Pose2Sim's own result (made with the correct rig) where both have
// the point; the fraction of Pose2Sim's points that `run` has.
std::pair<double, double> distance_to_pose2sim(const Outcome& run, const io::TrcData& theirs) {
  double sum = 0.0;
  std::size_t both = 0, theirs_count = 0;
  for (std::size_t i = 0; i < theirs.trajectories.positions.size(); ++i) {
    if (!theirs.trajectories.positions[i].allFinite()) continue;
    ++theirs_count;
    if (!run.trc.trajectories.positions[i].allFinite()) continue;
    sum += (run.trc.trajectories.positions[i] - theirs.trajectories.positions[i]).norm();
    ++both;
  }
  return {sum / static_cast<double>(both),
          static_cast<double>(both) / static_cast<double>(theirs_count)};
}

TEST(TriangulateRobust, AMiscalibratedCameraInPose2SimsRigIsNamedAndLeftOut) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const Pose2Sim demo = pose2sim(data);
  const auto theirs =
      io::read_trc(demo.openpose.parent_path() / "pose-3d/S00_P00_T01_BalancingTrial_0-100.trc");
  ASSERT_TRUE(theirs) << theirs.error().to_string();
  const auto dir = scratch_dir("kinema_robust_real");
  // cam_02 turned by 3° (about 88 px at its 1674 px focal length).
  const fs::path bad_rig = miscalibrated(demo.rig, "cam_02", math::radians(3.0), dir / "bad.toml");
  const auto run = [&](const fs::path& rig, const char* name, std::vector<std::string> extra) {
    extra.insert(extra.end(), {"--fps", "60", "--y-up"});
    return triangulate(rig, demo.openpose, dir / name, extra);
  };
  const Outcome automatic = run(bad_rig, "auto.trc", {});
  const Outcome fixed = run(bad_rig, "fixed.trc", {"--max-reprojection", "15"});
  const Outcome none = run(bad_rig, "none.trc", {"--max-reprojection", "none"});
  const Outcome good = run(demo.rig, "good.trc", {});
  const auto median = [](const Outcome& r) {
    return r.summary["median_reprojection_px"].get<double>();
  };
  const auto [d_auto, f_auto] = distance_to_pose2sim(automatic, *theirs);
  const auto [d_fixed, f_fixed] = distance_to_pose2sim(fixed, *theirs);
  const auto [d_none, f_none] = distance_to_pose2sim(none, *theirs);
  std::cout << fmt::format(
      "[ kinema ] cam_02 off by 3°: median reprojection automatic {:.2f} px (threshold {:.1f} px), "
      "15 px {:.2f} px, none {:.2f} px; good rig automatic {:.2f} px (threshold {:.1f} px)\n"
      "[ kinema ] median of the good cameras' medians: automatic {:.1f} px, 15 px {:.1f} px, none "
      "{:.1f} px\n[ kinema ] mean 3-D distance to Pose2Sim's result with the correct rig: "
      "automatic {:.1f} mm ({:.1f} % of its points), 15 px {:.1f} mm ({:.1f} %), none {:.1f} mm "
      "({:.1f} %)\n",
      median(automatic), automatic.summary["threshold_px"].get<double>(), median(fixed),
      median(none), median(good), good.summary["threshold_px"].get<double>(),
      median_of_good_cameras(automatic.summary, "cam_02"),
      median_of_good_cameras(fixed.summary, "cam_02"),
      median_of_good_cameras(none.summary, "cam_02"), d_auto * 1e3, f_auto * 100, d_fixed * 1e3,
      f_fixed * 100, d_none * 1e3, f_none * 100);
  std::cout << "[ kinema ] " << automatic.summary["cameras"].dump() << "\n";
  ASSERT_EQ(automatic.summary["warnings"].size(), 1u) << automatic.summary["warnings"].dump();
  const std::string warning = automatic.summary["warnings"][0];
  EXPECT_EQ(warning.rfind("camera cam_02: median ", 0), 0u) << warning;
  EXPECT_NE(automatic.err.find(fmt::format("warning: {}", warning)), std::string::npos)
      << automatic.err;
  EXPECT_EQ(std::count(automatic.err.begin(), automatic.err.end(), '\n'), 1) << automatic.err;
  EXPECT_GT(automatic.summary["cameras"][1]["median_reprojection_px"].get<double>(), 80.0);
  EXPECT_GT(automatic.summary["cameras"][1]["dropped_fraction"].get<double>(), 0.85);
  // Pose2Sim's 15 px names cam_02 too, and cam_03 (27 px off in half its views even with the
  // correct rig: the automatic bound, 33 px there, keeps those).
  ASSERT_EQ(fixed.summary["warnings"].size(), 2u) << fixed.summary["warnings"].dump();
  EXPECT_NE(fixed.summary["warnings"][0].get<std::string>().find("cam_02"), std::string::npos);
  EXPECT_NE(fixed.summary["warnings"][1].get<std::string>().find("cam_03"), std::string::npos);
  // The automatic default is clearly better than no threshold, in the summary, in the three good
  // cameras and against Pose2Sim's points from the correct rig, and close to 15 px in 3-D.
  EXPECT_LT(median(automatic), 0.5 * median(none));
  EXPECT_LT(median_of_good_cameras(automatic.summary, "cam_02"),
            0.6 * median_of_good_cameras(none.summary, "cam_02"));
  EXPECT_LT(d_auto, 0.6 * d_none);
  EXPECT_LT(d_auto, 1.15 * d_fixed);
  EXPECT_GT(f_auto, 0.99);
  // The correct rig: no warning.
  EXPECT_TRUE(good.summary["warnings"].empty()) << good.summary["warnings"].dump();
  EXPECT_TRUE(good.err.empty()) << good.err;
  fs::remove_all(dir);
}

// A synthetic 5-camera rig and a generated keypoint set of `keypoints` random points per frame.
struct Synthetic {
  mocap::Rig rig;
  mocap::TakeObservations obs;
  std::vector<math::Vec3> truth;  // frame-major
};

Synthetic synthetic(int keypoints, double noise_px) {
  Synthetic s;
  for (int i = 0; i < 5; ++i) {
    mocap::Camera c;
    c.name = fmt::format("c{}", i);
    c.width = 1280;
    c.height = 1024;
    c.intrinsics = {.fx = 1200.0, .fy = 1200.0, .cx = 639.5, .cy = 511.5};
    const double a = 2.0 * math::kPi * i / 5.0;
    c.cam_from_world = mocap::look_at(math::Vec3(4.0 * std::cos(a), 4.0 * std::sin(a), 2.0),
                                      math::Vec3(0, 0, 1), math::Vec3::UnitZ());
    s.rig.cameras.push_back(c);
  }
  s.obs.frame_rate = 0.0;  // OpenPose and DeepLabCut files give none
  for (const auto& c : s.rig.cameras) s.obs.cameras.push_back(c.name);
  for (int k = 0; k < keypoints; ++k) s.obs.markers.push_back(fmt::format("kp{}", k));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::normal_distribution<double> noise(0.0, noise_px);
  for (int f = 0; f < 12; ++f) {
    mocap::ObservationFrame frame;
    for (int k = 0; k < keypoints; ++k) {
      const math::Vec3 r = test::draw_vec3(u, rng);
      const math::Vec3 x(r.x(), r.y(), 1.0 + r.z());
      s.truth.push_back(x);
      for (int c = 0; c < 5; ++c) {
        if ((f + k + c) % 7 == 0) continue;  // occluded in some views
        math::Vec2 p = mocap::project(s.rig.cameras[static_cast<std::size_t>(c)], x).pixel;
        if (noise_px > 0.0) p += test::draw_vec2(noise, rng);
        frame.push_back({.camera = c, .pixel = p, .weight = 0.8, .marker = k});
      }
    }
    s.obs.frames.push_back(std::move(frame));
  }
  return s;
}

TEST(TriangulateAnyModel, GeneratedKeypointSetsAreRecoveredFromOpenPoseAndDeepLabCut) {
  const auto dir = scratch_dir("kinema_generated_keypoints");
  for (const int keypoints : {1, 7, 26, 133}) {
    const Synthetic s = synthetic(keypoints, 0.0);
    ASSERT_TRUE(io::write_rig(dir / "rig.json", s.rig));
    const auto op = dir / fmt::format("openpose{}", keypoints);
    std::vector<int> identity(static_cast<std::size_t>(keypoints));
    for (int k = 0; k < keypoints; ++k) identity[static_cast<std::size_t>(k)] = k;
    write_openpose(op, s.obs, identity);
    const auto dlc = dir / fmt::format("dlc{}", keypoints);
    write_deeplabcut(dlc, s.obs, s.obs.cameras);
    for (const fs::path& input : {op, dlc}) {
      const Outcome r = triangulate(dir / "rig.json", input, dir / "out.trc", {"--fps", "30"});
      ASSERT_EQ(r.trc.trajectories.markers, s.obs.markers) << input;
      EXPECT_EQ(r.summary["gaps"], 0) << input;
      EXPECT_TRUE(r.summary["warnings"].empty()) << input;
      EXPECT_EQ(r.trc.trajectories.frame_rate, 30.0);
      double worst = 0.0;
      for (std::size_t i = 0; i < s.truth.size(); ++i)
        worst = std::max(worst, (r.trc.trajectories.positions[i] - s.truth[i]).norm());
      EXPECT_LT(worst, 1.5e-6) << input;  // the TRC's 6 decimals (µm)
    }
    if (keypoints == 26) {  // 26 keypoints (HALPE-26's count) is no model kinema knows by name
      const Outcome r = triangulate(dir / "rig.json", op, dir / "out.trc", {"--fps", "30"});
      EXPECT_EQ(r.summary["keypoint_model"], "generic");
    }
  }
  fs::remove_all(dir);
}

TEST(TriangulateRobust, ASyntheticMiscalibratedCameraIsWarnedOfOnStderr) {
  const auto dir = scratch_dir("kinema_synthetic_bad_camera");
  Synthetic s = synthetic(9, 0.5);
  write_deeplabcut(dir / "dlc", s.obs, s.obs.cameras);
  // c3's calibration is off by 1° about its y axis; the rig in millimetres.
  const math::Quat q(Eigen::AngleAxisd(math::radians(1.0), math::Vec3::UnitY()));
  s.rig.cameras[3].cam_from_world.rotation = q * s.rig.cameras[3].cam_from_world.rotation;
  s.rig.cameras[3].cam_from_world.translation = q * s.rig.cameras[3].cam_from_world.translation;
  for (mocap::Camera& c : s.rig.cameras) c.cam_from_world.translation *= 1000.0;
  ASSERT_TRUE(io::write_rig(dir / "rig_mm.toml", s.rig));
  const Outcome r = triangulate(dir / "rig_mm.toml", dir / "dlc", dir / "out.trc",
                                {"--fps", "30", "--rig-unit", "0.001"});
  EXPECT_EQ(r.summary["trc_unit"], "m");
  ASSERT_EQ(r.summary["warnings"].size(), 1u) << r.summary.dump();
  EXPECT_NE(r.err.find("kinema mocap triangulate: warning: camera c3: median "), std::string::npos)
      << r.err;
  EXPECT_GT(r.summary["cameras"][3]["dropped_fraction"].get<double>(), 0.9);
  // Metres: the good cameras' 0.5 px noise, the bad camera left out. The greedy loop can end on
  // the bad camera and one good one when the error lies along their epipolar line (two views
  // cannot see it): 2 of the 108 points here, 6 and 8 cm off (RANSAC over pairs too).
  const auto errors = [&](const Outcome& o) {
    std::vector<double> e;
    for (std::size_t i = 0; i < s.truth.size(); ++i)
      e.push_back((o.trc.trajectories.positions[i] - s.truth[i]).norm());
    std::sort(e.begin(), e.end());
    return e;
  };
  const std::vector<double> greedy = errors(r);
  EXPECT_LT(greedy[greedy.size() / 2], 0.002);
  EXPECT_LT(greedy[greedy.size() - 3], 0.006);
  const Outcome ransac = triangulate(dir / "rig_mm.toml", dir / "dlc", dir / "ransac.trc",
                                     {"--fps", "30", "--rig-unit", "0.001", "--ransac"});
  EXPECT_EQ(ransac.summary["warnings"].size(), 1u);
  EXPECT_LT(errors(ransac)[greedy.size() / 2], 0.002);
  fs::remove_all(dir);
}

TEST(TriangulateAnyModel, BadKeypointOptionsAreOneLineAndExitTwo) {
  const auto dir = scratch_dir("kinema_keypoint_errors");
  const Synthetic s = synthetic(7, 0.0);
  ASSERT_TRUE(io::write_rig(dir / "rig.json", s.rig));
  std::vector<int> identity = {0, 1, 2, 3, 4, 5, 6};
  write_openpose(dir / "openpose", s.obs, identity);
  write_deeplabcut(dir / "dlc", s.obs, s.obs.cameras);
  const std::string op = (dir / "openpose").string();
  const std::string dlc = (dir / "dlc").string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{op, "--keypoint-names", "a,b,c"}, "7 keypoints; 3 keypoint names were given"},
      {{op, "--keypoint-names", "a,b,,d,e,f,g"}, "--keypoint-names: keypoint name 3 is empty"},
      {{op, "--keypoint-names", fmt::format("@{}", (dir / "missing.txt").string())}, "missing.txt"},
      {{op, "--pose-model", "body_25b"}, "the body_25b model has 25"},
      {{op, "--pose-model", "halpe"}, "unknown keypoint model 'halpe'"},
      {{dlc, "--pose-model", "coco"}, "DeepLabCut and kinema files name their own"},
      {{op, "--max-reprojection", "fifteen"}, "auto, none or a number of pixels"},
      {{op, "--max-reprojection", "-3"}, "auto, none or a number of pixels"},
      {{op, "--max-reprojection", "none", "--ransac"}, "--ransac needs a reprojection threshold"},
  };
  for (const auto& [extra, words] : cases) {
    std::vector<std::string> args = {
        "mocap",         "triangulate", "--cameras", (dir / "rig.json").string(),
        "--fps",         "30",          "-o",        (dir / "o.trc").string(),
        "--observations"};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = run_cli(args);
    EXPECT_EQ(r.code, 2) << words;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind("kinema mocap triangulate: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(words), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "o.trc"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace kinema::cli
