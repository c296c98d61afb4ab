// The capture pipeline in memory, on the bundled CMU walk filmed by the virtual studio (8 cameras,
// 43 markers): calibration from the wand and the L-frame, blobs or rendered images, matching and
// triangulation, judged against the ground truth — no files. Also the pipeline's pieces: frame
// detection over a frame source, evaluation, take triangulation, options and names.
//
// Size: the whole walk (278 frames, 600 wand frames) and 12 rendered frames by default. With the
// environment variable KINEMA_TEST_REDUCED=1 (sanitizer builds) the blob test films frames
// 120–200 with 300 wand frames and 50 L-frame frames, and the image test 6 frames with 300 wand
// frames; the thresholds are the same (the ghost rate of short windows varies: 0.06–0.2 % over
// the walk's 80-frame windows, 0.076 % over the whole walk).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "kinema_test/draw.hpp"
#include "kinema_test/paths.hpp"

#include "kinema/io/bvh.hpp"
#include "kinema/mocap/pipeline/detect_frames.hpp"
#include "kinema/mocap/pipeline/evaluate.hpp"
#include "kinema/mocap/pipeline/reconstruct.hpp"
#include "kinema/mocap/pipeline/simulate_capture.hpp"
#include "kinema/mocap/pipeline/triangulate_take.hpp"
#include "kinema/mocap/studio/rig_layout.hpp"

namespace kinema::mocap {
namespace {

using math::Vec2;
using math::Vec3;

bool reduced() {
  const char* v = std::getenv("KINEMA_TEST_REDUCED");
  return v != nullptr && std::string_view(v) == "1";
}

// The bundled walk, frames [first, end), staged in the studio.
skeleton::Motion walk(std::size_t first, std::size_t end) {
  auto file = io::read_bvh(kinema::test::source_dir() / "examples/motions/cmu_walk.bvh");
  EXPECT_TRUE(file) << file.error().to_string();
  if (end == 0) end = file->frame_count;
  auto part = select_frames(*file, first, end);
  EXPECT_TRUE(part) << part.error().to_string();
  auto staged = stage_motion(*part);
  EXPECT_TRUE(staged) << staged.error().to_string();
  return staged->motion;
}

// The studio's session: 8 ring cameras, the full marker set, 0.2 px centroid noise.
SimulatedCapture film(const skeleton::Motion& motion, int wand_frames, std::uint64_t seed) {
  auto rig = ring_rig({.cameras = 8}, {}, seed);
  EXPECT_TRUE(rig);
  auto set = skeleton::builtin_marker_set("full");
  EXPECT_TRUE(set);
  auto placed = skeleton::place_markers(*set, motion.skeleton);
  EXPECT_TRUE(placed) << placed.error().to_string();
  auto capture = simulate_capture(motion, *placed, *rig,
                                  {.film = {.noise_px = 0.2, .seed = seed},
                                   .wand_frames = wand_frames,
                                   .lframe_frames = reduced() ? 50 : 200});
  EXPECT_TRUE(capture) << capture.error().to_string();
  return std::move(*capture);
}

TEST(PipelineWalk, BlobsOfTheWalkReconstructToASubMillimetre) {
  const skeleton::Motion motion = reduced() ? walk(120, 200) : walk(0, 0);
  const SimulatedCapture sim = film(motion, reduced() ? 300 : 600, 3);
  std::vector<std::string> lines;
  auto r = reconstruct(sim.capture, {}, [&](std::string_view m) { lines.emplace_back(m); });
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(lines.front(), "calibrating from the wand take");
  EXPECT_EQ(r->frame_count(), motion.frame_count);
  EXPECT_FALSE(r->detections);
  ASSERT_EQ(r->markers.frame_count(), motion.frame_count);
  EXPECT_TRUE(r->markers.validate());
  EXPECT_EQ(r->markers.markers.front(), "U1");
  const Report report = evaluate(*r, sim.truth);
  EXPECT_EQ(report.frames, motion.frame_count);
  EXPECT_FALSE(report.from_images);
  EXPECT_LT(report.calibration_rms_px, 0.3);
  EXPECT_LT(report.lframe_rms_m, 1e-3);
  ASSERT_EQ(report.cameras.size(), 8u);
  for (const CameraEvaluation& c : report.cameras) {
    EXPECT_TRUE(c.compared) << c.name;
    EXPECT_LT(c.position_error_m, 0.004) << c.name;
    EXPECT_LT(math::degrees(c.rotation_error_rad), 0.1) << c.name;
  }
  ASSERT_TRUE(report.markers_3d) << report.ground_truth;
  const MarkerEvaluation& m = *report.markers_3d;
  std::cout << "[ kinema ] " << report.frames << " frames: 3-D error mean " << m.error_m.mean * 1e3
            << " mm, p95 " << m.error_m.p95 * 1e3 << " mm, max " << m.error_m.max * 1e3 << " mm; "
            << m.reconstructed << " of " << m.expected << " reconstructed, " << m.ghosts
            << " ghosts\n";
  EXPECT_GT(m.expected, 40u * motion.frame_count);
  EXPECT_LE(m.error_m.mean, 0.001);
  EXPECT_EQ(m.completeness, 1.0) << m.gaps << " gaps";
  EXPECT_TRUE(m.gap_examples.empty());
  EXPECT_LE(m.ghost_rate, 0.001);
  EXPECT_EQ(report.points, r->point_count());
}

// The second half of the pipeline on the same walk: the reconstructed points tracked, named with
// the take's marker set (fitted on the generic humanoid: no template, no truth) and filled, then
// judged by name against the true markers.
TEST(PipelineWalk, PointsAreTrackedNamedAndFilledFromTheMarkerSet) {
  if (reduced())
    GTEST_SKIP() << "runs in Release only (four minutes under the sanitizers); the same steps run "
                    "there through `mocap reconstruct` (cli.MocapStudio)";
  const skeleton::Motion motion = reduced() ? walk(120, 200) : walk(0, 0);
  const SimulatedCapture sim = film(motion, 300, 5);
  auto set = skeleton::builtin_marker_set("full");
  ASSERT_TRUE(set);
  std::vector<std::string> lines;
  auto r = reconstruct(sim.capture, {.marker_set = *set},
                       [&](std::string_view m) { lines.emplace_back(m); });
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(lines.back(), "tracking, labelling and filling the markers");
  ASSERT_TRUE(r->tracked) << r->tracking_error;
  const TrackedTake& t = *r->tracked;
  // The set's names first, in the set's order, then T1…; the filled copy keeps them.
  ASSERT_GE(t.labelled.markers.size(), set->markers.size());
  for (std::size_t m = 0; m < set->markers.size(); ++m)
    EXPECT_EQ(t.labelled.markers[m], set->markers[m].name);
  EXPECT_EQ(t.filled.markers, t.labelled.markers);
  EXPECT_EQ(t.filled.frame_count(), motion.frame_count);
  const Report report = evaluate(*r, sim.truth);
  ASSERT_TRUE(report.tracking);
  const TrackingEvaluation& e = *report.tracking;
  ASSERT_TRUE(e.compared);
  std::cout << "[ kinema ] tracked " << report.frames << " frames: " << e.named << " of "
            << set->markers.size() << " names given, seed frame " << e.seed_frame
            << ", label accuracy " << 100.0 * e.label_accuracy << " % (" << e.correct << " of "
            << e.samples << ", " << e.wrong << " wrong), " << e.swaps_repaired
            << " swaps repaired, " << e.unlabelled_points << " points unlabelled, " << e.gaps_filled
            << " of " << e.gaps << " gaps filled, " << e.seconds << " s\n";
  EXPECT_GT(e.samples, 40u * motion.frame_count);
  // Measured: 90.2 % over the whole walk (834 of 11,846 samples under a wrong name; 85.5 % and
  // 1,110 before label_take's vote). Not yet the 99.9 %: the seed frame's labels come
  // from the generic humanoid fitted to the studio's full set, and four of its 43 markers (CLAV,
  // STRN, C7, T10: the studio's CMU skeleton puts STRN above CLAV) are named wrongly there
  // (docs/mocap.md, "Labelling from a marker set"); the tracker then carries them faithfully.
  EXPECT_GE(e.named, 40u);
  EXPECT_GE(e.label_accuracy, 0.90);
  EXPECT_LE(static_cast<double>(e.wrong), 0.075 * static_cast<double>(e.samples));
  // A filled sample is never where a reconstructed one was: the fill only bridges gaps.
  for (std::size_t f = 0; f < t.labelled.frame_count(); ++f)
    for (std::size_t m = 0; m < set->markers.size(); ++m)
      if (t.labelled.at(f, m).allFinite()) {
        EXPECT_EQ(t.filled.at(f, m), t.labelled.at(f, m));
      }
  // Evaluation against itself: the truth named by itself is all correct.
  Reconstruction perfect = *r;
  perfect.tracked->labelled = sim.truth.markers;
  const Report self = evaluate(perfect, sim.truth);
  ASSERT_TRUE(self.tracking);
  EXPECT_EQ(self.tracking->correct, self.tracking->samples);
  EXPECT_EQ(self.tracking->wrong, 0u);
}

TEST(PipelineWalk, RenderedImagesAreDetectedWithinFiveHundredthsOfAPixel) {
  const skeleton::Motion motion = walk(100, reduced() ? 106 : 112);
  SimulatedCapture sim = film(motion, reduced() ? 300 : 400, 1);
  sim.capture.images = rendered_frames(sim);
  sim.capture.empty_volume = empty_volume_frames(sim);
  ASSERT_EQ(sim.capture.images->cameras().size(), 8u);
  ASSERT_EQ(sim.capture.images->frame_count(), motion.frame_count);
  auto r = reconstruct(sim.capture);
  ASSERT_TRUE(r) << r.error().to_string();
  ASSERT_TRUE(r->detections);
  EXPECT_EQ(r->detections->images, 8 * motion.frame_count);
  const Report report = evaluate(*r, sim.truth);
  EXPECT_TRUE(report.from_images);
  ASSERT_TRUE(report.detection);
  const DetectionEvaluation& d = *report.detection;
  ASSERT_TRUE(d.compared);
  std::cout << "[ kinema ] detection: recall " << d.recall << ", precision " << d.precision
            << ", centroid error " << d.centroid_error_px.mean << " px; " << d.merged
            << " merged blobs\n";
  EXPECT_GE(d.recall, 0.995);
  EXPECT_GE(d.precision, 0.995);
  EXPECT_LE(d.centroid_error_px.mean, 0.05);
  ASSERT_TRUE(report.markers_3d);
  EXPECT_LE(report.markers_3d->error_m.mean, 0.001);
  EXPECT_GE(report.markers_3d->completeness, 0.995);
}

// ---------------------------------------------------------------- the pieces

// Frames held in memory, for the detection tests.
class MemoryFrames final : public FrameSource {
 public:
  MemoryFrames(std::vector<std::string> cameras, std::vector<std::vector<core::Image8>> frames)
      : cameras_(std::move(cameras)), frames_(std::move(frames)) {}
  const std::vector<std::string>& cameras() const noexcept override { return cameras_; }
  std::size_t frame_count() const noexcept override {
    return frames_.empty() ? 0 : frames_[0].size();
  }
  core::Result<void> read(std::size_t camera, std::size_t frame,
                          core::Image8& image) const override {
    image = frames_[camera][frame];
    return core::ok();
  }
  std::string describe(std::size_t camera) const override { return "memory/" + cameras_[camera]; }

 private:
  std::vector<std::string> cameras_;
  std::vector<std::vector<core::Image8>> frames_;
};

// A 200 × 160 frame with discs at `centres` and a lamp at (20, 20), 2 grey levels of noise.
core::Image8 frame_with(const std::vector<Vec2>& centres, std::uint64_t seed) {
  std::vector<MarkerSpot> spots;
  for (const Vec2& c : centres) spots.push_back({.centre_px = c, .radius_px = 3.5});
  RenderOptions render;
  render.reflections = {{.centre_px = Vec2(20, 20), .radius_px = 3.0}};
  core::Image8 image(200, 160);
  render_markers(spots, render, seed, image);
  return image;
}

TEST(PipelineDetect, FindsTheMarkersOfEveryCameraAgainstTheEmptyVolume) {
  std::vector<std::vector<core::Image8>> frames(2), empty(2);
  std::vector<std::vector<Vec2>> truth;  // per frame, the markers (same in both cameras)
  for (int f = 0; f < 6; ++f) {
    truth.push_back({Vec2(40 + 12.0 * f, 50.25), Vec2(140.5, 130 - 15.0 * f)});
    for (int c = 0; c < 2; ++c)
      frames[static_cast<std::size_t>(c)].push_back(frame_with(truth.back(), 10 * f + c));
  }
  for (int k = 0; k < 5; ++k)
    for (int c = 0; c < 2; ++c)
      empty[static_cast<std::size_t>(c)].push_back(frame_with({}, 99 + k));
  const MemoryFrames source({"a", "b"}, frames);
  const MemoryFrames volume({"b", "a"}, empty);  // matched by name, not position
  std::vector<std::string> lines;
  for (const BackgroundMode mode :
       {BackgroundMode::kMedian, BackgroundMode::kRunning, BackgroundMode::kNone}) {
    const FrameDetectionOptions options{.background = mode, .running_warmup_frames = 0};
    auto d = detect_frames(source, mode == BackgroundMode::kMedian ? &volume : nullptr, options,
                           [&](std::string_view m) { lines.emplace_back(m); });
    ASSERT_TRUE(d) << d.error().to_string();
    EXPECT_EQ(d->images, 12u);
    EXPECT_EQ(d->observations.cameras, source.cameras());
    ASSERT_TRUE(d->observations.validate());
    for (std::size_t f = 0; f < 6; ++f)
      for (int c = 0; c < 2; ++c) {
        const std::vector<Vec2> found = camera_pixels(d->observations.frames[f], c);
        // The lamp is background for the median and (learnt after the first frame) running
        // modes, a blob without one.
        const bool lamp =
            mode == BackgroundMode::kNone || (mode == BackgroundMode::kRunning && f == 0);
        EXPECT_EQ(found.size(), lamp ? 3u : 2u) << to_string(mode) << " frame " << f;
        for (const Vec2& t : truth[f]) {
          double nearest = 1e9;
          for (const Vec2& p : found) nearest = std::min(nearest, (p - t).norm());
          EXPECT_LT(nearest, 0.1) << to_string(mode) << " frame " << f;
        }
      }
  }
  EXPECT_EQ(lines.front(), "a (1/2): 6 frames");
  // Refusals: an empty volume without the camera, a frame of another size, bad options.
  const MemoryFrames lacking({"a"}, {empty[0]});
  auto no_b = detect_frames(source, &lacking);
  ASSERT_FALSE(no_b);
  EXPECT_NE(no_b.error().message.find("camera 'b'"), std::string::npos);
  auto odd = frames;
  odd[1][3] = core::Image8(100, 100);
  auto resized = detect_frames(MemoryFrames({"a", "b"}, odd), &volume);
  ASSERT_FALSE(resized);
  EXPECT_EQ(resized.error().location.file, "memory/b");
  EXPECT_FALSE(detect_frames(source, nullptr, {.detect = {.threshold = 300}}));
  EXPECT_FALSE(detect_frames(MemoryFrames({}, {}), nullptr));
}

TEST(PipelineEvaluate, TheTruthItselfIsPerfectAndAGhostIsCounted) {
  const skeleton::Motion motion = walk(100, 104);
  const SimulatedCapture sim = film(motion, 60, 5);
  // A reconstruction that is the truth: every marker seen by two cameras, at its place.
  Reconstruction r;
  r.calibration.cameras = sim.truth.rig;
  r.calibration.per_camera.resize(sim.truth.rig.size());
  r.markers = sim.truth.markers;
  for (std::size_t f = 0; f < motion.frame_count; ++f) {
    std::vector<Vec3> points;
    for (std::size_t m = 0; m < sim.truth.markers.markers.size(); ++m)
      points.push_back(sim.truth.markers.at(f, m));
    r.points.push_back(points);
  }
  r.ghosts_rejected.assign(motion.frame_count, 0);
  Report report = evaluate(r, sim.truth);
  ASSERT_TRUE(report.markers_3d) << report.ground_truth;
  EXPECT_EQ(report.markers_3d->completeness, 1.0);
  EXPECT_EQ(report.markers_3d->error_m.max, 0.0);
  EXPECT_EQ(report.markers_3d->ghosts, 0u);
  for (const auto& c : report.cameras) EXPECT_EQ(c.position_error_m, 0.0);
  // One point moved away: a ghost, and its marker a gap (if two cameras saw it).
  r.points[2][0] += Vec3(0.5, 0.0, 0.0);
  report = evaluate(r, sim.truth);
  EXPECT_EQ(report.markers_3d->ghosts, 1u);
  EXPECT_NEAR(report.markers_3d->ghost_rate, 1.0 / static_cast<double>(r.point_count()), 1e-15);
  if (report.markers_3d->gaps == 1) {
    ASSERT_EQ(report.markers_3d->gap_examples.size(), 1u);
    EXPECT_EQ(report.markers_3d->gap_examples[0].frame, 2u);
    EXPECT_EQ(report.markers_3d->gap_examples[0].marker, sim.truth.markers.markers[0]);
  }
  // No truth: the cameras are reported, nothing is compared, and the report says why.
  report = evaluate(r, {});
  EXPECT_FALSE(report.markers_3d);
  EXPECT_FALSE(report.cameras[0].compared);
  EXPECT_NE(report.ground_truth.find("not found"), std::string::npos);
  const ErrorSummary s = summarise_errors(std::vector<double>{4, 1, 3, 2});
  EXPECT_EQ(s.mean, 2.5);
  EXPECT_EQ(s.p95, 4.0);
  EXPECT_EQ(s.max, 4.0);
  EXPECT_EQ(s.count, 4u);
}

TEST(PipelineTriangulate, ALabelledTakeIsRecoveredExactlyAndBlobsAreMatched) {
  auto rig = ring_rig({.cameras = 6}, {.focal_spread = 0.0}, 4);
  ASSERT_TRUE(rig);
  TakeObservations labelled;
  labelled.frame_rate = 100.0;
  for (auto it = rig->rbegin(); it != rig->rend(); ++it)  // the file's camera order differs
    labelled.cameras.push_back(it->name);
  labelled.markers = {"A", "B", "C"};
  TakeObservations blobs = labelled;
  blobs.markers.clear();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<Vec3> truth;
  for (int f = 0; f < 10; ++f) {
    ObservationFrame frame, unlabelled;
    for (int m = 0; m < 3; ++m) {
      const Vec3 r = kinema::test::draw_vec3(u, rng);
      const Vec3 x(0.4 * m - 0.4 + 0.1 * r.x(), r.y(), 1.0 + r.z());
      truth.push_back(x);
      for (std::size_t c = 0; c < rig->size(); ++c) {
        const int index = static_cast<int>(rig->size() - 1 - c);
        const Vec2 p = project((*rig)[c], x).pixel;
        unlabelled.push_back({.camera = index, .pixel = p});
        if ((f + m + static_cast<int>(c)) % 4 == 0) continue;  // occluded in some views
        frame.push_back({.camera = index, .pixel = p, .weight = 0.9, .marker = m});
      }
    }
    labelled.frames.push_back(frame);
    blobs.frames.push_back(unlabelled);
  }
  for (const TriangulationMethod method :
       {TriangulationMethod::kNonlinear, TriangulationMethod::kDlt,
        TriangulationMethod::kMidpoint}) {
    auto t = triangulate_take(*rig, labelled, {.triangulation = {.method = method}});
    ASSERT_TRUE(t) << t.error().to_string();
    EXPECT_FALSE(t->unlabelled);
    EXPECT_EQ(t->points(), 30u);
    EXPECT_EQ(t->gaps(), 0u);
    EXPECT_LT(t->mean_reprojection_px(), 1e-6);
    for (std::size_t i = 0; i < truth.size(); ++i)
      EXPECT_LT((t->markers.positions[i] - truth[i]).norm(), 1e-9) << to_string(method);
  }
  // Confidence below the threshold: every observation ignored, every point a gap.
  auto none = triangulate_take(*rig, labelled, {.triangulation = {.min_weight = 0.95}});
  ASSERT_TRUE(none);
  EXPECT_EQ(none->points(), 0u);
  EXPECT_EQ(none->gaps_too_few_cameras, 30u);
  auto matched = triangulate_take(*rig, blobs);
  ASSERT_TRUE(matched) << matched.error().to_string();
  EXPECT_TRUE(matched->unlabelled);
  EXPECT_EQ(matched->markers.markers, (std::vector<std::string>{"U1", "U2", "U3"}));
  EXPECT_EQ(matched->points(), 30u);
  EXPECT_EQ(matched->unmatched_blobs, 0u);
  for (std::size_t f = 0; f < 10; ++f)  // sorted by x: U1 is marker A
    EXPECT_LT((matched->markers.at(f, 0) - truth[3 * f]).norm(), 1e-6);
  std::size_t used = 0;
  for (const CameraUse& c : matched->cameras) used += c.observations_used;
  EXPECT_EQ(used, matched->cameras_used);
  // Refusals: a camera the rig lacks, no frame rate.
  TakeObservations stranger = labelled;
  stranger.cameras[0] = "cam99";
  EXPECT_FALSE(triangulate_take(*rig, stranger));
  TakeObservations no_rate = labelled;
  no_rate.frame_rate = 0.0;
  EXPECT_FALSE(triangulate_take(*rig, no_rate));
  EXPECT_TRUE(triangulate_take(*rig, no_rate, {.frame_rate = 50.0}));
}

TEST(Pipeline, NamesAndOptionsValidate) {
  for (const BackgroundMode m :
       {BackgroundMode::kMedian, BackgroundMode::kRunning, BackgroundMode::kNone})
    EXPECT_EQ(*parse_background_mode(to_string(m)), m);
  EXPECT_FALSE(parse_background_mode("mode"));
  for (const MergedBlobs m : {MergedBlobs::kSplit, MergedBlobs::kDrop})
    EXPECT_EQ(*parse_merged_blobs(to_string(m)), m);
  const auto keep = parse_merged_blobs("keep");
  ASSERT_FALSE(keep);
  EXPECT_NE(keep.error().message.find("split or drop"), std::string::npos);
  EXPECT_TRUE(ReconstructOptions{}.validate());
  EXPECT_FALSE(ReconstructOptions{.min_cameras = 1}.validate());
  EXPECT_FALSE(ReconstructOptions{.max_reprojection_px = 0.0}.validate());
  EXPECT_FALSE(ReconstructOptions{.detection = {.median_frames = 0}}.validate());
  EXPECT_FALSE(FrameDetectionOptions{.running_rate = 2.0}.validate());
  EXPECT_TRUE(CaptureSimulationOptions{}.validate());
  EXPECT_FALSE(CaptureSimulationOptions{.wand_frames = 10}.validate());
  EXPECT_FALSE(CaptureSimulationOptions{.reflections = -1}.validate());
  EXPECT_FALSE(CaptureSimulationOptions{.film = {.noise_px = -1.0}}.validate());
  EXPECT_FALSE(TakeTriangulationOptions{.frame_rate = -1.0}.validate());
  // A take without a frame rate, or a wand take naming a camera the rig lacks.
  EXPECT_FALSE(reconstruct(CaptureTake{}));
  CaptureTake take;
  take.frame_rate = 100.0;
  take.nominal_rig.resize(2);
  take.nominal_rig[0].name = "a";
  take.nominal_rig[1].name = "b";
  take.wand_observations.cameras = {"a", "c"};
  const auto stranger = reconstruct(take);
  ASSERT_FALSE(stranger);
  EXPECT_NE(stranger.error().message.find("camera 'c'"), std::string::npos);
}

}  // namespace
}  // namespace kinema::mocap
