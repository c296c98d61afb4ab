// The lecture's surface path: the mesh sliced by the plane through both ends that holds their mean
// surface normal.
#include <fmt/format.h>

#include <limits>
#include <vector>

#include "surface_detail.hpp"

#include "kinema/path/surface_path.hpp"

namespace kinema::path {

using detail::at;
using detail::check_ends;
using detail::checked;
using detail::describe;
using detail::finish;
using detail::make_point;
using detail::on_face;
using math::Vec3;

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

}  // namespace kinema::path
