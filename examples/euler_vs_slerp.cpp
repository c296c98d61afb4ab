// The lecture: interpolating Euler angles swings the object out of the plane of rotation, while
// slerp stays on the great circle. Tracks the tip of the x axis while turning 120° about (1, 1, 1)
// and writes the two paths as an SVG picture (two orthographic views of the unit sphere).
// Usage: example_euler_vs_slerp [OUT_DIR]   (writes OUT_DIR/euler_vs_slerp.svg)
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "kinema/math/euler.hpp"
#include "kinema/math/interpolation.hpp"
#include "kinema/math/quaternion.hpp"

namespace {

using kinema::math::Vec3;

// Two orthographic views of the unit sphere: an oblique one and one edge-on to the plane of the
// rotation (where slerp's circle is a straight line and any departure from the plane shows).
void write_svg(FILE* f, const std::vector<Vec3>& slerp_path, const std::vector<Vec3>& euler_path,
               const Vec3& axis) {
  const double size = 300.0, radius = 120.0;
  std::fprintf(f,
               "<svg xmlns='http://www.w3.org/2000/svg' width='%.0f' height='%.0f' "
               "font-family='sans-serif' font-size='13'>\n",
               2 * size, size + 60);
  std::fprintf(f, "<rect width='100%%' height='100%%' fill='white'/>\n");
  const Vec3 edge_on = axis.cross(Vec3(1, -1, 0)).normalized();  // in the plane, ⟂ axis
  const Vec3 views[2] = {Vec3(1.0, 0.35, 0.55).normalized(), (edge_on + 0.12 * axis).normalized()};
  const char* titles[2] = {"oblique view", "edge-on to the plane of rotation"};
  for (int panel = 0; panel < 2; ++panel) {
    const Vec3 d = views[panel];
    const Vec3 right = Vec3::UnitZ().cross(d).normalized();
    const Vec3 up = d.cross(right);
    const double cx = size * panel + size / 2, cy = size / 2 + 30;
    auto x_of = [&](const Vec3& p) { return cx + radius * p.dot(right); };
    auto y_of = [&](const Vec3& p) { return cy - radius * p.dot(up); };
    std::fprintf(f, "<circle cx='%.1f' cy='%.1f' r='%.1f' fill='#f4f6f8' stroke='#9aa5b1'/>\n", cx,
                 cy, radius);
    // The rotation axis through the sphere.
    std::fprintf(
        f,
        "<line x1='%.1f' y1='%.1f' x2='%.1f' y2='%.1f' stroke='#7b8794' stroke-dasharray='4 3'/>\n",
        x_of(-1.25 * axis), y_of(-1.25 * axis), x_of(1.25 * axis), y_of(1.25 * axis));
    auto polyline = [&](const std::vector<Vec3>& path, const char* colour, const char* dash) {
      std::fprintf(
          f, "<polyline fill='none' stroke='%s' stroke-width='2.5' stroke-dasharray='%s' points='",
          colour, dash);
      for (const Vec3& p : path) std::fprintf(f, "%.1f,%.1f ", x_of(p), y_of(p));
      std::fprintf(f, "'/>\n");
    };
    polyline(slerp_path, "#1565c0", "none");
    polyline(euler_path, "#c62828", "7 4");
    for (const Vec3& p : {slerp_path.front(), slerp_path.back()}) {
      std::fprintf(f, "<circle cx='%.1f' cy='%.1f' r='4' fill='#111'/>\n", x_of(p), y_of(p));
    }
    std::fprintf(f, "<text x='%.1f' y='%.1f' text-anchor='middle' fill='#333'>%s</text>\n", cx,
                 size + 45, titles[panel]);
  }
  std::fprintf(
      f, "<text x='12' y='22' fill='#1565c0'>slerp: the x axis tip stays on its circle</text>\n");
  std::fprintf(
      f,
      "<text x='12' y='40' fill='#c62828'>linear Euler (xyz) angles: it leaves the plane</text>\n");
  std::fprintf(f,
               "<text x='%.0f' y='22' text-anchor='end' fill='#333'>120° about (1, 1, 1)</text>\n",
               2 * size - 12);
  std::fprintf(f, "</svg>\n");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace kinema::math;
  const Vec3 axis = Vec3(1, 1, 1).normalized();
  const Quat q0 = Quat::Identity();
  const Quat q1(Eigen::AngleAxisd(radians(120), axis));
  const EulerConvention c = parse_euler_convention("xyz").value();
  const Vec3 e0 = euler_from_quat(q0, c).angles;
  const Vec3 e1 = closest_euler(euler_from_quat(q1, c).angles, c, e0);
  std::vector<Vec3> slerp_path, euler_path;
  double worst_off_plane = 0.0, worst_slerp_off_plane = 0.0;
  const double plane = axis.dot(Vec3::UnitX());
  for (int i = 0; i <= 60; ++i) {
    const double t = i / 60.0;
    const Vec3 ps = rotate_unit(slerp(q0, q1, t), Vec3::UnitX());
    const Vec3 pe = rotate_unit(quat_from_euler((1 - t) * e0 + t * e1, c), Vec3::UnitX());
    slerp_path.push_back(ps);
    euler_path.push_back(pe);
    worst_off_plane = std::fmax(worst_off_plane, std::abs(axis.dot(pe) - plane));
    worst_slerp_off_plane = std::fmax(worst_slerp_off_plane, std::abs(axis.dot(ps) - plane));
  }
  std::printf(
      "x-axis tip distance from the plane of rotation: Euler up to %.3f, slerp up to %.1e\n",
      worst_off_plane, worst_slerp_off_plane);
  if (argc > 1) {
    const std::string file = std::string(argv[1]) + "/euler_vs_slerp.svg";
    if (FILE* f = std::fopen(file.c_str(), "w")) {
      write_svg(f, slerp_path, euler_path, axis);
      std::fclose(f);
      std::printf("wrote %s\n", file.c_str());
    }
  }
  return worst_off_plane > 0.02 && worst_slerp_off_plane < 1e-12 ? 0 : 1;
}
