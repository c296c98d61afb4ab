// Tracking and labelling on synthetic takes (rigid bodies on smooth paths), where every sample's
// truth is known: options, failures, ghosts, gaps, and the template labelling end to end.
#include "kinema/mocap/track/track.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "kinema_test/corrupt_markers.hpp"

#include "kinema/mocap/track/label.hpp"
#include "kinema/mocap/track/label_template.hpp"

namespace kinema::mocap {
namespace {

TEST(Track, OptionsValidateNameTheField) {
  EXPECT_TRUE(TrackOptions{}.validate());
  const auto bad = TrackOptions{.neighbour_fraction = 0.7}.validate();
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("neighbour_fraction"), std::string::npos);
  EXPECT_FALSE((TrackOptions{.max_gap = 0}.validate()));
  EXPECT_FALSE((TrackOptions{.min_gate_m = 0.05, .max_gate_m = 0.01}.validate()));
  EXPECT_TRUE(LabelOptions{}.validate());
  EXPECT_FALSE((LabelOptions{.seed_majority = 0.4}.validate()));
}

TEST(Track, BadInputIsRefusedNotCrashed) {
  MarkerTrajectories t = make_trajectories({"U1", "U2"}, 3, 100.0);
  t.positions.pop_back();
  const auto r = track_markers(t);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, core::ErrorCode::kInvalidArgument);
  const MarkerTrajectories empty = make_trajectories({"U1"}, 0, 100.0);
  const auto e = track_markers(empty);
  ASSERT_TRUE(e) << e.error().message;
  EXPECT_TRUE(e->trajectories.markers.empty());
  LabelTemplate two{{"A", "B"}, {math::Vec3::Zero(), math::Vec3::UnitX()}};
  const auto l = label_markers(make_trajectories({"T1"}, 2, 100.0), two);
  ASSERT_FALSE(l);
  EXPECT_NE(l.error().message.find("at least 3"), std::string::npos);
}

// A flicker of fewer than min_length samples is a ghost by default; with min_trajectory = 1
// (for a labeller to judge) it is reported as a trajectory of its own, never joined to another,
// and the marker's trajectory is the same either way.
TEST(Track, ShortFragmentsAreKeptOnlyWhenAsked) {
  MarkerTrajectories t = make_trajectories({"U1", "U2"}, 40, 100.0);
  for (std::size_t f = 0; f < 40; ++f) t.at(f, 0) = math::Vec3(0.01 * static_cast<double>(f), 0, 1);
  t.at(20, 1) = math::Vec3(0.2, 0.5, 1.0);  // two frames of a point half a metre away
  t.at(21, 1) = math::Vec3(0.21, 0.5, 1.0);
  const auto dropped = track_markers(t);
  ASSERT_TRUE(dropped) << dropped.error().message;
  EXPECT_EQ(dropped->trajectories.markers.size(), 1U);
  EXPECT_EQ(dropped->unlabelled_points, 2U);
  EXPECT_EQ(dropped->ghost_trajectories, 1U);
  const auto kept = track_markers(t, {.min_trajectory = 1});
  ASSERT_TRUE(kept) << kept.error().message;
  ASSERT_EQ(kept->trajectories.markers.size(), 2U);
  EXPECT_EQ(kept->unlabelled_points, 0U);
  EXPECT_EQ(kept->ghost_trajectories, 0U);
  for (std::size_t f = 0; f < 40; ++f) {
    EXPECT_EQ(kept->trajectories.at(f, 0), t.at(f, 0));
    const bool flicker = f == 20 || f == 21;
    EXPECT_EQ(kept->trajectories.at(f, 1).allFinite(), flicker) << f;
  }
  EXPECT_FALSE((TrackOptions{.min_trajectory = 0}.validate()));
}

// Shuffled frames of a clean take: one trajectory per marker, every sample kept, none mixed.
TEST(Track, ShuffledCleanTakeGivesOneTrajectoryPerMarker) {
  const MarkerTrajectories truth = test::rigid_bodies_take(5, 400, 100.0);
  const test::CorruptedTake take = test::corrupt_markers(
      truth, {.seed = 2, .occluded_fraction = 0.0, .min_ghosts = 0, .max_ghosts = 0});
  for (const MotionModel model :
       {MotionModel::kConstantVelocity, MotionModel::kConstantAcceleration}) {
    const auto r = track_markers(take.points, {.model = model});
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->trajectories.markers.size(), truth.markers.size());
    EXPECT_EQ(r->births, truth.markers.size());
    EXPECT_EQ(r->unlabelled_points, 0U);
    EXPECT_EQ(r->trajectories.markers.front(), "T1");
    // Each T column follows exactly one true marker.
    for (std::size_t c = 0; c < r->trajectories.markers.size(); ++c) {
      int marker = -1;
      for (std::size_t f = 0; f < truth.frame_count(); ++f) {
        const math::Vec3& p = r->trajectories.at(f, c);
        ASSERT_TRUE(p.allFinite());
        int here = -1;
        for (std::size_t m = 0; m < truth.markers.size(); ++m)
          if (truth.at(f, m) == p) here = static_cast<int>(m);
        if (marker < 0) marker = here;
        ASSERT_EQ(here, marker) << "T" << c + 1 << " changed marker at frame " << f;
      }
    }
  }
}

// Ghosts living at most 10 frames are left out; short occlusions are bridged.
TEST(Track, GhostsLeftOutAndGapsBridged) {
  const MarkerTrajectories truth = test::rigid_bodies_take(4, 600, 100.0);
  const test::CorruptedTake take = test::corrupt_markers(truth, {.seed = 4, .max_occlusion = 30});
  const auto r = track_markers(take.points, {.max_gap = 40});
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_GT(r->ghost_trajectories, 0U);
  // Every ghost sample is left out of the reported trajectories.
  std::size_t ghosts_reported = 0;
  for (std::size_t f = 0; f < truth.frame_count(); ++f)
    for (std::size_t c = 0; c < r->trajectories.markers.size(); ++c) {
      const math::Vec3& p = r->trajectories.at(f, c);
      if (!p.allFinite()) continue;
      for (std::size_t k = 0; k < take.points.markers.size(); ++k)
        if (take.points.at(f, k) == p &&
            take.truth[f * take.points.markers.size() + k] == test::kGhost)
          ++ghosts_reported;
    }
  // A ghost that appears where an occluded marker's trajectory expects it can be taken up for a
  // frame or two before the marker returns (15 of ~1,200 ghost samples here).
  EXPECT_LE(ghosts_reported, take.ghost_samples / 50);
  EXPECT_GT(r->reidentified, 0U);
  EXPECT_LT(r->trajectories.markers.size(), 2 * truth.markers.size());
}

// Template labelling end to end on the synthetic take (the harness of the real-data tests).
// Without occlusions every sample is labelled right; with them (5–60 frames, 5 % of samples) it
// reaches 91.7 % and mislabels 1,446 samples of these 4-marker bodies that spin at up to
// 2 rad/s (a returning marker placed by three partners' distances alone can take its mirror
// image's label): a known weakness (docs/mocap.md), asserted at what holds so that a
// regression shows.
TEST(Label, SyntheticTakeLabelledFromItsFirstFrame) {
  const MarkerTrajectories truth = test::rigid_bodies_take(6, 800, 100.0);
  const test::CorruptedTake take = test::corrupt_markers(truth, {.seed = 9});
  const auto tracked = track_markers(take.points, {.min_trajectory = TrackOptions{}.min_length});
  ASSERT_TRUE(tracked) << tracked.error().message;
  const auto tmpl = template_from_frame(truth, 0);
  ASSERT_TRUE(tmpl) << tmpl.error().message;
  const auto labelled = label_markers(tracked->trajectories, *tmpl);
  ASSERT_TRUE(labelled) << labelled.error().message;
  // The template's names first, in its order.
  for (std::size_t k = 0; k < truth.markers.size(); ++k)
    EXPECT_EQ(labelled->trajectories.markers[k], truth.markers[k]);
  const test::LabelScore s = test::score_labelling(take, labelled->trajectories);
  std::printf("synthetic spinning bodies: %.2f %% labelled correctly, %zu wrong\n",
              100.0 * s.correct_fraction(), s.wrong);
  EXPECT_EQ(s.ghosts_labelled, 0U);
  // 91.7 % with g++ (Release; 92.4 % before the stale-seed rule), 90.4 % with clang under the
  // sanitizers before it (not re-measured): near-tied costs of the
  // mirror-image cases resolve differently with another compiler's rounding.
  EXPECT_GE(s.correct_fraction(), 0.90);
  EXPECT_LE(s.wrong, 1500U);
  // Clean (shuffled only): all of it.
  const test::CorruptedTake clean = test::corrupt_markers(
      truth, {.seed = 9, .occluded_fraction = 0.0, .min_ghosts = 0, .max_ghosts = 0});
  const auto clean_tracked =
      track_markers(clean.points, {.min_trajectory = TrackOptions{}.min_length});
  ASSERT_TRUE(clean_tracked);
  const auto clean_labelled = label_markers(clean_tracked->trajectories, *tmpl);
  ASSERT_TRUE(clean_labelled);
  const test::LabelScore c = test::score_labelling(clean, clean_labelled->trajectories);
  EXPECT_EQ(c.correct, c.samples);
}

// Every fragment reported (min_trajectory = 1) for the labeller, then those no label takes left
// out below min_unnamed samples: fewer T columns, the same named samples, their points counted
// as unlabelled.
TEST(Label, ShortUnnamedFragmentsAreLeftOutWhenAsked) {
  const MarkerTrajectories truth = test::rigid_bodies_take(3, 400, 100.0);
  const test::CorruptedTake take = test::corrupt_markers(truth, {.seed = 5});
  const auto tracked = track_markers(take.points, {.min_trajectory = 1});
  ASSERT_TRUE(tracked) << tracked.error().message;
  const auto tmpl = template_from_frame(truth, 0);
  ASSERT_TRUE(tmpl);
  const auto all = label_markers(tracked->trajectories, *tmpl);
  const auto kept = label_markers(tracked->trajectories, *tmpl, {.min_unnamed = 4});
  ASSERT_TRUE(all && kept);
  const auto count_short = [&](const LabelResult& r) {
    std::size_t n = 0;
    for (std::size_t c = truth.markers.size(); c < r.trajectories.markers.size(); ++c) {
      std::size_t valid = 0;
      for (std::size_t f = 0; f < r.trajectories.frame_count(); ++f)
        valid += r.trajectories.at(f, c).allFinite() ? 1U : 0U;
      n += valid < 4 ? 1U : 0U;
    }
    return n;
  };
  EXPECT_GT(count_short(*all), 0U);  // the ghosts' flicker is there to leave out
  EXPECT_EQ(count_short(*kept), 0U);
  EXPECT_LT(kept->unnamed, all->unnamed);
  EXPECT_EQ(kept->unnamed + count_short(*all), all->unnamed);
  EXPECT_EQ(kept->unlabelled_points, all->unlabelled_points);
  const test::LabelScore a = test::score_labelling(take, all->trajectories);
  const test::LabelScore k = test::score_labelling(take, kept->trajectories);
  EXPECT_EQ(a.correct, k.correct);
  EXPECT_EQ(a.wrong, k.wrong);
  EXPECT_FALSE(label_markers(tracked->trajectories, *tmpl, {.min_unnamed = 0}));
}

}  // namespace
}  // namespace kinema::mocap
