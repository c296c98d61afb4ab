#include "kinema/path/surface_path.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "kinema/path/arc_length.hpp"
#include "kinema/path/surface_mesh.hpp"

namespace kinema::path {
namespace {

using math::kPi;
using math::Vec3;

// An icosphere of radius r: the icosahedron subdivided `levels` times, vertices pushed onto the
// sphere.
SurfaceMesh icosphere(int levels, double r = 1.0) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMeshDesc d;
  for (const Vec3& v : {Vec3(-1, t, 0), Vec3(1, t, 0), Vec3(-1, -t, 0), Vec3(1, -t, 0),
                        Vec3(0, -1, t), Vec3(0, 1, t), Vec3(0, -1, -t), Vec3(0, 1, -t),
                        Vec3(t, 0, -1), Vec3(t, 0, 1), Vec3(-t, 0, -1), Vec3(-t, 0, 1)})
    d.vertices.push_back(v.normalized());
  d.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      d.vertices.push_back(
          (d.vertices[static_cast<std::size_t>(a)] + d.vertices[static_cast<std::size_t>(b)])
              .normalized());
      const int id = static_cast<int>(d.vertices.size()) - 1;
      midpoint.emplace(key, id);
      return id;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& tri : d.triangles) {
      const int a = mid(tri[0], tri[1]), b = mid(tri[1], tri[2]), c = mid(tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    d.triangles = std::move(next);
  }
  for (Vec3& v : d.vertices) v *= r;
  return SurfaceMesh::build(std::move(d)).value();
}

// An open cylinder about +z: `sides` facets round, `rings` + 1 rings of vertices from z = 0 to h.
SurfaceMesh cylinder(int sides, int rings, double r, double h) {
  TriangleMeshDesc d;
  for (int j = 0; j <= rings; ++j)
    for (int i = 0; i < sides; ++i) {
      const double a = 2 * kPi * i / sides;
      d.vertices.emplace_back(r * std::cos(a), r * std::sin(a), h * j / rings);
    }
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < sides; ++i) {
      const int v00 = j * sides + i, v10 = j * sides + (i + 1) % sides, v01 = v00 + sides,
                v11 = v10 + sides;
      d.triangles.push_back({v00, v10, v11});
      d.triangles.push_back({v00, v11, v01});
    }
  return SurfaceMesh::build(std::move(d)).value();
}

// A point on facet `facet` (between vertex angles facet and facet + 1) at fraction u across it.
Vec3 on_facet(int sides, double r, int facet, double u, double z) {
  const double a0 = 2 * kPi * facet / sides, a1 = 2 * kPi * (facet + 1) / sides;
  const Vec3 p0(r * std::cos(a0), r * std::sin(a0), z), p1(r * std::cos(a1), r * std::sin(a1), z);
  return (1 - u) * p0 + u * p1;
}

void expect_on_surface(const SurfaceMesh& mesh, const SurfacePath& path, double tolerance) {
  for (const SurfacePathPoint& p : path.points) {
    EXPECT_LE(closest_point(mesh, p.position).distance, tolerance);
    EXPECT_NEAR(p.normal.norm(), 1.0, 1e-12);
  }
}

TEST(SurfaceMesh, RejectsBrokenMeshesWithReasons) {
  TriangleMeshDesc d{{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0)},
                     {{0, 1, 2}, {1, 3, 2}}};
  ASSERT_TRUE(SurfaceMesh::build(d).has_value());
  auto bad = d;
  bad.triangles[1] = {1, 3, 9};
  EXPECT_NE(SurfaceMesh::build(bad).error().message.find("vertex 9"), std::string::npos);
  bad = d;
  bad.triangles[1] = {1, 2, 3};  // traverses 1 → 2 in the same direction as triangle 0
  EXPECT_NE(SurfaceMesh::build(bad).error().message.find("same direction"), std::string::npos);
  bad = d;
  bad.vertices[3] = Vec3(0.5, 0.5, 0);  // on the segment from vertex 1 to vertex 2
  EXPECT_NE(SurfaceMesh::build(bad).error().message.find("zero area"), std::string::npos);
  bad = d;
  bad.triangles.push_back({1, 2, 0});
  bad.triangles.push_back({2, 1, 3});
  EXPECT_FALSE(SurfaceMesh::build(bad).has_value());
  EXPECT_FALSE(SurfaceMesh::build(TriangleMeshDesc{}).has_value());
  // Coordinates whose fourth powers overflow (the point–triangle distance multiplies four lengths).
  bad = d;
  for (Vec3& v : bad.vertices) v *= 1e100;
  EXPECT_NE(SurfaceMesh::build(bad).error().message.find("beyond"), std::string::npos);
}

// End points the distance arithmetic cannot handle are refused by every method (a fuzzer found
// 1e200 snapping to no face at all, then an index of −1).
TEST(SurfacePath, RefusesEndPointsBeyondTheSpanOfAMesh) {
  const SurfaceMesh m = icosphere(1);
  const Vec3 near(0, 0, 1), far(1e200, 0, 0), nan(std::nan(""), 0, 0);
  for (const Vec3& bad : {far, nan}) {
    for (SurfaceMethod method :
         {SurfaceMethod::kPlane, SurfaceMethod::kValley, SurfaceMethod::kGeodesic}) {
      const auto p = surface_path(m, near, bad, method);
      ASSERT_FALSE(p.has_value());
      EXPECT_EQ(p.error().code, core::ErrorCode::kInvalidArgument);
      EXPECT_NE(p.error().message.find("end point"), std::string::npos) << p.error().message;
      EXPECT_FALSE(surface_path(m, bad, near, method).has_value());
    }
  }
  // closest_point itself always names a face, even for a point it cannot measure.
  EXPECT_EQ(closest_point(m, far).point.face, 0);
  EXPECT_GE(closest_point(m, Vec3(1e12, 0, 0)).point.face, 0);
  EXPECT_TRUE(geodesic_path(m, near, Vec3(1e12, 0, 0)).has_value());
}

TEST(SurfacePath, OptionsValidateTheirRangesAndTheMethodsRefuseWhatTheyRefuse) {
  EXPECT_TRUE(ValleyOptions{}.validate());
  EXPECT_TRUE(GeodesicOptions{}.validate());
  const SurfaceMesh m = icosphere(1);
  const Vec3 a(0, 0, 1), b(1, 0, 0);
  for (const ValleyOptions& bad :
       {ValleyOptions{.step_m = -1.0}, ValleyOptions{.downhill_weight = -0.1},
        ValleyOptions{.up = Vec3::Zero()}, ValleyOptions{.max_steps = 0}}) {
    ASSERT_FALSE(bad.validate());
    EXPECT_EQ(bad.validate().error().code, core::ErrorCode::kInvalidArgument);
    EXPECT_FALSE(valley_path(m, a, b, bad));
  }
  for (const GeodesicOptions& bad :
       {GeodesicOptions{.max_rounds = -1}, GeodesicOptions{.max_bend_swaps = -1},
        GeodesicOptions{.steiner_points = 0}}) {
    ASSERT_FALSE(bad.validate());
    const auto p = geodesic_path(m, a, b, bad);
    ASSERT_FALSE(p);
    EXPECT_EQ(p.error().code, core::ErrorCode::kInvalidArgument);
  }
}

TEST(SurfacePath, MethodNamesRoundTrip) {
  for (SurfaceMethod method :
       {SurfaceMethod::kPlane, SurfaceMethod::kValley, SurfaceMethod::kGeodesic})
    EXPECT_EQ(parse_surface_method(to_string(method)).value(), method);
  const auto unknown = parse_surface_method("straight");
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().code, core::ErrorCode::kParse);
}

TEST(SurfaceMesh, AdjacencyFansAndNormalsOnAClosedSphere) {
  const SurfaceMesh m = icosphere(2);
  for (int f = 0; f < m.face_count(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int g = m.neighbour(f, k);
      ASSERT_GE(g, 0);
      EXPECT_EQ(m.neighbour(g, m.shared_edge(g, f)), f);
    }
    EXPECT_GT(m.face_normal(f).dot(m.corner(f, 0)), 0.9);  // outward
  }
  for (int v = 0; v < m.vertex_count(); ++v) {
    EXPECT_TRUE(m.closed_fan(v));
    EXPECT_NEAR(m.vertex_normal(v).dot(m.vertices()[static_cast<std::size_t>(v)]), 1.0, 5e-3);
    const auto fan = m.vertex_faces(v);
    for (std::size_t i = 0; i < fan.size(); ++i)  // consecutive fan faces share an edge
      EXPECT_GE(m.shared_edge(fan[i], fan[(i + 1) % fan.size()]), 0);
  }
}

TEST(SurfaceMesh, ClosestPointAndHeightField) {
  HeightField field{.columns = 3,
                    .rows = 2,
                    .origin = {1, 2},
                    .spacing = {0.5, 1.0},
                    .heights = {0, 1, 2, 0, 1, 2}};
  const SurfaceMesh m = height_field_mesh(field).value();
  EXPECT_EQ(m.face_count(), 4);
  // The ramp z = 2 (x − 1): the foot of (1.5, 2.5, 0.5) along the normal (2, 0, −1)/√5 is
  // (1.3, 2.5, 0.6).
  const ClosestPoint c = closest_point(m, Vec3(1.5, 2.5, 0.5));
  EXPECT_NEAR((c.position - Vec3(1.3, 2.5, 0.6)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(c.distance, 0.5 / std::sqrt(5.0), 1e-12);
  // Beyond the edge x = 2 the closest point is on the edge.
  EXPECT_NEAR((closest_point(m, Vec3(3.0, 2.5, 2.0)).position - Vec3(2.0, 2.5, 2.0)).norm(), 0.0,
              1e-12);
  field.heights.pop_back();
  EXPECT_FALSE(height_field_mesh(field).has_value());
}

// On a prism the polyhedral geodesic is the straight line of the unrolled surface: exact.
TEST(GeodesicPath, EqualsTheUnrolledStraightLineOnAPrism) {
  const int sides = 24;
  const double r = 0.5, h = 2.0;
  const SurfaceMesh m = cylinder(sides, 12, r, h);
  const double chord = 2 * r * std::sin(kPi / sides);
  const Vec3 a = on_facet(sides, r, 0, 0.3, 0.2), b = on_facet(sides, r, 7, 0.6, 1.7);
  const auto path = geodesic_path(m, a, b);
  ASSERT_TRUE(path.has_value()) << path.error().message;
  const double unrolled = std::hypot((7 + 0.6 - 0.3) * chord, 1.5);
  EXPECT_NEAR(path->length, unrolled, 1e-9);
  expect_on_surface(m, *path, 1e-12);
  EXPECT_NEAR(path->points.front().position.z(), 0.2, 1e-12);
  EXPECT_NEAR(path->points.back().position.z(), 1.7, 1e-12);
}

// Against the smooth helix: the error shrinks as the prism gets finer.
TEST(GeodesicPath, ConvergesToTheHelixLength) {
  const double r = 1.0, dtheta = 2.0, dz = 1.0;
  double previous = 1e9;
  for (int sides : {16, 64, 256}) {
    const SurfaceMesh m = cylinder(sides, 8, r, 2.0);
    const Vec3 a(r, 0, 0.4), b(r * std::cos(dtheta), r * std::sin(dtheta), 0.4 + dz);
    const auto path = geodesic_path(m, a, b);
    ASSERT_TRUE(path.has_value()) << path.error().message;
    const double error = std::abs(path->length - std::hypot(r * dtheta, dz));
    EXPECT_LT(error, 0.5 * previous) << sides;
    previous = error;
  }
  EXPECT_LT(previous, 1e-4);
}

TEST(GeodesicPath, ConvergesToTheGreatCircleOnASphere) {
  const Vec3 a = Vec3(0.3, -0.8, 0.5).normalized(), b = Vec3(-0.6, 0.2, -0.7).normalized();
  const double exact = std::acos(a.dot(b));
  double previous = 1e9;
  for (int levels : {2, 3, 4}) {
    const SurfaceMesh m = icosphere(levels);
    const auto path = geodesic_path(m, a, b);
    ASSERT_TRUE(path.has_value()) << path.error().message;
    // The mesh is inscribed: its geodesic is shorter than the great circle, and approaches it.
    const double error = std::abs(path->length - exact);
    EXPECT_LT(error, 0.5 * previous) << levels;
    previous = error;
    expect_on_surface(m, *path, 1e-12);
    // Shortest: no plane slice on the same mesh is shorter.
    const auto slice = plane_slice_path(m, a, b);
    ASSERT_TRUE(slice.has_value());
    EXPECT_LE(path->length, slice->length + 1e-12);
  }
  EXPECT_LT(previous, 5e-3);
}

// The lecture's slice on a horizontal plane through a prism: the polygon arc, exactly.
TEST(PlaneSlicePath, CutsAPrismAlongItsPolygon) {
  const int sides = 12;
  const double r = 1.0;
  const SurfaceMesh m = cylinder(sides, 4, r, 1.0);
  const Vec3 a = on_facet(sides, r, 0, 0.5, 0.3), b = on_facet(sides, r, 3, 0.5, 0.3);
  const auto path = plane_slice_path(m, a, b);
  ASSERT_TRUE(path.has_value()) << path.error().message;
  const double chord = 2 * r * std::sin(kPi / sides);
  EXPECT_NEAR(path->length, 3 * chord, 1e-12);  // half a facet, two facets, half a facet
  for (const auto& p : path->points) EXPECT_NEAR(p.position.z(), 0.3, 1e-12);
  expect_on_surface(m, *path, 1e-12);
}

// On a sphere the plane through A, B and the mean normal holds the centre: a great circle.
TEST(PlaneSlicePath, FollowsTheGreatCircleOnASphere) {
  const SurfaceMesh m = icosphere(4, 2.0);
  const Vec3 a = 2.0 * Vec3(0.3, -0.8, 0.5).normalized(),
             b = 2.0 * Vec3(-0.6, 0.2, 0.7).normalized();
  const auto path = plane_slice_path(m, a, b);
  ASSERT_TRUE(path.has_value()) << path.error().message;
  const auto& pa = path->points.front().position;
  const auto& pb = path->points.back().position;
  const Vec3 n =
      (pb - pa).cross(path->points.front().normal + path->points.back().normal).normalized();
  for (const auto& p : path->points)
    EXPECT_NEAR(n.dot(p.position - pa), 0.0, 1e-12);  // in the plane
  EXPECT_NEAR(std::abs(n.dot(pa)), 0.0, 5e-3);        // and the plane nearly through the centre
  EXPECT_NEAR(path->length, 2.0 * std::acos(a.normalized().dot(b.normalized())), 1e-2);
}

// A flat 10 × 10 square with a slot cut from x = 4 to 6, y = 0 to 8: the straight slice from
// (2, 1) to (8, 1) runs into the slot both ways; the geodesic goes round the slot's two top
// corners.
SurfaceMesh slotted_square() {
  TriangleMeshDesc d;
  for (int y = 0; y <= 10; ++y)
    for (int x = 0; x <= 10; ++x) d.vertices.emplace_back(x, y, 0);
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 10; ++x) {
      if (x >= 4 && x < 6 && y < 8) continue;
      const int v00 = y * 11 + x, v10 = v00 + 1, v01 = v00 + 11, v11 = v01 + 1;
      d.triangles.push_back({v00, v10, v11});
      d.triangles.push_back({v00, v11, v01});
    }
  return SurfaceMesh::build(std::move(d)).value();
}

TEST(PlaneSlicePath, ReportsASliceThatLeavesTheMesh) {
  const SurfaceMesh m = slotted_square();
  const auto path = plane_slice_path(m, Vec3(2, 1.5, 0), Vec3(8, 1.5, 0));
  ASSERT_FALSE(path.has_value());
  EXPECT_EQ(path.error().code, core::ErrorCode::kNumerical);
  EXPECT_NE(path.error().message.find("boundary"), std::string::npos) << path.error().message;
}

TEST(GeodesicPath, BendsRoundBoundaryCornersExactly) {
  const SurfaceMesh m = slotted_square();
  const auto path = geodesic_path(m, Vec3(2, 1.5, 0), Vec3(8, 1.5, 0));
  ASSERT_TRUE(path.has_value()) << path.error().message;
  EXPECT_NEAR(path->length, 2 * std::hypot(2.0, 6.5) + 2.0, 1e-12);
  bool corner_a = false, corner_b = false;
  for (const auto& p : path->points) {
    corner_a |= (p.position - Vec3(4, 8, 0)).norm() < 1e-12;
    corner_b |= (p.position - Vec3(6, 8, 0)).norm() < 1e-12;
  }
  EXPECT_TRUE(corner_a && corner_b);
  // Unreachable: a second, separate square.
  TriangleMeshDesc two{
      {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(5, 0, 0), Vec3(6, 0, 0), Vec3(5, 1, 0)},
      {{0, 1, 2}, {3, 4, 5}}};
  const auto none =
      geodesic_path(SurfaceMesh::build(two).value(), Vec3(0.2, 0.2, 0), Vec3(5.2, 0.2, 0));
  ASSERT_FALSE(none.has_value());
  EXPECT_NE(none.error().message.find("not connected"), std::string::npos);
}

TEST(ValleyPath, IsTheStraightLineOnAFlatPlaneAndDescendsIntoATrough) {
  HeightField flat{.columns = 21,
                   .rows = 21,
                   .origin = {0, 0},
                   .spacing = {0.1, 0.1},
                   .heights = std::vector<double>(441, 0.0)};
  const SurfaceMesh plane = height_field_mesh(flat).value();
  const auto straight = valley_path(plane, Vec3(0.1, 0.2, 0), Vec3(1.7, 1.3, 0));
  ASSERT_TRUE(straight.has_value()) << straight.error().message;
  EXPECT_NEAR(straight->length, std::hypot(1.6, 1.1), 1e-9);

  // A trough z = (y − 1)² along x: from (0.2, 1.6) to (1.8, 1.6) the walk drops towards y = 1.
  HeightField trough{.columns = 41, .rows = 41, .origin = {0, 0}, .spacing = {0.05, 0.05}};
  for (int r = 0; r < 41; ++r)
    for (int c = 0; c < 41; ++c) trough.heights.push_back(std::pow(0.05 * r - 1.0, 2));
  const SurfaceMesh m = height_field_mesh(trough).value();
  const auto valley = valley_path(m, Vec3(0.2, 1.6, 0.36), Vec3(1.8, 1.6, 0.36));
  const auto slice = plane_slice_path(m, Vec3(0.2, 1.6, 0.36), Vec3(1.8, 1.6, 0.36));
  ASSERT_TRUE(valley.has_value()) << valley.error().message;
  ASSERT_TRUE(slice.has_value()) << slice.error().message;
  double lowest = 1e9;
  for (const auto& p : valley->points) lowest = std::min(lowest, p.position.z());
  EXPECT_LT(lowest, 0.5 * 0.36);  // well below the ends' height 0.36
  for (const auto& p : slice->points)
    EXPECT_NEAR(p.position.y(), 1.6, 1e-12);  // the slice stays level
  expect_on_surface(m, *valley, 1e-12);
  EXPECT_NEAR(valley->points.back().position.x(), 1.8, 1e-12);
}

// On a bumpy terrain locally shortest paths go either side of the bumps; the geodesic must still
// be no longer than the other two methods' paths between the same points.
TEST(GeodesicPath, IsNoLongerThanTheOtherMethodsOnABumpyTerrain) {
  HeightField field{.columns = 61, .rows = 61, .origin = {0, 0}, .spacing = {0.05, 0.05}};
  for (int r = 0; r < 61; ++r)
    for (int c = 0; c < 61; ++c)
      field.heights.push_back(0.2 * std::sin(2.7 * c * 0.05) * std::cos(3.1 * r * 0.05) +
                              0.05 * std::sin(11.0 * c * 0.05 + 5.0 * r * 0.05));
  const SurfaceMesh m = height_field_mesh(field).value();
  for (const auto& [from, to] : std::vector<std::pair<Vec3, Vec3>>{
           {Vec3(0.1, 0.2, 0), Vec3(2.9, 2.7, 0)}, {Vec3(0.3, 2.8, 0), Vec3(2.6, 0.4, 0)}}) {
    const auto geodesic = geodesic_path(m, from, to);
    ASSERT_TRUE(geodesic.has_value()) << geodesic.error().message;
    expect_on_surface(m, *geodesic, 1e-12);
    for (const auto& other : {plane_slice_path(m, from, to), valley_path(m, from, to)}) {
      if (other.has_value()) {
        EXPECT_LE(geodesic->length, other->length + 1e-12);
      }
    }
    EXPECT_GE(geodesic->length,
              (geodesic->points.back().position - geodesic->points.front().position).norm());
  }
}

TEST(SurfacePath, OrientationFollowsNormalAndTravel) {
  const SurfaceMesh m = icosphere(3);
  const auto path = geodesic_path(m, Vec3(1, 0, 0.1).normalized(), Vec3(0, 1, 0.2).normalized());
  ASSERT_TRUE(path.has_value());
  const auto rotations = surface_path_rotations(*path);
  ASSERT_EQ(rotations.size(), path->points.size());
  for (std::size_t i = 0; i + 1 < rotations.size(); ++i) {
    const Vec3 y = rotations[i] * Vec3::UnitY(), z = rotations[i] * Vec3::UnitZ();
    EXPECT_NEAR((y - path->points[i].normal).norm(), 0.0, 1e-12);
    const Vec3 travel = path->points[i + 1].position - path->points[i].position;
    if (travel.norm() > 1e-9) {
      EXPECT_GT(z.dot(travel.normalized()), 0.9);
    }
  }
  const auto curve = to_curve(*path);
  ASSERT_TRUE(curve.has_value());
  EXPECT_NEAR(ArcLength::build(*curve).value().total(), path->length, 1e-9);
}

TEST(WalkOnSurface, UnfoldsAcrossEdgesWithoutTurning) {
  // On a prism a straight walk round the side at constant height comes back to its start.
  const int sides = 10;
  const SurfaceMesh m = cylinder(sides, 2, 1.0, 1.0);
  const Vec3 start = on_facet(sides, 1.0, 0, 0.5, 0.25);
  const ClosestPoint c = closest_point(m, start);
  const Vec3 tangent = m.face_normal(c.point.face).cross(Vec3::UnitZ());
  const double perimeter = sides * 2 * std::sin(kPi / sides);
  const SurfaceWalk walk = walk_on_surface(m, c.point, tangent, perimeter);
  EXPECT_FALSE(walk.reached_boundary);
  EXPECT_NEAR((position(m, walk.points.back()) - start).norm(), 0.0, 1e-9);
  EXPECT_NEAR(walk.travelled, perimeter, 1e-12);
}

}  // namespace
}  // namespace kinema::path
