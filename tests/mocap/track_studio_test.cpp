// Tracking and labelling on a studio take through the whole optical pipeline: the bundled CMU
// walk filmed by 8 simulated ring cameras (blobs with 0.2 px noise), calibrated from a wand,
// reconstructed as unlabelled points U1…Un (`mocap::reconstruct`), then tracked and labelled from
// a frame of the true markers; scored against the truth (a reconstructed point is a marker's
// sample when it lies within 1 cm of that true marker, else a ghost).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "kinema_test/paths.hpp"
#include "kinema_test/reduced.hpp"

#include "kinema/io/bvh.hpp"
#include "kinema/mocap/pipeline/reconstruct.hpp"
#include "kinema/mocap/pipeline/simulate_capture.hpp"
#include "kinema/mocap/studio/rig_layout.hpp"
#include "kinema/mocap/studio/simulate.hpp"
#include "kinema/mocap/track/label.hpp"
#include "kinema/mocap/track/label_template.hpp"
#include "kinema/mocap/track/track.hpp"
#include "kinema/skeleton/marker_set.hpp"

namespace kinema::mocap {
namespace {

TEST(TrackStudio, ReconstructedWalkIsTrackedAndLabelled) {
  auto file = io::read_bvh(kinema::test::source_dir() / "examples/motions/cmu_walk.bvh");
  ASSERT_TRUE(file) << file.error().to_string();
  const std::size_t end =
      std::min<std::size_t>(file->frame_count, test::test_size<std::size_t>(300, 120));
  auto part = select_frames(*file, 1, end);
  ASSERT_TRUE(part) << part.error().to_string();
  auto staged = stage_motion(*part);
  ASSERT_TRUE(staged) << staged.error().to_string();
  const skeleton::Motion& motion = staged->motion;
  auto rig = ring_rig({.cameras = 8}, {}, 3);
  ASSERT_TRUE(rig);
  auto set = skeleton::builtin_marker_set("full");
  ASSERT_TRUE(set);
  auto placed = skeleton::place_markers(*set, motion.skeleton);
  ASSERT_TRUE(placed) << placed.error().to_string();
  auto capture = simulate_capture(motion, *placed, *rig,
                                  {.film = {.noise_px = 0.2, .seed = 3},
                                   .wand_frames = test::test_size(400, 300),
                                   .lframe_frames = test::test_size(200, 50)});
  ASSERT_TRUE(capture) << capture.error().to_string();
  auto r = reconstruct(capture->capture);
  ASSERT_TRUE(r) << r.error().to_string();
  const MarkerTrajectories& truth = capture->truth.markers;
  auto tracked = track_markers(r->markers, {.min_trajectory = 1});
  ASSERT_TRUE(tracked) << tracked.error().message;
  auto tmpl = template_from_frame(truth);
  ASSERT_TRUE(tmpl) << tmpl.error().message;
  auto labelled = label_markers(tracked->trajectories, *tmpl);
  ASSERT_TRUE(labelled) << labelled.error().message;
  const MarkerTrajectories& out = labelled->trajectories;
  // Score every reconstructed point by the true marker within 1 cm (if any).
  std::size_t samples = 0, correct = 0, wrong = 0, ghosts = 0, ghosts_labelled = 0;
  const std::size_t markers = truth.markers.size();
  for (std::size_t f = 0; f < r->markers.frame_count(); ++f) {
    for (std::size_t k = 0; k < r->markers.markers.size(); ++k) {
      const math::Vec3& p = r->markers.at(f, k);
      if (!p.allFinite()) continue;
      int who = -1;
      for (std::size_t m = 0; m < markers; ++m)
        if ((truth.at(f, m) - p).norm() < 0.01) who = static_cast<int>(m);
      int got = -1;
      for (std::size_t c = 0; c < markers; ++c)
        if (out.at(f, c) == p) got = static_cast<int>(c);
      if (who < 0) {
        ++ghosts;
        ghosts_labelled += got >= 0 ? 1 : 0;
        continue;
      }
      ++samples;
      correct += got == who ? 1 : 0;
      wrong += got >= 0 && got != who ? 1 : 0;
    }
  }
  const double fraction = static_cast<double>(correct) / static_cast<double>(samples);
  std::printf(
      "studio walk: %zu frames, %zu marker samples, %.4f %% labelled correctly, %zu wrong, "
      "%zu ghosts (%zu labelled)\n",
      r->markers.frame_count(), samples, 100.0 * fraction, wrong, ghosts, ghosts_labelled);
  EXPECT_GT(samples, 40U * r->markers.frame_count());
  // The target: 99.9 % with no wrong sample (99.92 %, 277 frames; docs/mocap.md
  // "Tracking and labelling").
  EXPECT_GE(fraction, test::reduced() ? 0.9 : 0.999);
  EXPECT_LE(wrong, test::reduced() ? 250U : 0U);
  EXPECT_EQ(ghosts_labelled, 0U);
}

}  // namespace
}  // namespace kinema::mocap
