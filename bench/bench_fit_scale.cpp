// Subject scaling (fit/scale.hpp) and the .osim writer (io/osim_write.hpp) on OpenSim's subject01
// of ../shared/data (gait2354 with its 39-marker Scale marker set, the 300-frame static trial,
// 5 measurements over 61 frames, 4 manual scales), next to reading the same .osim (the step every
// scaling run starts with). Scaling is one-off: the figures say it costs nothing next to the files.
// Without ../shared/data the bundled test model is scaled by manual factors only.
// Run: build/release/bench/bench_fit_scale
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "kinema_test/paths.hpp"

#include "kinema/core/file.hpp"
#include "kinema/fit/scale.hpp"
#include "kinema/io/osim.hpp"
#include "kinema/io/osim_setup.hpp"
#include "kinema/io/osim_write.hpp"
#include "kinema/io/trc.hpp"

namespace {

using namespace kinema;

struct Case {
  std::string text;  // the generic .osim document
  skeleton::OsimModel model;
  mocap::MarkerTrajectories trial;
  fit::ScaleOptions options;
};

const Case& subject() {
  static const Case c = [] {
    const auto dir = kinema::test::source_dir().parent_path() / "shared" / "data" / "opensim" /
                     "gait2354_subject01_walk";
    const auto setup = io::read_osim_scale_setup(dir / "subject01_Setup_Scale.xml");
    if (setup) {
      auto text = core::read_file(dir / setup->model_file);
      auto model = io::read_osim(dir / setup->model_file);
      auto trial = io::read_trc(dir / setup->scaler_marker_file);
      if (!text || !model || !trial) std::abort();
      auto markers = io::read_osim_marker_set(dir / setup->marker_set_file, *model);
      if (!markers) std::abort();
      auto with_markers = fit::update_marker_set(*model, *markers);
      if (!with_markers) std::abort();
      fit::ScaleOptions o;
      o.order = {fit::ScaleStep::kMeasurements, fit::ScaleStep::kManualScale};
      for (const auto& m : setup->measurements) {
        fit::ScaleMeasurement out{.name = m.name, .marker_pairs = m.marker_pairs};
        for (const auto& b : m.bodies) out.bodies.push_back({.body = b.first});
        o.measurements.push_back(std::move(out));
      }
      for (const auto& s : setup->manual_scales) {
        o.manual_scales.push_back({.body = s.segment, .factors = s.scales});
      }
      o.time_range = setup->scaler_time_range;
      o.preserve_mass_distribution = setup->preserve_mass_distribution;
      o.subject_mass = setup->mass;
      return Case{std::move(*text), std::move(*with_markers), std::move(trial->trajectories),
                  std::move(o)};
    }
    const auto leg = kinema::test::source_dir() / "tests" / "data" / "osim" / "test_leg.osim";
    auto text = core::read_file(leg);
    auto model = io::read_osim(leg);
    if (!text || !model) std::abort();
    fit::ScaleOptions o;
    o.manual_scales = {{.body = "pelvis", .factors = math::Vec3(1.1, 1.2, 1.05)},
                       {.body = "thigh", .factors = math::Vec3::Constant(0.95)}};
    return Case{std::move(*text), std::move(*model), {}, std::move(o)};
  }();
  return c;
}

void BM_ComputeScaleFactors(benchmark::State& state) {
  const Case& c = subject();
  for (auto _ : state) {
    auto f = fit::compute_scale_factors(c.model, c.trial, c.options);
    benchmark::DoNotOptimize(f);
  }
  state.counters["measurements"] = static_cast<double>(c.options.measurements.size());
}
BENCHMARK(BM_ComputeScaleFactors)->Unit(benchmark::kMicrosecond);

void BM_ScaleModel(benchmark::State& state) {
  const Case& c = subject();
  const auto f = fit::compute_scale_factors(c.model, c.trial, c.options);
  if (!f) std::abort();
  for (auto _ : state) {
    auto scaled = fit::scale_model(c.model, f->factors, c.options);
    benchmark::DoNotOptimize(scaled);
  }
  state.counters["bodies"] = static_cast<double>(c.model.bodies().size());
}
BENCHMARK(BM_ScaleModel)->Unit(benchmark::kMicrosecond);

void BM_FormatScaledOsim(benchmark::State& state) {
  const Case& c = subject();
  const auto f = fit::compute_scale_factors(c.model, c.trial, c.options);
  const auto scaled = fit::scale_model(c.model, f->factors, c.options);
  if (!scaled) std::abort();
  for (auto _ : state) {
    auto out = io::format_osim(c.text, *scaled);
    benchmark::DoNotOptimize(out);
  }
  state.counters["bytes"] = static_cast<double>(c.text.size());
}
BENCHMARK(BM_FormatScaledOsim)->Unit(benchmark::kMicrosecond);

// Reference point: parsing the same document into a model.
void BM_ParseOsim(benchmark::State& state) {
  const Case& c = subject();
  for (auto _ : state) {
    auto m = io::parse_osim(c.text);
    benchmark::DoNotOptimize(m);
  }
}
BENCHMARK(BM_ParseOsim)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
