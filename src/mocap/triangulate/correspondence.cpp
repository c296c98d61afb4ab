#include "kinema/mocap/triangulate/correspondence.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "triangulate_valid.hpp"

#include "kinema/core/assert.hpp"
#include "kinema/math/axis_angle.hpp"
#include "kinema/math/rigid_transform.hpp"

namespace kinema::mocap {
namespace {

using math::Mat3;
using math::Vec2;
using math::Vec3;

// A two-ray seed and the blobs of other cameras that support it.
struct Candidate {
  Vec3 point = Vec3::Zero();
  std::vector<int> blobs;  // one per camera
  double error = 0.0;      // mean reprojection error of the support (pixels)
};

// One frame's blobs as the matching steps see them, and the buffers they share.
struct Frame {
  std::span<const Camera> rig;
  std::span<const Observation> blobs;
  const CorrespondenceOptions& options;
  std::vector<std::vector<int>> by_camera{};  // usable blobs of each camera, in input order
  std::vector<Vec3> bearing{};                // undistorted normalised (x, y, 1) per blob
  std::vector<char> valid{};                  // undistortion converged
  std::vector<Observation> views{};           // the rays of the point being solved

  [[nodiscard]] int camera_of(int b) const { return blobs[static_cast<std::size_t>(b)].camera; }
  [[nodiscard]] const Observation& blob(int b) const { return blobs[static_cast<std::size_t>(b)]; }
  [[nodiscard]] const Observation& blob(std::size_t b) const { return blobs[b]; }
  // The candidate depths of a point in front of both cameras, within the options' range.
  [[nodiscard]] bool depth_in_range(const Vec3& x, int camera_a, int camera_b) const {
    const double za = rig[static_cast<std::size_t>(camera_a)].cam_from_world.apply(x).z();
    const double zb = rig[static_cast<std::size_t>(camera_b)].cam_from_world.apply(x).z();
    return !(za < options.min_depth_m || zb < options.min_depth_m || za > options.max_depth_m ||
             zb > options.max_depth_m);
  }
};

// Step 0: each usable blob's bearing, and the blobs grouped by camera.
Frame prepare_blobs(std::span<const Camera> rig, std::span<const Observation> blobs,
                    const CorrespondenceOptions& options) {
  Frame frame{.rig = rig, .blobs = blobs, .options = options};
  frame.by_camera.resize(rig.size());
  frame.bearing.assign(blobs.size(), Vec3::Zero());
  frame.valid.assign(blobs.size(), 0);
  for (std::size_t b = 0; b < blobs.size(); ++b) {
    KINEMA_ASSERT(blobs[b].camera >= 0 && static_cast<std::size_t>(blobs[b].camera) < rig.size(),
                  "a blob's camera index is outside the rig");
    const Undistorted u =
        normalized_from_pixel(rig[static_cast<std::size_t>(blobs[b].camera)], blobs[b].pixel);
    if (!blobs[b].pixel.allFinite() || !u.converged || !u.normalized.allFinite()) continue;
    frame.bearing[b] = u.normalized.homogeneous();
    frame.by_camera[static_cast<std::size_t>(blobs[b].camera)].push_back(static_cast<int>(b));
    frame.valid[b] = 1;
  }
  return frame;
}

// Step 1: for every camera pair, the blob pairs within max_epipolar_px of each other's epipolar
// lines (the mean of the two point-to-line distances, in pixels), triangulated, in depth range.
std::vector<Candidate> candidate_pairs(const Frame& frame) {
  const auto& rig = frame.rig;
  const auto n_cameras = rig.size();
  std::vector<Candidate> candidates;
  for (std::size_t i = 0; i < n_cameras; ++i) {
    for (std::size_t j = i + 1; j < n_cameras; ++j) {
      if (frame.by_camera[i].empty() || frame.by_camera[j].empty()) continue;
      const math::RigidTransform j_from_i = rig[j].cam_from_world * rig[i].cam_from_world.inverse();
      const Mat3 E = math::skew(j_from_i.translation) * j_from_i.rotation.toRotationMatrix();
      const double fi = std::sqrt(rig[i].intrinsics.fx * rig[i].intrinsics.fy);
      const double fj = std::sqrt(rig[j].intrinsics.fx * rig[j].intrinsics.fy);
      for (int a : frame.by_camera[i]) {
        const Vec3& xa = frame.bearing[static_cast<std::size_t>(a)];
        const Vec3 line_j = E * xa;
        const double nj = line_j.head<2>().norm();
        if (!(nj > 0.0)) continue;
        for (int b : frame.by_camera[j]) {
          const Vec3& xb = frame.bearing[static_cast<std::size_t>(b)];
          const Vec3 line_i = E.transpose() * xb;
          const double ni = line_i.head<2>().norm();
          if (!(ni > 0.0)) continue;
          const double d =
              0.5 * (std::abs(line_j.dot(xb)) / nj * fj + std::abs(line_i.dot(xa)) / ni * fi);
          if (d > frame.options.max_epipolar_px) continue;
          const Observation pair[2] = {{static_cast<int>(i), frame.blob(a).pixel, 1.0},
                                       {static_cast<int>(j), frame.blob(b).pixel, 1.0}};
          const TriangulatedPoint p =
              detail::triangulate_valid(rig, pair, {.method = TriangulationMethod::kDlt});
          if (p.status != TriangulationStatus::kOk) continue;
          if (!frame.depth_in_range(p.point_in_world, static_cast<int>(i), static_cast<int>(j)))
            continue;
          Candidate c;
          c.point = p.point_in_world;
          c.blobs = {a, b};
          candidates.push_back(std::move(c));
        }
      }
    }
  }
  return candidates;
}

// Support of a point from the cameras `chosen` has no blob of: in each, the nearest blob not
// `used` within max_reprojection_px joins `chosen`. Returns the mean reprojection error over
// `chosen` (pixels; 0 when empty).
double gather_support(const Frame& frame, const Vec3& x, std::vector<int>& chosen,
                      const std::vector<char>& used) {
  double total = 0.0;
  for (std::size_t k = 0; k < frame.rig.size(); ++k) {
    const bool already = std::any_of(chosen.begin(), chosen.end(), [&](int b) {
      return static_cast<std::size_t>(frame.camera_of(b)) == k;
    });
    const Projection pr = project(frame.rig[k], x);
    if (!pr.in_front) continue;
    if (already) {
      for (int b : chosen)
        if (static_cast<std::size_t>(frame.camera_of(b)) == k)
          total += (pr.pixel - frame.blob(b).pixel).norm();
      continue;
    }
    int best = -1;
    double best_d = frame.options.max_reprojection_px;
    for (int b : frame.by_camera[k]) {
      if (used[static_cast<std::size_t>(b)]) continue;
      const double d = (pr.pixel - frame.blob(b).pixel).norm();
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
}

// Step 2: each candidate's support with every blob free, then most-supported first (then the
// lowest error; ties keep the pairs' order).
void rank_candidates(const Frame& frame, std::vector<Candidate>& candidates) {
  const std::vector<char> none_used(frame.blobs.size(), 0);
  for (Candidate& c : candidates) c.error = gather_support(frame, c.point, c.blobs, none_used);
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) {
                     if (a.blobs.size() != b.blobs.size()) return a.blobs.size() > b.blobs.size();
                     return a.error < b.error;
                   });
}

// Triangulates the blobs `chosen` of the frame with `options`.
TriangulatedPoint solve(Frame& frame, const std::vector<int>& chosen,
                        const TriangulationOptions& options) {
  frame.views.clear();
  for (int b : chosen) {
    const Observation& blob = frame.blob(b);
    frame.views.push_back({blob.camera, blob.pixel, blob.weight});
  }
  return detail::triangulate_valid(frame.rig, frame.views, options);
}

// A point solved again from all its blobs (after one was added or taken away); every blob kept as
// a ray, in order.
void resolve(Frame& frame, MatchedPoint& m) {
  TriangulationOptions t = frame.options.triangulation;
  t.min_cameras = std::max(t.min_cameras, frame.options.min_rays);
  m.point = solve(frame, m.blobs, t);
  m.point.used.resize(m.blobs.size());
  std::iota(m.point.used.begin(), m.point.used.end(), 0);
}

// Step 3: the candidates accepted in rank order, each blob used once: a candidate whose seed
// blobs are free gathers its support again among the free blobs; with fewer than min_rays rays it
// is a ghost; else it is triangulated from all its rays, its support chosen again around that
// point (the two-ray seed is coarse) and solved once more when that changed it.
void grow_points(Frame& frame, const std::vector<Candidate>& candidates, std::vector<char>& used,
                 CorrespondenceResult& out) {
  const CorrespondenceOptions& options = frame.options;
  for (const Candidate& c : candidates) {
    if (used[static_cast<std::size_t>(c.blobs[0])] || used[static_cast<std::size_t>(c.blobs[1])])
      continue;
    std::vector<int> chosen = {c.blobs[0], c.blobs[1]};
    gather_support(frame, c.point, chosen, used);
    if (static_cast<int>(chosen.size()) < options.min_rays) {
      ++out.ghosts_rejected;
      continue;
    }
    TriangulationOptions t = options.triangulation;
    t.max_reprojection_px = std::min(t.max_reprojection_px, options.max_reprojection_px);
    t.min_cameras = std::max(t.min_cameras, options.min_rays);
    MatchedPoint m;
    m.point = solve(frame, chosen, t);
    if (m.point.status == TriangulationStatus::kOk) {
      // A near neighbour of another marker may have been taken first around the seed.
      std::vector<int> again = {c.blobs[0], c.blobs[1]};
      gather_support(frame, m.point.point_in_world, again, used);
      if (again != chosen && static_cast<int>(again.size()) >= options.min_rays) {
        TriangulatedPoint second = solve(frame, again, t);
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
    // Keep the rays the triangulation kept, renumbered as the point's own blobs.
    for (int k : m.point.used) {
      const int b = chosen[static_cast<std::size_t>(k)];
      m.blobs.push_back(b);
      used[static_cast<std::size_t>(b)] = 1;
    }
    m.point.used.clear();
    for (std::size_t k = 0; k < m.blobs.size(); ++k) m.point.used.push_back(static_cast<int>(k));
    out.points.push_back(std::move(m));
  }
}

// Step 4: a blob taken by one point may belong to a later one (two markers nearly merged in one
// view): it goes to the point that reprojects nearest it when that point has no blob in its
// camera and its own point keeps more than min_rays rays; both are solved again.
void hand_over_nearest(Frame& frame, CorrespondenceResult& out) {
  auto& points = out.points;
  for (std::size_t p = 0; p < points.size(); ++p) {
    for (std::size_t k = 0; k < points[p].blobs.size(); ++k) {
      const int b = points[p].blobs[k];
      const Observation& blob = frame.blob(b);
      const Camera& cam = frame.rig[static_cast<std::size_t>(blob.camera)];
      const double own = (project(cam, points[p].point.point_in_world).pixel - blob.pixel).norm();
      std::size_t best = p;
      double best_d = own;
      for (std::size_t q = 0; q < points.size(); ++q) {
        if (q == p) continue;
        const auto& qb = points[q].blobs;
        if (std::any_of(qb.begin(), qb.end(),
                        [&](int x) { return frame.camera_of(x) == blob.camera; }))
          continue;
        const Projection pr = project(cam, points[q].point.point_in_world);
        const double d = (pr.pixel - blob.pixel).norm();
        if (pr.in_front && d < best_d) {
          best_d = d;
          best = q;
        }
      }
      if (best == p || static_cast<int>(points[p].blobs.size()) <= frame.options.min_rays) continue;
      points[p].blobs.erase(points[p].blobs.begin() + static_cast<std::ptrdiff_t>(k));
      points[best].blobs.push_back(b);
      resolve(frame, points[p]);
      resolve(frame, points[best]);
      --k;
    }
  }
}

// Step 5, the recovery pass: a blob left over may be a marker seen by two cameras whose other
// blob was taken as a spare supporting ray by a point with rays to spare (an occluded marker's
// projection can land on another marker's blob). Pair it with the blob that fits it best — a
// spare ray that fits the pair at least twice as well as its point — and solve both again.
void recover_two_camera_markers(Frame& frame, std::vector<char>& used, CorrespondenceResult& out) {
  const CorrespondenceOptions& options = frame.options;
  const auto& blobs = frame.blobs;
  const auto& rig = frame.rig;
  std::fill(used.begin(), used.end(), 0);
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
    if (used[u] || !frame.valid[u]) continue;
    int best = -1;
    double best_error = options.max_reprojection_px;
    Vec3 best_point = Vec3::Zero();
    for (std::size_t v = 0; v < blobs.size(); ++v) {
      if (v == u || blobs[v].camera == blobs[u].camera || !frame.valid[v]) continue;
      const int q = owner[v];
      // Two blobs no point wanted were already offered as a pair above: only owned spare rays here.
      if (q < 0 ||
          static_cast<int>(out.points[static_cast<std::size_t>(q)].blobs.size()) <= spare_above - 1)
        continue;
      const double donor = donor_of(v, static_cast<std::size_t>(q));
      if (!(donor > donor_above)) continue;
      const Observation pair[2] = {{blobs[u].camera, blobs[u].pixel, 1.0},
                                   {blobs[v].camera, blobs[v].pixel, 1.0}};
      const TriangulatedPoint t =
          detail::triangulate_valid(rig, pair, {.method = TriangulationMethod::kDlt});
      if (t.status != TriangulationStatus::kOk) continue;
      if (!frame.depth_in_range(t.point_in_world, blobs[u].camera, blobs[v].camera)) continue;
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
    gather_support(frame, best_point, m.blobs, used);
    if (static_cast<int>(m.blobs.size()) < options.min_rays) continue;
    const int q = owner[static_cast<std::size_t>(best)];
    if (q >= 0) {
      auto& donor = out.points[static_cast<std::size_t>(q)].blobs;
      donor.erase(std::find(donor.begin(), donor.end(), best));
      resolve(frame, out.points[static_cast<std::size_t>(q)]);
      point_version[static_cast<std::size_t>(q)] = ++clock;
    }
    resolve(frame, m);
    for (int b : m.blobs) {
      used[static_cast<std::size_t>(b)] = 1;
      owner[static_cast<std::size_t>(b)] = static_cast<int>(out.points.size());
    }
    out.points.push_back(std::move(m));
    point_version.push_back(++clock);
  }
}

// Step 6: points whose last solve failed are ghosts after all (their blobs freed); the blobs in
// no point are listed as unmatched.
void reject_ghosts(std::vector<char>& used, CorrespondenceResult& out) {
  std::erase_if(out.points, [&](const MatchedPoint& m) {
    if (m.point.status == TriangulationStatus::kOk) return false;
    for (int b : m.blobs) used[static_cast<std::size_t>(b)] = 0;
    ++out.ghosts_rejected;
    return true;
  });
  for (std::size_t b = 0; b < used.size(); ++b)
    if (!used[b]) out.unmatched.push_back(static_cast<int>(b));
}

}  // namespace

core::Result<void> CorrespondenceOptions::validate() const {
  const auto bad = [](std::string_view field, const std::string& what) {
    return core::invalid_argument(fmt::format("correspondence options: {} {}", field, what));
  };
  if (!(max_epipolar_px > 0.0))
    return bad("max_epipolar_px", fmt::format("{} must be > 0 pixels", max_epipolar_px));
  if (!(max_reprojection_px > 0.0))
    return bad("max_reprojection_px", fmt::format("{} must be > 0 pixels", max_reprojection_px));
  if (min_rays < 2) return bad("min_rays", fmt::format("{} must be ≥ 2", min_rays));
  if (!(min_depth_m >= 0.0) || !std::isfinite(min_depth_m))
    return bad("min_depth_m", fmt::format("{} must be finite and ≥ 0 metres", min_depth_m));
  if (!(max_depth_m > min_depth_m))
    return bad("max_depth_m",
               fmt::format("{} must exceed min_depth_m ({} m)", max_depth_m, min_depth_m));
  if (auto t = triangulation.validate(); !t) return bad("triangulation:", t.error().message);
  return core::ok();
}

CorrespondenceResult match_unlabelled(std::span<const Camera> rig,
                                      std::span<const Observation> blobs,
                                      const CorrespondenceOptions& options) {
  const core::Result<void> valid = options.validate();
  KINEMA_ASSERT(valid.has_value(), valid.error().message);
  Frame frame = prepare_blobs(rig, blobs, options);
  std::vector<Candidate> candidates = candidate_pairs(frame);
  rank_candidates(frame, candidates);
  CorrespondenceResult out;
  std::vector<char> used(blobs.size(), 0);
  grow_points(frame, candidates, used, out);
  hand_over_nearest(frame, out);
  recover_two_camera_markers(frame, used, out);
  reject_ghosts(used, out);
  return out;
}

}  // namespace kinema::mocap
