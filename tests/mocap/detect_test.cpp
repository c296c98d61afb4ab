// Marker detection: the fast run-based detector against the flood-fill reference, centroid accuracy
// against rendered ground truth, filters, merged blobs, backgrounds, 16-bit frames, batches.
#include "kinema/mocap/detect/detect.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "kinema_test/allocations.hpp"

#include "kinema/mocap/detect/background.hpp"
#include "kinema/mocap/studio/render.hpp"

KINEMA_TEST_COUNT_MALLOC()

namespace kinema::mocap {
namespace {

using math::Vec2;

// n markers with random radii in [r_lo, r_hi] at random subpixel positions, at least `gap` px
// apart (edge to edge) and `margin` px inside the image.
std::vector<MarkerSpot> scatter(int n, int width, int height, double r_lo, double r_hi, double gap,
                                std::uint64_t seed, double margin = 8.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(margin, width - 1 - margin),
      uy(margin, height - 1 - margin), ur(r_lo, r_hi);
  std::vector<MarkerSpot> spots;
  while (static_cast<int>(spots.size()) < n) {
    MarkerSpot s{.centre_px = Vec2(ux(rng), uy(rng)), .radius_px = ur(rng)};
    const bool clear = std::all_of(spots.begin(), spots.end(), [&](const MarkerSpot& o) {
      return (o.centre_px - s.centre_px).norm() > o.radius_px + s.radius_px + gap;
    });
    if (clear) spots.push_back(s);
  }
  return spots;
}

// For each spot, the detection nearest its centre within its radius (−1 if none).
std::vector<int> match(const std::vector<MarkerSpot>& spots, const std::vector<Detection>& found) {
  std::vector<int> index(spots.size(), -1);
  for (std::size_t s = 0; s < spots.size(); ++s) {
    double best = spots[s].radius_px;
    for (std::size_t d = 0; d < found.size(); ++d) {
      const double e = (found[d].centroid_px - spots[s].centre_px).norm();
      if (e < best) {
        best = e;
        index[s] = static_cast<int>(d);
      }
    }
  }
  return index;
}

void expect_same(const std::vector<Detection>& a, const std::vector<Detection>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].centroid_px.x(), b[i].centroid_px.x(), 1e-9) << i;
    EXPECT_NEAR(a[i].centroid_px.y(), b[i].centroid_px.y(), 1e-9) << i;
    EXPECT_EQ(a[i].area_px, b[i].area_px) << i;
    EXPECT_EQ(a[i].peak, b[i].peak) << i;
    EXPECT_NEAR(a[i].roundness, b[i].roundness, 1e-9) << i;
    EXPECT_EQ(a[i].merged, b[i].merged) << i;
    EXPECT_EQ(a[i].touches_border, b[i].touches_border) << i;
  }
}

TEST(Detect, MatchesTheFloodFillReferenceOnAwkwardImages) {
  // Widths that are not multiples of 64, blobs across chunk borders and image edges, touching
  // blobs, U shapes that merge late (union-find), a padded stride.
  for (int trial = 0; trial < 12; ++trial) {
    const int width = 61 + 37 * trial;
    const int height = 40 + 11 * trial;
    core::Image8 image(width, height);
    auto spots = scatter(6 + trial, width, height, 0.8, 5.0, -2.0, 100 + trial, 0.0);
    render_markers(spots, {.noise_sigma = 6.0}, 7 + trial, image);
    // A U: two columns joined only at the bottom.
    for (int y = 2; y < std::min(height, 20); ++y) image.at(3, y) = image.at(9, y) = 250;
    for (int x = 3; x <= 9; ++x) image.at(x, std::min(height, 20) - 1) = 250;
    // Padded copy.
    const int stride = width + 13;
    std::vector<std::uint8_t> padded(static_cast<std::size_t>(stride) * height, 255);
    for (int y = 0; y < height; ++y)
      std::copy_n(image.row(y), width, padded.data() + static_cast<std::size_t>(y) * stride);
    const core::ImageView8 view{padded.data(), width, height, stride};
    DetectOptions options{.threshold = 60, .min_area_px = 1, .min_roundness = 0.0};
    DetectScratch scratch = make_detect_scratch(width, height, options);
    std::vector<Detection> fast;
    const DetectionStats stats = detect_markers(view, options, scratch, fast);
    const auto reference = detect_markers_reference(image.view(), options);
    expect_same(fast, reference);
    EXPECT_EQ(stats.components, static_cast<int>(fast.size()));
    EXPECT_GT(fast.size(), 3u);
  }
}

TEST(Detect, FindsEveryMarkerWithCentroidsWithinFiveHundredthsOfAPixel) {
  // 40 markers of 2–6 px radius on a 1280×1024 frame, sensor noise σ = 2 grey levels, 20 frames.
  int truth = 0, found = 0, extra = 0;
  double error_sum = 0.0, error_max = 0.0;
  DetectScratch scratch = make_detect_scratch(1280, 1024);
  std::vector<Detection> detections;
  core::Image8 image(1280, 1024);
  for (int frame = 0; frame < 20; ++frame) {
    const auto spots = scatter(40, 1280, 1024, 2.0, 6.0, 3.0, 1000 + frame);
    render_markers(spots, {}, 50 + frame, image);
    (void)detect_markers(image.view(), {}, scratch, detections);
    const auto index = match(spots, detections);
    std::vector<char> used(detections.size(), 0);
    for (std::size_t s = 0; s < spots.size(); ++s) {
      ++truth;
      if (index[s] < 0) continue;
      ++found;
      used[index[s]] = 1;
      const double e = (detections[index[s]].centroid_px - spots[s].centre_px).norm();
      error_sum += e;
      error_max = std::max(error_max, e);
      EXPECT_FALSE(detections[index[s]].merged);
      // The thresholded area reaches into the soft edge: its radius is a little larger.
      EXPECT_GT(detections[index[s]].radius_px, spots[s].radius_px - 0.2);
      EXPECT_LT(detections[index[s]].radius_px, spots[s].radius_px + 1.0);
    }
    extra += static_cast<int>(std::count(used.begin(), used.end(), 0));
  }
  const double recall = static_cast<double>(found) / truth;
  const double precision = static_cast<double>(found) / (found + extra);
  EXPECT_GE(recall, 0.995);
  EXPECT_GE(precision, 0.995);
  EXPECT_LE(error_sum / found, 0.05) << "max " << error_max;
  RecordProperty("centroid_error_mean_px", std::to_string(error_sum / found));
}

TEST(Detect, CentroidOfASharpDiscIsItsCentreWithoutNoise) {
  core::Image8 image(64, 64);
  for (double dx : {0.0, 0.25, 0.5, 0.73}) {
    const MarkerSpot spot{.centre_px = Vec2(30.0 + dx, 31.0 - 0.4 * dx), .radius_px = 4.0};
    render_markers(std::span(&spot, 1), {.noise_sigma = 0.0}, 1, image);
    DetectScratch scratch = make_detect_scratch(64, 64);
    std::vector<Detection> d;
    (void)detect_markers(image.view(), {}, scratch, d);
    ASSERT_EQ(d.size(), 1u);
    EXPECT_LT((d[0].centroid_px - spot.centre_px).norm(), 0.02) << dx;
    EXPECT_GT(d[0].roundness, 0.97);
    EXPECT_EQ(d[0].peak, 230);
  }
}

TEST(Detect, FlagsTwoTouchingMarkersAsMerged) {
  core::Image8 image(80, 60);
  const std::vector<MarkerSpot> spots = {{.centre_px = Vec2(30.0, 30.0), .radius_px = 4.0},
                                         {.centre_px = Vec2(38.0, 30.0), .radius_px = 4.0}};
  render_markers(spots, {.noise_sigma = 0.0}, 1, image);
  DetectScratch scratch = make_detect_scratch(80, 60);
  std::vector<Detection> d;
  (void)detect_markers(image.view(), {}, scratch, d);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_TRUE(d[0].merged);
  EXPECT_NEAR(d[0].roundness, 0.45, 0.08);  // two equal discs touching: √(1/5) for uniform discs
  EXPECT_NEAR(d[0].centroid_px.x(), 34.0, 1e-6);
  // Split: two centroids, one at each disc (the soft edges overlap a little across the cut).
  (void)detect_markers(image.view(), {.split_merged = true}, scratch, d);
  ASSERT_EQ(d.size(), 2u);
  std::sort(d.begin(), d.end(), [](const Detection& a, const Detection& b) {
    return a.centroid_px.x() < b.centroid_px.x();
  });
  EXPECT_NEAR(d[0].centroid_px.x(), 30.0, 0.2);
  EXPECT_NEAR(d[1].centroid_px.x(), 38.0, 0.2);
  EXPECT_NEAR(d[0].centroid_px.y(), 30.0, 1e-6);
  EXPECT_TRUE(d[0].split && d[1].split);
  EXPECT_FALSE(d[0].merged);
  EXPECT_EQ(d[0].component, d[1].component);
  EXPECT_GT(d[0].roundness, 0.85);
  // A single round marker is never split.
  core::Image8 one(64, 64);
  const MarkerSpot spot{.centre_px = Vec2(30.3, 31.2), .radius_px = 4.0};
  render_markers(std::span(&spot, 1), {}, 2, one);
  (void)detect_markers(one.view(), {.split_merged = true}, scratch, d);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_FALSE(d[0].split);
}

TEST(Detect, AWarmScratchDetectsWithoutAllocating) {
  // Markers, touching pairs (split) and a background: after one frame the scratch and the
  // detections have their room, and the next frames allocate nothing.
  constexpr int kWidth = 640, kHeight = 480;
  auto spots = scatter(30, kWidth, kHeight, 2.0, 6.0, 3.0, 77);
  for (int k = 0; k < 6; ++k)
    spots.push_back({.centre_px = spots[static_cast<std::size_t>(k)].centre_px +
                                  Vec2(1.6 * spots[static_cast<std::size_t>(k)].radius_px, 0.5),
                     .radius_px = spots[static_cast<std::size_t>(k)].radius_px});
  core::Image8 image(kWidth, kHeight);
  render_markers(spots, {}, 5, image);
  Background bg;
  bg.width = kWidth;
  bg.height = kHeight;
  bg.level.assign(static_cast<std::size_t>(kWidth) * kHeight, 16);
  bg.spread.assign(bg.level.size(), 2.0f);
  const DetectOptions options{.threshold = 30, .split_merged = true};
  const Subtraction subtraction = prepare_subtraction(bg, options);
  DetectScratch scratch = make_detect_scratch(kWidth, kHeight, options);
  std::vector<Detection> d;
  (void)detect_markers(image.view(), options, scratch, d, &subtraction);
  ASSERT_GT(std::count_if(d.begin(), d.end(), [](const Detection& x) { return x.split; }), 0);
  const std::size_t allocations = test::count_mallocs([&] {
    for (int repeat = 0; repeat < 3; ++repeat) {
      (void)detect_markers(image.view(), options, scratch, d, &subtraction);
      (void)detect_markers(image.view(), options, scratch, d);
    }
  });
  if (!KINEMA_TEST_CAN_COUNT_MALLOC) GTEST_SKIP() << "malloc cannot be counted here";
  EXPECT_EQ(allocations, 0u);
  // A moved scratch keeps its memory; any frame size works.
  DetectScratch moved = std::move(scratch);
  core::Image8 large(1000, 700);
  render_markers(scatter(20, 1000, 700, 2.0, 5.0, 3.0, 78), {}, 6, large);
  (void)detect_markers(large.view(), {}, moved, d);
  EXPECT_EQ(d.size(), 20u);
}

TEST(Detect, OptionsValidateNamesTheField) {
  EXPECT_TRUE(DetectOptions{}.validate());
  const auto names = [](const DetectOptions& o) {
    const auto v = o.validate();
    return v ? std::string() : v.error().message;
  };
  EXPECT_NE(names({.threshold = -1}).find("threshold"), std::string::npos);
  EXPECT_NE(names({.threshold = 70000}).find("threshold"), std::string::npos);
  EXPECT_NE(names({.adaptive_sigmas = -2.0}).find("adaptive_sigmas"), std::string::npos);
  EXPECT_NE(names({.min_area_px = 10, .max_area_px = 5}).find("max_area_px"), std::string::npos);
  EXPECT_NE(names({.min_roundness = 1.5}).find("min_roundness"), std::string::npos);
  EXPECT_NE(names({.merged_roundness = -0.1}).find("merged_roundness"), std::string::npos);
  EXPECT_NE(names({.min_peak = -3}).find("min_peak"), std::string::npos);
  EXPECT_NE(names({.max_detections = -1}).find("max_detections"), std::string::npos);
  // Zero is refused too: a threshold of 0 takes the whole background, no blob has 0 pixels, and
  // a cap of 0 detections would detect nothing.
  EXPECT_NE(names({.threshold = 0}).find("threshold"), std::string::npos);
  EXPECT_NE(names({.min_area_px = 0}).find("min_area_px"), std::string::npos);
  EXPECT_NE(names({.max_detections = 0}).find("max_detections"), std::string::npos);
  EXPECT_TRUE(DetectOptions{.threshold = 40 * 257}.validate());  // 16-bit levels are fine
}

TEST(Detect, FiltersOnAreaRoundnessAndBrightness) {
  core::Image8 image(200, 100, 0);
  // A line (a reflection off an edge), a faint blob, a single hot pixel, a good marker.
  for (int x = 10; x < 60; ++x) image.at(x, 20) = image.at(x, 21) = 200;
  const std::vector<MarkerSpot> spots = {
      {.centre_px = Vec2(100.0, 50.0), .radius_px = 4.0, .brightness = 0.25},
      {.centre_px = Vec2(150.0, 50.0), .radius_px = 4.0}};
  core::Image8 discs(200, 100);
  render_markers(spots, {.background_level = 0, .noise_sigma = 0.0}, 1, discs);
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    image.pixels[i] = std::max(image.pixels[i], discs.pixels[i]);
  image.at(5, 90) = 255;
  DetectScratch scratch = make_detect_scratch(200, 100);
  std::vector<Detection> d;
  const DetectionStats stats =
      detect_markers(image.view(), {.threshold = 30, .min_peak = 100}, scratch, d);
  EXPECT_EQ(stats.components, 4);
  EXPECT_EQ(stats.rejected_area, 1);
  EXPECT_EQ(stats.rejected_roundness, 1);
  EXPECT_EQ(stats.rejected_peak, 1);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NEAR(d[0].centroid_px.x(), 150.0, 0.02);
}

TEST(Detect, FlagsBlobsAtTheBorderAndTruncatesFloodedFrames) {
  core::Image8 image(100, 100, 0);
  const MarkerSpot spot{.centre_px = Vec2(1.0, 50.0), .radius_px = 4.0};
  render_markers(std::span(&spot, 1), {.background_level = 0, .noise_sigma = 0.0}, 1, image);
  DetectScratch scratch = make_detect_scratch(100, 100);
  std::vector<Detection> d;
  (void)detect_markers(image.view(), {}, scratch, d);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_TRUE(d[0].touches_border);
  // A checkerboard of lit pixels: thousands of components; the cap holds.
  core::Image8 flood(128, 128, 0);
  for (int y = 0; y < 128; y += 2)
    for (int x = 0; x < 128; x += 2) flood.at(x, y) = 255;
  const DetectionStats stats =
      detect_markers(flood.view(), {.min_area_px = 1, .max_detections = 100}, scratch, d);
  EXPECT_TRUE(stats.truncated);
  EXPECT_EQ(stats.components, 100);
}

TEST(Detect, BackgroundSubtractionIgnoresStaticReflections) {
  // 15 frames of moving markers with two fixed lamps in view: the median learns the lamps.
  RenderOptions options{.reflections = {{.centre_px = Vec2(200.0, 100.0), .radius_px = 6.0},
                                        {.centre_px = Vec2(50.0, 300.0), .radius_px = 3.0}}};
  std::vector<core::Image8> frames;
  std::vector<std::vector<MarkerSpot>> truth;
  for (int f = 0; f < 15; ++f) {
    truth.push_back(scatter(10, 320, 400, 2.5, 4.0, 3.0, 300 + f));
    frames.emplace_back(320, 400);
    render_markers(truth.back(), options, 900 + f, frames.back());
  }
  std::vector<core::ImageView8> views;
  for (const auto& f : frames) views.push_back(f.view());
  auto bg = median_background(views);
  ASSERT_TRUE(bg) << bg.error().to_string();
  EXPECT_GT(bg->level[100 * 320 + 200], 200);  // the lamp is background now
  EXPECT_NEAR(bg->level[10 * 320 + 10], 16, 2);
  EXPECT_NEAR(bg->spread[10 * 320 + 10], 2.0, 1.6);
  for (double sigmas : {0.0, 8.0}) {
    const DetectOptions detect_options{.threshold = 40, .adaptive_sigmas = sigmas};
    const Subtraction subtraction = prepare_subtraction(*bg, detect_options);
    DetectScratch scratch = make_detect_scratch(320, 400, detect_options);
    std::vector<Detection> with, without;
    (void)detect_markers(views[3], detect_options, scratch, with, &subtraction);
    (void)detect_markers(views[3], detect_options, scratch, without);
    const auto index = match(truth[3], with);
    const auto lamps = [](const std::vector<Detection>& d) {
      return std::count_if(d.begin(), d.end(), [](const Detection& x) {
        return (x.centroid_px - Vec2(200.0, 100.0)).norm() < 3.0 ||
               (x.centroid_px - Vec2(50.0, 300.0)).norm() < 3.0;
      });
    };
    EXPECT_EQ(lamps(without), 2);
    EXPECT_EQ(lamps(with), 0) << sigmas;
    EXPECT_EQ(std::count(index.begin(), index.end(), -1), 0) << sigmas;  // every marker still found
    EXPECT_EQ(detect_markers_reference(views[3], detect_options, &subtraction).size(), with.size());
  }
}

TEST(Detect, RunningBackgroundLearnsTheLampsAndNotTheMarkers) {
  RenderOptions options{.reflections = {{.centre_px = Vec2(100.0, 60.0), .radius_px = 5.0}}};
  RunningBackground running;
  core::Image8 image(160, 120);
  for (int f = 0; f < 60; ++f) {
    render_markers(scatter(5, 160, 120, 3.0, 4.0, 3.0, 40 + f), options, 70 + f, image);
    ASSERT_TRUE(running.update(image.view(), 0.1));
  }
  const Background bg = running.background();
  EXPECT_GT(bg.level[60 * 160 + 100], 200);
  int bright = 0;
  for (std::size_t i = 0; i < bg.level.size(); ++i) bright += bg.level[i] > 60;
  EXPECT_LT(bright, 120);  // the lamp's ~80 pixels, not the markers' trails
  core::Image8 other(10, 10);
  auto wrong = running.update(other.view());
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().message.find("cannot update"), std::string::npos);
  EXPECT_FALSE(running.update(image.view(), 0.0));
  EXPECT_FALSE(median_background({}));
  const std::vector<core::ImageView8> mixed = {image.view(), other.view()};
  EXPECT_FALSE(median_background(mixed));
}

TEST(Detect, SixteenBitFramesGiveTheSameDetections) {
  core::Image8 image(300, 200);
  render_markers(scatter(12, 300, 200, 2.0, 5.0, 3.0, 5), {}, 9, image);
  core::Image16 wide(300, 200);
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    wide.pixels[i] = static_cast<std::uint16_t>(image.pixels[i] * 257);
  DetectScratch scratch = make_detect_scratch(300, 200);
  std::vector<Detection> narrow, deep;
  (void)detect_markers(image.view(), {.threshold = 40}, scratch, narrow);
  (void)detect_markers(wide.view(), {.threshold = 40 * 257}, scratch, deep);
  for (auto& d : deep) d.peak /= 257;
  expect_same(narrow, deep);
  EXPECT_EQ(narrow.size(), 12u);
}

TEST(Detect, BatchMatchesOneFrameAtATime) {
  std::vector<core::Image8> frames;
  for (int f = 0; f < 9; ++f) {
    frames.emplace_back(256, 256);
    render_markers(scatter(8, 256, 256, 2.0, 4.0, 3.0, 600 + f), {}, f, frames.back());
  }
  std::vector<core::ImageView8> views;
  for (const auto& f : frames) views.push_back(f.view());
  const auto batch = detect_markers_batch(views, {}, {}, 3);
  ASSERT_EQ(batch.size(), frames.size());
  DetectScratch scratch = make_detect_scratch(256, 256);
  std::vector<Detection> one;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    (void)detect_markers(views[f], {}, scratch, one);
    expect_same(batch[f], one);
  }
}

TEST(Render, IsDeterministicAndBlursAlongTheMotion) {
  core::Image8 a(120, 80), b(120, 80), c(120, 80);
  const MarkerSpot spot{
      .centre_px = Vec2(60.0, 40.0), .radius_px = 3.0, .blur_px = Vec2(12.0, 0.0)};
  render_markers(std::span(&spot, 1), {}, 4, a);
  render_markers(std::span(&spot, 1), {}, 4, b);
  render_markers(std::span(&spot, 1), {}, 5, c);
  EXPECT_EQ(a.pixels, b.pixels);
  EXPECT_NE(a.pixels, c.pixels);
  DetectScratch scratch = make_detect_scratch(120, 80);
  std::vector<Detection> d;
  (void)detect_markers(a.view(), {.threshold = 25}, scratch, d);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NEAR(d[0].centroid_px.x(), 60.0, 0.1);  // a symmetric smear keeps its centre
  EXPECT_LT(d[0].roundness, 0.7);
  EXPECT_DOUBLE_EQ(disc_coverage(0.0, 3.0, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(disc_coverage(3.0, 3.0, 1.0), 0.5);
  EXPECT_DOUBLE_EQ(disc_coverage(3.6, 3.0, 1.0), 0.0);
}

TEST(Detect, DetectionsBecomeObservationsWithTheirRoundnessAsWeight) {
  std::vector<Detection> d(2);
  d[0].centroid_px = Vec2(10.5, 20.25);
  d[0].roundness = 0.9;
  d[1].centroid_px = Vec2(3, 4);
  d[1].roundness = 0.4;
  d[1].merged = true;
  ObservationFrame frame = {{.camera = 0, .pixel = Vec2(1, 1)}};
  append_observations(d, 2, frame);
  ASSERT_EQ(frame.size(), 3u);
  EXPECT_EQ(frame[1].camera, 2);
  EXPECT_EQ(frame[1].pixel, d[0].centroid_px);
  EXPECT_EQ(frame[1].weight, 0.9);
  EXPECT_FALSE(frame[1].labelled());
  EXPECT_EQ(frame[2].weight, 0.4);
}

}  // namespace
}  // namespace kinema::mocap
