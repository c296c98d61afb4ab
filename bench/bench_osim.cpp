// OpenSim models: FK of every body and marker, and the markers' Jacobians — analytic next to the
// naive peer (central differences, 2n FK passes) — on the scaled gait2354 model of
// ../shared/data (23 coordinates, 12 joints, 39 markers; the knees' translations follow splines),
// or the bundled test model when ../shared/data is absent. Per call: one IK iteration's worth.
// Run: build/release/bench/bench_osim
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <random>
#include <vector>

#include "kinema_test/paths.hpp"

#include "kinema/io/osim.hpp"
#include "kinema/skeleton/osim_model.hpp"

namespace {

using namespace kinema;

const skeleton::OsimModel& model() {
  static const skeleton::OsimModel m = [] {
    const auto shared = kinema::test::source_dir().parent_path() / "shared" / "data" / "opensim" /
                        "gait2354_subject01_walk" / "reference" / "subject01_simbody.osim";
    auto read = io::read_osim(shared);
    if (!read)
      read =
          io::read_osim(kinema::test::source_dir() / "tests" / "data" / "osim" / "test_leg.osim");
    if (!read) std::abort();
    return std::move(*read);
  }();
  return m;
}

std::vector<double> pose() {
  std::vector<double> q = model().default_coordinates();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.4, 0.1);
  for (double& v : q) v += u(rng);
  return q;
}

void BM_OsimForwardKinematicsAndMarkers(benchmark::State& state) {
  const auto& m = model();
  const std::vector<double> q = pose();
  std::vector<math::RigidTransform> bodies(m.bodies().size());
  std::vector<math::Vec3> markers(m.markers().size());
  for (auto _ : state) {
    skeleton::osim_forward_kinematics(m, q, bodies);
    skeleton::osim_marker_positions(m, bodies, markers);
    benchmark::DoNotOptimize(markers.data());
  }
  state.counters["markers"] = static_cast<double>(m.markers().size());
  state.counters["coordinates"] = static_cast<double>(m.coordinates().size());
}
BENCHMARK(BM_OsimForwardKinematicsAndMarkers);

void BM_OsimMarkerJacobiansAnalytic(benchmark::State& state) {
  const auto& m = model();
  const std::vector<double> q = pose();
  std::vector<math::RigidTransform> bodies(m.bodies().size());
  Eigen::Matrix<double, 3, Eigen::Dynamic> jacobian(3, static_cast<Eigen::Index>(q.size()));
  for (auto _ : state) {
    skeleton::osim_forward_kinematics(m, q, bodies);
    for (std::size_t k = 0; k < m.markers().size(); ++k) {
      skeleton::osim_marker_jacobian(m, q, bodies, k, jacobian);
      benchmark::DoNotOptimize(jacobian.data());
    }
  }
}
BENCHMARK(BM_OsimMarkerJacobiansAnalytic);

void BM_OsimMarkerJacobiansFromCoordinateMotions(benchmark::State& state) {
  const auto& m = model();
  const std::vector<double> q = pose();
  std::vector<math::RigidTransform> bodies(m.bodies().size());
  std::vector<skeleton::OsimCoordinateMotion> motions(q.size());
  Eigen::Matrix<double, 3, Eigen::Dynamic> jacobian(3, static_cast<Eigen::Index>(q.size()));
  for (auto _ : state) {
    skeleton::osim_forward_kinematics(m, q, bodies);
    skeleton::osim_coordinate_motions(m, q, bodies, motions);
    for (std::size_t k = 0; k < m.markers().size(); ++k) {
      skeleton::osim_marker_jacobian(m, bodies, motions, k, jacobian);
      benchmark::DoNotOptimize(jacobian.data());
    }
  }
}
BENCHMARK(BM_OsimMarkerJacobiansFromCoordinateMotions);

void BM_OsimMarkerJacobiansCentralDifferences(benchmark::State& state) {
  const auto& m = model();
  std::vector<double> q = pose();
  std::vector<math::RigidTransform> bodies(m.bodies().size());
  std::vector<math::Vec3> plus(m.markers().size());
  std::vector<math::Vec3> minus(m.markers().size());
  Eigen::Matrix<double, 3, Eigen::Dynamic> jacobian(3, static_cast<Eigen::Index>(q.size()));
  double max_difference = 0.0;
  for (auto _ : state) {
    for (std::size_t c = 0; c < q.size(); ++c) {
      const double keep = q[c];
      q[c] = keep + 1e-6;
      skeleton::osim_forward_kinematics(m, q, bodies);
      skeleton::osim_marker_positions(m, bodies, plus);
      q[c] = keep - 1e-6;
      skeleton::osim_forward_kinematics(m, q, bodies);
      skeleton::osim_marker_positions(m, bodies, minus);
      q[c] = keep;
      benchmark::DoNotOptimize(plus.data());
      benchmark::DoNotOptimize(minus.data());
    }
  }
  // The two agree (printed as a counter): the last column against the analytic one.
  skeleton::osim_forward_kinematics(m, q, bodies);
  for (std::size_t k = 0; k < m.markers().size(); ++k) {
    skeleton::osim_marker_jacobian(m, q, bodies, k, jacobian);
    const math::Vec3 numeric = (plus[k] - minus[k]) / 2e-6;
    max_difference = std::max(max_difference, (jacobian.col(jacobian.cols() - 1) - numeric).norm());
  }
  state.counters["max_difference_m"] = max_difference;
}
BENCHMARK(BM_OsimMarkerJacobiansCentralDifferences);

}  // namespace

BENCHMARK_MAIN();
