// OpenCV's FileStorage YAML calibrations (io/rig.hpp), read: a single camera or a stereo pair.
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>

#include "json_reader.hpp"
#include "rig_text.hpp"

#include "kinema/io/rig.hpp"
#include "kinema/math/axis_angle.hpp"

namespace kinema::io {
namespace {

using core::ErrorCode;
using mocap::BrownConrady;
using mocap::Camera;
using mocap::Fisheye;
using mocap::Rig;

core::SourceLocation yaml_location(const YAML::Mark& mark, std::string_view file) {
  core::SourceLocation loc;
  loc.file = std::string(file);
  if (mark.line >= 0) {
    loc.line = mark.line + 1;
    loc.column = mark.column + 1;
  }
  return loc;
}

// OpenCV's FileStorage writes "%YAML:1.0", which YAML 1.2 parsers read as an unknown directive;
// it is rewritten to "%YAML 1.0"-free text by dropping the directive line (same line count kept).
std::string without_opencv_directive(std::string_view text) {
  std::string s(text);
  if (s.rfind("%YAML:", 0) == 0) {
    const std::size_t end = s.find('\n');
    s.replace(0, end == std::string::npos ? s.size() : end, "");
  }
  return s;
}

class YamlReader {
 public:
  explicit YamlReader(std::string_view file) : file_(file) {}

  core::Error fail(const YAML::Node& n, const std::string& message) const {
    return core::make_error(ErrorCode::kParse, message, yaml_location(n.Mark(), file_));
  }

  // An !!opencv-matrix (rows, cols, dt, data) as row-major numbers.
  core::Result<std::vector<double>> matrix(const YAML::Node& n, const std::string& key, int* rows,
                                           int* cols) const {
    if (!n.IsMap() || !n["rows"] || !n["cols"] || !n["data"])
      return fail(n, fmt::format("'{}' must be an opencv-matrix (rows, cols, dt, data)", key));
    int r = 0;
    int c = 0;
    try {
      r = n["rows"].as<int>();
      c = n["cols"].as<int>();
    } catch (const YAML::Exception&) {
      return fail(n, fmt::format("'{}': rows and cols must be whole numbers", key));
    }
    const YAML::Node data = n["data"];
    if (r <= 0 || c <= 0 || r > 64 || c > 64 || !data.IsSequence() ||
        data.size() != static_cast<std::size_t>(r) * static_cast<std::size_t>(c))
      return fail(n, fmt::format("'{}': data must hold rows × cols numbers", key));
    std::vector<double> out;
    for (const auto& e : data) {
      double v = 0.0;
      try {
        v = e.as<double>();
      } catch (const YAML::Exception&) {
        return fail(e, fmt::format("'{}': data holds something that is not a number", key));
      }
      if (!std::isfinite(v))
        return fail(e, fmt::format("'{}': data holds a number that is not finite", key));
      out.push_back(v);
    }
    *rows = r;
    *cols = c;
    return out;
  }

  core::Result<int> whole(const YAML::Node& n, const std::string& key) const {
    try {
      const int v = n.as<int>();
      if (v > 0 && v <= 1'000'000) return v;
    } catch (const YAML::Exception&) {
    }
    return fail(n, fmt::format("'{}' must be a positive whole number of pixels", key));
  }

  core::Result<Camera> camera(const YAML::Node& root, const char* k_key, const char* d_key,
                              std::string name) const {
    Camera c;
    c.name = std::move(name);
    int rows = 0;
    int cols = 0;
    KINEMA_GET(k, matrix(root[k_key], k_key, &rows, &cols));
    if (rows != 3 || cols != 3) return fail(root[k_key], fmt::format("'{}' must be 3 × 3", k_key));
    const std::vector<double>& K = *k;
    if (K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0 || K[8] != 1.0)
      return fail(root[k_key],
                  fmt::format("'{}' must be upper triangular with K[2][2] = 1", k_key));
    c.intrinsics = {.fx = K[0], .fy = K[4], .cx = K[2], .cy = K[5], .skew = K[1]};
    if (d_key != nullptr && root[d_key]) {
      KINEMA_GET(d, matrix(root[d_key], d_key, &rows, &cols));
      if (d->size() != 4 && d->size() != 5) {
        return core::make_error(
            ErrorCode::kUnsupported,
            fmt::format("'{}' has {} coefficients; kinema's Brown–Conrady model takes 4 or 5 "
                        "(k1 k2 p1 p2 [k3]), not OpenCV's rational or thin-prism terms",
                        d_key, d->size()),
            yaml_location(root[d_key].Mark(), file_));
      }
      const std::vector<double>& D = *d;
      c.distortion = BrownConrady{
          .k1 = D[0], .k2 = D[1], .p1 = D[2], .p2 = D[3], .k3 = D.size() > 4 ? D[4] : 0.0};
    }
    return c;
  }

  std::string_view file_;
};

}  // namespace

core::Result<Rig> parse_rig_opencv_yaml(std::string_view text, std::string_view name,
                                        const RigReadOptions& options) {
  KINEMA_TRY(options.validate());
  // yaml-cpp recurses too; its quoting is alike.
  detail::Nesting n = detail::bracket_nesting(text, 32);
  if (const detail::Nesting block = detail::yaml_inline_block_nesting(text);
      block.depth > 16 && n.depth <= 32) {
    n.depth = 33;
    n.line = block.line;
  }
  if (n.depth > 32) {
    core::SourceLocation loc;
    loc.file = std::string(name);
    loc.line = n.line;
    return core::make_error(ErrorCode::kParse,
                            "sequences or maps nested too deep: this is no calibration", loc);
  }
  YAML::Node root;
  try {
    root = YAML::Load(without_opencv_directive(text));
  } catch (const YAML::Exception& e) {
    return core::make_error(ErrorCode::kParse, e.msg.empty() ? "not valid YAML" : e.msg,
                            yaml_location(e.mark, name));
  }
  const YamlReader reader(name);
  core::SourceLocation top;
  top.file = std::string(name);
  top.line = 1;
  if (!root.IsMap())
    return core::make_error(ErrorCode::kParse,
                            "an OpenCV calibration file is a map of named values", top);
  Rig rig;
  const auto size_of = [&](Camera& c) -> core::Result<void> {
    for (const char* w : {"image_width", "imageWidth"})
      if (root[w]) {
        KINEMA_GET(v, reader.whole(root[w], w));
        c.width = *v;
      }
    for (const char* h : {"image_height", "imageHeight"})
      if (root[h]) {
        KINEMA_GET(v, reader.whole(root[h], h));
        c.height = *v;
      }
    if (root["image_size"]) {
      const YAML::Node s = root["image_size"];
      if (!s.IsSequence() || s.size() != 2)
        return reader.fail(s, "'image_size' must be [width, height]");
      KINEMA_GET(w, reader.whole(s[0], "image_size"));
      KINEMA_GET(h, reader.whole(s[1], "image_size"));
      c.width = *w;
      c.height = *h;
    }
    if (c.width == 0 || c.height == 0)
      return core::make_error(ErrorCode::kParse,
                              "the file gives no image size (image_width and image_height)", top);
    return core::ok();
  };
  static constexpr std::pair<const char*, const char*> kSingle[] = {
      {"camera_matrix", "distortion_coefficients"}, {"cameraMatrix", "distCoeffs"}, {"K", "D"}};
  bool found = false;
  for (const auto& [k_key, d_key] : kSingle) {
    if (!root[k_key]) continue;
    KINEMA_GET(c, reader.camera(root, k_key, d_key, "camera"));
    KINEMA_GET(sized, size_of(*c));
    rig.cameras.push_back(std::move(*c));
    found = true;
    break;
  }
  if (!found && root["M1"] && root["M2"]) {
    KINEMA_GET(a, reader.camera(root, "M1", "D1", "camera1"));
    KINEMA_GET(b, reader.camera(root, "M2", "D2", "camera2"));
    KINEMA_GET(sized_a, size_of(*a));
    b->width = a->width;
    b->height = a->height;
    if (root["R"] && root["T"]) {
      int rows = 0;
      int cols = 0;
      KINEMA_GET(r, reader.matrix(root["R"], "R", &rows, &cols));
      math::Mat3 R;
      if (rows == 3 && cols == 3) {
        for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = (*r)[static_cast<std::size_t>(i)];
      } else if (rows * cols == 3) {
        R = math::matrix_from_rotvec(math::Vec3((*r)[0], (*r)[1], (*r)[2]));
      } else {
        return reader.fail(root["R"], "'R' must be a 3 × 3 rotation matrix or a Rodrigues vector");
      }
      if (!((R.transpose() * R - math::Mat3::Identity()).norm() < 1e-6) || !(R.determinant() > 0.0))
        return reader.fail(root["R"], "'R' is not a rotation matrix");
      KINEMA_GET(t, reader.matrix(root["T"], "T", &rows, &cols));
      if (rows * cols != 3) return reader.fail(root["T"], "'T' must hold 3 numbers");
      b->cam_from_world.rotation = math::Quat(R).normalized();
      b->cam_from_world.translation = math::Vec3((*t)[0], (*t)[1], (*t)[2]) * options.length_unit_m;
    }
    rig.cameras.push_back(std::move(*a));
    rig.cameras.push_back(std::move(*b));
    found = true;
  }
  if (!found)
    return core::make_error(
        ErrorCode::kParse,
        "no camera matrix found (camera_matrix, cameraMatrix, K, or a stereo pair M1 and M2)", top);
  KINEMA_GET(checked, detail::check_cameras(rig, [&](std::size_t) { return top; }));
  return rig;
}

}  // namespace kinema::io
