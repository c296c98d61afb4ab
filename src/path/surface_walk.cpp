// Walking straight on a surface (a straightest geodesic, unfolding across edges) and greedy valley
// following built on it.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "surface_detail.hpp"

#include "kinema/path/surface_path.hpp"

namespace kinema::path {

using detail::barycentric_rate;
using detail::check_ends;
using detail::checked;
using detail::describe;
using detail::finish;
using detail::in_plane;
using detail::make_point;
using detail::transfer_to;
using math::Vec3;

SurfaceWalk walk_on_surface(const SurfaceMesh& mesh, const SurfacePoint& start,
                            const math::Vec3& direction, double distance) {
  SurfaceWalk walk;
  int f = start.face;
  Vec3 weights = start.barycentric;
  Vec3 d = in_plane(direction, mesh.face_normal(f));
  if (!(d.norm() > 0.0) || !(distance > 0.0)) {
    walk.points.push_back(start);
    return walk;
  }
  d.normalize();
  double remaining = distance;
  const int max_crossings = 4 * mesh.face_count() + 16;
  for (int crossing = 0;; ++crossing) {
    const Vec3 rate = barycentric_rate(mesh, f, d);
    double t_exit = std::numeric_limits<double>::infinity();
    int corner = -1;
    for (int c = 0; c < 3; ++c) {
      if (rate[c] < 0.0) {
        const double t = std::max(0.0, -weights[c] / rate[c]);
        if (t < t_exit) {
          t_exit = t;
          corner = c;
        }
      }
    }
    if (corner < 0 || t_exit >= remaining || crossing >= max_crossings) {
      weights += remaining * rate;
      weights = weights.cwiseMax(0.0);
      weights /= weights.sum();
      walk.travelled += remaining;
      walk.points.push_back({f, weights});
      break;
    }
    weights += t_exit * rate;
    weights[corner] = 0.0;
    weights = weights.cwiseMax(0.0);
    weights /= weights.sum();
    walk.travelled += t_exit;
    remaining -= t_exit;
    const int k = (corner + 1) % 3;  // the edge opposite the corner whose weight reached zero
    walk.points.push_back({f, weights});
    const int g = mesh.neighbour(f, k);
    if (g < 0) {
      walk.reached_boundary = true;
      break;
    }
    // Unfold: turn the direction about the shared edge from f's plane into g's.
    const Vec3 axis = (mesh.corner(f, (k + 1) % 3) - mesh.corner(f, k)).normalized();
    const Vec3& nf = mesh.face_normal(f);
    const Vec3& ng = mesh.face_normal(g);
    const double angle = std::atan2(nf.cross(ng).dot(axis), nf.dot(ng));
    d = in_plane(Eigen::AngleAxisd(angle, axis) * d, ng);
    const double len = d.norm();
    if (!(len > 0.0)) break;
    d /= len;
    weights = transfer_to(mesh, f, k, weights, g);
    f = g;
  }
  walk.direction = d;
  return walk;
}

core::Result<void> ValleyOptions::validate() const {
  if (!(step_m >= 0.0) || !(downhill_weight >= 0.0) || !up.allFinite() || !(up.norm() > 0.0) ||
      max_steps < 1)
    return core::invalid_argument(
        "valley options need step ≥ 0, downhill_weight ≥ 0, a non-zero up and max_steps ≥ 1");
  return core::ok();
}

core::Result<SurfacePath> valley_path(const SurfaceMesh& mesh, const math::Vec3& from,
                                      const math::Vec3& to, const ValleyOptions& options) {
  if (auto valid = options.validate(); !valid) return valid.error();
  const double step = options.step_m > 0.0 ? options.step_m : 0.5 * mesh.mean_edge_length();
  const Vec3 up = options.up.normalized();
  if (auto error = check_ends(from, to)) return *error;
  const ClosestPoint a = closest_point(mesh, from);
  const ClosestPoint b = closest_point(mesh, to);
  std::vector<SurfacePathPoint> points{make_point(mesh, a.point)};
  SurfacePoint here = a.point;
  Vec3 x = a.position;
  for (int steps = 0; steps < options.max_steps; ++steps) {
    if ((b.position - x).norm() <= step) {
      points.push_back(make_point(mesh, b.point));
      SurfacePath path = finish(std::move(points), a, b);
      path.iterations = steps;
      return checked(std::move(path));
    }
    const Vec3& n = mesh.face_normal(here.face);
    Vec3 goal = in_plane(b.position - x, n);
    const Vec3 downhill = -in_plane(up, n);
    if (goal.norm() > 0.0) goal.normalize();
    Vec3 heading = goal + options.downhill_weight * downhill;
    if (!(heading.norm() > 1e-12)) heading = goal.norm() > 0.0 ? goal : downhill;
    if (!(heading.norm() > 1e-12))
      return core::numerical_error(fmt::format(
          "the valley walk has no direction at {} (the goal is straight along the normal "
          "on a level face)",
          describe(x)));
    const SurfaceWalk walk = walk_on_surface(mesh, here, heading, step);
    for (const SurfacePoint& p : walk.points) points.push_back(make_point(mesh, p));
    here = walk.points.back();
    x = position(mesh, here);
    if (walk.reached_boundary)
      return core::numerical_error(fmt::format(
          "the valley walk reached the mesh boundary at {} after {} steps", describe(x), steps));
  }
  return core::numerical_error(
      fmt::format("the valley walk did not reach {} in {} steps (it got to {}); raise max_steps or "
                  "lower downhill_weight",
                  describe(b.position), options.max_steps, describe(x)));
}

}  // namespace kinema::path
