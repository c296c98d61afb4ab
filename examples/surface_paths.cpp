// The lecture's three ways of going from one point to another over a surface, on the bundled
// terrain of two hills (examples/meshes/hills.obj): the plane slice climbs over both hill tops, the
// valley walk goes round them lower down, and the geodesic is the shortest. Checks exactly that and
// writes a picture: a top view over the terrain's heights and the three height profiles.
// Usage: example_surface_paths [OUT_DIR]   (writes OUT_DIR/surface_paths.svg)
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "kinema/io/mesh.hpp"
#include "kinema/path/surface_path.hpp"

namespace {

using kinema::math::Vec3;
using kinema::path::SurfacePath;

double max_height(const SurfacePath& p) {
  double z = -1e9;
  for (const auto& q : p.points) z = std::max(z, q.position.z());
  return z;
}

void write_svg(FILE* f, const kinema::path::SurfaceMesh& mesh,
               const std::vector<const SurfacePath*>& paths) {
  const char* colours[3] = {"#d62728", "#2ca02c", "#1f77b4"};
  const char* names[3] = {"plane slice", "valley walk", "geodesic"};
  const double scale = 120.0;  // pixels per metre in the top view
  std::fprintf(
      f,
      "<svg xmlns='http://www.w3.org/2000/svg' width='860' height='400' font-family='sans-serif' "
      "font-size='13'>\n<rect width='860' height='400' fill='white'/>\n");
  // Top view: the terrain's cells (pairs of neighbouring triangles; a lone triangle alone) shaded
  // by mean height, darker = higher.
  std::fprintf(f, "<g transform='translate(20,20)'>\n");
  auto grey_of = [](double z) {
    return static_cast<int>(245 - 150 * std::clamp(z / 0.7, 0.0, 1.0));
  };
  for (int t = 0; t < mesh.face_count(); ++t) {
    std::vector<Vec3> corners = {mesh.corner(t, 0), mesh.corner(t, 1), mesh.corner(t, 2)};
    if (t + 1 < mesh.face_count() && mesh.shared_edge(t, t + 1) >= 0) {
      const int k =
          mesh.shared_edge(t, t + 1);  // insert the other triangle's far corner into edge k
      for (int c = 0; c < 3; ++c) {
        const Vec3 p = mesh.corner(t + 1, c);
        if ((p - corners[0]).norm() > 0 && (p - corners[1]).norm() > 0 &&
            (p - corners[2]).norm() > 0)
          corners.insert(corners.begin() + k + 1, p);
      }
      ++t;
    }
    double z = 0;
    for (const Vec3& p : corners) z += p.z() / static_cast<double>(corners.size());
    const int g = grey_of(z);
    std::fprintf(f, "<polygon fill='rgb(%d,%d,%d)' points='", g, g, std::min(255, g + 8));
    for (const Vec3& p : corners) std::fprintf(f, "%.0f,%.0f ", scale * p.x(), scale * (3 - p.y()));
    std::fprintf(f, "'/>\n");
  }
  for (std::size_t i = 0; i < paths.size(); ++i) {
    std::fprintf(f, "<polyline fill='none' stroke='%s' stroke-width='2.5' points='", colours[i]);
    for (const auto& p : paths[i]->points)
      std::fprintf(f, "%.1f,%.1f ", scale * p.position.x(), scale * (3 - p.position.y()));
    std::fprintf(f, "'/>\n");
  }
  std::fprintf(f, "<text x='0' y='378'>top view (darker = higher), 3 m × 3 m</text></g>\n");
  // Height profiles against arc length.
  std::fprintf(f,
               "<g transform='translate(420,40)'>\n<line x1='0' y1='300' x2='420' y2='300' "
               "stroke='black'/>\n"
               "<line x1='0' y1='0' x2='0' y2='300' stroke='black'/>\n");
  const double sx = 120.0, sz = 400.0;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    std::fprintf(f, "<polyline fill='none' stroke='%s' stroke-width='2' points='", colours[i]);
    for (const auto& p : paths[i]->points)
      std::fprintf(f, "%.1f,%.1f ", sx * p.s, 300 - sz * p.position.z());
    std::fprintf(f, "'/>\n<text x='250' y='%zu' fill='%s'>%s: %.3f m</text>\n", 20 + 18 * i,
                 colours[i], names[i], paths[i]->length);
  }
  std::fprintf(f, "<text x='120' y='325'>arc length (m) → height profile</text></g>\n</svg>\n");
}

}  // namespace

int main(int argc, char** argv) {
  const auto mesh = kinema::io::read_mesh(KINEMA_EXAMPLE_MESH);
  if (!mesh) {
    std::fprintf(stderr, "%s\n", mesh.error().to_string().c_str());
    return 1;
  }
  const Vec3 from(0.2, 1.5, 0), to(2.8, 1.5, 0);
  const auto plane = kinema::path::plane_slice_path(*mesh, from, to);
  const auto valley = kinema::path::valley_path(*mesh, from, to);
  const auto geodesic = kinema::path::geodesic_path(*mesh, from, to);
  if (!plane || !valley || !geodesic) {
    std::fprintf(stderr, "a method found no path\n");
    return 1;
  }
  std::printf("plane slice  %.4f m, highest point %.3f m\n", plane->length, max_height(*plane));
  std::printf("valley walk  %.4f m, highest point %.3f m\n", valley->length, max_height(*valley));
  std::printf("geodesic     %.4f m, highest point %.3f m\n", geodesic->length,
              max_height(*geodesic));
  const bool claims = max_height(*valley) < max_height(*plane) - 0.1 &&  // the walk stays lower
                      geodesic->length < plane->length &&
                      geodesic->length < valley->length;  // the geodesic is shortest
  if (argc > 1) {
    const std::string file = std::string(argv[1]) + "/surface_paths.svg";
    if (FILE* f = std::fopen(file.c_str(), "w")) {
      write_svg(f, *mesh, {&*plane, &*valley, &*geodesic});
      std::fclose(f);
    }
  }
  return claims ? 0 : 1;
}
