// `kinema mocap track`, in process: a synthetic take of rigid bodies written labelled, stripped
// and shuffled into U1…Un, tracked and named from its labelled first frame; the errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "kinema_test/cli_runner.hpp"
#include "kinema_test/corrupt_markers.hpp"
#include "kinema_test/paths.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/core/file.hpp"
#include "kinema/io/c3d.hpp"
#include "kinema/io/marker_set_json.hpp"
#include "kinema/io/trc.hpp"
#include "kinema/skeleton/marker_set.hpp"

namespace kinema::cli {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

fs::path scratch(const std::string& name) {
  const fs::path dir = kinema::test::binary_dir() / "test-output" / "cli-track";
  fs::create_directories(dir);
  return dir / name;
}

struct Files {
  fs::path labelled, points;
  mocap::MarkerTrajectories truth;
  test::CorruptedTake take;
};

Files write_take() {
  Files f;
  f.truth = test::rigid_bodies_take(4, 300, 100.0);
  f.take =
      test::corrupt_markers(f.truth, {.seed = 5, .occluded_fraction = 0.03, .max_occlusion = 20});
  f.labelled = scratch("labelled.trc");
  f.points = scratch("points.trc");
  io::TrcData labelled = io::trc_of(f.truth, "labelled");
  labelled.units = "mm";
  EXPECT_TRUE(io::write_trc(f.labelled, labelled, {.decimals = 9}));
  io::TrcData points = io::trc_of(f.take.points, "points");
  points.units = "mm";
  EXPECT_TRUE(io::write_trc(f.points, points, {.decimals = 9}));
  return f;
}

TEST(TrackCommand, TracksAndNamesFromATemplate) {
  const Files f = write_take();
  const fs::path out = scratch("tracked.trc");
  const auto r = run_cli({"mocap", "track", f.points.string(), "-o", out.string(), "--template",
                          f.labelled.string(), "--max-gap", "30"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["frames"], 300);
  EXPECT_GE(doc["labelled"].get<int>(), 15);  // all 16 but one (see tests/mocap/track_test.cpp)
  EXPECT_GE(doc["trajectories"].get<int>(), 16);
  EXPECT_GE(doc["unlabelled_points"].get<std::size_t>(), f.take.ghost_samples / 2);
  EXPECT_TRUE(doc.contains("swaps_repaired"));
  // The output: the template's names first, in its order, in the input's unit.
  const auto written = io::read_trc(out);
  ASSERT_TRUE(written) << written.error().message;
  EXPECT_EQ(written->units, "mm");
  const auto& names = written->trajectories.markers;
  ASSERT_GE(names.size(), 16U);
  for (std::size_t k = 0; k < 16; ++k) EXPECT_EQ(names[k], f.truth.markers[k]);
  // Named samples where the truth has that marker (the file's 9 decimals of mm), and others.
  std::size_t right = 0;
  std::size_t wrong = 0;
  for (std::size_t fr = 0; fr < 300; ++fr) {
    for (std::size_t k = 0; k < 16; ++k) {
      const math::Vec3& p = written->trajectories.at(fr, k);
      if (!p.allFinite()) continue;
      ++((p - f.truth.at(fr, k)).norm() < 1e-6 ? right : wrong);
    }
  }
  // What holds on this small take (the library's figures: docs/mocap.md).
  EXPECT_GE(static_cast<double>(right), 0.65 * static_cast<double>(f.take.true_samples));
  EXPECT_LE(wrong, right / 10);
}

TEST(TrackCommand, WithoutTemplateWritesUnnamedTrajectories) {
  const Files f = write_take();
  const fs::path out = scratch("unnamed.trc");
  const auto r = run_cli({"mocap", "track", f.points.string(), "-o", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["labelled"], 0);
  const auto written = io::read_trc(out);
  ASSERT_TRUE(written);
  ASSERT_FALSE(written->trajectories.markers.empty());
  EXPECT_EQ(written->trajectories.markers[0], "T1");
  EXPECT_EQ(doc["trajectories"], written->trajectories.markers.size());
}

TEST(TrackCommand, ErrorsAreOneLineAndExitTwo) {
  const Files f = write_take();
  const fs::path out = scratch("never.trc");
  fs::remove(out);
  auto expect_error = [&](const std::vector<std::string>& args, const std::string& needle) {
    const auto r = run_cli(args);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  };
  expect_error({"mocap", "track", "missing.trc", "-o", out.string()}, "kinema mocap track: ");
  expect_error({"mocap", "track", f.points.string(), "-o", scratch("x.csv").string()},
               "the output is a .trc file");
  expect_error({"mocap", "track", f.points.string(), "-o", out.string(), "--template",
                f.labelled.string(), "--template-frame", "5000"},
               "template frame 5000 is out of range");
  expect_error({"mocap", "track", f.points.string(), "-o", out.string(), "--template-frame", "3"},
               "--template-frame needs --template");
  expect_error({"mocap", "track", f.points.string(), "-o", out.string(), "--template",
                scratch("t.json").string()},
               "is not a .trc or .c3d file");
}

}  // namespace
}  // namespace kinema::cli

namespace kinema::cli {
namespace {

// A real C3D end to end: CMU 85_12 (41 markers, 4,499 frames at 120 Hz, gap-free) read as
// unlabelled points and named from its own first frame: no sample under another marker's name,
// and all but 81 of 184,459 back under their own (where two markers pass within 5 mm the tracker
// breaks them into pieces: the rest are in T columns or left out as too short).
TEST(TrackCommand, RealC3dNamedFromItsOwnFirstFrame) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const fs::path input = data / "c3d/cmu_mocaprecovery/85_12.c3d";
  const fs::path out = scratch("85_12_tracked.trc");
  const auto r = run_cli({"mocap", "track", input.string(), "-o", out.string(), "--template",
                          input.string(), "--template-frame", "0"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["frames"], 4499);
  EXPECT_EQ(doc["labelled"], 41);
  EXPECT_GE(doc["trajectories"].get<int>(), 41);
  const auto original = io::read_c3d(input);
  ASSERT_TRUE(original);
  const auto truth = io::trajectories_of(*original);
  ASSERT_TRUE(truth);
  const auto written = io::read_trc(out);
  ASSERT_TRUE(written) << written.error().message;
  EXPECT_EQ(written->units, original->point_units);
  const auto& names = written->trajectories.markers;
  ASSERT_GE(names.size(), 41U);
  std::size_t same = 0;
  std::size_t other = 0;
  for (std::size_t f = 0; f < 4499; ++f) {
    for (std::size_t m = 0; m < 41; ++m) {
      EXPECT_EQ(names[m], truth->markers[m]);
      const math::Vec3& p = written->trajectories.at(f, m);
      if (!p.allFinite()) continue;
      ++((p - truth->at(f, m)).norm() < 1e-6 ? same : other);
    }
  }
  std::printf("85_12 through the CLI: %zu of %zu samples under their own name, %zu under another\n",
              same, truth->positions.size(), other);
  EXPECT_EQ(other, 0U);
  EXPECT_GE(static_cast<double>(same), 0.995 * static_cast<double>(truth->positions.size()));
}

// Without a template: the names come from a marker set, the plug-in-gait markers the capture has
// (a marker-set file), fitted to the take (BTK's walk, its 16 lower-body markers stripped of their
// names and shuffled, with ghosts and gaps).
TEST(TrackCommand, NamesFromAMarkerSetWithoutATemplate) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  auto c3d = io::read_c3d(data / "c3d/btk_pig/PiG_Motion3_FF.c3d");
  ASSERT_TRUE(c3d) << c3d.error().to_string();
  auto all = io::trajectories_of(*c3d);
  ASSERT_TRUE(all);
  // The file's first 16 points are the markers (the rest are model outputs).
  mocap::MarkerTrajectories truth = mocap::make_trajectories(
      std::vector<std::string>(all->markers.begin(), all->markers.begin() + 16), all->frame_count(),
      all->frame_rate);
  truth.times = all->times;
  for (std::size_t f = 0; f < all->frame_count(); ++f)
    for (std::size_t m = 0; m < 16; ++m) truth.at(f, m) = all->at(f, m);
  const test::CorruptedTake take = test::corrupt_markers(truth, {.seed = 3});
  const fs::path points = scratch("pig_points.trc");
  ASSERT_TRUE(io::write_trc(points, io::trc_of(take.points, "points"), {.decimals = 9}));
  // The lab's protocol: the plug-in-gait markers this capture has, as a marker-set file.
  auto set = skeleton::builtin_marker_set("plug-in-gait");
  ASSERT_TRUE(set);
  std::vector<skeleton::MarkerDef> kept;
  for (const skeleton::MarkerDef& def : set->markers)
    if (std::find(truth.markers.begin(), truth.markers.end(), def.name) != truth.markers.end())
      kept.push_back(def);
  ASSERT_EQ(kept.size(), 16U);
  set->markers = kept;
  const fs::path set_file = scratch("pig_lower_body.json");
  ASSERT_TRUE(core::write_file_atomic(set_file, io::format_marker_set_json(*set)));
  const fs::path out = scratch("pig_named.trc");
  const auto r = run_cli(
      {"mocap", "track", points.string(), "-o", out.string(), "--marker-set", set_file.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto written = io::read_trc(out);
  ASSERT_TRUE(written) << written.error().message;
  std::size_t right = 0;
  std::size_t wrong = 0;
  for (std::size_t m = 0; m < 16; ++m) {
    const auto& names = written->trajectories.markers;
    const auto it = std::find(names.begin(), names.end(), truth.markers[m]);
    ASSERT_NE(it, names.end()) << truth.markers[m];
    const auto column = static_cast<std::size_t>(it - names.begin());
    for (std::size_t f = 0; f < truth.frame_count(); ++f) {
      const math::Vec3& p = written->trajectories.at(f, column);
      if (!p.allFinite()) continue;
      ++((p - truth.at(f, m)).norm() < 1e-4 ? right : wrong);  // the output's decimals (metres)
    }
  }
  std::printf(
      "PiG walk named from its plug-in-gait markers: %zu samples under their own name, %zu "
      "under another (of %zu true samples)\n",
      right, wrong, take.true_samples);
  // Measured: 3,889 of 4,086 under their own name (95.2 %), 192 under another (77.6 % and 431
  // before label_take's vote). The seed frame is entirely right on this walk corrupted the same way
  // (MarkerSetLabelling.PlugInGaitWalkWithGhostsThatFollowMarkers); what is wrong comes from
  // carrying its names along the take (label_markers), still short of a template's figures
  // (TracksAndNamesFromATemplate, docs/mocap.md).
  EXPECT_GE(static_cast<double>(right), 0.95 * static_cast<double>(take.true_samples));
  EXPECT_LE(static_cast<double>(wrong), 0.05 * static_cast<double>(take.true_samples));
  // A template and a marker set exclude each other.
  const auto both = run_cli({"mocap", "track", points.string(), "-o", out.string(), "--template",
                             points.string(), "--marker-set", "full"});
  EXPECT_EQ(both.code, 2);
  EXPECT_NE(both.err.find("exclude each other"), std::string::npos) << both.err;
  const auto unknown =
      run_cli({"mocap", "track", points.string(), "-o", out.string(), "--marker-set", "nonesuch"});
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.err.find("--marker-set"), std::string::npos) << unknown.err;
}

}  // namespace
}  // namespace kinema::cli
