#include "kinema/mocap/calibrate/wand.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include <Eigen/Dense>

#include "blocks.hpp"
#include "reprojection_cost.hpp"

#include "kinema/mocap/triangulate/triangulate.hpp"

namespace kinema::mocap {
namespace {

using core::ErrorCode;
using math::Mat3;
using math::Vec2;
using math::Vec3;

core::Error numerical(std::string m) {
  return core::make_error(ErrorCode::kNumerical, std::move(m));
}
core::Error invalid(std::string m) {
  return core::make_error(ErrorCode::kInvalidArgument, std::move(m));
}

// Undistorted normalised coordinates of a pixel (nullopt-like: NaN when undistortion fails).
Vec2 normalised(const Camera& c, const Vec2& pixel) {
  const Intrinsics& k = c.intrinsics;
  const double yd = (pixel.y() - k.cy) / k.fy;
  const double xd = (pixel.x() - k.cx - k.skew * yd) / k.fx;
  const Undistorted u = undistort(c.distortion, Vec2(xd, yd));
  if (!u.converged) return Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  return u.normalized;
}

// ---------------------------------------------------------------- essential matrix

// Linear 8-point estimate (Hartley-normalised bearings), projected onto the essential manifold.
Mat3 essential_8point(const std::vector<Vec2>& x1, const std::vector<Vec2>& x2,
                      const std::vector<int>& idx) {
  Eigen::MatrixXd A(static_cast<Eigen::Index>(idx.size()), 9);
  for (std::size_t r = 0; r < idx.size(); ++r) {
    const Vec2& a = x1[static_cast<std::size_t>(idx[r])];
    const Vec2& b = x2[static_cast<std::size_t>(idx[r])];
    A.row(static_cast<Eigen::Index>(r)) << b.x() * a.x(), b.x() * a.y(), b.x(), b.y() * a.x(),
        b.y() * a.y(), b.y(), a.x(), a.y(), 1.0;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::VectorXd e = svd.matrixV().col(8);
  Mat3 E;
  E << e(0), e(1), e(2), e(3), e(4), e(5), e(6), e(7), e(8);
  Eigen::JacobiSVD<Mat3> s(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return s.matrixU() * Eigen::Vector3d(1.0, 1.0, 0.0).asDiagonal() * s.matrixV().transpose();
}

double sampson(const Mat3& E, const Vec2& a, const Vec2& b) {
  const Vec3 x1 = a.homogeneous();
  const Vec3 x2 = b.homogeneous();
  const Vec3 Ex1 = E * x1;
  const Vec3 Etx2 = E.transpose() * x2;
  const double num = x2.dot(Ex1);
  const double den = Ex1.head<2>().squaredNorm() + Etx2.head<2>().squaredNorm();
  return den > 0.0 ? num * num / den : std::numeric_limits<double>::infinity();
}

// Relative pose cam2_from_cam1 (unit baseline) from E, by cheirality over the points.
math::RigidTransform pose_from_essential(const Mat3& E, const std::vector<Vec2>& x1,
                                         const std::vector<Vec2>& x2,
                                         const std::vector<int>& inliers) {
  Eigen::JacobiSVD<Mat3> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 U = svd.matrixU();
  Mat3 V = svd.matrixV();
  if (U.determinant() < 0.0) U.col(2) *= -1.0;
  if (V.determinant() < 0.0) V.col(2) *= -1.0;
  Mat3 W;
  W << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const Mat3 Rs[2] = {U * W * V.transpose(), U * W.transpose() * V.transpose()};
  const Vec3 ts[2] = {U.col(2), -U.col(2)};
  math::RigidTransform best;
  int best_count = -1;
  for (const Mat3& R : Rs) {
    for (const Vec3& t : ts) {
      int count = 0;
      for (int i : inliers) {
        // Depths s1, s2 with s2 x2 = s1 R x1 + t (least squares).
        const Vec3 a = R * x1[static_cast<std::size_t>(i)].homogeneous();
        const Vec3 b = x2[static_cast<std::size_t>(i)].homogeneous();
        Eigen::Matrix<double, 3, 2> M;
        M.col(0) = a;
        M.col(1) = -b;
        const Eigen::Vector2d s = M.colPivHouseholderQr().solve(-t);
        if (s(0) > 0.0 && s(1) > 0.0) ++count;
      }
      if (count > best_count) {
        best_count = count;
        best = {math::Quat(R).normalized(), t};
      }
    }
  }
  return best;
}

// ---------------------------------------------------------------- small helpers

math::RigidTransform kabsch(const std::vector<Vec3>& from, const std::vector<Vec3>& to) {
  Vec3 cf = Vec3::Zero();
  Vec3 ct = Vec3::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) {
    cf += from[i];
    ct += to[i];
  }
  cf /= static_cast<double>(from.size());
  ct /= static_cast<double>(to.size());
  Mat3 H = Mat3::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) H += (from[i] - cf) * (to[i] - ct).transpose();
  Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0) D(2, 2) = -1.0;
  const Mat3 R = svd.matrixV() * D * svd.matrixU().transpose();
  return {math::Quat(R).normalized(), ct - R * cf};
}

struct CameraBlocks {
  std::array<double, 5> intrinsics{};
  std::array<double, 5> distortion{};
  std::array<double, 6> pose{};
};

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
  c.intrinsics = {.fx = b.intrinsics[0],
                  .fy = aspect > 0.0 ? b.intrinsics[0] / aspect : b.intrinsics[1],
                  .cx = b.intrinsics[2],
                  .cy = b.intrinsics[3],
                  .skew = b.intrinsics[4]};
  c.distortion = BrownConrady{.k1 = b.distortion[0],
                              .k2 = b.distortion[1],
                              .p1 = b.distortion[2],
                              .p2 = b.distortion[3],
                              .k3 = b.distortion[4]};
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

// The pose of camera c from 3-D points it sees (resection), with its intrinsics held.
core::Result<math::RigidTransform> resect(const Camera& c,
                                          const std::vector<PointCorrespondence>& points) {
  auto P = projection_dlt(points);
  if (!P) return P.error();
  auto d = decompose_projection(*P);
  if (!d) return d.error();
  CameraBlocks b = blocks_of(c);
  b.pose = detail::pose_block(d->cam_from_world);
  ceres::Problem problem;
  for (const auto& p : points) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<detail::ReprojectionCost, 2, 5, 5, 6>(
                                 new detail::ReprojectionCost(p.point_in_world, p.pixel, 0.0)),
                             new ceres::HuberLoss(2.0), b.intrinsics.data(), b.distortion.data(),
                             b.pose.data());
  }
  problem.SetParameterBlockConstant(b.intrinsics.data());
  problem.SetParameterBlockConstant(b.distortion.data());
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(50, false), &problem, &summary);
  if (!summary.IsSolutionUsable()) return numerical("a camera's resection did not converge");
  return detail::pose_from_block(b.pose);
}

}  // namespace

WandSighting find_wand(const Camera& camera, std::span<const Vec2> blobs, const Wand& wand,
                       const WandOptions& options) {
  WandSighting out;
  if (blobs.size() < 3 || blobs.size() > 40 || !(wand.a > 0.0) || !(wand.b > 0.0)) return out;
  // Ideal (undistorted) pixels for the geometric tests.
  std::vector<Vec2> ideal;
  const double f = std::sqrt(camera.intrinsics.fx * camera.intrinsics.fy);
  for (const Vec2& p : blobs) {
    const Vec2 n = normalised(camera, p);
    ideal.push_back(n * f);
  }
  const double expected = std::log(wand.a / wand.b);
  const double tolerance = std::log1p(options.ratio_tolerance);
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < ideal.size(); ++i) {
    for (std::size_t k = i + 1; k < ideal.size(); ++k) {
      const Vec2 d = ideal[k] - ideal[i];
      const double length = d.norm();
      if (!(length > 1.0)) continue;
      const Vec2 u = d / length;
      for (std::size_t j = 0; j < ideal.size(); ++j) {
        if (j == i || j == k || !ideal[j].allFinite()) continue;
        const Vec2 r = ideal[j] - ideal[i];
        const double along = r.dot(u);
        const double off = std::abs(r.x() * u.y() - r.y() * u.x());
        if (along <= 0.0 || along >= length || off > options.collinearity_px) continue;
        const double ratio = std::log(along / (length - along));
        // i = A (ratio a/b) or i = C (ratio b/a).
        const double as_a = std::abs(ratio - expected);
        const double as_c = std::abs(ratio + expected);
        const double e = std::min(as_a, as_c);
        if (e > tolerance) continue;
        const double score = e + off / options.collinearity_px;
        if (score < best) {
          best = score;
          out.found = true;
          const std::size_t a = as_a <= as_c ? i : k;
          const std::size_t c = as_a <= as_c ? k : i;
          out.abc = {blobs[a], blobs[j], blobs[c]};
        }
      }
    }
  }
  return out;
}

core::Result<RigAlignment> align_to_lframe(std::span<Camera> rig, const LFrame& lframe,
                                           std::span<const ObservationFrame> frames,
                                           const CorrespondenceOptions& matching) {
  const auto& layout = lframe.markers_in_world;
  if (layout.size() < 3 || layout.size() > 8) return invalid("an L-frame has 3 to 8 markers");
  if (frames.empty()) return invalid("the L-frame needs at least one frame of blobs");
  const std::size_t n = layout.size();
  const double pairs = static_cast<double>(n * (n - 1) / 2);
  std::vector<Vec3> sum(n, Vec3::Zero());
  std::vector<int> count(n, 0);
  std::vector<Vec3> identified;  // the markers as first identified
  double best_found = std::numeric_limits<double>::infinity();
  std::vector<Observation> blobs;
  for (const ObservationFrame& frame : frames) {
    blobs.clear();
    for (const Observation& o : frame) {
      if (o.camera < 0 || static_cast<std::size_t>(o.camera) >= rig.size())
        return invalid(fmt::format("an L-frame blob's camera {} is not one of the rig's {}",
                                   o.camera, rig.size()));
      blobs.push_back({.camera = o.camera, .pixel = o.pixel});  // weights and labels ignored
    }
    const CorrespondenceResult matched = match_unlabelled(rig, blobs, matching);
    std::vector<Vec3> points;
    for (const auto& m : matched.points) points.push_back(m.point.point_in_world);
    if (identified.empty()) {
      if (points.size() < n) continue;
      if (points.size() > 14) points.resize(14);
      // Identify: the assignment whose distances best match the layout's.
      std::vector<int> assign(n, -1);
      std::vector<int> best_assign;
      double best = std::numeric_limits<double>::infinity();
      std::vector<char> taken(points.size(), 0);
      const auto search = [&](auto&& self, std::size_t depth, double cost) -> void {
        if (cost >= best) return;
        if (depth == n) {
          best = cost;
          best_assign = assign;
          return;
        }
        for (std::size_t p = 0; p < points.size(); ++p) {
          if (taken[p]) continue;
          double add = 0.0;
          for (std::size_t q = 0; q < depth; ++q) {
            const double dm = (points[p] - points[static_cast<std::size_t>(assign[q])]).norm();
            const double dl = (layout[depth] - layout[q]).norm();
            add += (dm - dl) * (dm - dl);
          }
          taken[p] = 1;
          assign[depth] = static_cast<int>(p);
          self(self, depth + 1, cost + add);
          taken[p] = 0;
        }
      };
      search(search, 0, 0.0);
      best_found = std::min(best_found, std::sqrt(best / pairs));
      if (best_assign.empty() || !(std::sqrt(best / pairs) < 0.01)) continue;
      for (int a : best_assign) identified.push_back(points[static_cast<std::size_t>(a)]);
    }
    // Each marker: the nearest point within 2 cm of where it was identified.
    for (std::size_t i = 0; i < n; ++i) {
      double nearest = 0.02;
      int pick = -1;
      for (std::size_t p = 0; p < points.size(); ++p) {
        const double d = (points[p] - identified[i]).norm();
        if (d < nearest) {
          nearest = d;
          pick = static_cast<int>(p);
        }
      }
      if (pick >= 0) {
        sum[i] += points[static_cast<std::size_t>(pick)];
        ++count[i];
      }
    }
  }
  if (identified.empty())
    return numerical(
        std::isfinite(best_found)
            ? fmt::format(
                  "no reconstructed points match the L-frame's distances (best RMS {:.1f} mm)",
                  best_found * 1000.0)
            : fmt::format("the L-frame's {} markers were not all reconstructed in any frame", n));
  std::vector<Vec3> measured;
  for (std::size_t i = 0; i < n; ++i) measured.push_back(sum[i] / count[i]);
  RigAlignment out;
  out.new_from_old = kabsch(measured, layout);
  double residual = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    residual += (out.new_from_old.apply(measured[i]) - layout[i]).squaredNorm();
  out.rms_m = std::sqrt(residual / static_cast<double>(n));
  const math::RigidTransform old_from_new = out.new_from_old.inverse();
  for (Camera& c : rig) c.cam_from_world = c.cam_from_world * old_from_new;
  return out;
}

core::Result<WandCalibration> calibrate_wand(std::span<const Camera> initial,
                                             std::span<const ObservationFrame> frames,
                                             const Wand& wand, const WandOptions& options,
                                             const LFrame& lframe,
                                             std::span<const ObservationFrame> lframe_frames) {
  const std::size_t n_cameras = initial.size();
  if (n_cameras < 2) return invalid("wand calibration needs at least 2 cameras");
  if (!(wand.a > 0.0) || !(wand.b > 0.0) || !std::isfinite(wand.a) || !std::isfinite(wand.b))
    return invalid("the wand lengths must be positive");
  if (std::abs(wand.a - wand.b) < 0.05 * std::max(wand.a, wand.b))
    return invalid(
        "the wand's two spacings must differ by at least 5 % so that its ends can be told apart");
  if (options.min_cameras_per_frame < 2) return invalid("min_cameras_per_frame must be at least 2");
  std::vector<Camera> rig(initial.begin(), initial.end());
  for (Camera& c : rig) {
    c.cam_from_world = {};
    if (!std::holds_alternative<BrownConrady>(c.distortion))
      return invalid("wand calibration estimates Brown–Conrady lenses only");
    if (auto v = c.validate(); !v) return v.error();
  }
  for (std::size_t f = 0; f < frames.size(); ++f)
    for (const Observation& o : frames[f])
      if (o.camera < 0 || static_cast<std::size_t>(o.camera) >= n_cameras)
        return invalid(fmt::format("frame {} has a blob of camera {}; the rig has {} cameras", f,
                                   o.camera, n_cameras));

  // 1. The wand in every view.
  std::vector<std::vector<WandSighting>> seen;
  std::vector<std::vector<Vec2>> pixels(n_cameras);
  for (const ObservationFrame& frame : frames) {
    for (auto& p : pixels) p.clear();
    for (const Observation& o : frame)
      pixels[static_cast<std::size_t>(o.camera)].push_back(o.pixel);
    std::vector<WandSighting> row(n_cameras);
    int count = 0;
    for (std::size_t c = 0; c < n_cameras; ++c) {
      row[c] = find_wand(rig[c], pixels[c], wand, options);
      count += row[c].found ? 1 : 0;
    }
    if (count >= options.min_cameras_per_frame) seen.push_back(std::move(row));
  }
  if (seen.size() < 10)
    return numerical(
        fmt::format("the wand was found in only {} frames (at least 10 needed)", seen.size()));

  // 2. The best-connected pair.
  std::size_t pi = 0;
  std::size_t pj = 1;
  int most = -1;
  for (std::size_t i = 0; i < n_cameras; ++i)
    for (std::size_t j = i + 1; j < n_cameras; ++j) {
      int common = 0;
      for (const auto& row : seen) common += row[i].found && row[j].found ? 1 : 0;
      if (common > most) {
        most = common;
        pi = i;
        pj = j;
      }
    }
  if (most < 4) return numerical("no two cameras see the wand together in 4 frames or more");
  std::vector<Vec2> x1;
  std::vector<Vec2> x2;
  std::vector<std::size_t> frame_of;
  for (std::size_t f = 0; f < seen.size(); ++f) {
    if (!seen[f][pi].found || !seen[f][pj].found) continue;
    for (int m = 0; m < 3; ++m) {
      const Vec2 a = normalised(rig[pi], seen[f][pi].abc[static_cast<std::size_t>(m)]);
      const Vec2 b = normalised(rig[pj], seen[f][pj].abc[static_cast<std::size_t>(m)]);
      if (!a.allFinite() || !b.allFinite()) continue;
      x1.push_back(a);
      x2.push_back(b);
      frame_of.push_back(f);
    }
  }
  std::mt19937_64 rng(options.seed);
  const double f_pair = std::sqrt(rig[pi].intrinsics.fx * rig[pj].intrinsics.fx);
  const double threshold = options.ransac_threshold_px / f_pair;
  std::vector<int> all(x1.size());
  std::iota(all.begin(), all.end(), 0);
  std::vector<int> best_inliers;
  for (int trial = 0; trial < options.ransac_trials && x1.size() >= 8; ++trial) {
    std::vector<int> sample = all;
    for (int k = 0; k < 8; ++k) {
      std::uniform_int_distribution<std::size_t> pick(static_cast<std::size_t>(k),
                                                      sample.size() - 1);
      std::swap(sample[static_cast<std::size_t>(k)], sample[pick(rng)]);
    }
    sample.resize(8);
    const Mat3 E = essential_8point(x1, x2, sample);
    std::vector<int> inliers;
    for (int i : all)
      if (sampson(E, x1[static_cast<std::size_t>(i)], x2[static_cast<std::size_t>(i)]) <
          threshold * threshold)
        inliers.push_back(i);
    if (inliers.size() > best_inliers.size()) best_inliers = std::move(inliers);
  }
  if (best_inliers.size() < 12)
    return numerical(fmt::format(
        "cameras '{}' and '{}': no consistent epipolar geometry from their common wand frames",
        rig[pi].name, rig[pj].name));
  const Mat3 E = essential_8point(x1, x2, best_inliers);
  const math::RigidTransform j_from_i = pose_from_essential(E, x1, x2, best_inliers);
  rig[pi].cam_from_world = {};
  rig[pj].cam_from_world = j_from_i;
  // Scale from the wand: its triangulated length against a + b.
  {
    std::vector<double> lengths;
    for (std::size_t f = 0; f < seen.size(); ++f) {
      if (!seen[f][pi].found || !seen[f][pj].found) continue;
      Vec3 ends[2];
      bool ok = true;
      for (int e = 0; e < 2; ++e) {
        const std::size_t m = e == 0 ? 0 : 2;
        const Observation o[2] = {{static_cast<int>(pi), seen[f][pi].abc[m], 1.0},
                                  {static_cast<int>(pj), seen[f][pj].abc[m], 1.0}};
        const TriangulatedPoint t = triangulate(rig, o, {.method = TriangulationMethod::kDlt});
        ok = ok && t.status == TriangulationStatus::kOk;
        ends[e] = t.point_in_world;
      }
      if (ok) lengths.push_back((ends[1] - ends[0]).norm());
    }
    if (lengths.empty()) return numerical("the first camera pair triangulates no wand");
    std::nth_element(lengths.begin(),
                     lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 2),
                     lengths.end());
    const double scale = (wand.a + wand.b) / lengths[lengths.size() / 2];
    rig[pj].cam_from_world.translation *= scale;
  }

  // 3. The other cameras by resection against triangulated wand markers.
  std::vector<char> placed(n_cameras, 0);
  placed[pi] = placed[pj] = 1;
  for (std::size_t round = 2; round < n_cameras; ++round) {
    std::size_t best_camera = n_cameras;
    std::vector<PointCorrespondence> best_points;
    for (std::size_t c = 0; c < n_cameras; ++c) {
      if (placed[c]) continue;
      std::vector<PointCorrespondence> points;
      for (const auto& row : seen) {
        if (!row[c].found) continue;
        for (std::size_t m = 0; m < 3; ++m) {
          std::vector<Observation> obs;
          for (std::size_t k = 0; k < n_cameras; ++k)
            if (placed[k] && row[k].found) obs.push_back({static_cast<int>(k), row[k].abc[m], 1.0});
          if (obs.size() < 2) continue;
          const TriangulatedPoint t = triangulate(
              rig, obs, {.method = TriangulationMethod::kDlt, .max_reprojection_px = 5.0});
          if (t.status == TriangulationStatus::kOk)
            points.push_back({t.point_in_world, row[c].abc[m]});
        }
      }
      if (points.size() > best_points.size()) {
        best_points = std::move(points);
        best_camera = c;
      }
    }
    if (best_camera == n_cameras || best_points.size() < 12) {
      std::string missing;
      for (std::size_t c = 0; c < n_cameras; ++c)
        if (!placed[c]) missing += (missing.empty() ? "'" : ", '") + rig[c].name + "'";
      return numerical(
          fmt::format("camera {} never sees the wand together with two placed cameras", missing));
    }
    auto pose = resect(rig[best_camera], best_points);
    if (!pose) {
      core::Error e = pose.error();
      e.message = fmt::format("camera '{}': {}", rig[best_camera].name, e.message);
      return e;
    }
    rig[best_camera].cam_from_world = *pose;
    placed[best_camera] = 1;
  }

  // 4. Bundle adjustment over cameras and wands.
  std::vector<CameraBlocks> cams;
  std::vector<double> aspect(n_cameras, 0.0);
  for (std::size_t c = 0; c < n_cameras; ++c) {
    cams.push_back(blocks_of(rig[c]));
    if (options.flags.fix_aspect_ratio) aspect[c] = rig[c].intrinsics.fx / rig[c].intrinsics.fy;
    if (!options.flags.estimate_skew) cams[c].intrinsics[4] = 0.0;
    if (options.flags.zero_tangential) cams[c].distortion[2] = cams[c].distortion[3] = 0.0;
  }
  struct WandBlock {
    std::array<double, 3> a{};
    std::array<double, 3> d{};
    std::size_t row = 0;
  };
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
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  const double offsets[3] = {0.0, wand.a, wand.a + wand.b};
  std::vector<int> observations(n_cameras, 0);
  std::vector<int> frames_seen(n_cameras, 0);
  for (WandBlock& w : wands) {
    for (std::size_t c = 0; c < n_cameras; ++c) {
      const WandSighting& s = seen[w.row][c];
      if (!s.found) continue;
      ++frames_seen[c];
      for (int m = 0; m < 3; ++m) {
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<detail::WandMarkerCost, 2, 5, 5, 6, 3, 3>(
                new detail::WandMarkerCost(offsets[m], s.abc[static_cast<std::size_t>(m)],
                                           aspect[c])),
            new ceres::HuberLoss(2.0), cams[c].intrinsics.data(), cams[c].distortion.data(),
            cams[c].pose.data(), w.a.data(), w.d.data());
        ++observations[c];
      }
    }
    problem.SetManifold(w.d.data(), new ceres::SphereManifold<3>());
  }
  const std::vector<int> fixed_k =
      detail::fixed_intrinsics(options.flags, options.flags.fix_aspect_ratio);
  const std::vector<int> fixed_d = detail::fixed_distortion(options.flags);
  for (std::size_t c = 0; c < n_cameras; ++c) {
    if (observations[c] == 0) continue;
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
  problem.SetParameterBlockConstant(
      cams[pi].pose.data());  // the gauge: the first pair's first camera
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(options.max_iterations, true), &problem, &summary);
  if (!summary.IsSolutionUsable())
    return numerical(fmt::format("the bundle adjustment failed: {}", summary.message));

  WandCalibration out;
  for (std::size_t c = 0; c < n_cameras; ++c) {
    apply_blocks(cams[c], aspect[c], rig[c]);
    if (auto v = rig[c].validate(); !v)
      return numerical(fmt::format("the adjusted camera is not valid: {}", v.error().message));
  }
  // World = the first camera's frame (rig order).
  const math::RigidTransform old_from_new = rig[0].cam_from_world.inverse();
  for (Camera& c : rig) c.cam_from_world = c.cam_from_world * old_from_new;

  // Reports: per-camera RMS (plain squared errors), wand lengths re-triangulated.
  double total = 0.0;
  int total_n = 0;
  out.per_camera.resize(n_cameras);
  for (const WandBlock& w : wands) {
    const Vec3 a(w.a[0], w.a[1], w.a[2]);
    const Vec3 d(w.d[0], w.d[1], w.d[2]);
    for (std::size_t c = 0; c < n_cameras; ++c) {
      const WandSighting& s = seen[w.row][c];
      if (!s.found) continue;
      for (int m = 0; m < 3; ++m) {
        const Vec3 world = old_from_new.inverse().apply(a + offsets[m] * d);
        const double e2 =
            (project(rig[c], world).pixel - s.abc[static_cast<std::size_t>(m)]).squaredNorm();
        out.per_camera[c].rms_px += e2;
        total += e2;
        ++total_n;
      }
    }
  }
  for (std::size_t c = 0; c < n_cameras; ++c) {
    out.per_camera[c].observations = observations[c];
    out.per_camera[c].frames = frames_seen[c];
    out.per_camera[c].rms_px =
        observations[c] > 0 ? std::sqrt(out.per_camera[c].rms_px / observations[c]) : 0.0;
  }
  out.rms_px = total_n > 0 ? std::sqrt(total / total_n) : 0.0;
  out.frames_used = static_cast<int>(wands.size());
  double sum = 0.0;
  double sum2 = 0.0;
  int count = 0;
  for (const WandBlock& w : wands) {
    Vec3 ends[2];
    bool ok = true;
    for (int e = 0; e < 2 && ok; ++e) {
      std::vector<Observation> obs;
      for (std::size_t k = 0; k < n_cameras; ++k)
        if (seen[w.row][k].found)
          obs.push_back({static_cast<int>(k), seen[w.row][k].abc[e == 0 ? 0 : 2], 1.0});
      const TriangulatedPoint t = triangulate(rig, obs);
      ok = t.status == TriangulationStatus::kOk;
      ends[e] = t.point_in_world;
    }
    if (!ok) continue;
    const double err = (ends[1] - ends[0]).norm() - (wand.a + wand.b);
    sum += err;
    sum2 += err * err;
    ++count;
  }
  if (count > 0) {
    out.wand_length_mean_error_m = sum / count;
    out.wand_length_rms_error_m = std::sqrt(sum2 / count);
  }

  // 5. The L-frame.
  if (!lframe.markers_in_world.empty()) {
    auto aligned = align_to_lframe(rig, lframe, lframe_frames);
    if (!aligned) return aligned.error();
    out.lframe_applied = true;
    out.lframe_rms_m = aligned->rms_m;
  }
  out.cameras = std::move(rig);
  out.iterations = static_cast<int>(summary.iterations.size());
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  return out;
}

}  // namespace kinema::mocap
