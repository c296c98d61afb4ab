#pragma once
/// @file
/// Triangle meshes for paths on surfaces: an editable description, the validated immutable mesh
/// with adjacency and normals, points on the surface (face + barycentric weights), closest-point
/// queries, and height fields turned into meshes.
///
/// Frames and units: vertex positions are in the world frame, in metres (the readers in
/// kinema/io/mesh.hpp convert at the file boundary). Triangles are counter-clockwise seen from the
/// side their normal points to. Faces and vertices are indices into the mesh's arrays.

#include <array>
#include <span>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"

namespace kinema::path {

/// The largest coordinate magnitude a surface mesh or a path query point may have (m). The exact
/// point–triangle distance multiplies four lengths; beyond ~1e77 that overflows, so positions are
/// bounded far below it (1e12 m is seven astronomical units).
inline constexpr double kMaxSurfaceCoordinate = 1e12;

/// An editable triangle mesh: positions and vertex-index triples.
struct TriangleMeshDesc {
  std::vector<math::Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
};

/// A validated triangle mesh: every index in range, no triangle of zero area or with a repeated
/// vertex, every edge shared by at most two triangles, which traverse it in opposite directions
/// (consistent orientation). Open meshes (with boundary edges) are allowed.
class SurfaceMesh {
 public:
  /// Validates `desc` and builds adjacency and normals; O(F log F). Errors (kInvalidArgument) name
  /// the first offending triangle or edge: an index out of range, a degenerate triangle (area below
  /// 1e-14 of the squared bounding-box diagonal), a non-finite position or one farther than
  /// kMaxSurfaceCoordinate from the origin on an axis, an edge used by three or more triangles, or
  /// two triangles that traverse an edge in the same direction.
  [[nodiscard]] static core::Result<SurfaceMesh> build(TriangleMeshDesc desc);

  [[nodiscard]] std::span<const math::Vec3> vertices() const noexcept { return vertices_; }
  [[nodiscard]] std::span<const std::array<int, 3>> triangles() const noexcept {
    return triangles_;
  }
  [[nodiscard]] int vertex_count() const noexcept { return static_cast<int>(vertices_.size()); }
  [[nodiscard]] int face_count() const noexcept { return static_cast<int>(triangles_.size()); }
  /// The face across edge k of face f (edge k joins corners k and k+1 mod 3), or −1 at a boundary.
  [[nodiscard]] int neighbour(int f, int k) const noexcept {
    return neighbours_[static_cast<std::size_t>(f)][static_cast<std::size_t>(k)];
  }
  /// Which edge of face `g` is the edge it shares with `f` (−1 when they share none).
  [[nodiscard]] int shared_edge(int g, int f) const noexcept;
  /// Unit normal of face f (right-hand rule on its corner order).
  [[nodiscard]] const math::Vec3& face_normal(int f) const noexcept {
    return face_normals_[static_cast<std::size_t>(f)];
  }
  /// Area of face f (m²).
  [[nodiscard]] double face_area(int f) const noexcept {
    return face_areas_[static_cast<std::size_t>(f)];
  }
  /// Unit vertex normal: the corner-angle-weighted mean of the incident face normals.
  [[nodiscard]] const math::Vec3& vertex_normal(int v) const noexcept {
    return vertex_normals_[static_cast<std::size_t>(v)];
  }
  /// Faces around vertex v in counter-clockwise order (seen from the normal side), starting after a
  /// boundary edge when v is on the boundary; `closed_fan(v)` says whether the fan goes all round.
  [[nodiscard]] std::span<const int> vertex_faces(int v) const noexcept;
  [[nodiscard]] bool closed_fan(int v) const noexcept {
    return closed_fan_[static_cast<std::size_t>(v)] != 0;
  }
  /// Mean edge length (m), the mesh's natural step size.
  [[nodiscard]] double mean_edge_length() const noexcept { return mean_edge_length_; }
  /// Corner position: vertex `k` (0..2) of face f.
  [[nodiscard]] const math::Vec3& corner(int f, int k) const noexcept {
    return vertices_[static_cast<std::size_t>(
        triangles_[static_cast<std::size_t>(f)][static_cast<std::size_t>(k)])];
  }

 private:
  std::vector<math::Vec3> vertices_;
  std::vector<std::array<int, 3>> triangles_;
  std::vector<std::array<int, 3>> neighbours_;
  std::vector<math::Vec3> face_normals_;
  std::vector<double> face_areas_;
  std::vector<math::Vec3> vertex_normals_;
  std::vector<int>
      fan_offsets_;  // vertex_faces(v) = fan_faces_[fan_offsets_[v] .. fan_offsets_[v+1])
  std::vector<int> fan_faces_;
  std::vector<char> closed_fan_;
  double mean_edge_length_ = 0.0;
};

/// A point on the surface: a face and barycentric weights of its three corners (summing to 1).
struct SurfacePoint {
  int face = -1;
  math::Vec3 barycentric = math::Vec3(1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0);
};

/// World position of a surface point (m).
[[nodiscard]] math::Vec3 position(const SurfaceMesh& mesh, const SurfacePoint& p) noexcept;
/// Smooth unit normal at a surface point: the barycentric blend of the vertex normals, normalised.
[[nodiscard]] math::Vec3 smooth_normal(const SurfaceMesh& mesh, const SurfacePoint& p) noexcept;
/// Barycentric weights of `x` (projected into face f's plane) with respect to face f.
[[nodiscard]] math::Vec3 barycentric(const SurfaceMesh& mesh, int f, const math::Vec3& x) noexcept;

struct ClosestPoint {
  SurfacePoint point;
  math::Vec3 position = math::Vec3::Zero();
  double distance = 0.0;  ///< From the query point (m).
};

/// The point of the mesh closest to `x` (exact point–triangle distance over every face: O(F); the
/// path methods call it twice per query). Always names a face of the mesh (face 0 when `x` is not
/// finite, with a non-finite distance). Precondition: the mesh has a face.
[[nodiscard]] ClosestPoint closest_point(const SurfaceMesh& mesh, const math::Vec3& x) noexcept;

/// A regular grid of heights z(x, y): `heights[row * columns + column]` is the height at
/// x = origin.x + column · spacing.x, y = origin.y + row · spacing.y (world +z up, metres).
struct HeightField {
  int columns = 0;
  int rows = 0;
  math::Vec2 origin = math::Vec2::Zero();
  math::Vec2 spacing = math::Vec2(1.0, 1.0);
  std::vector<double> heights{};
};

/// Triangulates a height field (two triangles per cell, split along the diagonal from the cell's
/// lower-left to upper-right corner, normals up). Errors: fewer than 2 × 2 samples, a heights array
/// of the wrong size, non-finite heights, or non-positive spacing.
[[nodiscard]] core::Result<SurfaceMesh> height_field_mesh(const HeightField& field);

}  // namespace kinema::path
