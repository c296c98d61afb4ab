#pragma once
// Private to the path module: what the surface path methods share (surface_path.hpp).
//   surface_path.cpp      names, the method dispatch, rotations along a path, curves
//   plane_slice.cpp       the lecture's plane slice
//   surface_walk.cpp      straight walks on the surface and valley following
//   geodesic_corridor.cpp the face corridors that seed the geodesic
//   geodesic.cpp          unfolding, the funnel and the straightening of the geodesic
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/path/surface_mesh.hpp"
#include "kinema/path/surface_path.hpp"

namespace kinema::path::detail {

[[nodiscard]] inline std::size_t at(int i) { return static_cast<std::size_t>(i); }

/// "(x, y, z)" with six significant digits, for messages.
[[nodiscard]] std::string describe(const math::Vec3& x);

/// The path methods' end points must be finite and within the span a surface mesh may have
/// (kInvalidArgument naming the point otherwise).
[[nodiscard]] std::optional<core::Error> check_ends(const math::Vec3& from, const math::Vec3& to);

/// A path point at a surface point: its position, smooth normal and face (s left 0).
[[nodiscard]] SurfacePathPoint make_point(const SurfaceMesh& mesh, const SurfacePoint& p);

/// The path through `points`: cumulative arc length, total length and the snap distances of the
/// end points' closest-point queries.
[[nodiscard]] SurfacePath finish(std::vector<SurfacePathPoint> points, const ClosestPoint& a,
                                 const ClosestPoint& b);

/// A path whose length is not finite (only degenerate input can cause one) becomes an error.
[[nodiscard]] core::Result<SurfacePath> checked(SurfacePath path);

/// d/ds of the barycentric weights when moving along direction d (in face f's plane).
[[nodiscard]] math::Vec3 barycentric_rate(const SurfaceMesh& mesh, int f, const math::Vec3& d);

/// The part of d perpendicular to the unit normal n.
[[nodiscard]] inline math::Vec3 in_plane(const math::Vec3& d, const math::Vec3& n) {
  return d - n * n.dot(d);
}

/// The weights of a point on edge k of face f (given by f's weights) expressed in face g.
[[nodiscard]] math::Vec3 transfer_to(const SurfaceMesh& mesh, int f, int k,
                                     const math::Vec3& weights, int g);

/// True when x lies on face f, up to `tolerance` (m) off its plane or outside its edges.
[[nodiscard]] inline bool on_face(const SurfaceMesh& mesh, int f, const math::Vec3& x,
                                  double tolerance) {
  if (std::abs(mesh.face_normal(f).dot(x - mesh.corner(f, 0))) > tolerance) return false;
  const math::Vec3 w = barycentric(mesh, f, x);
  const double scale = std::sqrt(mesh.face_area(f));
  return w.minCoeff() * scale >= -tolerance;
}

/// True when vertex v is a corner of face f.
[[nodiscard]] inline bool has_vertex_of(const SurfaceMesh& mesh, int f, int v) {
  const auto& t = mesh.triangles()[at(f)];
  return t[0] == v || t[1] == v || t[2] == v;
}

/// Geodesic corridors (geodesic_corridor.cpp): sequences of faces from a's face to b's in which
/// consecutive faces share an edge; empty when there is none.
/// A corridor from a Dijkstra search over Steiner points (the vertices and `k` points inside
/// every edge).
[[nodiscard]] std::vector<int> steiner_corridor(const SurfaceMesh& mesh, const ClosestPoint& a,
                                                const ClosestPoint& b, int k);
/// The shortest corridor from fa to fb in the face-adjacency graph (edge-midpoint distances).
[[nodiscard]] std::vector<int> face_corridor(const SurfaceMesh& mesh, int fa, int fb,
                                             const math::Vec3& pa, const math::Vec3& pb);

}  // namespace kinema::path::detail
