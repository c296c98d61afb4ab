// Step 4 of the wand calibration: the bundle adjustment of every camera and every frame's wand.
#include <fmt/format.h>

#include <cmath>
#include <vector>

#include "blocks.hpp"
#include "refinement.hpp"
#include "reprojection_cost.hpp"
#include "wand_steps.hpp"

#include "kinema/mocap/triangulate/triangulate.hpp"

namespace kinema::mocap::detail {

using math::Vec3;

CameraBlocks blocks_of(const Camera& c) {
  CameraBlocks b;
  const Intrinsics& k = c.intrinsics;
  b.intrinsics = {k.fx, k.fy, k.cx, k.cy, k.skew};
  const auto& d = std::get<BrownConrady>(c.distortion);
  b.distortion = {d.k1, d.k2, d.p1, d.p2, d.k3};
  b.pose = detail::pose_block(c.cam_from_world);
  return b;
}

void apply_blocks(const CameraBlocks& b, double aspect, Camera& c) {
  set_lens_from_blocks(b.intrinsics, b.distortion, aspect, c);
  c.cam_from_world = detail::pose_from_block(b.pose);
}

ceres::Solver::Options solver_options(int max_iterations, bool large) {
  ceres::Solver::Options o;
  o.max_num_iterations = max_iterations;
  o.num_threads = 1;
  o.logging_type = ceres::SILENT;
  o.function_tolerance = 1e-12;
  o.gradient_tolerance = 1e-12;
  o.parameter_tolerance = 1e-12;
  if (large) {
    o.linear_solver_type =
        ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) ||
                ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE)
            ? ceres::SPARSE_SCHUR
            : ceres::DENSE_SCHUR;
  } else {
    o.linear_solver_type = ceres::DENSE_QR;
  }
  return o;
}

namespace {

// Each frame's wand as the adjustment starts it: its ends triangulated (DLT) by every camera that
// saw it, A and the direction to C; frames whose ends do not triangulate are left out.
std::vector<WandBlock> initial_wands(std::span<const Camera> rig, const WandSightings& seen) {
  const std::size_t n_cameras = rig.size();
  std::vector<WandBlock> wands;
  for (std::size_t f = 0; f < seen.size(); ++f) {
    Vec3 ends[2];
    bool ok = true;
    for (int e = 0; e < 2 && ok; ++e) {
      std::vector<Observation> obs;
      for (std::size_t k = 0; k < n_cameras; ++k)
        if (seen[f][k].found)
          obs.push_back({static_cast<int>(k), seen[f][k].abc[e == 0 ? 0 : 2], 1.0});
      const TriangulatedPoint t = triangulate(rig, obs, {.method = TriangulationMethod::kDlt});
      ok = t.status == TriangulationStatus::kOk;
      ends[e] = t.point_in_world;
    }
    if (!ok || !((ends[1] - ends[0]).norm() > 0.0)) continue;
    const Vec3 d = (ends[1] - ends[0]).normalized();
    wands.push_back({{ends[0].x(), ends[0].y(), ends[0].z()}, {d.x(), d.y(), d.z()}, f});
  }
  return wands;
}

}  // namespace

core::Result<BundleAdjustment> bundle_adjust(std::span<Camera> rig, const WandSightings& seen,
                                             const Wand& wand, const WandOptions& options,
                                             std::size_t gauge) {
  const std::size_t n_cameras = rig.size();
  std::vector<CameraBlocks> cams;
  std::vector<double> aspect(n_cameras, 0.0);
  for (std::size_t c = 0; c < n_cameras; ++c) {
    cams.push_back(blocks_of(rig[c]));
    if (options.flags.fix_aspect_ratio) aspect[c] = rig[c].intrinsics.fx / rig[c].intrinsics.fy;
    if (!options.flags.estimate_skew) cams[c].intrinsics[4] = 0.0;
    if (options.flags.zero_tangential) cams[c].distortion[2] = cams[c].distortion[3] = 0.0;
  }
  BundleAdjustment out;
  out.wands = initial_wands(rig, seen);
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  const double offsets[3] = {0.0, wand.a, wand.a + wand.b};
  out.observations.assign(n_cameras, 0);
  out.frames_seen.assign(n_cameras, 0);
  for (WandBlock& w : out.wands) {
    for (std::size_t c = 0; c < n_cameras; ++c) {
      const WandSighting& s = seen[w.row][c];
      if (!s.found) continue;
      ++out.frames_seen[c];
      for (int m = 0; m < 3; ++m) {
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<WandMarkerCost, 2, 5, 5, 6, 3, 3>(
                new WandMarkerCost(offsets[m], s.abc[static_cast<std::size_t>(m)], aspect[c])),
            new ceres::HuberLoss(2.0), cams[c].intrinsics.data(), cams[c].distortion.data(),
            cams[c].pose.data(), w.a.data(), w.d.data());
        ++out.observations[c];
      }
    }
    problem.SetManifold(w.d.data(), new ceres::SphereManifold<3>());
  }
  const std::vector<int> fixed_k = fixed_intrinsics(options.flags, options.flags.fix_aspect_ratio);
  const std::vector<int> fixed_d = fixed_distortion(options.flags);
  for (std::size_t c = 0; c < n_cameras; ++c) {
    if (out.observations[c] == 0) continue;
    if (!options.refine_intrinsics) {
      problem.SetParameterBlockConstant(cams[c].intrinsics.data());
      problem.SetParameterBlockConstant(cams[c].distortion.data());
    } else {
      if (!fixed_k.empty())
        problem.SetManifold(cams[c].intrinsics.data(), new ceres::SubsetManifold(5, fixed_k));
      if (fixed_d.size() == 5)
        problem.SetParameterBlockConstant(cams[c].distortion.data());
      else if (!fixed_d.empty())
        problem.SetManifold(cams[c].distortion.data(), new ceres::SubsetManifold(5, fixed_d));
    }
  }
  problem.SetParameterBlockConstant(cams[gauge].pose.data());
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(options.max_iterations, true), &problem, &summary);
  if (!summary.IsSolutionUsable())
    return core::numerical_error(fmt::format("the bundle adjustment failed: {}", summary.message));
  for (std::size_t c = 0; c < n_cameras; ++c) {
    apply_blocks(cams[c], aspect[c], rig[c]);
    if (auto v = rig[c].validate(); !v)
      return core::numerical_error(
          fmt::format("the adjusted camera is not valid: {}", v.error().message));
  }
  out.iterations = static_cast<int>(summary.iterations.size());
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  return out;
}

}  // namespace kinema::mocap::detail
