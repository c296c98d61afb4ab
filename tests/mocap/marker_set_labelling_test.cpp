// Labelling without a template: a marker set's body model (the generic humanoid, not the true
// skeleton) fitted to unlabelled, shuffled points with ghosts, on real Plug-in-Gait captures
// (../shared/data) and on studio takes of CMU skeletons. The truth is the files' own labels (or
// the studio's): every figure below is checked against it.
#include "kinema/mocap/track/marker_set_labelling.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "kinema_test/corrupt_markers.hpp"
#include "kinema_test/paths.hpp"
#include "kinema_test/reduced.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/io/bvh.hpp"
#include "kinema/io/c3d.hpp"
#include "kinema/mocap/studio/simulate.hpp"
#include "kinema/mocap/track/runs.hpp"
#include "kinema/mocap/track/track.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/generic_humanoid.hpp"
#include "kinema/skeleton/marker_set.hpp"
#include "kinema/skeleton/pose.hpp"

// The heaviest real-data fits (a minute each under the sanitizers) run in Release only; under
// KINEMA_TEST_REDUCED the same code runs here on the BTK walk and the synthetic cases.
#define KINEMA_RELEASE_ONLY()                                                               \
  do {                                                                                      \
    if (::kinema::test::reduced())                                                          \
      GTEST_SKIP() << "runs in Release only (a minute under the sanitizers); the BTK walk " \
                      "covers this code here";                                              \
  } while (false)

namespace kinema::mocap {
namespace {

using math::Vec3;

// A take with the truth: per frame the set's markers (NaN where unseen) and extra real points
// that are no marker of the set (a file's unlabelled "*N" points), which count as ghosts.
struct Truth {
  std::vector<std::string> names;  // the set's order
  double frame_rate = 100.0;
  std::size_t frames = 0;
  std::vector<Vec3> markers;  // [frame · names + marker]
  std::vector<std::vector<Vec3>> extra;
};

// One corrupted frame: the points shuffled, with 1–3 ghosts near the body; the truth per point.
struct Corrupted {
  std::vector<Vec3> points;
  std::vector<int> marker_of_point;  // −1: ghost
};

// ~5 % of the markers dropped (occluded) on top of the file's own gaps.
Corrupted corrupt(const Truth& t, std::size_t f, std::mt19937_64& rng) {
  Corrupted c;
  const std::size_t n = t.names.size();
  std::vector<Vec3> seen;
  std::bernoulli_distribution dropped(0.05);
  for (std::size_t m = 0; m < n; ++m) {
    const Vec3& p = t.markers[f * n + m];
    if (!is_valid_sample(p) || dropped(rng)) continue;
    c.points.push_back(p);
    c.marker_of_point.push_back(static_cast<int>(m));
    seen.push_back(p);
  }
  for (const Vec3& p : t.extra[f]) {
    c.points.push_back(p);
    c.marker_of_point.push_back(-1);
  }
  // Ghosts: 5–25 cm from a random marker (reflections and merged blobs sit near the body).
  std::uniform_int_distribution<int> how_many(1, 3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> reach(0.05, 0.25);
  const int ghosts = seen.empty() ? 0 : how_many(rng);
  for (int g = 0; g < ghosts; ++g) {
    const Vec3& near = seen[std::uniform_int_distribution<std::size_t>(0, seen.size() - 1)(rng)];
    Vec3 d(unit(rng), unit(rng), unit(rng));
    if (d.norm() < 1e-6) d = Vec3::UnitX();
    c.points.push_back(near + reach(rng) * d.normalized());
    c.marker_of_point.push_back(-1);
  }
  std::vector<std::size_t> order(c.points.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  Corrupted shuffled;
  for (const std::size_t i : order) {
    shuffled.points.push_back(c.points[i]);
    shuffled.marker_of_point.push_back(c.marker_of_point[i]);
  }
  return shuffled;
}

struct Score {
  std::size_t frames = 0;
  std::size_t frames_correct = 0;
  std::size_t markers = 0;  // present markers
  std::size_t markers_correct = 0;
  std::size_t ghosts = 0;
  std::size_t ghosts_labelled = 0;
};

// True when every point's label is right (markers, and ghosts left unlabelled).
bool score_frame(const Corrupted& c, const FrameLabelling& l, Score& s) {
  bool all = true;
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const int truth = c.marker_of_point[i];
    const int got = l.marker_of_point[i];
    if (truth >= 0) {
      ++s.markers;
      s.markers_correct += got == truth ? 1 : 0;
    } else {
      ++s.ghosts;
      s.ghosts_labelled += got >= 0 ? 1 : 0;
    }
    all &= got == truth;
  }
  ++s.frames;
  s.frames_correct += all ? 1 : 0;
  return all;
}

// The points of a truth as an unlabelled take: each frame's points shuffled into columns U1…,
// with ghosts; `truth_of` keeps, per frame and column, the marker index (−1 ghost or empty).
MarkerTrajectories unlabelled_take(const Truth& t, std::uint64_t seed,
                                   std::vector<std::vector<int>>& truth_of) {
  std::mt19937_64 rng(seed);
  std::vector<Corrupted> frames;
  std::size_t width = 0;
  for (std::size_t f = 0; f < t.frames; ++f) {
    frames.push_back(corrupt(t, f, rng));
    width = std::max(width, frames.back().points.size());
  }
  std::vector<std::string> names;
  for (std::size_t i = 0; i < width; ++i) {
    std::string name = "U";
    name += std::to_string(i + 1);
    names.push_back(name);
  }
  MarkerTrajectories take = make_trajectories(names, t.frames, t.frame_rate);
  truth_of.assign(t.frames, std::vector<int>(width, -1));
  for (std::size_t f = 0; f < t.frames; ++f)
    for (std::size_t i = 0; i < frames[f].points.size(); ++i) {
      take.at(f, i) = frames[f].points[i];
      truth_of[f][i] = frames[f].marker_of_point[i];
    }
  return take;
}

// `set` restricted to the markers named in `names` (the file's), renamed by `rename` first.
skeleton::MarkerSet subset(skeleton::MarkerSet set, const std::set<std::string>& names,
                           const std::map<std::string, std::string>& rename = {}) {
  std::vector<skeleton::MarkerDef> kept;
  for (skeleton::MarkerDef def : set.markers) {
    if (const auto it = rename.find(def.name); it != rename.end()) def.name = it->second;
    if (names.count(def.name) > 0) kept.push_back(def);
  }
  set.markers = kept;
  return set;
}

// The part after a Vicon subject prefix ("Male:LASI" → "LASI").
std::string bare(const std::string& label) {
  const auto colon = label.rfind(':');
  return colon == std::string::npos ? label : label.substr(colon + 1);
}

// A real C3D file's markers of `set` as a truth; points whose label starts with '*' (the file's
// own unlabelled points) are extras. Other labels (model outputs, angles) are left out.
Truth truth_of_c3d(const std::filesystem::path& file, skeleton::MarkerSet& set,
                   const std::map<std::string, std::string>& rename = {}) {
  auto c3d = io::read_c3d(file);
  EXPECT_TRUE(c3d) << c3d.error().to_string();
  auto traj = io::trajectories_of(*c3d);
  EXPECT_TRUE(traj) << traj.error().to_string();
  std::set<std::string> names;
  for (const std::string& label : traj->markers) names.insert(bare(label));
  set = subset(set, names, rename);
  Truth t;
  t.frame_rate = traj->frame_rate;
  t.frames = traj->frame_count();
  for (const auto& def : set.markers) t.names.push_back(def.name);
  std::vector<int> column(t.names.size(), -1);
  std::vector<std::size_t> extras;
  for (std::size_t c = 0; c < traj->markers.size(); ++c) {
    const std::string name = bare(traj->markers[c]);
    if (!name.empty() && name[0] == '*') extras.push_back(c);
    for (std::size_t m = 0; m < t.names.size(); ++m)
      if (t.names[m] == name) column[m] = static_cast<int>(c);
  }
  t.markers.resize(t.frames * t.names.size());
  t.extra.resize(t.frames);
  for (std::size_t f = 0; f < t.frames; ++f) {
    for (std::size_t m = 0; m < t.names.size(); ++m) {
      // Some files write a marker they lost as (0, 0, 0) with a valid residual: a gap.
      const Vec3& p = traj->at(f, static_cast<std::size_t>(column[m]));
      t.markers[f * t.names.size() + m] =
          p == Vec3::Zero() ? Vec3::Constant(std::numeric_limits<double>::quiet_NaN()) : p;
    }
    for (const std::size_t c : extras)
      if (is_valid_sample(traj->at(f, c))) t.extra[f].push_back(traj->at(f, c));
  }
  return t;
}

// Per-frame labelling of `frames` frames spread over the truth, and label_take on the whole
// take; prints the figures. Returns the per-frame score; `take_correct` says whether the frame
// label_take chose is labelled entirely right.
double fraction(std::size_t a, std::size_t b) { return b == 0 ? 0.0 : double(a) / double(b); }

Score evaluate(const std::string& what, const Truth& t, const MarkerSetModel& model,
               std::size_t frames, bool& take_correct, double& calibrated_accuracy,
               std::size_t* chosen_wrong = nullptr) {
  calibrated_accuracy = 0.0;
  Score s;
  std::map<std::pair<std::string, std::string>, int> wrong;
  std::mt19937_64 rng(7);
  const std::size_t step = std::max<std::size_t>(1, t.frames / frames);
  double fit_seconds = 0.0;
  std::size_t fits = 0;
  for (std::size_t f = 0; f < t.frames; f += step) {
    const Corrupted c = corrupt(t, f, rng);
    std::size_t present = 0;
    for (const int m : c.marker_of_point) present += m >= 0 ? 1 : 0;
    if (present < 3) continue;
    const std::clock_t fit_start = std::clock();  // CPU time: the VM's cores are shared
    auto l = label_frame(model, c.points);
    fit_seconds += static_cast<double>(std::clock() - fit_start) / CLOCKS_PER_SEC;
    ++fits;
    EXPECT_TRUE(l) << l.error().to_string();
    if (!l) continue;
    score_frame(c, *l, s);
    for (std::size_t i = 0; i < c.points.size(); ++i)
      if (c.marker_of_point[i] >= 0 && l->marker_of_point[i] != c.marker_of_point[i]) {
        const int got = l->marker_of_point[i];
        ++wrong[{t.names[static_cast<std::size_t>(c.marker_of_point[i])],
                 got < 0 ? std::string("ghost") : t.names[static_cast<std::size_t>(got)]}];
      }
  }
  // The commonest mistakes per frame (the truth's name → the label's), to see what limits it.
  {
    std::vector<std::pair<int, std::string>> worst;
    for (const auto& [pair, count] : wrong)
      worst.emplace_back(-count, pair.first + "→" + pair.second);
    std::sort(worst.begin(), worst.end());
    std::string line;
    for (std::size_t i = 0; i < std::min<std::size_t>(8, worst.size()); ++i)
      line += fmt::format(" {} ×{}", worst[i].second, -worst[i].first);
    std::printf("[ labelling ] %s: commonest per-frame mistakes:%s\n", what.c_str(), line.c_str());
  }
  std::printf("[ labelling ] %s: label_frame %.1f ms of CPU per frame (%zu frames, %zu markers)\n",
              what.c_str(), fits > 0 ? 1e3 * fit_seconds / static_cast<double>(fits) : 0.0, fits,
              t.names.size());
  std::vector<std::vector<int>> truth;
  const MarkerTrajectories take = unlabelled_take(t, 11, truth);
  const std::clock_t take_start = std::clock();
  auto chosen = label_take(model, take);
  std::printf("[ labelling ] %s: label_take %.2f s of CPU\n", what.c_str(),
              static_cast<double>(std::clock() - take_start) / CLOCKS_PER_SEC);
  EXPECT_TRUE(chosen) << chosen.error().to_string();
  take_correct = false;
  if (chosen) {
    Corrupted c;
    for (std::size_t i = 0; i < take.markers.size(); ++i) {
      c.points.push_back(take.at(chosen->frame, i));
      c.marker_of_point.push_back(truth[chosen->frame][i]);
    }
    Score one;
    take_correct = score_frame(c, chosen->labelling, one);
    // What is wrong, when something is: the truth's name → the label's.
    const auto name_of = [&](int m) {
      return m < 0 ? std::string("ghost") : t.names[static_cast<std::size_t>(m)];
    };
    if (chosen_wrong != nullptr) *chosen_wrong = 0;
    for (std::size_t i = 0; i < c.points.size(); ++i)
      if (chosen->labelling.marker_of_point[i] != c.marker_of_point[i]) {
        if (chosen_wrong != nullptr) ++*chosen_wrong;
        std::printf("[ labelling ] %s: frame %zu: %s labelled %s\n", what.c_str(), chosen->frame,
                    name_of(c.marker_of_point[i]).c_str(),
                    name_of(chosen->labelling.marker_of_point[i]).c_str());
      }
    // The same frames labelled one by one with the body calibrated on the chosen frame.
    const MarkerSetModel calibrated = calibrate_model(model, chosen->labelling);
    Score after;
    std::mt19937_64 again(7);
    for (std::size_t f = 0; f < t.frames; f += step) {
      const Corrupted cf = corrupt(t, f, again);
      std::size_t present = 0;
      for (const int m : cf.marker_of_point) present += m >= 0 ? 1 : 0;
      if (present < 3) continue;
      auto l = label_frame(calibrated, cf.points);
      if (l) score_frame(cf, *l, after);
    }
    calibrated_accuracy = fraction(after.markers_correct, after.markers);
    std::printf(
        "[ labelling ] %s: calibrated on it, per frame %zu/%zu frames fully correct (%.1f %%), "
        "markers %.2f %%\n",
        what.c_str(), after.frames_correct, after.frames,
        100.0 * fraction(after.frames_correct, after.frames), 100.0 * calibrated_accuracy);
    std::printf(
        "[ labelling ] %s: label_take chose frame %zu of %zu (%zu of %zu markers, RMS %.1f mm): "
        "%s\n",
        what.c_str(), chosen->frame, t.frames, chosen->labelling.assigned, t.names.size(),
        1e3 * chosen->labelling.rms_m, take_correct ? "all correct" : "WRONG");
  }
  std::printf(
      "[ labelling ] %s: per frame %zu/%zu frames fully correct (%.1f %%), markers %.2f %% of "
      "%zu, ghosts labelled %zu of %zu\n",
      what.c_str(), s.frames_correct, s.frames, 100.0 * double(s.frames_correct) / double(s.frames),
      100.0 * double(s.markers_correct) / double(s.markers), s.markers, s.ghosts_labelled,
      s.ghosts);
  return s;
}

skeleton::MarkerSet pig() { return *skeleton::builtin_marker_set("plug-in-gait"); }

TEST(MarkerSetLabelling, GenericHumanoidCarriesEveryBuiltInSet) {
  auto body = skeleton::generic_humanoid(1.75);
  ASSERT_TRUE(body) << body.error().to_string();
  // Its roles are the ones map_humanoid finds by itself (by name and structure).
  const auto rest = skeleton::rest_pose(body->skeleton);
  auto mapped =
      skeleton::map_humanoid(body->skeleton, skeleton::joint_positions(body->skeleton, rest));
  ASSERT_TRUE(mapped) << mapped.error().to_string();
  for (const auto role : skeleton::humanoid_roles()) {
    EXPECT_TRUE(body->roles[role].valid()) << skeleton::to_string(role);
    EXPECT_EQ((*mapped)[role], body->roles[role]) << skeleton::to_string(role);
  }
  // Winter's proportions: head top at the height, hips at 0.53 H, knees at 0.285 H.
  const auto p = skeleton::joint_positions(body->skeleton, rest);
  const auto z = [&](skeleton::HumanoidRole r) { return p[body->roles[r].index()].z(); };
  EXPECT_NEAR(z(skeleton::HumanoidRole::kHeadTop), 1.75, 1e-12);
  EXPECT_NEAR(z(skeleton::HumanoidRole::kLeftHip), 0.53 * 1.75, 1e-12);
  EXPECT_NEAR(z(skeleton::HumanoidRole::kRightKnee), 0.285 * 1.75, 1e-12);
  EXPECT_LT(p[body->roles[skeleton::HumanoidRole::kLeftHip].index()].x(), 0.0);  // right is +x
  for (const char* name : {"minimal", "full", "plug-in-gait"}) {
    auto placed = skeleton::place_markers(*skeleton::builtin_marker_set(name), body->skeleton,
                                          body->roles, rest);
    ASSERT_TRUE(placed) << name << ": " << placed.error().to_string();
    EXPECT_EQ(placed->markers.size(), skeleton::builtin_marker_set(name)->markers.size());
  }
  for (const double bad : {0.0, -1.0, 0.2, 3.5, std::nan("")}) {
    auto refused = skeleton::generic_humanoid(bad);
    ASSERT_FALSE(refused);
    EXPECT_NE(refused.error().message.find("0.3 … 3 m"), std::string::npos);
  }
}

TEST(MarkerSetLabelling, RefusesBadOptions) {
  auto model = make_marker_set_model(pig());
  ASSERT_TRUE(model);
  const std::vector<Vec3> points(5, Vec3::Zero());
  EXPECT_FALSE(label_frame(*model, points, {.up = Vec3(0, 0, 2)}));
  EXPECT_FALSE(label_frame(*model, points, {.heading_steps = 0}));
  EXPECT_FALSE(label_frame(*model, points, {.initial_gate_m = 0.05, .max_distance_m = 0.1}));
  EXPECT_FALSE(label_frame(*model, points, {.pose_prior_m_per_rad = -1.0}));
  MarkerTrajectories empty = make_trajectories({"U1"}, 3, 100.0);
  auto none = label_take(*model, empty);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("no frame"), std::string::npos);
  MarkerTrajectories two = make_trajectories({"U1", "U2", "U3"}, 3, 100.0);
  EXPECT_FALSE(label_take(*model, two, {.candidates = 0}));
  EXPECT_FALSE(label_take(*model, two, {.smoothness_m = -1.0}));
  // A tracking of another take (another frame count) is refused before any fit.
  auto other = label_take(*model, two, make_trajectories({"T1"}, 4, 100.0));
  ASSERT_FALSE(other);
  EXPECT_NE(other.error().message.find("4 frames, the points 3"), std::string::npos)
      << other.error().message;
  // Another model's result leaves the model as it is.
  EXPECT_TRUE(calibrate_model(*model, FrameLabelling{}).scalable);
  // Too few points is an answer, not an error.
  auto few = label_frame(*model, std::vector<Vec3>{Vec3::Zero(), Vec3::UnitX()});
  ASSERT_TRUE(few);
  EXPECT_EQ(few->assigned, 0u);
}

// The studio's truth of `set` placed on a CMU skeleton filming `motion`.
Truth truth_of_studio(const skeleton::Motion& motion, const skeleton::MarkerSet& set) {
  Truth t;
  auto placed = skeleton::place_markers(set, motion);
  EXPECT_TRUE(placed) << placed.error().to_string();
  auto take = simulate_take(motion, *placed, {});
  EXPECT_TRUE(take) << take.error().to_string();
  t.names = take->marker_names;
  t.frame_rate = 1.0 / take->frame_time;
  t.frames = take->frame_count;
  t.markers = take->markers_in_world;
  t.extra.resize(t.frames);
  return t;
}

// Plug-in-Gait with the arm marker names Vicon uses (the built-in set says LFRM for LFRA).
skeleton::MarkerSet vicon_pig() {
  skeleton::MarkerSet set = pig();
  for (auto& def : set.markers) {
    if (def.name == "LFRM") def.name = "LFRA";
    if (def.name == "RFRM") def.name = "RFRA";
  }
  return set;
}

constexpr std::size_t kFrames = 30;  // frames labelled one by one per file

TEST(MarkerSetLabelling, PlugInGaitWalkOfBtk) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  skeleton::MarkerSet set = pig();
  const Truth t = truth_of_c3d(data / "c3d/btk_pig/PiG_Motion3_FF.c3d", set);
  ASSERT_EQ(t.names.size(), 16u);  // the lower body: pelvis and legs
  auto model = make_marker_set_model(set);
  ASSERT_TRUE(model) << model.error().to_string();
  bool chosen_correct = false;
  double calibrated = 0.0;
  // Under the sanitizers (35× slower here) a third of the frames one by one; label_take whole.
  const std::size_t frames = test::reduced() ? kFrames / 3 : kFrames;
  const Score s =
      evaluate("btk PiG_Motion3 (walk, 16 markers)", t, *model, frames, chosen_correct, calibrated);
  EXPECT_TRUE(chosen_correct);  // the seed frame of the take is labelled entirely right
  EXPECT_GE(calibrated, 0.8);   // frames labelled with the body calibrated on it
  EXPECT_GE(fraction(s.markers_correct, s.markers), 0.65);
}

// The walk with the tracking tests' corruption (occlusions of 5–60 frames, ghosts that follow a
// marker for up to 10 frames: trajectories of their own): the frame label_take returns is still
// entirely right, with and without the vote (the `mocap track --marker-set` case).
TEST(MarkerSetLabelling, PlugInGaitWalkWithGhostsThatFollowMarkers) {
  KINEMA_RELEASE_ONLY();
  KINEMA_REQUIRE_SHARED_DATA(data);
  skeleton::MarkerSet set = pig();
  const Truth t = truth_of_c3d(data / "c3d/btk_pig/PiG_Motion3_FF.c3d", set);
  ASSERT_EQ(t.names.size(), 16u);
  MarkerTrajectories labelled = make_trajectories(t.names, t.frames, t.frame_rate);
  labelled.positions = t.markers;
  const test::CorruptedTake take = test::corrupt_markers(labelled, {.seed = 3});
  auto model = make_marker_set_model(set);
  ASSERT_TRUE(model);
  const std::size_t slots = take.points.markers.size();
  for (const std::size_t votes : {std::size_t{40}, std::size_t{0}}) {
    auto chosen = label_take(*model, take.points, {.vote_frames = votes});
    ASSERT_TRUE(chosen) << chosen.error().to_string();
    std::size_t wrong = 0;
    std::size_t named = 0;
    for (std::size_t k = 0; k < slots; ++k) {
      const int truth = take.truth[chosen->frame * slots + k];
      if (truth == test::kEmpty) continue;
      const int got = chosen->labelling.marker_of_point[k];
      if (got != (truth == test::kGhost ? -1 : truth)) {
        ++wrong;
        std::printf("[ labelling ] btk walk, following ghosts: %s labelled %s\n",
                    truth < 0 ? "ghost" : t.names[static_cast<std::size_t>(truth)].c_str(),
                    got < 0 ? "ghost" : t.names[static_cast<std::size_t>(got)].c_str());
      }
      named += got >= 0 ? 1 : 0;
    }
    std::printf(
        "[ labelling ] btk walk, following ghosts, vote of %zu frames: frame %zu, %zu named, "
        "%zu wrong\n",
        votes, chosen->frame, named, wrong);
    EXPECT_EQ(wrong, 0u) << votes;
    EXPECT_GE(named, 15u) << votes;
  }
}

TEST(MarkerSetLabelling, PlugInGaitStaticOfBtk) {
  KINEMA_RELEASE_ONLY();
  KINEMA_REQUIRE_SHARED_DATA(data);
  skeleton::MarkerSet set = pig();
  const Truth t = truth_of_c3d(data / "c3d/btk_pig/PiG_Calibration3_FF.c3d", set);
  ASSERT_EQ(t.names.size(), 16u);
  auto model = make_marker_set_model(set);
  ASSERT_TRUE(model);
  bool chosen_correct = false;
  double calibrated = 0.0;
  const Score s = evaluate("btk PiG_Calibration3 (static, 16 markers)", t, *model, kFrames,
                           chosen_correct, calibrated);
  EXPECT_TRUE(chosen_correct);  // the seed frame of the take is labelled entirely right
  EXPECT_GE(calibrated, 0.8);   // frames labelled with the body calibrated on it
  EXPECT_GE(fraction(s.markers_correct, s.markers), 0.72);
}

TEST(MarkerSetLabelling, FullBodyPlugInGaitWithMedialMarkers) {
  KINEMA_RELEASE_ONLY();
  KINEMA_REQUIRE_SHARED_DATA(data);
  // Plug-in-Gait with the medial knee and ankle markers (the `full` set's), named as this lab
  // names them, and a sacrum marker: a lab's own set. This file's upper-body markers are all
  // (0, 0, 0) (gaps), so only the pelvis and legs are seen.
  skeleton::MarkerSet set = vicon_pig();
  const std::map<std::string, std::string> medial = {
      {"LKNM", "LKNEin"}, {"RKNM", "RKNEin"}, {"LMED", "LANKin"}, {"RMED", "RANKin"}};
  const skeleton::MarkerSet full = *skeleton::builtin_marker_set("full");
  for (const auto& def : full.markers)
    if (const auto it = medial.find(def.name); it != medial.end()) {
      skeleton::MarkerDef d = def;
      d.name = it->second;
      set.markers.push_back(d);
    }
  set.markers.push_back({.name = "SACR",
                         .ride = "pelvis",
                         .anchor = "pelvis",
                         .toward = "",
                         .along = 0.0,
                         .offset_in_body = Vec3(0.0, -0.12, 0.07)});
  const Truth t = truth_of_c3d(data / "c3d/btk_others/FunctionalStatic.c3d", set);
  ASSERT_EQ(t.names.size(), 44u);
  auto model = make_marker_set_model(set);
  ASSERT_TRUE(model) << model.error().to_string();
  bool chosen_correct = false;
  double calibrated = 0.0;
  std::size_t wrong = 0;
  const Score s = evaluate("btk FunctionalStatic (PiG + medial + SACR, legs seen)", t, *model,
                           kFrames, chosen_correct, calibrated, &wrong);
  RecordProperty("chosen_frame_correct", chosen_correct ? 1 : 0);
  EXPECT_LE(wrong, 9u);  // points of the chosen frame labelled wrongly (16 before the vote)
  EXPECT_GE(fraction(s.markers_correct, s.markers), 0.04);  // far from good: see docs/mocap.md
}

// The CMU and HDM05 labs' Plug-in-Gait variant: waist markers for the pelvis, shin for tibia,
// and a fifth-metatarsal marker per foot.
skeleton::MarkerSet cmu_variant() {
  skeleton::MarkerSet set = pig();
  set.markers.push_back({.name = "LMT5",
                         .ride = "left_ankle",
                         .anchor = "left_toe",
                         .toward = "",
                         .along = 0.0,
                         .offset_in_body = Vec3(-0.04, -0.02, 0.0)});
  set.markers.push_back({.name = "RMT5",
                         .ride = "right_ankle",
                         .anchor = "right_toe",
                         .toward = "",
                         .along = 0.0,
                         .offset_in_body = Vec3(0.04, -0.02, 0.0)});
  return set;
}
const std::map<std::string, std::string> kCmuNames = {
    {"LASI", "LFWT"}, {"RASI", "RFWT"}, {"LPSI", "LBWT"}, {"RPSI", "RBWT"},
    {"LTIB", "LSHN"}, {"RTIB", "RSHN"}, {"RBAK", "RBAC"}};

TEST(MarkerSetLabelling, CmuCaptureWithWaistMarkers) {
  KINEMA_RELEASE_ONLY();
  KINEMA_REQUIRE_SHARED_DATA(data);
  skeleton::MarkerSet set = cmu_variant();
  const Truth t = truth_of_c3d(data / "c3d/cmu_mocaprecovery/85_12.c3d", set, kCmuNames);
  ASSERT_EQ(t.names.size(), 41u);
  auto model = make_marker_set_model(set);
  ASSERT_TRUE(model) << model.error().to_string();
  bool chosen_correct = false;
  double calibrated = 0.0;
  std::size_t wrong = 0;
  const Score s =
      evaluate("CMU 85_12 (41 markers)", t, *model, kFrames, chosen_correct, calibrated, &wrong);
  // Not yet met: the frame label_take chooses is not entirely right here (docs/mocap.md).
  RecordProperty("chosen_frame_correct", chosen_correct ? 1 : 0);
  EXPECT_LE(wrong, 8u);  // points of the chosen frame labelled wrongly (8 before the vote)
  EXPECT_GE(fraction(s.markers_correct, s.markers), 0.36);
}

TEST(MarkerSetLabelling, Hdm05Capture) {
  KINEMA_RELEASE_ONLY();
  KINEMA_REQUIRE_SHARED_DATA(data);
  skeleton::MarkerSet set = cmu_variant();
  const Truth t =
      truth_of_c3d(data / "c3d/hdm05_mocaprecovery/HDM_mm_01-02_03_120.c3d", set, kCmuNames);
  ASSERT_EQ(t.names.size(), 41u);
  auto model = make_marker_set_model(set);
  ASSERT_TRUE(model);
  bool chosen_correct = false;
  double calibrated = 0.0;
  std::size_t wrong = 0;
  const Score s = evaluate("HDM05 mm_01-02_03 (41 markers, 3 unlabelled points)", t, *model,
                           kFrames, chosen_correct, calibrated, &wrong);
  // Not yet met: the frame label_take chooses is not entirely right here (docs/mocap.md).
  RecordProperty("chosen_frame_correct", chosen_correct ? 1 : 0);
  EXPECT_LE(wrong, 10u);  // points of the chosen frame labelled wrongly (10 before the vote)
  EXPECT_GE(fraction(s.markers_correct, s.markers), 0.40);
}

TEST(MarkerSetLabelling, UpperBodyPlugInGait) {
  KINEMA_RELEASE_ONLY();
  KINEMA_REQUIRE_SHARED_DATA(data);
  skeleton::MarkerSet set = vicon_pig();
  const Truth t = truth_of_c3d(data / "c3d/btk_others/shd01.c3d", set);
  ASSERT_EQ(t.names.size(), 27u);
  auto model = make_marker_set_model(set);
  ASSERT_TRUE(model);
  bool chosen_correct = false;
  double calibrated = 0.0;
  const Score s = evaluate("btk shd01 (upper body, 27 markers)", t, *model, kFrames, chosen_correct,
                           calibrated);
  // The head is turned 60° from the trunk over the whole take: right since the fit restarts
  // with the head turned (docs/mocap.md).
  EXPECT_TRUE(chosen_correct);
  EXPECT_GE(calibrated, 0.88);  // frames labelled with the body calibrated on it (90.2 %)
  EXPECT_GE(fraction(s.markers_correct, s.markers),
            0.62);  // 64.1 % (57.1 % with the head straight)
}

const skeleton::Motion& cmu_walk();

TEST(MarkerSetLabelling, CalibrationPutsEachMarkerOnItsPoint) {
  // The oracle: forward kinematics of the calibrated model at the fitted pose and scale puts
  // every assigned marker exactly on its point; missing markers keep the model's offset.
  const skeleton::MarkerSet set = *skeleton::builtin_marker_set("minimal");
  const Truth t = truth_of_studio(cmu_walk(), set);
  auto model = make_marker_set_model(set);
  ASSERT_TRUE(model);
  std::vector<Vec3> points(t.markers.begin(),
                           t.markers.begin() + static_cast<std::ptrdiff_t>(t.names.size()));
  points[3] = Vec3::Constant(std::nan(""));  // one marker unseen
  auto l = label_frame(*model, points);
  ASSERT_TRUE(l);
  ASSERT_GE(l->assigned, 10u);
  const MarkerSetModel calibrated = calibrate_model(*model, *l);
  EXPECT_FALSE(calibrated.scalable);
  EXPECT_DOUBLE_EQ(calibrated.scale, l->scale);
  std::vector<math::RigidTransform> world(calibrated.skeleton.joint_count());
  skeleton::forward_kinematics(calibrated.skeleton, l->pose, world);
  const Vec3 root = world[calibrated.roles[skeleton::HumanoidRole::kPelvis].index()].translation;
  for (std::size_t i = 0; i < calibrated.markers.markers.size(); ++i) {
    const auto& m = calibrated.markers.markers[i];
    const Vec3 at = root + l->scale * (world[m.ride.index()].apply(m.offset_in_joint) - root);
    if (l->point_of_marker[i] >= 0) {
      EXPECT_LT((at - l->labels.positions[i]).norm(), 1e-9) << m.name;
    } else {
      EXPECT_LT((m.offset_in_joint - model->markers.markers[i].offset_in_joint).norm(), 1e-15);
    }
  }
}

const skeleton::Motion& cmu_walk() {
  static const skeleton::Motion motion = [] {
    auto bvh = io::read_bvh(kinema::test::source_dir().string() + "/examples/motions/cmu_walk.bvh");
    EXPECT_TRUE(bvh) << bvh.error().to_string();
    auto staged = stage_motion(*bvh);
    EXPECT_TRUE(staged) << staged.error().to_string();
    return staged->motion;
  }();
  return motion;
}

// The vote over the caller's tracking (the pipeline's: min_trajectory = 1, every ghost fragment
// reported) gives what label_take's own tracking (min_trajectory = min_length) gives: the
// fragments under vote_min_samples do not vote.
TEST(MarkerSetLabelling, VotesOverTheCallersTrackingAsOverItsOwn) {
  KINEMA_RELEASE_ONLY();
  const skeleton::MarkerSet set = *skeleton::builtin_marker_set("minimal");
  const Truth t = truth_of_studio(cmu_walk(), set);
  std::vector<std::vector<int>> truth;
  const MarkerTrajectories take = unlabelled_take(t, 11, truth);
  auto model = make_marker_set_model(set);
  ASSERT_TRUE(model);
  TrackOptions every;
  every.min_trajectory = 1;
  auto tracked = track_markers(take, every);
  ASSERT_TRUE(tracked) << tracked.error().to_string();
  TrackOptions own;
  own.min_trajectory = own.min_length;
  auto long_only = track_markers(take, own);
  ASSERT_TRUE(long_only);
  // The ghosts' fragments are there: the filter has something to leave out.
  EXPECT_GT(tracked->trajectories.markers.size(), long_only->trajectories.markers.size());
  auto alone = label_take(*model, take);
  ASSERT_TRUE(alone) << alone.error().to_string();
  auto given = label_take(*model, take, tracked->trajectories);
  ASSERT_TRUE(given) << given.error().to_string();
  EXPECT_EQ(given->frame, alone->frame);
  EXPECT_EQ(given->labelling.marker_of_point, alone->labelling.marker_of_point);
  EXPECT_EQ(given->labelling.assigned, alone->labelling.assigned);
}

TEST(MarkerSetLabelling, StudioTakesOfTheBuiltInSetsWithTheGenericBody) {
  KINEMA_RELEASE_ONLY();
  for (const char* name : {"full", "minimal", "plug-in-gait"}) {
    const skeleton::MarkerSet set = *skeleton::builtin_marker_set(name);
    const Truth t = truth_of_studio(cmu_walk(), set);
    auto model = make_marker_set_model(set);
    ASSERT_TRUE(model);
    bool chosen_correct = false;
    double calibrated = 0.0;
    std::size_t wrong = 0;
    const Score s = evaluate(std::string("studio CMU walk, ") + name, t, *model, kFrames,
                             chosen_correct, calibrated, &wrong);
    const std::string which = name;
    // The seed frame is entirely right for the minimal set; not yet for full and plug-in-gait
    // (CLAV, STRN, C7, T10: the studio's CMU skeletons put STRN above CLAV, docs/mocap.md).
    if (which == "minimal") {
      EXPECT_TRUE(chosen_correct) << name;
      EXPECT_GE(calibrated, 0.8) << name;
    } else {
      EXPECT_LE(wrong, which == "full" ? 4u : 6u) << name;  // 5 and 7 before the vote
    }
    EXPECT_GE(fraction(s.markers_correct, s.markers), which == "minimal" ? 0.75 : 0.64) << name;
  }
}

}  // namespace
}  // namespace kinema::mocap
