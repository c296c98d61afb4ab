// Marker inverse kinematics per frame on OpenSim's gait2354 walk (../shared/data: the scaled
// model, 73 frames of the walking trial, Setup_IK.xml's weights), warm-started frame after frame:
// kinema's solver (fit/marker_ik.hpp) without and with the floor, next to Ceres
// (Levenberg–Marquardt with dense normal equations on the same residuals and the same analytic
// Jacobians, no floor). Each benchmark iteration solves the whole take; the counter time_per_frame
// is the CPU time per frame (seconds, with an SI prefix: 59u is 59 µs). Without ../shared/data the
// benchmarks say so and skip. Run: build/release/bench/bench_fit_ik
#include <benchmark/benchmark.h>
#include <ceres/ceres.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <vector>

#include "kinema_test/paths.hpp"

#include "kinema/fit/marker_data.hpp"
#include "kinema/fit/marker_ik.hpp"
#include "kinema/io/osim.hpp"
#include "kinema/io/osim_setup.hpp"
#include "kinema/io/trc.hpp"
#include "kinema/skeleton/osim_model.hpp"

namespace {

using namespace kinema;

struct Walk {
  skeleton::OsimModel model;
  fit::MarkerIkOptions options{};
  std::vector<std::vector<math::Vec3>> frames{};  // per frame, per model marker (NaN: none)
  std::vector<double> start{};                    // frame 0 solved: the warm start of each pass
  mocap::MarkerTrajectories trajectories{};       // the whole trial (for the take benchmark)
};

const Walk* walk() {
  static const std::optional<Walk> w = []() -> std::optional<Walk> {
    const auto dir = kinema::test::source_dir().parent_path() / "shared" / "data" / "opensim" /
                     "gait2354_subject01_walk";
    auto model = io::read_osim(dir / "reference" / "subject01_simbody.osim");
    auto setup = io::read_osim_ik_setup(dir / "subject01_Setup_IK.xml");
    auto trc = io::read_trc(dir / "subject01_walk1.trc");
    if (!model || !setup || !trc) return std::nullopt;
    Walk out{.model = std::move(*model)};
    const auto& m = out.model;
    out.options.marker_weights.assign(m.markers().size(), 0.0);
    for (const auto& t : setup->tasks.markers) {
      const std::size_t k = m.find_marker(t.name);
      if (t.apply && k < m.markers().size()) out.options.marker_weights[k] = t.weight;
    }
    for (const auto& t : setup->tasks.coordinates) {
      const auto c = m.find_coordinate(t.name);
      if (t.apply && c.valid() && t.weight > 0.0) {
        out.options.coordinate_tasks.push_back(
            {.coordinate = c,
             .weight = t.weight,
             .target = m.coordinates()[c.index()].default_value});
      }
    }
    std::vector<std::string> names;
    for (const auto& mk : m.markers()) names.push_back(mk.name);
    const auto match = fit::match_markers(names, trc->trajectories.markers);
    const auto& traj = trc->trajectories;
    for (std::size_t f = 0; f < traj.frame_count(); ++f) {
      if (traj.times[f] < 0.4 - 1e-3 || traj.times[f] > 1.6 + 1e-3) continue;
      std::vector<math::Vec3> x(names.size(), math::Vec3::Constant(NAN));
      for (std::size_t k = 0; k < names.size(); ++k) {
        if (match.column_of_model[k] >= 0) {
          x[k] = traj.at(f, static_cast<std::size_t>(match.column_of_model[k]));
        }
      }
      out.frames.push_back(std::move(x));
    }
    out.trajectories = trc->trajectories;
    // Frame 0 solved once from the default pose: the warm start every iteration begins from.
    out.start = m.default_coordinates();
    auto scratch = fit::make_marker_ik_scratch(m, out.options);
    (void)fit::solve_marker_ik_frame(m, out.frames[0], out.start, out.options, scratch);
    return out;
  }();
  return w ? &*w : nullptr;
}

void solve_take_kinema(benchmark::State& state, bool floor) {
  const Walk* w = walk();
  if (w == nullptr) {
    state.SkipWithError("../shared/data/opensim is absent");
    return;
  }
  fit::MarkerIkOptions options = w->options;
  if (floor) {
    double lowest = INFINITY;
    const auto contacts = fit::default_floor_contacts(w->model);
    // The lowest foot marker of the take (a floor every frame touches or nearly).
    for (std::size_t k = 0; k < w->model.markers().size(); ++k) {
      const auto& frame = w->model.frames()[w->model.markers()[k].frame.index()];
      const std::string& body = w->model.bodies()[frame.body.index()].name;
      if (body.rfind("calcn", 0) != 0 && body.rfind("toes", 0) != 0) continue;
      for (const auto& x : w->frames) {
        if (x[k].allFinite()) lowest = std::min(lowest, x[k].y());
      }
    }
    options.floor =
        fit::FloorPlane{.normal = fit::model_up(w->model), .height = lowest, .contacts = contacts};
  }
  auto scratch = fit::make_marker_ik_scratch(w->model, options);
  std::vector<double> q = w->start;
  double iterations = 0.0;
  for (auto _ : state) {
    q = w->start;
    for (const auto& x : w->frames) {
      const fit::MarkerIkFrame r = fit::solve_marker_ik_frame(w->model, x, q, options, scratch);
      iterations += r.iterations;
      benchmark::DoNotOptimize(q.data());
    }
  }
  const auto frames = static_cast<double>(w->frames.size());
  state.counters["time_per_frame"] =
      benchmark::Counter(frames * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["iterations_per_frame"] =
      iterations / (frames * static_cast<double>(state.iterations()));
}

void BM_FitIkWalkKinema(benchmark::State& state) { solve_take_kinema(state, false); }
BENCHMARK(BM_FitIkWalkKinema)->Unit(benchmark::kMillisecond);
void BM_FitIkWalkKinemaFloor(benchmark::State& state) { solve_take_kinema(state, true); }
BENCHMARK(BM_FitIkWalkKinemaFloor)->Unit(benchmark::kMillisecond);

// The whole take through solve_marker_ik: column matching, the first frame's root start (eight
// headings), the restart guard (5 restarts on this walk) and the outputs' buffers.
void BM_FitIkWalkTakeKinema(benchmark::State& state) {
  const Walk* w = walk();
  if (w == nullptr) {
    state.SkipWithError("../shared/data/opensim is absent");
    return;
  }
  double restarts = 0.0;
  for (auto _ : state) {
    auto take = fit::solve_marker_ik(w->model, w->trajectories, w->options, std::pair{0.4, 1.6});
    if (!take) std::abort();
    restarts = static_cast<double>(take->restarts);
    benchmark::DoNotOptimize(take->q.data());
  }
  state.counters["time_per_frame"] =
      benchmark::Counter(static_cast<double>(w->frames.size() * state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["restarts"] = restarts;
}
BENCHMARK(BM_FitIkWalkTakeKinema)->Unit(benchmark::kMillisecond);

// Every seen marker's weighted residual √w (x − x̂(q)) in one block, with the analytic Jacobian
// −√w ∂x̂/∂q over all coordinates: one FK and one pass of coordinate motions per evaluation, as
// kinema's solver (the model has no couplers nor locks: every coordinate is free).
class MarkersResidual final : public ceres::CostFunction {
 public:
  MarkersResidual(const skeleton::OsimModel& model, const std::vector<math::Vec3>& measured,
                  const std::vector<double>& weights)
      : model_(model),
        q_(model.coordinates().size()),
        bodies_(model.bodies().size()),
        markers_(model.markers().size()),
        motions_(model.coordinates().size()),
        jacobian_(3, static_cast<Eigen::Index>(model.coordinates().size())) {
    for (std::size_t k = 0; k < measured.size(); ++k) {
      if (weights[k] > 0.0 && measured[k].allFinite()) {
        used_.push_back(k);
        measured_.push_back(measured[k]);
        sqrt_weights_.push_back(std::sqrt(weights[k]));
      }
    }
    mutable_parameter_block_sizes()->push_back(static_cast<int>(model.coordinates().size()));
    set_num_residuals(static_cast<int>(3 * used_.size()));
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const std::size_t n = q_.size();
    std::copy(parameters[0], parameters[0] + n, q_.begin());
    skeleton::osim_forward_kinematics(model_, q_, bodies_);
    skeleton::osim_marker_positions(model_, bodies_, markers_);
    const bool want_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
    if (want_jacobian) skeleton::osim_coordinate_motions(model_, q_, bodies_, motions_);
    for (std::size_t i = 0; i < used_.size(); ++i) {
      const math::Vec3& x = markers_[used_[i]];
      for (std::size_t a = 0; a < 3; ++a) {
        residuals[3 * i + a] = sqrt_weights_[i] * (measured_[i][static_cast<Eigen::Index>(a)] -
                                                   x[static_cast<Eigen::Index>(a)]);
      }
      if (!want_jacobian) continue;
      skeleton::osim_marker_jacobian(model_, bodies_, motions_, used_[i], jacobian_);
      for (std::size_t a = 0; a < 3; ++a) {
        for (std::size_t c = 0; c < n; ++c) {
          jacobians[0][(3 * i + a) * n + c] =
              -sqrt_weights_[i] *
              jacobian_(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(c));
        }
      }
    }
    return true;
  }

 private:
  const skeleton::OsimModel& model_;
  std::vector<std::size_t> used_{};
  std::vector<math::Vec3> measured_{};
  std::vector<double> sqrt_weights_{};
  mutable std::vector<double> q_;
  mutable std::vector<math::RigidTransform> bodies_;
  mutable std::vector<math::Vec3> markers_;
  mutable std::vector<skeleton::OsimCoordinateMotion> motions_;
  mutable Eigen::Matrix<double, 3, Eigen::Dynamic> jacobian_;
};

// √w (q_c − target): one coordinate task.
class CoordinateResidual final : public ceres::CostFunction {
 public:
  CoordinateResidual(std::size_t n, std::size_t coordinate, double target, double weight)
      : n_(n), coordinate_(coordinate), target_(target), sqrt_weight_(std::sqrt(weight)) {
    mutable_parameter_block_sizes()->push_back(static_cast<int>(n));
    set_num_residuals(1);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    residuals[0] = sqrt_weight_ * (parameters[0][coordinate_] - target_);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      std::fill(jacobians[0], jacobians[0] + n_, 0.0);
      jacobians[0][coordinate_] = sqrt_weight_;
    }
    return true;
  }

 private:
  std::size_t n_, coordinate_;
  double target_, sqrt_weight_;
};

void BM_FitIkWalkCeres(benchmark::State& state) {
  const Walk* w = walk();
  if (w == nullptr) {
    state.SkipWithError("../shared/data/opensim is absent");
    return;
  }
  const auto& m = w->model;
  const std::size_t n = m.coordinates().size();
  std::vector<double> q = w->start;
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  options.max_num_iterations = 100;
  options.function_tolerance = 1e-12;
  options.gradient_tolerance = 1e-12;
  options.parameter_tolerance = 1e-10;
  options.logging_type = ceres::SILENT;
  double iterations = 0.0;
  double objective_gap = 0.0;  // largest (ceres − kinema) / kinema objective, frame by frame
  auto scratch = fit::make_marker_ik_scratch(m, w->options);
  std::vector<double> q_kinema = w->start;
  bool first = true;
  for (auto _ : state) {
    q = w->start;
    if (first) q_kinema = w->start;
    for (const auto& x : w->frames) {
      ceres::Problem::Options po;
      po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
      ceres::Problem problem(po);
      problem.AddResidualBlock(new MarkersResidual(m, x, w->options.marker_weights), nullptr,
                               q.data());
      for (const auto& t : w->options.coordinate_tasks) {
        problem.AddResidualBlock(
            new CoordinateResidual(n, t.coordinate.index(), t.target, t.weight), nullptr, q.data());
      }
      ceres::Solver::Summary summary;
      ceres::Solve(options, &problem, &summary);
      iterations += static_cast<double>(summary.iterations.size());
      if (first) {
        state.PauseTiming();
        const auto r = fit::solve_marker_ik_frame(m, x, q_kinema, w->options, scratch);
        objective_gap =
            std::max(objective_gap, (2.0 * summary.final_cost - r.objective) / r.objective);
        state.ResumeTiming();
      }
    }
    first = false;
  }
  const auto frames = static_cast<double>(w->frames.size());
  state.counters["time_per_frame"] =
      benchmark::Counter(frames * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["iterations_per_frame"] =
      iterations / (frames * static_cast<double>(state.iterations()));
  state.counters["objective_vs_kinema"] = objective_gap;
}
BENCHMARK(BM_FitIkWalkCeres)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
