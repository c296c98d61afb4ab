// Path curves: evaluation with derivatives and arc-length inversion (issue 4 asks for frames per
// second over 10⁶ samples and arc-length inversion speed). No Debian package offers these curve
// types with arc length to race against in the same binary; the figures go to docs/PERFORMANCE.md.
#include <benchmark/benchmark.h>

#include <vector>

#include "kinema/math/random_rotation.hpp"
#include "kinema/path/arc_length.hpp"
#include "kinema/path/frames.hpp"
#include "kinema/path/surface_path.hpp"

namespace {

using kinema::math::Vec3;
using kinema::path::ArcLength;
using kinema::path::Curve;

std::vector<Vec3> points(std::size_t n) {
  kinema::math::SplitMix64 rng(1);
  std::vector<Vec3> p;
  for (std::size_t i = 0; i < n; ++i)
    p.emplace_back(static_cast<double>(i), rng.uniform(-1, 1), rng.uniform(-1, 1));
  return p;
}

void evaluate(benchmark::State& state, const Curve& curve) {
  std::vector<double> u(1 << 14);
  for (std::size_t i = 0; i < u.size(); ++i)
    u[i] = curve.u_min() +
           (curve.u_max() - curve.u_min()) * static_cast<double>(i) / static_cast<double>(u.size());
  for (auto _ : state) {
    for (double x : u) benchmark::DoNotOptimize(curve.evaluate(x));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(u.size()));
}

void catmull_rom_evaluate(benchmark::State& state) {
  evaluate(state,
           Curve::catmull_rom(points(100), kinema::path::CatmullRomKind::kCentripetal).value());
}

void nurbs_evaluate(benchmark::State& state) {
  const auto p = points(100);
  std::vector<double> knots{0, 0, 0};
  for (int i = 0; i <= 97; ++i) knots.push_back(i);
  knots.insert(knots.end(), {97, 97, 97});
  evaluate(state, Curve::nurbs(3, p, std::vector<double>(100, 1.0), knots).value());
}

void arc_length_build(benchmark::State& state) {
  const Curve c =
      Curve::catmull_rom(points(100), kinema::path::CatmullRomKind::kCentripetal).value();
  for (auto _ : state) benchmark::DoNotOptimize(ArcLength::build(c).value().total());
  state.SetItemsProcessed(state.iterations() * 99);  // segments
}

void arc_length_inversion(benchmark::State& state) {
  const ArcLength a =
      ArcLength::build(
          Curve::catmull_rom(points(100), kinema::path::CatmullRomKind::kCentripetal).value())
          .value();
  kinema::math::SplitMix64 rng(2);
  std::vector<double> s(4096);
  for (double& x : s) x = rng.uniform(0.0, a.total());
  for (auto _ : state) {
    for (double x : s) benchmark::DoNotOptimize(a.parameter_at(x));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(s.size()));
}

// Frames for 10⁶ samples of a 100-point centripetal Catmull-Rom path (issue 4's workload).
void frames(benchmark::State& state, bool frenet) {
  const ArcLength a =
      ArcLength::build(
          Curve::catmull_rom(points(100), kinema::path::CatmullRomKind::kCentripetal).value())
          .value();
  std::vector<double> s(1000000);
  for (std::size_t i = 0; i < s.size(); ++i)
    s[i] = a.total() * static_cast<double>(i) / static_cast<double>(s.size() - 1);
  for (auto _ : state) {
    const auto f =
        frenet ? kinema::path::frenet_frames(a, s) : kinema::path::rotation_minimising_frames(a, s);
    benchmark::DoNotOptimize(f.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(s.size()));
}

}  // namespace

BENCHMARK_CAPTURE(frames, frenet, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(frames, rmf, false)->Unit(benchmark::kMillisecond);
BENCHMARK(catmull_rom_evaluate);
BENCHMARK(nurbs_evaluate);
BENCHMARK(arc_length_build);
BENCHMARK(arc_length_inversion);
// A 100,352-triangle terrain (224 × 224 cells, like bench_geodesic's); geodesics are measured in
// bench_geodesic, next to CGAL.
const kinema::path::SurfaceMesh& terrain() {
  static const kinema::path::SurfaceMesh mesh = [] {
    kinema::path::HeightField field{
        .columns = 225, .rows = 225, .origin = {0, 0}, .spacing = {0.02, 0.02}};
    for (int r = 0; r < field.rows; ++r)
      for (int c = 0; c < field.columns; ++c)
        field.heights.push_back(0.2 * std::sin(0.9 * c * 0.02) * std::cos(1.3 * r * 0.02) +
                                0.05 * std::sin(7.0 * c * 0.02 + 3.0 * r * 0.02));
    return kinema::path::height_field_mesh(field).value();
  }();
  return mesh;
}

void plane_slice_100k_triangles(benchmark::State& state) {
  const auto& mesh = terrain();
  for (auto _ : state)
    benchmark::DoNotOptimize(
        kinema::path::plane_slice_path(mesh, {0.1, 0.2, 0}, {4.3, 4.1, 0})->length);
}
BENCHMARK(plane_slice_100k_triangles)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
