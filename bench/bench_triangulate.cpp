// Triangulation and calibration, kinema next to OpenCV 4.6 (libopencv-dev) in the same binary.
// Triangulation: 4096 seeded points in a 1.6 m volume seen by a ring of 8 pinhole cameras (4 m
// away), pixels with 0.2 px noise; per point, two views (cameras 0 and 2) and all eight. Peers:
// cv::triangulatePoints (two views, batched), and a plain 8-view homogeneous DLT by Eigen's SVD
// (what OpenCV's sfm module does per point). Counter `rms_mm`: the estimate's RMS error against
// the truth — equal accuracy is the condition of the comparison. Calibration: 15 views of a 9 × 6
// board, kinema's calibrate_planar against cv::calibrateCamera on the same points.
// Run: build/release/bench/bench_triangulate
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/SVD>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "kinema/math/axis_angle.hpp"
#include "kinema/mocap/calibrate/calibrate.hpp"
#include "kinema/mocap/triangulate/triangulate.hpp"

namespace {

using namespace kinema;
using math::Vec2;
using math::Vec3;
using Mat34 = Eigen::Matrix<double, 3, 4>;

constexpr int kPoints = 4096;

struct Scene {
  std::vector<mocap::Camera> rig;
  std::vector<Mat34> P;
  std::vector<Vec3> truth;
  std::vector<std::vector<Vec2>> pixels;  // [point][camera]
};

const Scene& scene() {
  static const Scene s = [] {
    Scene out;
    for (int i = 0; i < 8; ++i) {
      mocap::Camera c;
      c.width = 1280;
      c.height = 1024;
      c.intrinsics = {.fx = 1000.0 + 10.0 * i, .fy = 1000.0 + 10.0 * i, .cx = 640.0, .cy = 512.0};
      const double a = 2.0 * math::kPi * i / 8.0;
      c.cam_from_world = mocap::look_at(Vec3(4.0 * std::cos(a), 4.0 * std::sin(a), 2.5),
                                        Vec3(0, 0, 1), Vec3::UnitZ());
      out.rig.push_back(c);
      out.P.push_back(mocap::projection_matrix(c));
    }
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-0.8, 0.8);
    std::normal_distribution<double> noise(0.0, 0.2);
    for (int k = 0; k < kPoints; ++k) {
      const Vec3 x(u(rng), u(rng), 1.0 + u(rng));
      out.truth.push_back(x);
      std::vector<Vec2> px;
      for (const auto& c : out.rig)
        px.push_back(mocap::project(c, x).pixel + Vec2(noise(rng), noise(rng)));
      out.pixels.push_back(px);
    }
    return out;
  }();
  return s;
}

const std::vector<int>& views(int n) {
  static const std::vector<int> two = {0, 2};
  static const std::vector<int> eight = {0, 1, 2, 3, 4, 5, 6, 7};
  return n == 2 ? two : eight;
}

void report(benchmark::State& state, double sum_sq) {
  state.counters["rms_mm"] = std::sqrt(sum_sq / kPoints) * 1000.0;
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * kPoints);
  state.counters["us_per_point"] = benchmark::Counter(
      static_cast<double>(kPoints) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert, benchmark::Counter::kIs1000);
}

void BM_Kinema_Linear(benchmark::State& state) {
  const Scene& s = scene();
  const auto& v = views(static_cast<int>(state.range(0)));
  std::vector<Mat34> P;
  for (int c : v) P.push_back(s.P[static_cast<std::size_t>(c)]);
  std::vector<std::vector<Vec2>> px(kPoints);
  for (int k = 0; k < kPoints; ++k)
    for (int c : v)
      px[static_cast<std::size_t>(k)].push_back(
          s.pixels[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)]);
  double sum_sq = 0.0;
  for (auto _ : state) {
    sum_sq = 0.0;
    for (int k = 0; k < kPoints; ++k) {
      const auto r = mocap::triangulate_linear(P, px[static_cast<std::size_t>(k)]);
      benchmark::DoNotOptimize(r);
      sum_sq += (r.point_in_world - s.truth[static_cast<std::size_t>(k)]).squaredNorm();
    }
  }
  report(state, sum_sq);
}
BENCHMARK(BM_Kinema_Linear)->Arg(2)->Arg(8);

void BM_Kinema_Nonlinear(benchmark::State& state) {
  const Scene& s = scene();
  const auto& v = views(static_cast<int>(state.range(0)));
  std::vector<std::vector<mocap::Observation>> obs(kPoints);
  for (int k = 0; k < kPoints; ++k)
    for (int c : v)
      obs[static_cast<std::size_t>(k)].push_back(
          {c, s.pixels[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)], 1.0});
  double sum_sq = 0.0;
  for (auto _ : state) {
    sum_sq = 0.0;
    for (int k = 0; k < kPoints; ++k) {
      const auto r = mocap::triangulate(s.rig, obs[static_cast<std::size_t>(k)]);
      sum_sq += (r.point_in_world - s.truth[static_cast<std::size_t>(k)]).squaredNorm();
    }
  }
  report(state, sum_sq);
}
BENCHMARK(BM_Kinema_Nonlinear)->Arg(2)->Arg(8);

void BM_OpenCV_TriangulatePoints(benchmark::State& state) {
  const Scene& s = scene();
  cv::Mat P1(3, 4, CV_64F);
  cv::Mat P2(3, 4, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      P1.at<double>(r, c) = s.P[0](r, c);
      P2.at<double>(r, c) = s.P[2](r, c);
    }
  cv::Mat x1(2, kPoints, CV_64F);
  cv::Mat x2(2, kPoints, CV_64F);
  for (int k = 0; k < kPoints; ++k) {
    x1.at<double>(0, k) = s.pixels[static_cast<std::size_t>(k)][0].x();
    x1.at<double>(1, k) = s.pixels[static_cast<std::size_t>(k)][0].y();
    x2.at<double>(0, k) = s.pixels[static_cast<std::size_t>(k)][2].x();
    x2.at<double>(1, k) = s.pixels[static_cast<std::size_t>(k)][2].y();
  }
  cv::Mat X;
  for (auto _ : state) {
    cv::triangulatePoints(P1, P2, x1, x2, X);
    benchmark::DoNotOptimize(X.data);
  }
  double sum_sq = 0.0;
  for (int k = 0; k < kPoints; ++k) {
    const double w = X.at<double>(3, k);
    const Vec3 p(X.at<double>(0, k) / w, X.at<double>(1, k) / w, X.at<double>(2, k) / w);
    sum_sq += (p - s.truth[static_cast<std::size_t>(k)]).squaredNorm();
  }
  report(state, sum_sq);
}
BENCHMARK(BM_OpenCV_TriangulatePoints);

void BM_Eigen_SvdDlt(benchmark::State& state) {
  const Scene& s = scene();
  const auto& v = views(static_cast<int>(state.range(0)));
  double sum_sq = 0.0;
  Eigen::MatrixXd A(2 * static_cast<Eigen::Index>(v.size()), 4);
  for (auto _ : state) {
    sum_sq = 0.0;
    for (int k = 0; k < kPoints; ++k) {
      for (std::size_t i = 0; i < v.size(); ++i) {
        const Mat34& P = s.P[static_cast<std::size_t>(v[i])];
        const Vec2& x = s.pixels[static_cast<std::size_t>(k)][static_cast<std::size_t>(v[i])];
        A.row(static_cast<Eigen::Index>(2 * i)) = x.x() * P.row(2) - P.row(0);
        A.row(static_cast<Eigen::Index>(2 * i + 1)) = x.y() * P.row(2) - P.row(1);
      }
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
      const Eigen::Vector4d h = svd.matrixV().col(3);
      const Vec3 p = h.head<3>() / h(3);
      benchmark::DoNotOptimize(p);
      sum_sq += (p - s.truth[static_cast<std::size_t>(k)]).squaredNorm();
    }
  }
  report(state, sum_sq);
}
BENCHMARK(BM_Eigen_SvdDlt)->Arg(2)->Arg(8);

// Calibration: 15 views of a 9 × 6 board with 0.2 px noise.
struct Boards {
  std::vector<mocap::PlanarView> views;
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
};

const Boards& boards() {
  static const Boards b = [] {
    Boards out;
    mocap::Camera c;
    c.width = 640;
    c.height = 480;
    c.intrinsics = {.fx = 830.0, .fy = 828.0, .cx = 322.0, .cy = 243.0};
    c.distortion = mocap::BrownConrady{.k1 = -0.25, .k2 = 0.08, .p1 = 1e-3, .p2 = -6e-4};
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::normal_distribution<double> noise(0.0, 0.2);
    while (out.views.size() < 15) {
      c.cam_from_world = {math::quat_from_rotvec(Vec3(0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng))),
                          Vec3(-0.1 + 0.05 * u(rng), -0.06 + 0.05 * u(rng), 0.5 + 0.1 * u(rng))};
      mocap::PlanarView view;
      std::vector<cv::Point3f> obj;
      std::vector<cv::Point2f> img;
      bool inside = true;
      for (int i = 0; i < 54; ++i) {
        const Vec3 p(0.025 * (i % 9), 0.025 * (i / 9), 0.0);
        const Vec2 px = mocap::project(c, p).pixel + Vec2(noise(rng), noise(rng));
        inside = inside && px.x() > 5 && px.y() > 5 && px.x() < 634 && px.y() < 474;
        const cv::Point2f pf(static_cast<float>(px.x()), static_cast<float>(px.y()));
        view.points_in_board.push_back(p);
        view.pixels.emplace_back(pf.x, pf.y);
        obj.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), 0.0f);
        img.push_back(pf);
      }
      if (!inside) continue;
      out.views.push_back(view);
      out.object.push_back(obj);
      out.image.push_back(img);
    }
    return out;
  }();
  return b;
}

void BM_Kinema_CalibratePlanar(benchmark::State& state) {
  const Boards& b = boards();
  double rms = 0.0;
  for (auto _ : state) {
    const auto cal = mocap::calibrate_planar(b.views, 640, 480);
    rms = cal ? cal->rms_px : -1.0;
    benchmark::DoNotOptimize(rms);
  }
  state.counters["rms_px"] = rms;
}
BENCHMARK(BM_Kinema_CalibratePlanar)->Unit(benchmark::kMillisecond);

void BM_OpenCV_CalibrateCamera(benchmark::State& state) {
  const Boards& b = boards();
  double rms = 0.0;
  for (auto _ : state) {
    cv::Mat K;
    cv::Mat d;
    std::vector<cv::Mat> r;
    std::vector<cv::Mat> t;
    rms = cv::calibrateCamera(b.object, b.image, cv::Size(640, 480), K, d, r, t);
    benchmark::DoNotOptimize(rms);
  }
  state.counters["rms_px"] = rms;
}
BENCHMARK(BM_OpenCV_CalibrateCamera)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
