// Tracking and labelling on real labelled takes of ../shared/data: labels stripped, frames
// shuffled, occlusions punched, ghosts added (kinema_test/corrupt_markers.hpp), then tracked,
// labelled from a complete frame of the uncorrupted take and scored sample by sample.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>

#include "kinema_test/corrupt_markers.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/io/c3d.hpp"
#include "kinema/io/trc.hpp"
#include "kinema/mocap/track/label.hpp"
#include "kinema/mocap/track/label_template.hpp"
#include "kinema/mocap/track/track.hpp"

namespace kinema::mocap {
namespace {

core::Result<MarkerTrajectories> load(const std::filesystem::path& file) {
  if (file.extension() == ".trc") {
    auto data = io::read_trc(file);
    if (!data) return data.error();
    return data->trajectories;
  }
  auto c3d = io::read_c3d(file);
  if (!c3d) return c3d.error();
  return io::trajectories_of(*c3d);
}

struct Figures {
  test::LabelScore score;
  LabelResult label;
  TrackResult track;
  double seconds = 0.0;
};

Figures run(const MarkerTrajectories& truth, std::uint64_t seed) {
  Figures fig;
  const test::CorruptedTake take = test::corrupt_markers(truth, {.seed = seed});
  const auto t0 = std::chrono::steady_clock::now();
  auto tracked = track_markers(take.points, {.min_trajectory = 1});
  EXPECT_TRUE(tracked) << tracked.error().message;
  if (!tracked) return fig;
  auto tmpl = template_from_frame(truth);
  EXPECT_TRUE(tmpl) << tmpl.error().message;
  if (!tmpl) return fig;
  auto labelled = label_markers(tracked->trajectories, *tmpl);
  EXPECT_TRUE(labelled) << labelled.error().message;
  if (!labelled) return fig;
  fig.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fig.score = test::score_labelling(take, labelled->trajectories);
  fig.label = *labelled;
  fig.track = *tracked;
  return fig;
}

void report(std::string_view name, const Figures& f) {
  std::printf(
      "%s: %zu samples, %.4f %% labelled correctly, %zu wrong, %.2f swaps/1e4, %zu ghosts "
      "labelled; %zu pieces, %zu labels, %zu swaps repaired, %.2f s\n",
      std::string(name).c_str(), f.score.samples, 100.0 * f.score.correct_fraction(), f.score.wrong,
      f.score.swaps_per_10k(), f.score.ghosts_labelled, f.label.pieces, f.label.labelled,
      f.label.swaps_repaired, f.seconds);
}

// What a real file must reach after corruption. The targets are ≥ 99.9 % correct,
// ≤ 1 swap per 10⁴ marker-frames and no ghost labelled; where a file does not reach them yet the
// test asserts the figure it holds (docs/mocap.md, "Tracking and labelling", lists both).
struct Expect {
  double min_correct = 0.999;
  double max_swaps_per_10k = 1.0;
  std::size_t max_ghosts = 0;
};

struct Case {
  const char* file;
  std::size_t step = 1;           // 2: every other frame (120 Hz → 60 Hz)
  std::size_t frames = 2000;      // a window from the first frame (a few seconds of run time)
  std::size_t first_markers = 0;  // only the first n markers (0: all but unnamed '*' points)
};

MarkerTrajectories prepare(const MarkerTrajectories& t, const Case& c) {
  // The same window under the sanitizers: the figures depend on the window, and a reduced run
  // must not check a weaker claim (about 1 s each in Release).
  const std::size_t frames = c.frames;

  MarkerTrajectories w = test::subsample(t, c.step, 0, frames);
  std::vector<std::string> names;
  for (const std::string& n : w.markers)
    if (!n.empty() && n[0] != '*') names.push_back(n);  // '*12': an unnamed point, not a marker
  if (c.first_markers > 0 && names.size() > c.first_markers) names.resize(c.first_markers);
  return test::select_markers(w, names);
}

void check(const Case& c, const Expect& e) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto t = load(data / c.file);
  ASSERT_TRUE(t) << t.error().message;
  const MarkerTrajectories truth = prepare(*t, c);
  const Figures f = run(truth, 1);
  report(fmt::format("{} (every {} frame(s), {} Hz)", c.file, c.step, truth.frame_rate), f);
  // The harness really corrupted the take: ~5 % of the samples removed, 1–3 ghosts per frame.
  const test::CorruptedTake take = test::corrupt_markers(truth, {.seed = 1});
  EXPECT_GT(take.removed_samples, take.true_samples / 40);
  EXPECT_GE(take.ghost_samples, truth.frame_count());
  EXPECT_GE(f.score.correct_fraction(), e.min_correct);
  EXPECT_LE(f.score.swaps_per_10k(), e.max_swaps_per_10k);
  EXPECT_LE(f.score.ghosts_labelled, e.max_ghosts);
}

// 41 markers at 120 Hz (numediart MocapRecovery's copy of CMU 85_12, gap-free).
TEST(TrackRealData, Cmu85_12At120Hz) {
  check({.file = "c3d/cmu_mocaprecovery/85_12.c3d"}, {});  // 99.99 %: the targets
}
TEST(TrackRealData, Cmu85_12At60Hz) {
  check({.file = "c3d/cmu_mocaprecovery/85_12.c3d", .step = 2},
        {.min_correct = 0.998});  // 99.895 %
}
// HDM05 (44 points, 41 named markers, 120 Hz).
TEST(TrackRealData, Hdm05At120Hz) {
  check({.file = "c3d/hdm05_mocaprecovery/HDM_mm_01-02_03_120.c3d"}, {});  // 100 %: the targets
}
TEST(TrackRealData, Hdm05At120HzFirst600Frames) {
  check({.file = "c3d/hdm05_mocaprecovery/HDM_mm_01-02_03_120.c3d", .frames = 600}, {});
}
TEST(TrackRealData, Hdm05At60Hz) {
  check({.file = "c3d/hdm05_mocaprecovery/HDM_mm_01-02_03_120.c3d", .step = 2},
        {});  // 100 %: the targets
}
// Plug-in-Gait walk (BTKData): its 16 lower-body markers (the other points are model outputs).
TEST(TrackRealData, PluginGaitWalkAt100Hz) {
  check({.file = "c3d/btk_pig/PiG_Motion3_FF.c3d", .first_markers = 16}, {});  // 100 %
}
TEST(TrackRealData, PluginGaitWalkAt50Hz) {
  check({.file = "c3d/btk_pig/PiG_Motion3_FF.c3d", .step = 2, .first_markers = 16},
        {});  // 100 % (147 frames: one lost piece would weigh 0.5 %)
}
// OpenSim's gait2354 walk (41 markers, 60 Hz, 151 frames).
TEST(TrackRealData, OpenSimWalkAt60Hz) {
  check({.file = "opensim/gait2354_subject01_walk/subject01_walk1.trc"}, {});  // 100 % (151 frames)
}
// Pose2Sim's triangulated keypoints (21, 60 Hz, 100 frames): the Butterworth-filtered file;
// the raw one jitters by up to 0.3 m per frame (p99 of the second difference 0.17 m), more than
// the distance between toe and heel keypoints, so no frame-to-frame tracker keeps identities.
TEST(TrackRealData, Pose2SimBalancingAt60Hz) {
  check({.file = "multicam/pose2sim_demo/S00_P00_SingleParticipant/S00_P00_T01_BalancingTrial/"
                 "pose-3d/S00_P00_T01_BalancingTrial_0-100_filt_butterworth.trc"},
        {.min_correct = 0.68, .max_swaps_per_10k = 27.0, .max_ghosts = 0});  // 68.3 %, 26.9
}

// A template in another pose: the plug-in-gait walk labelled from its static calibration trial
// (the same subject standing; the same 16 markers), corrupted as above. No frame of the walk
// matches the standing pose within 2 cm, so the seed is judged by the take's rigid pairs.
TEST(TrackRealData, PluginGaitWalkFromItsStaticTrial) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const Case c{.file = "c3d/btk_pig/PiG_Motion3_FF.c3d", .first_markers = 16};
  const auto walk = load(data / c.file);
  ASSERT_TRUE(walk) << walk.error().message;
  const MarkerTrajectories truth = prepare(*walk, c);
  const auto still = load(data / "c3d/btk_pig/PiG_Calibration3_FF.c3d");
  ASSERT_TRUE(still) << still.error().message;
  auto tmpl = template_from_frame(test::select_markers(*still, truth.markers));
  ASSERT_TRUE(tmpl) << tmpl.error().message;
  const test::CorruptedTake take = test::corrupt_markers(truth, {.seed = 1});
  auto tracked = track_markers(take.points, {.min_trajectory = 1});
  ASSERT_TRUE(tracked) << tracked.error().message;
  auto labelled = label_markers(tracked->trajectories, *tmpl);
  ASSERT_TRUE(labelled) << labelled.error().message;
  Figures f;
  f.score = test::score_labelling(take, labelled->trajectories);
  f.label = *labelled;
  report("PiG walk from its static trial", f);
  // 99.88 % (was 5.9 % before the seed by rigid pairs; docs/mocap.md).
  EXPECT_GE(f.score.correct_fraction(), 0.998);
  EXPECT_EQ(f.score.wrong, 0U);
  EXPECT_EQ(f.score.ghosts_labelled, 0U);
}

// Without occlusions and ghosts (labels stripped, frames shuffled) tracking and the template
// match alone label (nearly) every sample: HDM05 at 60 Hz loses 8 of 41,000 where two markers
// pass within a centimetre and the tracker breaks a trajectory into pieces too short to keep.
TEST(TrackRealData, ShuffledOnlyIsLabelledPerfectly) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  for (const Case c :
       {Case{.file = "c3d/cmu_mocaprecovery/85_12.c3d", .frames = 1000},
        Case{.file = "c3d/hdm05_mocaprecovery/HDM_mm_01-02_03_120.c3d", .step = 2, .frames = 1000},
        Case{.file = "opensim/gait2354_subject01_walk/subject01_walk1.trc"}}) {
    const auto t = load(data / c.file);
    ASSERT_TRUE(t) << t.error().message;
    const MarkerTrajectories truth = prepare(*t, c);
    const test::CorruptedTake take = test::corrupt_markers(
        truth, {.seed = 3, .occluded_fraction = 0.0, .min_ghosts = 0, .max_ghosts = 0});
    auto tracked = track_markers(take.points, {.min_trajectory = TrackOptions{}.min_length});
    ASSERT_TRUE(tracked);
    auto tmpl = template_from_frame(truth);
    ASSERT_TRUE(tmpl);
    auto labelled = label_markers(tracked->trajectories, *tmpl);
    ASSERT_TRUE(labelled);
    const test::LabelScore s = test::score_labelling(take, labelled->trajectories);
    EXPECT_GE(s.correct_fraction(), 0.999) << c.file;
    EXPECT_EQ(s.wrong, 0U) << c.file;
    EXPECT_EQ(tracked->trajectories.markers.size(), truth.markers.size()) << c.file;
  }
}

}  // namespace
}  // namespace kinema::mocap
