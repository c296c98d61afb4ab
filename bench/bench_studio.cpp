// The virtual studio and the reconstruction, in frames per second: the bundled CMU walk (278
// frames) filmed by a ring of 8 cameras with the 43-marker full-body set — simulate_take (FK,
// markers, projections, occlusion by 19 body capsules), and per frame the unlabelled
// correspondence + triangulation of its ~220 blobs (match_unlabelled, 2 rays at least) on the true
// rig. No peer: no Debian library simulates a capture; the detection peer is in bench_detect.
// Run: build/release/bench/bench_studio
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "kinema_test/paths.hpp"

#include "kinema/io/bvh.hpp"
#include "kinema/mocap/studio/rig_layout.hpp"
#include "kinema/mocap/studio/simulate.hpp"
#include "kinema/mocap/triangulate/correspondence.hpp"
#include "kinema/skeleton/marker_set.hpp"

namespace {

using namespace kinema;

struct Fixture {
  mocap::StagedMotion staged;
  std::vector<mocap::Camera> rig;
  skeleton::PlacedMarkerSet markers;
  mocap::Take take;
  std::vector<mocap::ObservationFrame> blobs;  // per frame
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    auto motion =
        io::read_bvh(kinema::test::source_dir().string() + "/examples/motions/cmu_walk.bvh");
    x.staged = *mocap::stage_motion(*motion);
    x.rig = *mocap::ring_rig({.cameras = 8}, {}, 1);
    x.markers =
        *skeleton::place_markers(*skeleton::builtin_marker_set("full"), x.staged.motion.skeleton);
    x.take = *mocap::simulate_take(x.staged.motion, x.markers, x.rig, {.noise_px = 0.2});
    for (std::size_t fr = 0; fr < x.take.frame_count; ++fr) {
      mocap::ObservationFrame b;
      for (std::size_t c = 0; c < x.rig.size(); ++c)
        for (std::size_t m = 0; m < x.take.marker_names.size(); ++m) {
          const auto& v = x.take.view(fr, c, m);
          if (v.visibility == mocap::Visibility::kVisible)
            b.push_back({static_cast<int>(c), v.observed, 1.0});
        }
      x.blobs.push_back(std::move(b));
    }
    return x;
  }();
  return f;
}

void BM_SimulateTake(benchmark::State& state) {
  const Fixture& f = fixture();
  for (auto _ : state) {
    auto take = mocap::simulate_take(f.staged.motion, f.markers, f.rig, {.noise_px = 0.2});
    benchmark::DoNotOptimize(take->views.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(f.take.frame_count));
  state.counters["frames_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * f.take.frame_count), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulateTake)->Unit(benchmark::kMillisecond);

void BM_ReconstructFrame(benchmark::State& state) {
  const Fixture& f = fixture();
  std::size_t i = 0;
  std::size_t points = 0;
  for (auto _ : state) {
    auto r = mocap::match_unlabelled(
        f.rig, f.blobs[i], {.max_epipolar_px = 1.5, .max_reprojection_px = 1.5, .min_rays = 2});
    points += r.points.size();
    benchmark::DoNotOptimize(r.points.data());
    i = (i + 1) % f.blobs.size();
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["points_per_frame"] =
      static_cast<double>(points) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_ReconstructFrame)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
