// Marker detection, kinema next to OpenCV 4.6 (libopencv-dev) in the same binary, on the issue's
// frame: 1280 × 1024 8-bit grey, 40 markers of 2–6 px radius, sensor noise σ = 2 grey levels
// (rendered by mocap/studio). Peers: cv::threshold + cv::connectedComponentsWithStats (BBDT)
// with its unweighted centroids, and cv::SimpleBlobDetector; a memcpy of the frame for scale.
// Counter `err_px`: mean centroid error against the rendered centres over 16 frames (the accuracy
// each method delivers at that speed). Also: one simulated frame rendered, and detection on 8
// frames spread over the machine's threads.
// Run: build/release/bench/bench_detect
#include <benchmark/benchmark.h>

#include <cstring>
#include <random>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "kinema/mocap/detect/detect.hpp"
#include "kinema/mocap/studio/render.hpp"

namespace {

using namespace kinema;
using math::Vec2;

constexpr int kWidth = 1280;
constexpr int kHeight = 1024;
constexpr int kFrames = 16;

struct Frames {
  std::vector<core::Image8> images;
  std::vector<std::vector<mocap::MarkerSpot>> truth;
};

const Frames& frames() {
  static const Frames f = [] {
    Frames out;
    std::mt19937_64 rng(8);
    std::uniform_real_distribution<double> ux(8.0, kWidth - 9.0), uy(8.0, kHeight - 9.0),
        ur(2.0, 6.0);
    for (int i = 0; i < kFrames; ++i) {
      std::vector<mocap::MarkerSpot> spots;
      while (spots.size() < 40) {
        const mocap::MarkerSpot s{.centre_px = Vec2(ux(rng), uy(rng)), .radius_px = ur(rng)};
        bool clear = true;
        for (const auto& o : spots)
          clear &= (o.centre_px - s.centre_px).norm() > o.radius_px + s.radius_px + 3.0;
        if (clear) spots.push_back(s);
      }
      core::Image8 image(kWidth, kHeight);
      mocap::render_markers(spots, {}, 100 + i, image);
      out.images.push_back(std::move(image));
      out.truth.push_back(std::move(spots));
    }
    return out;
  }();
  return f;
}

// Mean distance from each true centre to the nearest found point within its radius.
double mean_error(const std::vector<std::vector<Vec2>>& found) {
  double sum = 0.0;
  int n = 0;
  for (int i = 0; i < kFrames; ++i)
    for (const auto& s : frames().truth[i]) {
      double best = s.radius_px;
      for (const Vec2& p : found[i]) best = std::min(best, (p - s.centre_px).norm());
      if (best < s.radius_px) {
        sum += best;
        ++n;
      }
    }
  return n > 0 ? sum / n : -1.0;
}

cv::Mat as_mat(const core::Image8& image) {
  return cv::Mat(image.height, image.width, CV_8UC1,
                 const_cast<std::uint8_t*>(image.pixels.data()));
}

void BM_Kinema_Detect(benchmark::State& state) {
  mocap::DetectScratch scratch = mocap::make_detect_scratch(kWidth, kHeight);
  std::vector<mocap::Detection> d;
  std::vector<std::vector<Vec2>> found(kFrames);
  for (int i = 0; i < kFrames; ++i) {
    (void)mocap::detect_markers(frames().images[i].view(), {}, scratch, d);
    for (const auto& x : d) found[i].push_back(x.centroid_px);
  }
  int i = 0;
  for (auto _ : state) {
    (void)mocap::detect_markers(frames().images[i].view(), {}, scratch, d);
    benchmark::DoNotOptimize(d.data());
    i = (i + 1) % kFrames;
  }
  state.counters["err_px"] = mean_error(found);
  state.counters["markers"] = static_cast<double>(d.size());
}
BENCHMARK(BM_Kinema_Detect);

void BM_Kinema_DetectWithBackground(benchmark::State& state) {
  mocap::Background bg;
  bg.width = kWidth;
  bg.height = kHeight;
  bg.level.assign(static_cast<std::size_t>(kWidth) * kHeight, 16);
  bg.spread.assign(bg.level.size(), 2.0f);
  const mocap::DetectOptions options{.threshold = 24};
  const mocap::Subtraction subtraction = mocap::prepare_subtraction(bg, options);
  mocap::DetectScratch scratch = mocap::make_detect_scratch(kWidth, kHeight, options);
  std::vector<mocap::Detection> d;
  int i = 0;
  for (auto _ : state) {
    (void)mocap::detect_markers(frames().images[i].view(), options, scratch, d, &subtraction);
    benchmark::DoNotOptimize(d.data());
    i = (i + 1) % kFrames;
  }
  state.counters["markers"] = static_cast<double>(d.size());
}
BENCHMARK(BM_Kinema_DetectWithBackground);

void BM_Kinema_DetectBatch8(benchmark::State& state) {
  std::vector<core::ImageView8> views;
  for (int i = 0; i < 8; ++i) views.push_back(frames().images[i].view());
  for (auto _ : state) {
    auto out = mocap::detect_markers_batch(views, {});
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * 8);
}
BENCHMARK(BM_Kinema_DetectBatch8)->UseRealTime();

void BM_OpenCV_ThresholdConnectedComponents(benchmark::State& state) {
  cv::Mat binary, labels, stats, centroids;
  std::vector<std::vector<Vec2>> found(kFrames);
  const auto run = [&](int i) {
    cv::threshold(as_mat(frames().images[i]), binary, 40, 255, cv::THRESH_BINARY);
    return cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S,
                                            cv::CCL_BBDT);
  };
  for (int i = 0; i < kFrames; ++i) {
    const int n = run(i);
    for (int k = 1; k < n; ++k)
      if (stats.at<int>(k, cv::CC_STAT_AREA) >= 3)
        found[i].push_back(Vec2(centroids.at<double>(k, 0), centroids.at<double>(k, 1)));
  }
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(run(i));
    i = (i + 1) % kFrames;
  }
  state.counters["err_px"] = mean_error(found);
}
BENCHMARK(BM_OpenCV_ThresholdConnectedComponents);

void BM_OpenCV_SimpleBlobDetector(benchmark::State& state) {
  cv::SimpleBlobDetector::Params params;
  params.filterByColor = true;
  params.blobColor = 255;
  params.minThreshold = 40;
  params.maxThreshold = 200;
  params.thresholdStep = 40;
  params.minArea = 3;
  params.maxArea = 20000;
  params.filterByCircularity = false;
  params.filterByConvexity = false;
  params.filterByInertia = false;
  params.minDistBetweenBlobs = 2;
  auto detector = cv::SimpleBlobDetector::create(params);
  std::vector<cv::KeyPoint> keys;
  std::vector<std::vector<Vec2>> found(kFrames);
  for (int i = 0; i < kFrames; ++i) {
    detector->detect(as_mat(frames().images[i]), keys);
    for (const auto& k : keys) found[i].push_back(Vec2(k.pt.x, k.pt.y));
  }
  int i = 0;
  for (auto _ : state) {
    detector->detect(as_mat(frames().images[i]), keys);
    benchmark::DoNotOptimize(keys.data());
    i = (i + 1) % kFrames;
  }
  state.counters["err_px"] = mean_error(found);
}
BENCHMARK(BM_OpenCV_SimpleBlobDetector);

void BM_Memcpy_Frame(benchmark::State& state) {
  std::vector<std::uint8_t> copy(frames().images[0].pixels.size());
  int i = 0;
  for (auto _ : state) {
    std::memcpy(copy.data(), frames().images[i].pixels.data(), copy.size());
    benchmark::DoNotOptimize(copy.data());
    benchmark::ClobberMemory();
    i = (i + 1) % kFrames;
  }
}
BENCHMARK(BM_Memcpy_Frame);

void BM_Kinema_RenderFrame(benchmark::State& state) {
  core::Image8 image(kWidth, kHeight);
  std::uint64_t seed = 0;
  for (auto _ : state) {
    mocap::render_markers(frames().truth[0], {}, ++seed, image);
    benchmark::DoNotOptimize(image.pixels.data());
  }
}
BENCHMARK(BM_Kinema_RenderFrame);

}  // namespace

BENCHMARK_MAIN();
