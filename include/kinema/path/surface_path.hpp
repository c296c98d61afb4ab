#pragma once
/// @file
/// Paths on triangle meshes between two points: the lecture's plane slice, greedy valley following,
/// and the shortest geodesic; walking straight on a surface; orienting an object that moves along
/// such a path by the surface normal and its direction of travel.
///
/// Every method snaps `from` and `to` onto the mesh (closest point) and returns a polyline lying on
/// the surface, with a smooth normal and the face at each point, and the arc length along it. World
/// frame, metres. Body frames follow docs/conventions.md: +z forward (direction of travel), +y up
/// (the surface normal), +x = y × z. A `from` or `to` that is not finite or lies farther than
/// kMaxSurfaceCoordinate from the origin on an axis is refused (kInvalidArgument) by every method.

#include <cstdint>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/path/curve.hpp"
#include "kinema/path/surface_mesh.hpp"

namespace kinema::path {

/// One point of a surface path.
struct SurfacePathPoint {
  math::Vec3 position = math::Vec3::Zero();
  math::Vec3 normal = math::Vec3::UnitZ();  ///< Smooth unit surface normal there.
  int face = -1;   ///< A face containing the point (the one the path leaves by).
  double s = 0.0;  ///< Arc length from the start (m).
};

enum class SurfaceMethod : std::uint8_t {
  kPlane,     ///< The lecture's plane through start and end containing the average surface normal.
  kValley,    ///< Greedy walk towards the end, bent downhill (steepest descent along the surface).
  kGeodesic,  ///< The shortest path on the mesh (exact polyhedral geodesic).
};

/// "plane", "valley", "geodesic".
[[nodiscard]] std::string_view to_string(SurfaceMethod method) noexcept;
/// The inverse of to_string(SurfaceMethod); fails with kParse listing the names.
[[nodiscard]] core::Result<SurfaceMethod> parse_surface_method(std::string_view name);

struct SurfacePath {
  std::vector<SurfacePathPoint> points;  ///< From the (snapped) start to the (snapped) end.
  double length = 0.0;                   ///< Total arc length (m).
  double from_snap = 0.0;                ///< Distance from `from` to the mesh (m).
  double to_snap = 0.0;                  ///< Distance from `to` to the mesh (m).
  int iterations = 0;                    ///< Valley steps, or geodesic straightening rounds.
};

struct PlaneSliceOptions {};

/// The lecture's method. The plane contains the snapped start A and end B and the mean of the
/// smooth normals there; it is intersected with the mesh and the connected piece of the
/// intersection joining A to B is kept (the shorter one when the slice is a closed loop through
/// both). Cost O(F). Errors (kNumerical): the line AB is parallel to the mean normal; the slice
/// leaves the mesh at a boundary in both directions before reaching B; A lies on a vertex that the
/// plane touches without crossing a face (move A slightly).
[[nodiscard]] core::Result<SurfacePath> plane_slice_path(const SurfaceMesh& mesh,
                                                         const math::Vec3& from,
                                                         const math::Vec3& to,
                                                         const PlaneSliceOptions& options = {});

struct ValleyOptions {
  /// Step length along the surface (m, ≥ 0); 0 takes half the mean edge length.
  double step_m = 0.0;
  /// Weight of the downhill direction against the direction to the goal (≥ 0). At each step the
  /// walk heads along g + k·D in the tangent plane: g the unit direction to the goal, D the
  /// downhill vector −(up − (up·n) n) (length sin of the slope). k < 1 keeps every step heading
  /// towards the goal; larger k follows valleys more closely and may circle.
  double downhill_weight = 0.8;
  /// World up: what "downhill" means.
  math::Vec3 up = math::Vec3::UnitZ();
  /// Steps before giving up (≥ 1).
  int max_steps = 100000;

  /// Checks step_m ≥ 0, downhill_weight ≥ 0, a finite non-zero up and max_steps ≥ 1; fails with
  /// kInvalidArgument.
  [[nodiscard]] core::Result<void> validate() const;
};

/// Greedy valley following: walks straight on the surface (unfolding across edges) in steps, each
/// step heading towards the goal and bent downhill by the steepest-descent direction; ends with a
/// straight piece to B once B is within one step. Errors: kNumerical when the walk reaches a
/// boundary or runs out of steps (the message says where it got to); kInvalidArgument for
/// options that options.validate() refuses.
[[nodiscard]] core::Result<SurfacePath> valley_path(const SurfaceMesh& mesh, const math::Vec3& from,
                                                    const math::Vec3& to,
                                                    const ValleyOptions& options = {});

struct GeodesicOptions {
  /// Straightening rounds (each: unfold the face corridor, shortest path through it, reroute round
  /// vertices where the path can be shortened) before giving up.
  int max_rounds = 1000;
  /// Improvements tried by taking the other side of a vertex the result bends round (a saddle,
  /// where both sides are locally shortest).
  int max_bend_swaps = 64;
  /// Points inside each edge for the Steiner-graph search that seeds one of the corridors (≥ 1).
  int steiner_points = 3;

  /// Checks max_rounds ≥ 0, max_bend_swaps ≥ 0 and steiner_points ≥ 1; fails with
  /// kInvalidArgument.
  [[nodiscard]] core::Result<void> validate() const;
};

/// The shortest path on the mesh between the snapped points: a corridor of faces from a shortest
/// path in the face-adjacency graph (Dijkstra, edge-midpoint distances), then repeated
/// straightening: the corridor is unfolded into the plane, the shortest path through it found by
/// the funnel algorithm (exact), and wherever that path bends round a vertex on the side where the
/// angle is less than π the corridor is rerouted round the vertex's other side. The result is a
/// locally shortest polyhedral geodesic (straight when unfolded, bending only at vertices where
/// both sides measure at least π). Errors (kNumerical): the two points lie on disconnected pieces
/// of the mesh, or the rounds run out; kInvalidArgument for options that options.validate()
/// refuses.
[[nodiscard]] core::Result<SurfacePath> geodesic_path(const SurfaceMesh& mesh,
                                                      const math::Vec3& from, const math::Vec3& to,
                                                      const GeodesicOptions& options = {});

/// Runs the chosen method with default options.
[[nodiscard]] core::Result<SurfacePath> surface_path(const SurfaceMesh& mesh,
                                                     const math::Vec3& from, const math::Vec3& to,
                                                     SurfaceMethod method);

/// Walks straight on the surface from `start` along `direction` (projected into the start face's
/// plane) for `distance` metres, unfolding the direction across each edge it crosses (a straightest
/// geodesic). Returns the points where it crosses edges and the end point; stops early at a
/// boundary
/// (`reached_boundary`).
struct SurfaceWalk {
  std::vector<SurfacePoint> points;  ///< Edge crossings, then the end point.
  math::Vec3 direction =
      math::Vec3::Zero();  ///< Unit direction of travel at the end, in the end face's plane.
  double travelled = 0.0;
  bool reached_boundary = false;
};
[[nodiscard]] SurfaceWalk walk_on_surface(const SurfaceMesh& mesh, const SurfacePoint& start,
                                          const math::Vec3& direction, double distance);

/// world_from_body rotations for an object moving along the path: body +y along the surface normal,
/// +z along the direction of travel (projected perpendicular to the normal), +x = y × z. At the
/// last point the previous direction of travel is kept.
[[nodiscard]] std::vector<math::Quat> surface_path_rotations(const SurfacePath& path);

/// The path as a polyline curve (its arc length is the path's), for the frame and camera tools.
/// Consecutive duplicate points are merged. Error: fewer than two distinct points.
[[nodiscard]] core::Result<Curve> to_curve(const SurfacePath& path);

}  // namespace kinema::path
