// The shortest path on a mesh: a corridor of faces (geodesic_corridor.cpp) unfolded into the
// plane, the shortest path through it by the funnel algorithm, and rerouting round the vertices
// it can be shortened round, until it is a locally shortest polyhedral geodesic.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "surface_detail.hpp"

#include "kinema/path/surface_path.hpp"

namespace kinema::path {

using detail::at;
using detail::check_ends;
using detail::describe;
using detail::face_corridor;
using detail::finish;
using detail::has_vertex_of;
using detail::make_point;
using detail::steiner_corridor;
using math::Vec2;
using math::Vec3;

namespace {

double cross2(const Vec2& u, const Vec2& v) { return u.x() * v.y() - u.y() * v.x(); }

// The corridor unfolded into the plane: 2D corners per corridor face (in the face's corner order).
struct Unfolded {
  std::vector<std::array<Vec2, 3>> corners;
};

Vec2 place_third(const Vec2& pa, const Vec2& pb, double la, double lb, const Vec2& away_from) {
  const Vec2 ab = pb - pa;
  const double l = ab.norm();
  const double x = (la * la - lb * lb + l * l) / (2.0 * l);
  const double y = std::sqrt(std::max(0.0, la * la - x * x));
  const Vec2 ex = ab / l, ey(-ex.y(), ex.x());
  const Vec2 c1 = pa + x * ex + y * ey, c2 = pa + x * ex - y * ey;
  // The new corner goes on the other side of the edge from the previous face's third corner.
  return cross2(ab, c1 - pa) * cross2(ab, away_from - pa) <= 0.0 ? c1 : c2;
}

Unfolded unfold(const SurfaceMesh& mesh, const std::vector<int>& corridor) {
  Unfolded u;
  u.corners.resize(corridor.size());
  {
    const int f = corridor[0];
    const Vec3 p0 = mesh.corner(f, 0), p1 = mesh.corner(f, 1), p2 = mesh.corner(f, 2);
    const double l01 = (p1 - p0).norm();
    const Vec3 e1 = (p1 - p0) / l01;
    const double x = (p2 - p0).dot(e1);
    const double y = ((p2 - p0) - x * e1).norm();
    u.corners[0] = {Vec2(0, 0), Vec2(l01, 0), Vec2(x, y)};  // counter-clockwise, like the face
  }
  for (std::size_t i = 1; i < corridor.size(); ++i) {
    const int f = corridor[i - 1], g = corridor[i];
    const int kf = mesh.shared_edge(f, g);
    const auto& tf = mesh.triangles()[at(f)];
    const auto& tg = mesh.triangles()[at(g)];
    const int va = tf[at(kf)], vb = tf[at((kf + 1) % 3)];
    const Vec2 pa = u.corners[i - 1][at(kf)], pb = u.corners[i - 1][at((kf + 1) % 3)];
    const Vec2 opposite = u.corners[i - 1][at((kf + 2) % 3)];
    for (int c = 0; c < 3; ++c) {
      const int v = tg[at(c)];
      if (v == va) {
        u.corners[i][at(c)] = pa;
      } else if (v == vb) {
        u.corners[i][at(c)] = pb;
      } else {
        const Vec3& pc = mesh.vertices()[at(v)];
        u.corners[i][at(c)] = place_third(pa, pb, (pc - mesh.vertices()[at(va)]).norm(),
                                          (pc - mesh.vertices()[at(vb)]).norm(), opposite);
      }
    }
  }
  return u;
}

struct Portal {
  Vec2 left, right;
  int left_vertex = -1, right_vertex = -1;
};

struct Apex {
  Vec2 point;
  int vertex = -1;  // −1 for the end points
  int portal = 0;   // index in the portal list (0 = start, n − 1 = end)
  bool left = false;
};

// Shortest path through the portals (the simple stupid funnel algorithm: Lee & Preparata's funnel
// with restarts). Returns the apices: start, the wall vertices the path bends round, end.
std::vector<Apex> funnel(const std::vector<Portal>& portals) {
  std::vector<Apex> path;
  Vec2 apex = portals[0].left, left = portals[0].left, right = portals[0].right;
  int apex_index = 0, left_index = 0, right_index = 0;
  path.push_back({apex, -1, 0, false});
  const int n = static_cast<int>(portals.size());
  auto same = [](const Vec2& p, const Vec2& q) { return (p - q).squaredNorm() < 1e-30; };
  for (int i = 1; i < n; ++i) {
    const Portal& p = portals[at(i)];
    // Right wall: tighten when the new right point is left of (or on) the current right ray.
    if (cross2(right - apex, p.right - apex) >= 0.0) {
      if (same(apex, right) || cross2(left - apex, p.right - apex) < 0.0) {
        right = p.right;
        right_index = i;
      } else {  // crosses the left wall: the left point becomes the new apex
        if (left_index == n - 1) break;  // that is the end point
        apex = left;
        apex_index = left_index;
        path.push_back({apex, portals[at(left_index)].left_vertex, left_index, true});
        left = right = apex;
        left_index = right_index = apex_index;
        i = apex_index;
        continue;
      }
    }
    // Left wall: tighten when the new left point is right of (or on) the current left ray.
    if (cross2(left - apex, p.left - apex) <= 0.0) {
      if (same(apex, left) || cross2(right - apex, p.left - apex) > 0.0) {
        left = p.left;
        left_index = i;
      } else {
        if (right_index == n - 1) break;
        apex = right;
        apex_index = right_index;
        path.push_back({apex, portals[at(right_index)].right_vertex, right_index, false});
        left = right = apex;
        left_index = right_index = apex_index;
        i = apex_index;
        continue;
      }
    }
  }
  path.push_back({portals.back().left, -1, n - 1, false});
  return path;
}

double corner_angle_at(const SurfaceMesh& mesh, int f, int v) {
  const auto& t = mesh.triangles()[at(f)];
  for (int k = 0; k < 3; ++k) {
    if (t[at(k)] != v) continue;
    const Vec3 u = mesh.corner(f, (k + 1) % 3) - mesh.corner(f, k);
    const Vec3 w = mesh.corner(f, (k + 2) % 3) - mesh.corner(f, k);
    return std::atan2(u.cross(w).norm(), u.dot(w));
  }
  return 0.0;
}

// A run of corridor faces [first, last] round vertex v.
struct Run {
  std::size_t first, last;
  int vertex;
};

// The corridor with the run round v replaced by the faces round v's other side.
std::vector<int> reroute(const SurfaceMesh& mesh, const std::vector<int>& corridor,
                         const Run& run) {
  const auto fan = mesh.vertex_faces(run.vertex);
  const auto n_fan = static_cast<int>(fan.size());
  auto index_in_fan = [&](int f) {
    return static_cast<int>(std::find(fan.begin(), fan.end(), f) - fan.begin());
  };
  const int i0 = index_in_fan(corridor[run.first]);
  const int i1 = index_in_fan(corridor[run.first + 1]);
  const int i_last = index_in_fan(corridor[run.last]);
  const int step = (i1 - i0 + n_fan) % n_fan == 1 ? -1 : 1;  // the run went the other way
  std::vector<int> replacement{corridor[run.first]};
  for (int i = (i0 + step + n_fan) % n_fan; i != i_last; i = (i + step + n_fan) % n_fan) {
    replacement.push_back(fan[at(i)]);
    if (replacement.size() > fan.size()) break;
  }
  replacement.push_back(corridor[run.last]);
  std::vector<int> next(corridor.begin(),
                        corridor.begin() + static_cast<std::ptrdiff_t>(run.first));
  next.insert(next.end(), replacement.begin(), replacement.end());
  next.insert(next.end(), corridor.begin() + static_cast<std::ptrdiff_t>(run.last) + 1,
              corridor.end());
  return next;
}

struct Straightened {
  SurfacePath path;
  std::vector<int> corridor;
  std::vector<Run> bends;  // interior vertices the path bends round (both sides ≥ π)
};

// Straightens the path through `corridor` from a (in its first face) to b (in its last face) until
// it is a locally shortest geodesic; nullopt if the rounds run out.
std::optional<Straightened> straighten(const SurfaceMesh& mesh, std::vector<int> corridor,
                                       const ClosestPoint& a_in, const ClosestPoint& b_in,
                                       int max_rounds) {
  ClosestPoint a = a_in, b = b_in;
  a.point = {corridor.front(), barycentric(mesh, corridor.front(), a.position)};
  b.point = {corridor.back(), barycentric(mesh, corridor.back(), b.position)};
  for (int round = 0; round < max_rounds; ++round) {
    const Unfolded u = unfold(mesh, corridor);
    const std::size_t m = corridor.size();
    std::vector<Portal> portals;
    portals.reserve(m + 1);
    auto point_2d = [&](std::size_t i, const Vec3& w) {
      return Vec2(w[0] * u.corners[i][0] + w[1] * u.corners[i][1] + w[2] * u.corners[i][2]);
    };
    const Vec2 start = point_2d(0, a.point.barycentric), end = point_2d(m - 1, b.point.barycentric);
    portals.push_back({start, start, -1, -1});
    for (std::size_t i = 0; i + 1 < m; ++i) {
      const int k = mesh.shared_edge(corridor[i], corridor[i + 1]);
      const auto& t = mesh.triangles()[at(corridor[i])];
      // Leaving face i through edge k (corner k → k+1, the face on its left): k+1 is on the
      // traveller's left.
      portals.push_back(
          {u.corners[i][at((k + 1) % 3)], u.corners[i][at(k)], t[at((k + 1) % 3)], t[at(k)]});
    }
    portals.push_back({end, end, -1, -1});
    const std::vector<Apex> apices = funnel(portals);

    // Wall vertices the path can be shortened round (the angle on the wall side is less than π);
    // each is rerouted round its other side. Runs that do not overlap are rerouted in one round,
    // from the corridor's end backwards so that earlier indices stay valid.
    std::vector<Run> reroutes, bends;
    for (std::size_t j = 1; j + 1 < apices.size(); ++j) {
      const Apex& ap = apices[j];
      const int v = ap.vertex;
      if (v < 0 || !mesh.closed_fan(v)) continue;
      const Vec2 in = ap.point - apices[j - 1].point, out = apices[j + 1].point - ap.point;
      const double turn = std::atan2(cross2(in, out), in.dot(out));  // > 0: turns left
      const double corridor_side = math::kPi + (ap.left ? turn : -turn);
      if (!(corridor_side > math::kPi + 1e-9)) continue;  // straight through v: nothing to gain
      double total = 0.0;
      for (int f : mesh.vertex_faces(v)) total += corner_angle_at(mesh, f, v);
      // The run of corridor faces around v at this portal (portal p joins faces p − 1 and p).
      const auto p = static_cast<std::size_t>(ap.portal);
      std::size_t first = p - 1, last = p;
      while (first > 0 && has_vertex_of(mesh, corridor[first - 1], v)) --first;
      while (last + 1 < m && has_vertex_of(mesh, corridor[last + 1], v)) ++last;
      if (!(total - corridor_side < math::kPi - 1e-9)) {
        bends.push_back({first, last, v});  // locally shortest here (a saddle): kept
        continue;
      }
      if (!reroutes.empty() && first <= reroutes.back().last)
        continue;  // overlaps the previous one
      reroutes.push_back({first, last, v});
    }
    for (auto r = reroutes.rbegin(); r != reroutes.rend(); ++r)
      corridor = reroute(mesh, corridor, *r);
    const bool rerouted = !reroutes.empty();
    if (rerouted) continue;

    // Converged: the points where the straight pieces cross the portals, and the wall vertices.
    std::vector<SurfacePathPoint> points{make_point(mesh, a.point)};
    for (std::size_t j = 0; j + 1 < apices.size(); ++j) {
      const Vec2 p0 = apices[j].point, p1 = apices[j + 1].point;
      for (int q = apices[j].portal + 1; q < apices[j + 1].portal; ++q) {
        const Portal& portal = portals[at(q)];
        const Vec2 e = portal.left - portal.right;
        const double denom = cross2(p1 - p0, e);
        double t = 0.0;
        if (std::abs(denom) > 0.0)
          t = std::clamp(cross2(p1 - p0, p0 - portal.right) / denom, 0.0, 1.0);
        const int f = corridor[at(q) - 1];
        const int k = mesh.shared_edge(f, corridor[at(q)]);
        SurfacePoint sp{f, Vec3::Zero()};
        sp.barycentric[k] = 1.0 - t;      // right end (corner k) …
        sp.barycentric[(k + 1) % 3] = t;  // … to left end (corner k + 1)
        SurfacePathPoint point = make_point(mesh, sp);
        point.face = corridor[at(q)];
        points.push_back(point);
      }
      if (j + 2 < apices.size()) {  // a wall vertex
        const int v = apices[j + 1].vertex;
        const int f = corridor[at(apices[j + 1].portal)];
        SurfacePoint sp{f, Vec3::Zero()};
        for (int c = 0; c < 3; ++c)
          if (mesh.triangles()[at(f)][at(c)] == v) sp.barycentric[c] = 1.0;
        points.push_back(make_point(mesh, sp));
      }
    }
    points.push_back(make_point(mesh, b.point));
    SurfacePath path = finish(std::move(points), a_in, b_in);
    path.iterations = round;
    return Straightened{std::move(path), std::move(corridor), std::move(bends)};
  }
  return std::nullopt;
}

}  // namespace

core::Result<void> GeodesicOptions::validate() const {
  if (max_rounds < 0 || max_bend_swaps < 0 || steiner_points < 1)
    return core::invalid_argument(
        fmt::format("geodesic options need max_rounds ≥ 0, max_bend_swaps ≥ 0 and "
                    "steiner_points ≥ 1 (got {}, {}, {})",
                    max_rounds, max_bend_swaps, steiner_points));
  return core::ok();
}

core::Result<SurfacePath> geodesic_path(const SurfaceMesh& mesh, const math::Vec3& from,
                                        const math::Vec3& to, const GeodesicOptions& options) {
  if (auto valid = options.validate(); !valid) return valid.error();
  if (auto error = check_ends(from, to)) return *error;
  const ClosestPoint a = closest_point(mesh, from);
  const ClosestPoint b = closest_point(mesh, to);
  if (a.point.face == b.point.face)
    return finish({make_point(mesh, a.point), make_point(mesh, b.point)}, a, b);
  // Two starting corridors, each straightened; the shorter result wins. The face-graph Dijkstra
  // corridor can lie on the wrong side of a bump (its midpoint metric overestimates zig-zags); the
  // plane slice's faces are a second, independent guess.
  std::vector<std::vector<int>> corridors;
  corridors.push_back(face_corridor(mesh, a.point.face, b.point.face, a.position, b.position));
  if (auto steiner = steiner_corridor(mesh, a, b, options.steiner_points); !steiner.empty())
    corridors.push_back(std::move(steiner));
  if (corridors.front().empty())
    return core::numerical_error(
        fmt::format("{} and {} lie on parts of the mesh that are not connected",
                    describe(a.position), describe(b.position)));
  if (const auto slice = plane_slice_path(mesh, from, to)) {
    std::vector<int> faces;
    for (std::size_t i = 0; i + 1 < slice->points.size(); ++i) {
      const int f = slice->points[i].face;
      if (faces.empty() || faces.back() != f) faces.push_back(f);
    }
    bool connected = faces.size() >= 2;
    for (std::size_t i = 0; connected && i + 1 < faces.size(); ++i)
      connected = mesh.shared_edge(faces[i], faces[i + 1]) >= 0;
    if (connected) corridors.push_back(std::move(faces));
  }
  std::optional<Straightened> best;
  int rounds = 0;
  for (const auto& corridor : corridors) {
    auto s = straighten(mesh, corridor, a, b, options.max_rounds);
    if (!s || !std::isfinite(s->path.length)) continue;
    rounds += s->path.iterations;
    if (!best || s->path.length < best->path.length) best = std::move(s);
  }
  if (!best)
    return core::numerical_error(
        fmt::format("the geodesic did not settle in {} straightening rounds", options.max_rounds));
  // A path bending round a saddle vertex is locally shortest on either side of it; try the other
  // side of each such bend and keep any shorter result (a local search over those choices).
  for (int pass = 0; pass < options.max_bend_swaps; ++pass) {
    bool improved = false;
    for (const Run& bend : best->bends) {
      auto s = straighten(mesh, reroute(mesh, best->corridor, bend), a, b, options.max_rounds);
      if (!s || !std::isfinite(s->path.length)) continue;
      rounds += s->path.iterations;
      if (s->path.length < best->path.length - 1e-12 * (1.0 + best->path.length)) {
        best = std::move(s);
        improved = true;
        break;
      }
    }
    if (!improved) break;
  }
  best->path.iterations = rounds;
  return best->path;
}

}  // namespace kinema::path
