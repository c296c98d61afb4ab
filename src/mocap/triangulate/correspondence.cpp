#include "kinema/mocap/triangulate/correspondence.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "kinema/core/assert.hpp"
#include "kinema/math/rigid_transform.hpp"

namespace kinema::mocap {
namespace {

using math::Mat3;
using math::Vec2;
using math::Vec3;

Mat3 cross_matrix(const Vec3& v) {
  Mat3 m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

struct Candidate {
  Vec3 point = Vec3::Zero();
  std::vector<int> blobs;  // one per camera
  double error = 0.0;      // mean reprojection error of the support (pixels)
};

}  // namespace

core::Result<void> CorrespondenceOptions::validate() const {
  if (!(max_epipolar_px > 0.0) || !std::isfinite(max_epipolar_px))
    return core::invalid_argument("max_epipolar_px must be a positive number of pixels");
  if (!(max_reprojection_px > 0.0) || !std::isfinite(max_reprojection_px))
    return core::invalid_argument("max_reprojection_px must be a positive number of pixels");
  if (min_rays < 2)
    return core::invalid_argument(
        fmt::format("min_rays must be at least 2 (two cameras), not {}", min_rays));
  if (!(min_depth_m >= 0.0) || !(max_depth_m > min_depth_m) || !std::isfinite(max_depth_m))
    return core::invalid_argument("the depth range must be 0 ≤ min_depth_m < max_depth_m (metres)");
  return triangulation.validate();
}

CorrespondenceResult match_unlabelled(std::span<const Camera> rig,
                                      std::span<const Observation> blobs,
                                      const CorrespondenceOptions& options) {
  const auto n_cameras = rig.size();
  std::vector<std::vector<int>> by_camera(n_cameras);
  std::vector<Vec3> bearing(blobs.size(), Vec3::Zero());  // undistorted normalised (x, y, 1)
  std::vector<char> valid(blobs.size(), 0);               // undistortion converged
  for (std::size_t b = 0; b < blobs.size(); ++b) {
    KINEMA_ASSERT(blobs[b].camera >= 0 && static_cast<std::size_t>(blobs[b].camera) < n_cameras,
                  "a blob's camera index is outside the rig");
    const Camera& c = rig[static_cast<std::size_t>(blobs[b].camera)];
    const Intrinsics& k = c.intrinsics;
    const double yd = (blobs[b].pixel.y() - k.cy) / k.fy;
    const double xd = (blobs[b].pixel.x() - k.cx - k.skew * yd) / k.fx;
    const Undistorted u = undistort(c.distortion, Vec2(xd, yd));
    if (!blobs[b].pixel.allFinite() || !u.converged || !u.normalized.allFinite()) continue;
    bearing[b] = u.normalized.homogeneous();
    by_camera[static_cast<std::size_t>(blobs[b].camera)].push_back(static_cast<int>(b));
    valid[b] = 1;
  }

  // Candidates from epipolar pairs.
  std::vector<Candidate> candidates;
  for (std::size_t i = 0; i < n_cameras; ++i) {
    for (std::size_t j = i + 1; j < n_cameras; ++j) {
      if (by_camera[i].empty() || by_camera[j].empty()) continue;
      const math::RigidTransform j_from_i = rig[j].cam_from_world * rig[i].cam_from_world.inverse();
      const Mat3 E = cross_matrix(j_from_i.translation) * j_from_i.rotation.toRotationMatrix();
      const double fi = std::sqrt(rig[i].intrinsics.fx * rig[i].intrinsics.fy);
      const double fj = std::sqrt(rig[j].intrinsics.fx * rig[j].intrinsics.fy);
      for (int a : by_camera[i]) {
        const Vec3 line_j = E * bearing[static_cast<std::size_t>(a)];
        const double nj = line_j.head<2>().norm();
        if (!(nj > 0.0)) continue;
        for (int b : by_camera[j]) {
          const Vec3& xb = bearing[static_cast<std::size_t>(b)];
          const Vec3 line_i = E.transpose() * xb;
          const double ni = line_i.head<2>().norm();
          if (!(ni > 0.0)) continue;
          const double d =
              0.5 * (std::abs(line_j.dot(xb)) / nj * fj +
                     std::abs(line_i.dot(bearing[static_cast<std::size_t>(a)])) / ni * fi);
          if (d > options.max_epipolar_px) continue;
          const Observation pair[2] = {
              {static_cast<int>(i), blobs[static_cast<std::size_t>(a)].pixel, 1.0},
              {static_cast<int>(j), blobs[static_cast<std::size_t>(b)].pixel, 1.0}};
          const TriangulatedPoint p = triangulate(rig, pair, {.method = TriangulationMethod::kDlt});
          if (p.status != TriangulationStatus::kOk) continue;
          const double zi = rig[i].cam_from_world.apply(p.point_in_world).z();
          const double zj = rig[j].cam_from_world.apply(p.point_in_world).z();
          if (zi < options.min_depth_m || zj < options.min_depth_m || zi > options.max_depth_m ||
              zj > options.max_depth_m)
            continue;
          Candidate c;
          c.point = p.point_in_world;
          c.blobs = {a, b};
          candidates.push_back(std::move(c));
        }
      }
    }
  }

  // Support from the other cameras: the nearest blob within the reprojection threshold.
  const auto support = [&](const Vec3& x, std::vector<int>& chosen, const std::vector<char>& used) {
    double total = 0.0;
    for (std::size_t k = 0; k < n_cameras; ++k) {
      const bool already = std::any_of(chosen.begin(), chosen.end(), [&](int b) {
        return static_cast<std::size_t>(blobs[static_cast<std::size_t>(b)].camera) == k;
      });
      const Projection pr = project(rig[k], x);
      if (!pr.in_front) continue;
      if (already) {
        for (int b : chosen)
          if (static_cast<std::size_t>(blobs[static_cast<std::size_t>(b)].camera) == k)
            total += (pr.pixel - blobs[static_cast<std::size_t>(b)].pixel).norm();
        continue;
      }
      int best = -1;
      double best_d = options.max_reprojection_px;
      for (int b : by_camera[k]) {
        if (used[static_cast<std::size_t>(b)]) continue;
        const double d = (pr.pixel - blobs[static_cast<std::size_t>(b)].pixel).norm();
        if (d <= best_d) {
          best_d = d;
          best = b;
        }
      }
      if (best >= 0) {
        chosen.push_back(best);
        total += best_d;
      }
    }
    return chosen.empty() ? 0.0 : total / static_cast<double>(chosen.size());
  };
  const std::vector<char> none_used(blobs.size(), 0);
  for (Candidate& c : candidates) c.error = support(c.point, c.blobs, none_used);
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) {
                     if (a.blobs.size() != b.blobs.size()) return a.blobs.size() > b.blobs.size();
                     return a.error < b.error;
                   });

  CorrespondenceResult out;
  std::vector<char> used(blobs.size(), 0);
  std::vector<Observation> views;
  for (const Candidate& c : candidates) {
    if (used[static_cast<std::size_t>(c.blobs[0])] || used[static_cast<std::size_t>(c.blobs[1])])
      continue;
    std::vector<int> chosen = {c.blobs[0], c.blobs[1]};
    support(c.point, chosen, used);
    if (static_cast<int>(chosen.size()) < options.min_rays) {
      ++out.ghosts_rejected;
      continue;
    }
    views.clear();
    for (int b : chosen) {
      const Observation& blob = blobs[static_cast<std::size_t>(b)];
      views.push_back({blob.camera, blob.pixel, blob.weight});
    }
    TriangulationOptions t = options.triangulation;
    t.max_reprojection_px = std::min(t.max_reprojection_px, options.max_reprojection_px);
    t.min_cameras = std::max(t.min_cameras, options.min_rays);
    MatchedPoint m;
    m.point = triangulate(rig, views, t);
    if (m.point.status == TriangulationStatus::kOk) {
      // The two-ray seed is coarse: choose the other cameras' blobs again around the point seen by
      // all its rays (a near neighbour of another marker may have been taken first), re-solve.
      std::vector<int> again = {c.blobs[0], c.blobs[1]};
      support(m.point.point_in_world, again, used);
      if (again != chosen && static_cast<int>(again.size()) >= options.min_rays) {
        views.clear();
        for (int b : again) {
          const Observation& blob = blobs[static_cast<std::size_t>(b)];
          views.push_back({blob.camera, blob.pixel, blob.weight});
        }
        TriangulatedPoint second = triangulate(rig, views, t);
        if (second.status == TriangulationStatus::kOk) {
          m.point = std::move(second);
          chosen = std::move(again);
        }
      }
    }
    if (m.point.status != TriangulationStatus::kOk) {
      ++out.ghosts_rejected;
      continue;
    }
    for (int k : m.point.used) {
      const int b = chosen[static_cast<std::size_t>(k)];
      m.blobs.push_back(b);
      used[static_cast<std::size_t>(b)] = 1;
    }
    m.point.used.clear();
    for (std::size_t k = 0; k < m.blobs.size(); ++k) m.point.used.push_back(static_cast<int>(k));
    out.points.push_back(std::move(m));
  }
  // A blob taken by one point may belong to a later one (two markers nearly merged in one view):
  // hand it to the point that reprojects nearest it when that point has no blob in its camera,
  // and solve both again.
  const auto camera_of = [&](int b) { return blobs[static_cast<std::size_t>(b)].camera; };
  const auto resolve = [&](MatchedPoint& m) {
    views.clear();
    for (int b : m.blobs)
      views.push_back({camera_of(b), blobs[static_cast<std::size_t>(b)].pixel,
                       blobs[static_cast<std::size_t>(b)].weight});
    TriangulationOptions t = options.triangulation;
    t.min_cameras = std::max(t.min_cameras, options.min_rays);
    m.point = triangulate(rig, views, t);
    m.point.used.resize(m.blobs.size());
    std::iota(m.point.used.begin(), m.point.used.end(), 0);
  };
  for (std::size_t p = 0; p < out.points.size(); ++p) {
    for (std::size_t k = 0; k < out.points[p].blobs.size(); ++k) {
      const int b = out.points[p].blobs[k];
      const Observation& blob = blobs[static_cast<std::size_t>(b)];
      const Camera& cam = rig[static_cast<std::size_t>(blob.camera)];
      const double own =
          (project(cam, out.points[p].point.point_in_world).pixel - blob.pixel).norm();
      std::size_t best = p;
      double best_d = own;
      for (std::size_t q = 0; q < out.points.size(); ++q) {
        if (q == p) continue;
        const auto& qb = out.points[q].blobs;
        if (std::any_of(qb.begin(), qb.end(), [&](int x) { return camera_of(x) == blob.camera; }))
          continue;
        const Projection pr = project(cam, out.points[q].point.point_in_world);
        const double d = (pr.pixel - blob.pixel).norm();
        if (pr.in_front && d < best_d) {
          best_d = d;
          best = q;
        }
      }
      if (best == p || static_cast<int>(out.points[p].blobs.size()) <= options.min_rays) continue;
      out.points[p].blobs.erase(out.points[p].blobs.begin() + static_cast<std::ptrdiff_t>(k));
      out.points[best].blobs.push_back(b);
      resolve(out.points[p]);
      resolve(out.points[best]);
      --k;
    }
  }
  // Recovery: a blob left over may be a marker seen by two cameras whose other blob was taken as
  // a spare supporting ray by a point with rays to spare (an occluded marker's projection can land
  // on another marker's blob). Pair it with the blob that fits it best — an unused one, or a
  // spare ray that fits the pair at least twice as well as its point — and solve both again.
  for (std::size_t b = 0; b < blobs.size(); ++b) used[b] = 0;
  std::vector<int> owner(blobs.size(), -1);
  for (std::size_t p = 0; p < out.points.size(); ++p)
    for (int b : out.points[p].blobs) {
      used[static_cast<std::size_t>(b)] = 1;
      owner[static_cast<std::size_t>(b)] = static_cast<int>(p);
    }
  const int spare_above = std::max(options.min_rays, 3);
  // How far each owned blob lies from its point's projection: only rays their point fits poorly
  // can be handed over, so the others are skipped before any triangulation. Cached per blob and
  // measured again once its point has been solved again.
  std::vector<double> donor_px(blobs.size(), 0.0);
  std::vector<int> donor_version(blobs.size(), -1);
  std::vector<int> point_version(out.points.size(), 0);
  int clock =
      0;  // versions are unique across points: a blob handed to a new point is measured anew
  auto donor_of = [&](std::size_t b, std::size_t p) {
    if (donor_version[b] != point_version[p]) {
      const Camera& cam = rig[static_cast<std::size_t>(blobs[b].camera)];
      donor_px[b] =
          (project(cam, out.points[p].point.point_in_world).pixel - blobs[b].pixel).norm();
      donor_version[b] = point_version[p];
    }
    return donor_px[b];
  };
  const double donor_above = options.max_reprojection_px / 3.0;
  for (std::size_t u = 0; u < blobs.size(); ++u) {
    if (used[u] || !valid[u]) continue;
    int best = -1;
    double best_error = options.max_reprojection_px;
    Vec3 best_point = Vec3::Zero();
    for (std::size_t v = 0; v < blobs.size(); ++v) {
      if (v == u || blobs[v].camera == blobs[u].camera || !valid[v]) continue;
      const int q = owner[v];
      // Two blobs no point wanted were already offered as a pair above: only owned spare rays here.
      if (q < 0 ||
          static_cast<int>(out.points[static_cast<std::size_t>(q)].blobs.size()) <= spare_above - 1)
        continue;
      const double donor = donor_of(v, static_cast<std::size_t>(q));
      if (!(donor > donor_above)) continue;
      const Observation pair[2] = {{blobs[u].camera, blobs[u].pixel, 1.0},
                                   {blobs[v].camera, blobs[v].pixel, 1.0}};
      const TriangulatedPoint t = triangulate(rig, pair, {.method = TriangulationMethod::kDlt});
      if (t.status != TriangulationStatus::kOk) continue;
      const double zu =
          rig[static_cast<std::size_t>(blobs[u].camera)].cam_from_world.apply(t.point_in_world).z();
      const double zv =
          rig[static_cast<std::size_t>(blobs[v].camera)].cam_from_world.apply(t.point_in_world).z();
      if (zu < options.min_depth_m || zv < options.min_depth_m || zu > options.max_depth_m ||
          zv > options.max_depth_m)
        continue;
      const double error = 0.5 * (t.reprojection_px[0] + t.reprojection_px[1]);
      // Only a ray its point fits poorly (worse than a third of the tolerance) is handed over, and
      // only to a pair it fits at least twice as well: a stray blob rarely meets both.
      if (!(error < 0.5 * donor)) continue;
      if (error < best_error) {
        best_error = error;
        best = static_cast<int>(v);
        best_point = t.point_in_world;
      }
    }
    if (best < 0) continue;
    MatchedPoint m;
    m.blobs = {static_cast<int>(u), best};
    support(best_point, m.blobs, used);
    if (static_cast<int>(m.blobs.size()) < options.min_rays) continue;
    const int q = owner[static_cast<std::size_t>(best)];
    if (q >= 0) {
      auto& donor = out.points[static_cast<std::size_t>(q)].blobs;
      donor.erase(std::find(donor.begin(), donor.end(), best));
      resolve(out.points[static_cast<std::size_t>(q)]);
      point_version[static_cast<std::size_t>(q)] = ++clock;
    }
    resolve(m);
    for (int b : m.blobs) {
      used[static_cast<std::size_t>(b)] = 1;
      owner[static_cast<std::size_t>(b)] = static_cast<int>(out.points.size());
    }
    out.points.push_back(std::move(m));
    point_version.push_back(++clock);
  }
  std::erase_if(out.points, [&](const MatchedPoint& m) {
    if (m.point.status == TriangulationStatus::kOk) return false;
    for (int b : m.blobs) used[static_cast<std::size_t>(b)] = 0;
    ++out.ghosts_rejected;
    return true;
  });
  for (std::size_t b = 0; b < blobs.size(); ++b)
    if (!used[b]) out.unmatched.push_back(static_cast<int>(b));
  return out;
}

}  // namespace kinema::mocap
