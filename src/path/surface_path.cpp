#include "kinema/path/surface_path.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <queue>

namespace kinema::path {
namespace {

using math::Vec2;
using math::Vec3;

std::size_t at(int i) { return static_cast<std::size_t>(i); }

std::string describe(const Vec3& x) {
  return fmt::format("({:.6g}, {:.6g}, {:.6g})", x.x(), x.y(), x.z());
}

// The path methods' end points must be finite and within the span a surface mesh may have.
std::optional<core::Error> check_ends(const Vec3& from, const Vec3& to) {
  for (const Vec3* x : {&from, &to}) {
    if (!x->allFinite() || !(x->cwiseAbs().maxCoeff() <= kMaxSurfaceCoordinate))
      return core::invalid_argument(
          fmt::format("the {} point {} is not finite or lies beyond {:g} m from the origin",
                      x == &from ? "start" : "end", describe(*x), kMaxSurfaceCoordinate));
  }
  return std::nullopt;
}

SurfacePathPoint make_point(const SurfaceMesh& mesh, const SurfacePoint& p) {
  return {position(mesh, p), smooth_normal(mesh, p), p.face, 0.0};
}

// Cumulative arc length, total length and snap distances.
SurfacePath finish(std::vector<SurfacePathPoint> points, const ClosestPoint& a,
                   const ClosestPoint& b) {
  SurfacePath path;
  path.points = std::move(points);
  for (std::size_t i = 1; i < path.points.size(); ++i) {
    path.points[i].s =
        path.points[i - 1].s + (path.points[i].position - path.points[i - 1].position).norm();
  }
  path.length = path.points.empty() ? 0.0 : path.points.back().s;
  path.from_snap = a.distance;
  path.to_snap = b.distance;
  return path;
}

// A path whose length is not finite (only degenerate input can cause one) becomes an error.
core::Result<SurfacePath> checked(SurfacePath path) {
  if (!std::isfinite(path.length))
    return core::numerical_error(
        "the path's length is not finite (the mesh has degenerate triangles along it)");
  return path;
}

// d/ds of the barycentric weights when moving along direction d (in face f's plane).
Vec3 barycentric_rate(const SurfaceMesh& mesh, int f, const Vec3& d) {
  const Vec3 e1 = mesh.corner(f, 1) - mesh.corner(f, 0), e2 = mesh.corner(f, 2) - mesh.corner(f, 0);
  const Vec3 n = e1.cross(e2);
  const double n2 = n.squaredNorm();
  const double v = d.cross(e2).dot(n) / n2;
  const double w = e1.cross(d).dot(n) / n2;
  return {-v - w, v, w};
}

Vec3 in_plane(const Vec3& d, const Vec3& n) { return d - n * n.dot(d); }

// The weights of a point on edge k of face f (given by f's weights) expressed in face g.
Vec3 transfer_to(const SurfaceMesh& mesh, int f, int k, const Vec3& weights, int g) {
  const auto& tf = mesh.triangles()[at(f)];
  const auto& tg = mesh.triangles()[at(g)];
  Vec3 out = Vec3::Zero();
  for (int c = 0; c < 3; ++c) {
    if (tg[at(c)] == tf[at(k)]) out[c] = weights[k];
    if (tg[at(c)] == tf[at((k + 1) % 3)]) out[c] = weights[(k + 1) % 3];
  }
  const double sum = out.sum();
  return sum > 0.0 ? Vec3(out / sum) : out;
}

// True when x lies on face f, up to `tolerance` (m) off its plane or outside its edges.
bool on_face(const SurfaceMesh& mesh, int f, const Vec3& x, double tolerance) {
  if (std::abs(mesh.face_normal(f).dot(x - mesh.corner(f, 0))) > tolerance) return false;
  const Vec3 w = barycentric(mesh, f, x);
  const double scale = std::sqrt(mesh.face_area(f));
  return w.minCoeff() * scale >= -tolerance;
}

bool has_vertex_of(const SurfaceMesh& mesh, int f, int v) {
  const auto& t = mesh.triangles()[at(f)];
  return t[0] == v || t[1] == v || t[2] == v;
}

}  // namespace

std::string_view to_string(SurfaceMethod method) noexcept {
  switch (method) {
    case SurfaceMethod::kPlane:
      return "plane";
    case SurfaceMethod::kValley:
      return "valley";
    case SurfaceMethod::kGeodesic:
      return "geodesic";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// Plane slice

core::Result<SurfacePath> plane_slice_path(const SurfaceMesh& mesh, const math::Vec3& from,
                                           const math::Vec3& to,
                                           const PlaneSliceOptions& /*options*/) {
  if (auto error = check_ends(from, to)) return *error;
  const ClosestPoint a = closest_point(mesh, from);
  const ClosestPoint b = closest_point(mesh, to);
  const int fa = a.point.face, fb = b.point.face;
  if (fa == fb) return finish({make_point(mesh, a.point), make_point(mesh, b.point)}, a, b);
  if (on_face(mesh, fa, b.position, 1e-9 * mesh.mean_edge_length()))
    return finish({make_point(mesh, a.point), make_point(mesh, b.point)}, a, b);
  const Vec3 mean_normal = smooth_normal(mesh, a.point) + smooth_normal(mesh, b.point);
  const Vec3 chord = b.position - a.position;
  Vec3 plane_normal = chord.cross(mean_normal);
  if (!(plane_normal.norm() > 1e-9 * chord.norm() * mean_normal.norm()))
    return core::numerical_error(
        "the line from start to end is parallel to the mean surface normal: no slicing plane");
  plane_normal.normalize();

  std::vector<double> dist(at(mesh.vertex_count()));
  for (int v = 0; v < mesh.vertex_count(); ++v)
    dist[at(v)] = plane_normal.dot(mesh.vertices()[at(v)] - a.position);
  // A vertex exactly on the plane counts as positive (a consistent tie-break shared by all faces).
  auto side = [&](int v) { return dist[at(v)] >= 0.0; };
  auto crosses = [&](int f, int k) {
    const auto& t = mesh.triangles()[at(f)];
    return side(t[at(k)]) != side(t[at((k + 1) % 3)]);
  };
  auto crossing = [&](int f, int k) {
    const auto& t = mesh.triangles()[at(f)];
    const double da = dist[at(t[at(k)])], db = dist[at(t[at((k + 1) % 3)])];
    const double u = da / (da - db);
    SurfacePoint p{f, Vec3::Zero()};
    p.barycentric[k] = 1.0 - u;
    p.barycentric[(k + 1) % 3] = u;
    return p;
  };

  // A and B may sit on an edge or vertex in the plane, where the face the closest-point query chose
  // is not crossed by the slice: any face holding the point counts as its face.
  const double tolerance = 1e-9 * mesh.mean_edge_length();
  auto exits_of = [&](int f) {
    std::vector<int> exits;
    for (int k = 0; k < 3; ++k)
      if (crosses(f, k)) exits.push_back(k);
    return exits;
  };
  int start_face = fa;
  std::vector<int> exits = exits_of(fa);
  for (int f = 0; exits.size() != 2 && f < mesh.face_count(); ++f) {
    if (f != fa && on_face(mesh, f, a.position, tolerance) && exits_of(f).size() == 2) {
      start_face = f;
      exits = exits_of(f);
    }
  }
  if (exits.size() != 2)
    return core::numerical_error(
        fmt::format("the start point {} lies on a vertex that the slicing plane touches without "
                    "crossing its face; move it slightly",
                    describe(a.position)));
  auto holds_end = [&](int f) { return f == fb || on_face(mesh, f, b.position, tolerance); };
  SurfacePoint start_point = a.point;
  if (start_face != fa) start_point = {start_face, barycentric(mesh, start_face, a.position)};

  std::vector<SurfacePathPoint> best;
  double best_length = std::numeric_limits<double>::infinity();
  for (int exit : exits) {
    std::vector<SurfacePathPoint> points{make_point(mesh, start_point)};
    int f = start_face, k = exit;
    bool reached = false;
    for (int step = 0; step <= mesh.face_count(); ++step) {
      const int g = mesh.neighbour(f, k);
      if (g < 0 || g == start_face)
        break;  // left the mesh, or went round a closed slice without meeting B
      SurfacePathPoint p = make_point(mesh, crossing(f, k));
      p.face = g;
      points.push_back(p);
      if (holds_end(g)) {
        points.push_back(make_point(mesh, b.point));
        reached = true;
        break;
      }
      const int entry = mesh.shared_edge(g, f);
      int next = -1;
      for (int kk = 0; kk < 3; ++kk)
        if (kk != entry && crosses(g, kk)) next = kk;
      if (next < 0) break;
      f = g;
      k = next;
    }
    if (!reached) continue;
    double length = 0.0;
    for (std::size_t i = 1; i < points.size(); ++i)
      length += (points[i].position - points[i - 1].position).norm();
    if (length < best_length) {
      best_length = length;
      best = std::move(points);
    }
  }
  if (best.empty())
    return core::numerical_error(fmt::format(
        "the plane slice from {} leaves the mesh at a boundary in both directions before "
        "reaching {}",
        describe(a.position), describe(b.position)));
  return checked(finish(std::move(best), a, b));
}

// ---------------------------------------------------------------------------------------------
// Walking straight on the surface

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

// ---------------------------------------------------------------------------------------------
// Valley following

core::Result<SurfacePath> valley_path(const SurfaceMesh& mesh, const math::Vec3& from,
                                      const math::Vec3& to, const ValleyOptions& options) {
  if (!(options.step >= 0.0) || !(options.downhill_weight >= 0.0) || !options.up.allFinite() ||
      !(options.up.norm() > 0.0) || options.max_steps < 1)
    return core::invalid_argument(
        "valley options need step ≥ 0, downhill_weight ≥ 0, a non-zero up and max_steps ≥ 1");
  const double step = options.step > 0.0 ? options.step : 0.5 * mesh.mean_edge_length();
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

// ---------------------------------------------------------------------------------------------
// Geodesic: corridor from the face graph, then funnel + rerouting round vertices

namespace {

// A face corridor from a Dijkstra search over Steiner points: the vertices and `k` evenly spaced
// points inside every edge, joined by straight segments across each face. Its paths are within
// about one edge length / (k + 1) of the geodesic's length, so the corridor lies in the right
// region of the mesh (round the right side of bumps and holes) far more often than the face graph.
// Empty if there is no connection.
std::vector<int> steiner_corridor(const SurfaceMesh& mesh, const ClosestPoint& a,
                                  const ClosestPoint& b, int k) {
  const int nf = mesh.face_count(), nv = mesh.vertex_count();
  // Edge ids: each undirected edge once, from the face with the lower index (or the only face).
  std::vector<std::array<int, 3>> edge_of(at(nf));
  int edges = 0;
  for (int f = 0; f < nf; ++f)
    for (int e = 0; e < 3; ++e) {
      const int g = mesh.neighbour(f, e);
      if (g < 0 || f < g) {
        edge_of[at(f)][at(e)] = edges++;
      } else {
        edge_of[at(f)][at(e)] = edge_of[at(g)][at(mesh.shared_edge(g, f))];
      }
    }
  // Node ids: vertices, then k per edge (ordered from the edge's lower-id face's corner e to e+1),
  // then the start (source) and end (target) points.
  const int source = nv + edges * k, target = source + 1;
  const auto nodes = at(target + 1);
  std::vector<Vec3> where(nodes);
  for (int v = 0; v < nv; ++v) where[at(v)] = mesh.vertices()[at(v)];
  for (int f = 0; f < nf; ++f)
    for (int e = 0; e < 3; ++e) {
      const int g = mesh.neighbour(f, e);
      if (!(g < 0 || f < g)) continue;
      for (int j = 0; j < k; ++j) {
        const double t = (j + 1.0) / (k + 1.0);
        where[at(nv + edge_of[at(f)][at(e)] * k + j)] =
            (1 - t) * mesh.corner(f, e) + t * mesh.corner(f, (e + 1) % 3);
      }
    }
  where[at(source)] = a.position;
  where[at(target)] = b.position;
  // The nodes on face f's boundary (and the start or end point inside it).
  std::vector<int> on_face;
  auto face_nodes = [&](int f) {
    on_face.clear();
    for (int e = 0; e < 3; ++e) {
      on_face.push_back(mesh.triangles()[at(f)][at(e)]);
      for (int j = 0; j < k; ++j) on_face.push_back(nv + edge_of[at(f)][at(e)] * k + j);
    }
    if (f == a.point.face) on_face.push_back(source);
    if (f == b.point.face) on_face.push_back(target);
  };
  // Faces touching a node: a vertex's fan, an edge point's one or two faces, the start's or end's
  // face.
  std::vector<int> edge_face(at(edges), -1), edge_face2(at(edges), -1);
  for (int f = 0; f < nf; ++f)
    for (int e = 0; e < 3; ++e) {
      const int id = edge_of[at(f)][at(e)];
      (edge_face[at(id)] < 0 ? edge_face[at(id)] : edge_face2[at(id)]) = f;
    }
  std::vector<int> touching;
  auto faces_of = [&](int n) {
    touching.clear();
    if (n < nv) {
      for (int f : mesh.vertex_faces(n)) touching.push_back(f);
    } else if (n < source) {
      const int id = (n - nv) / k;
      touching.push_back(edge_face[at(id)]);
      if (edge_face2[at(id)] >= 0) touching.push_back(edge_face2[at(id)]);
    } else {
      touching.push_back(n == source ? a.point.face : b.point.face);
    }
  };
  std::vector<double> best(nodes, std::numeric_limits<double>::infinity());
  std::vector<int> previous(nodes, -1), via(nodes, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  best[at(source)] = 0.0;
  queue.emplace(0.0, source);
  while (!queue.empty()) {
    const auto [d, n] = queue.top();
    queue.pop();
    if (d > best[at(n)]) continue;
    if (n == target) break;
    faces_of(n);
    const std::vector<int> faces = touching;
    for (int f : faces) {
      face_nodes(f);
      for (int m : on_face) {
        if (m == n) continue;
        const double nd = d + (where[at(m)] - where[at(n)]).norm();
        if (nd < best[at(m)]) {
          best[at(m)] = nd;
          previous[at(m)] = n;
          via[at(m)] = f;
          queue.emplace(nd, m);
        }
      }
    }
  }
  if (!std::isfinite(best[at(target)])) return {};
  // The faces crossed, in order; where two consecutive faces meet only at a vertex, the fan between
  // them (the shorter way round) is inserted so that neighbours share an edge.
  std::vector<int> faces{b.point.face};
  for (int n = target; previous[at(n)] >= 0; n = previous[at(n)]) faces.push_back(via[at(n)]);
  faces.push_back(a.point.face);
  std::reverse(faces.begin(), faces.end());
  std::vector<int> corridor;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const int f = faces[i];
    if (!corridor.empty() && corridor.back() == f) continue;
    if (!corridor.empty() && mesh.shared_edge(corridor.back(), f) < 0) {
      // Find the vertex they share and walk its fan from corridor.back() to f, the shorter way.
      int v = -1;
      for (int c : mesh.triangles()[at(f)])
        if (has_vertex_of(mesh, corridor.back(), c)) v = c;
      if (v < 0) return {};
      const auto fan = mesh.vertex_faces(v);
      const auto n_fan = static_cast<int>(fan.size());
      const int i0 =
          static_cast<int>(std::find(fan.begin(), fan.end(), corridor.back()) - fan.begin());
      const int i1 = static_cast<int>(std::find(fan.begin(), fan.end(), f) - fan.begin());
      if (i0 >= n_fan || i1 >= n_fan) return {};
      const int forward = (i1 - i0 + n_fan) % n_fan;
      const bool open = !mesh.closed_fan(v);
      const int step = open ? (i1 > i0 ? 1 : -1) : (forward <= n_fan - forward ? 1 : -1);
      for (int j = (i0 + step + n_fan) % n_fan; j != i1; j = (j + step + n_fan) % n_fan)
        corridor.push_back(fan[at(j)]);
    }
    corridor.push_back(f);
  }
  for (std::size_t i = 0; i + 1 < corridor.size(); ++i)
    if (mesh.shared_edge(corridor[i], corridor[i + 1]) < 0) return {};
  return corridor;
}

// Shortest face corridor from fa to fb through shared edges (edge-midpoint distances); empty if
// none.
std::vector<int> face_corridor(const SurfaceMesh& mesh, int fa, int fb, const Vec3& pa,
                               const Vec3& pb) {
  const auto nf = at(mesh.face_count());
  std::vector<double> best(nf, std::numeric_limits<double>::infinity());
  std::vector<int> previous(nf, -1);
  std::vector<Vec3> reached_at(nf);  // the midpoint by which each face was reached
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  best[at(fa)] = 0.0;
  reached_at[at(fa)] = pa;
  queue.emplace(0.0, fa);
  while (!queue.empty()) {
    const auto [d, f] = queue.top();
    queue.pop();
    if (d > best[at(f)]) continue;
    if (f == fb) break;
    for (int k = 0; k < 3; ++k) {
      const int g = mesh.neighbour(f, k);
      if (g < 0) continue;
      const Vec3 mid = 0.5 * (mesh.corner(f, k) + mesh.corner(f, (k + 1) % 3));
      double nd = d + (mid - reached_at[at(f)]).norm();
      if (g == fb) nd += (pb - mid).norm();
      if (nd < best[at(g)]) {
        best[at(g)] = nd;
        previous[at(g)] = f;
        reached_at[at(g)] = mid;
        queue.emplace(nd, g);
      }
    }
  }
  if (!std::isfinite(best[at(fb)])) return {};
  std::vector<int> corridor;
  for (int f = fb; f >= 0; f = previous[at(f)]) corridor.push_back(f);
  std::reverse(corridor.begin(), corridor.end());
  return corridor;
}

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

}  // namespace

namespace {

// Straightens the path through `corridor` from a (in its first face) to b (in its last face) until
// it is a locally shortest geodesic; nullopt if the rounds run out.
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

core::Result<SurfacePath> geodesic_path(const SurfaceMesh& mesh, const math::Vec3& from,
                                        const math::Vec3& to, const GeodesicOptions& options) {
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

core::Result<SurfacePath> surface_path(const SurfaceMesh& mesh, const math::Vec3& from,
                                       const math::Vec3& to, SurfaceMethod method) {
  switch (method) {
    case SurfaceMethod::kPlane:
      return plane_slice_path(mesh, from, to);
    case SurfaceMethod::kValley:
      return valley_path(mesh, from, to);
    case SurfaceMethod::kGeodesic:
      return geodesic_path(mesh, from, to);
  }
  return core::invalid_argument("unknown surface path method");
}

// ---------------------------------------------------------------------------------------------
// Orientation and conversion

std::vector<math::Quat> surface_path_rotations(const SurfacePath& path) {
  std::vector<math::Quat> out;
  out.reserve(path.points.size());
  Vec3 travel = Vec3::Zero();
  for (std::size_t i = 0; i < path.points.size(); ++i) {
    const Vec3& n = path.points[i].normal;
    if (i + 1 < path.points.size()) {
      const Vec3 next = path.points[i + 1].position - path.points[i].position;
      if (next.norm() > 0.0) travel = next;
    }
    Vec3 z = in_plane(travel, n);
    if (!(z.norm() > 1e-12)) {  // no travel yet, or travel along the normal: any tangent direction
      z = n.unitOrthogonal();
    }
    z.normalize();
    const Vec3 x = n.cross(z);
    math::Mat3 r;
    r.col(0) = x;
    r.col(1) = n;
    r.col(2) = z;
    out.emplace_back(r);
    out.back().normalize();
  }
  return out;
}

core::Result<Curve> to_curve(const SurfacePath& path) {
  std::vector<Vec3> points;
  for (const SurfacePathPoint& p : path.points) {
    if (points.empty() || (p.position - points.back()).norm() > 1e-12 * (1.0 + p.position.norm()))
      points.push_back(p.position);
  }
  if (points.size() < 2)
    return core::invalid_argument("a surface path of one point is not a curve");
  return Curve::polyline(std::move(points));
}

}  // namespace kinema::path
