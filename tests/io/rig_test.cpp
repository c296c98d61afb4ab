// Camera rig files: kinema's JSON and Pose2Sim's TOML round-trip exactly; Pose2Sim's demo rig
// places its cameras where the independent Qualisys calibration says; anipose's TOML and OpenCV's
// YAML read with the values their tools wrote; malformed files fail at the right line.
#include "kinema/io/rig.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "kinema_test/shared_data.hpp"

#include "kinema/core/file.hpp"
#include "kinema/math/axis_angle.hpp"

namespace kinema::io {
namespace {

using mocap::BrownConrady;
using mocap::Camera;
using mocap::Fisheye;
using mocap::Rig;

Rig sample_rig() {
  Rig rig;
  Camera a;
  a.name = "cam_a";
  a.width = 1280;
  a.height = 1024;
  a.intrinsics = {
      .fx = 1234.5678901234567, .fy = 1230.25, .cx = 639.5, .cy = 511.75, .skew = 0.125};
  a.distortion = BrownConrady{.k1 = -0.21, .k2 = 0.05, .p1 = 1e-4, .p2 = -2e-4, .k3 = 0.003};
  a.cam_from_world = {math::quat_from_rotvec(math::Vec3(0.3, -1.2, 2.9)),
                      math::Vec3(0.1, -0.2, 3.3)};
  Camera b;
  b.name = "cam b";  // not a bare TOML key
  b.width = 640;
  b.height = 480;
  b.intrinsics = {.fx = 300.0, .fy = 301.0, .cx = 320.0, .cy = 240.0};
  b.distortion = Fisheye{.k1 = 0.01, .k2 = -0.002, .k3 = 3e-4, .k4 = -1e-5};
  b.cam_from_world = {math::quat_from_rotvec(math::Vec3(-2.0, 0.5, 0.25)),
                      math::Vec3(-1.0, 0.0, 4.0)};
  Camera c;
  c.name = "cam_c";
  c.width = 100;
  c.height = 200;
  c.intrinsics = {.fx = 100.0, .fy = 100.0, .cx = 50.0, .cy = 100.0};
  c.distortion = BrownConrady{.k1 = 0.1, .k2 = 0.0, .p1 = 0.0, .p2 = 0.0, .k3 = 0.0};
  rig.cameras = {a, b, c};
  return rig;
}

void expect_same_camera(const Camera& x, const Camera& y, double rotation_tol) {
  EXPECT_EQ(x.name, y.name);
  EXPECT_EQ(x.width, y.width);
  EXPECT_EQ(x.height, y.height);
  EXPECT_EQ(x.intrinsics.fx, y.intrinsics.fx);
  EXPECT_EQ(x.intrinsics.fy, y.intrinsics.fy);
  EXPECT_EQ(x.intrinsics.cx, y.intrinsics.cx);
  EXPECT_EQ(x.intrinsics.cy, y.intrinsics.cy);
  EXPECT_EQ(x.intrinsics.skew, y.intrinsics.skew);
  ASSERT_EQ(x.distortion.index(), y.distortion.index());
  if (const auto* b = std::get_if<BrownConrady>(&x.distortion)) {
    const auto& o = std::get<BrownConrady>(y.distortion);
    EXPECT_EQ(b->k1, o.k1);
    EXPECT_EQ(b->k2, o.k2);
    EXPECT_EQ(b->p1, o.p1);
    EXPECT_EQ(b->p2, o.p2);
    EXPECT_EQ(b->k3, o.k3);
  } else {
    const auto& f = std::get<Fisheye>(x.distortion);
    const auto& o = std::get<Fisheye>(y.distortion);
    EXPECT_EQ(f.k1, o.k1);
    EXPECT_EQ(f.k4, o.k4);
  }
  EXPECT_LE(x.cam_from_world.rotation.angularDistance(y.cam_from_world.rotation), rotation_tol);
  EXPECT_EQ(x.cam_from_world.translation, y.cam_from_world.translation);
}

TEST(Rig, JsonRoundTripsExactly) {
  const Rig rig = sample_rig();
  const auto text = format_rig_json(rig);
  ASSERT_TRUE(text) << text.error().to_string();
  const auto back = parse_rig_json(*text, "rig.json");
  ASSERT_TRUE(back) << back.error().to_string();
  ASSERT_EQ(back->cameras.size(), 3U);
  for (std::size_t i = 0; i < 3; ++i) {
    expect_same_camera(rig.cameras[i], back->cameras[i], 0.0);
    EXPECT_EQ(rig.cameras[i].cam_from_world.rotation.coeffs(),
              back->cameras[i].cam_from_world.rotation.coeffs());
  }
}

TEST(Rig, TomlRoundTripsToTheRotationVector) {
  const Rig rig = sample_rig();
  const auto text = format_rig_toml(rig);
  ASSERT_TRUE(text) << text.error().to_string();
  EXPECT_NE(text->find("[\"cam b\"]"), std::string::npos) << *text;
  EXPECT_NE(text->find("fisheye = true"), std::string::npos);
  // k3 = 0: Pose2Sim's four coefficients.
  EXPECT_NE(text->find("distortions = [ 0.1, 0, 0, 0]"), std::string::npos) << *text;
  const auto back = parse_rig_toml(*text, "rig.toml");
  ASSERT_TRUE(back) << back.error().to_string();
  ASSERT_EQ(back->cameras.size(), 3U);
  // The rotation passes through a Rodrigues vector: equal to rounding.
  for (std::size_t i = 0; i < 3; ++i) expect_same_camera(rig.cameras[i], back->cameras[i], 1e-15);
}

TEST(Rig, WritesAtomicallyByExtensionAndRefusesYaml) {
  const auto dir = std::filesystem::temp_directory_path() / "kinema_rig_test";
  std::filesystem::create_directories(dir);
  const Rig rig = sample_rig();
  for (const char* name : {"rig.json", "rig.TOML"}) {
    ASSERT_TRUE(write_rig(dir / name, rig));
    const auto back = read_rig(dir / name);
    ASSERT_TRUE(back) << back.error().to_string();
    EXPECT_EQ(back->cameras.size(), 3U);
  }
  const auto yaml = write_rig(dir / "rig.yml", rig);
  ASSERT_FALSE(yaml);
  EXPECT_EQ(yaml.error().code, core::ErrorCode::kUnsupported);
  EXPECT_FALSE(std::filesystem::exists(dir / "rig.yml"));
  EXPECT_FALSE(read_rig(dir / "rig.txt"));
  Rig bad = rig;
  bad.cameras[1].name = "cam_a";
  EXPECT_FALSE(format_rig_json(bad));
  bad.cameras[1].name = "";
  EXPECT_FALSE(format_rig_toml(bad));
  EXPECT_FALSE(format_rig_toml(Rig{}));
  std::filesystem::remove_all(dir);
}

TEST(Rig, Pose2SimCamerasSitWhereQualisysPutThem) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto calib = data / "multicam/pose2sim_demo/S00_Calibration";
  const auto rig = read_rig(calib / "Calib_qualisys.toml");
  ASSERT_TRUE(rig) << rig.error().to_string();
  ASSERT_EQ(rig->cameras.size(), 4U);
  const Camera& c1 = rig->cameras[0];
  EXPECT_EQ(c1.name, "cam_01");
  EXPECT_EQ(c1.width, 1088);
  EXPECT_EQ(c1.height, 1920);
  EXPECT_EQ(c1.intrinsics.fx, 1681.244873046875);
  EXPECT_EQ(c1.intrinsics.cy, 948.137390140625);
  const auto& d = std::get<BrownConrady>(c1.distortion);
  EXPECT_EQ(d.k1, -0.000721609375);
  EXPECT_EQ(d.p2, 1.078125e-05);
  EXPECT_EQ(d.k3, 0.0);
  // The independent source: Qualisys' own file gives each camera's position in millimetres.
  const auto qca = core::read_file(calib / "Calib.qca.txt");
  ASSERT_TRUE(qca);
  // (std::regex trips GCC 12's -Wmaybe-uninitialized under the sanitizers: plain finds.)
  const auto attribute = [](std::string_view element, std::string_view name) {
    const std::string key = " " + std::string(name) + "=\"";
    const std::size_t start = element.find(key) + key.size();
    return std::stod(std::string(element.substr(start, element.find('"', start) - start)));
  };
  std::size_t i = 0;
  for (std::size_t at = qca->find("<transform "); at != std::string::npos;
       at = qca->find("<transform ", at + 1), ++i) {
    ASSERT_LT(i, 4U);
    const std::string_view element = std::string_view(*qca).substr(at, qca->find('>', at) - at);
    const math::Vec3 qualisys(attribute(element, "x") / 1000.0, attribute(element, "y") / 1000.0,
                              attribute(element, "z") / 1000.0);
    EXPECT_LT((mocap::center_in_world(rig->cameras[i]) - qualisys).norm(), 1e-6)
        << rig->cameras[i].name;
  }
  EXPECT_EQ(i, 4U);
}

TEST(Rig, ReadsAniposeTomlInItsUnits) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto dir = data / "multicam/anipose_calib_examples";
  const auto rig = read_rig(dir / "12cam-allen-mouse_calibration.toml", {.length_unit_m = 0.001});
  ASSERT_TRUE(rig) << rig.error().to_string();
  EXPECT_EQ(rig->cameras.size(), 12U);
  const auto seven = read_rig(dir / "7cam-allen-mouse_calibration.toml", {.length_unit_m = 0.001});
  ASSERT_TRUE(seven) << seven.error().to_string();
  ASSERT_EQ(seven->cameras.size(), 7U);
  const Camera& c0 = seven->cameras[0];
  EXPECT_EQ(c0.name, "cam088");
  EXPECT_EQ(c0.width, 1440);
  EXPECT_EQ(c0.height, 1080);
  EXPECT_EQ(c0.intrinsics.cx, 719.5);
  EXPECT_EQ(c0.intrinsics.fx, 1852.4059883563652);
  EXPECT_EQ(std::get<BrownConrady>(c0.distortion).k1, -0.03617269969805811);
  EXPECT_NEAR(c0.cam_from_world.translation.z(), -0.01817036813575914, 1e-17);
  // The project configuration is not a calibration: refused with the reason.
  const auto config = read_rig(dir / "7cam-allen-mouse_config.toml");
  ASSERT_FALSE(config);
  EXPECT_EQ(config.error().code, core::ErrorCode::kParse);
  EXPECT_GT(config.error().location.line, 0);
}

TEST(Rig, ReadsOpenCvCalibrationYaml) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto rig =
      read_rig(data / "calibration/opencv_chessboard_stereo/reference/left_intrinsics.yml");
  ASSERT_TRUE(rig) << rig.error().to_string();
  ASSERT_EQ(rig->cameras.size(), 1U);
  const Camera& c = rig->cameras[0];
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_EQ(c.intrinsics.fx, 5.3591573396163199e+02);
  EXPECT_EQ(c.intrinsics.fy, 5.3591573396163199e+02);
  EXPECT_EQ(c.intrinsics.cx, 3.4228315473308373e+02);
  EXPECT_EQ(c.intrinsics.cy, 2.3557082909788173e+02);
  const auto& d = std::get<BrownConrady>(c.distortion);
  EXPECT_EQ(d.k1, -2.6637260909660682e-01);
  EXPECT_EQ(d.k3, 2.3839153080878486e-01);
  // The image list beside it holds no camera.
  const auto list = read_rig(data / "calibration/opencv_chessboard_stereo/calibration.yml");
  ASSERT_FALSE(list);
  EXPECT_NE(list.error().message.find("no camera matrix"), std::string::npos);
}

TEST(Rig, ReadsAnOpenCvStereoPair) {
  const std::string text =
      "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
      "M1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., 320., 0., 500., "
      "240., 0., 0., 1. ]\n"
      "D1: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ -0.1, 0.01, 0., 0., 0. ]\n"
      "M2: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 510., 0., 321., 0., 511., "
      "241., 0., 0., 1. ]\n"
      "D2: !!opencv-matrix\n   rows: 1\n   cols: 4\n   dt: d\n   data: [ -0.2, 0.02, 0.001, 0.002 "
      "]\n"
      "R: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ 0., 0.1, 0. ]\n"
      "T: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ -60., 0., 0. ]\n";
  const auto rig = parse_rig_opencv_yaml(text, "stereo.yml", {.length_unit_m = 0.001});
  ASSERT_TRUE(rig) << rig.error().to_string();
  ASSERT_EQ(rig->cameras.size(), 2U);
  EXPECT_EQ(rig->cameras[1].intrinsics.fy, 511.0);
  EXPECT_EQ(std::get<BrownConrady>(rig->cameras[1].distortion).p2, 0.002);
  EXPECT_NEAR(rig->cameras[1].cam_from_world.translation.x(), -0.06, 1e-17);
  EXPECT_NEAR(math::rotvec_from_quat(rig->cameras[1].cam_from_world.rotation).y(), 0.1, 1e-15);
  EXPECT_TRUE(rig->cameras[0].cam_from_world.rotation.isApprox(math::Quat::Identity()));
}

struct BadInput {
  const char* what;
  const char* text;
  int line;
  const char* says;
};

TEST(Rig, MalformedJsonFailsAtTheValue) {
  const BadInput cases[] = {
      {"syntax", "{\"cameras\": [\n  {\"name\": \"a\",,}]}", 2, "not valid JSON"},
      {"empty rig", "{\"cameras\": []}", 1, "non-empty"},
      {"missing intrinsics",
       "{\"cameras\": [\n{\"name\": \"a\", \"width\": 10, \"height\": 10,\n\"cam_from_world\": "
       "{\"rotation\": [1,0,0,0], "
       "\"translation\": [0,0,0]}}]}",
       2, "intrinsics"},
      {"unit quaternion",
       "{\"cameras\": [{\"name\": \"a\", \"width\": 10, \"height\": 10,\n\"intrinsics\": {\"fx\": "
       "1, \"fy\": 1, \"cx\": 0, "
       "\"cy\": 0},\n\"cam_from_world\": {\"rotation\": [2,0,0,0], \"translation\": [0,0,0]}}]}",
       3, "not unit"},
      {"negative focal",
       "{\"cameras\": [{\"name\": \"a\", \"width\": 10, \"height\": 10,\n\"intrinsics\": {\"fx\": "
       "-1, \"fy\": 1, \"cx\": 0, "
       "\"cy\": 0},\n\"cam_from_world\": {\"rotation\": [1,0,0,0], \"translation\": [0,0,0]}}]}",
       1, "camera 'a'"},
      {"unknown model",
       "{\"cameras\": [{\"name\": \"a\", \"width\": 10, \"height\": 10, \"intrinsics\": {\"fx\": "
       "1, \"fy\": 1, \"cx\": 0, "
       "\"cy\": 0},\n\"distortion\": {\"model\": \"division\"},\n\"cam_from_world\": "
       "{\"rotation\": [1,0,0,0], "
       "\"translation\": [0,0,0]}}]}",
       2, "division"},
      {"fractional width",
       "{\"cameras\": [{\"name\": \"a\", \"width\": 10.5, \"height\": 10, \"intrinsics\": {}, "
       "\"cam_from_world\": {}}]}",
       1, "whole number"},
  };
  for (const BadInput& c : cases) {
    const auto rig = parse_rig_json(c.text, "bad.json");
    ASSERT_FALSE(rig) << c.what;
    EXPECT_EQ(rig.error().location.file, "bad.json") << c.what;
    EXPECT_EQ(rig.error().location.line, c.line) << c.what << ": " << rig.error().to_string();
    EXPECT_NE(rig.error().to_string().find(c.says), std::string::npos)
        << c.what << ": " << rig.error().to_string();
  }
}

TEST(Rig, MalformedTomlFailsAtTheValue) {
  const std::string good_tail =
      "matrix = [ [ 100.0, 0.0, 50.0], [ 0.0, 100.0, 50.0], [ 0.0, 0.0, 1.0]]\n"
      "distortions = [ 0.0, 0.0, 0.0, 0.0]\nrotation = [ 0.0, 0.0, 0.0]\ntranslation = [ 0.0, 0.0, "
      "1.0]\n";
  const std::string missing_size = "[cam_1]\nname = \"cam_1\"\n" + good_tail;
  const std::string bad_size = "[cam_1]\nsize = [ 100.5, 100.0]\n" + good_tail;
  const std::string bad_matrix =
      "[cam_1]\nsize = [ 100, 100]\nmatrix = [ [ 100.0, 0.0, 50.0], [ 0.0, 100.0, 50.0]]\n"
      "rotation = [ 0.0, 0.0, 0.0]\ntranslation = [ 0.0, 0.0, 1.0]\n";
  const std::string bad_dist =
      "[cam_1]\nsize = [ 100, 100]\n" + good_tail + "[cam_2]\nsize = [ 100, 100]\n" +
      std::string("matrix = [ [ 100.0, 0.0, 50.0], [ 0.0, 100.0, 50.0], [ 0.0, 0.0, 1.0]]\n") +
      "distortions = [ 0.1, 0.2, 0.3]\n";
  const std::string syntax = "[cam_1]\nsize = [ 100, 100\n";
  const std::string text_number =
      "[cam_1]\nsize = [ 100, 100]\n" + good_tail + "[cam_2]\nsize = [ \"a\", 100]\n";
  const std::string duplicate = "[cam_1]\nsize = [ 100, 100]\n" + good_tail +
                                "[cam_2]\nname = \"cam_1\"\nsize = [ 100, 100]\n" + good_tail;
  const struct {
    const char* what;
    const std::string& text;
    int line;
    const char* says;
  } cases[] = {
      {"missing size", missing_size, 1, "no \"size\""},
      {"fractional size", bad_size, 2, "whole numbers"},
      {"two-row matrix", bad_matrix, 3, "3 rows"},
      {"three distortions", bad_dist, 10, "4 to 5 numbers"},
      {"syntax", syntax, 3, "separator"},
      {"string in size", text_number, 8, "must be a number"},
      {"duplicate names", duplicate, 7, "two cameras"},
  };
  for (const auto& c : cases) {
    const auto rig = parse_rig_toml(c.text, "bad.toml");
    ASSERT_FALSE(rig) << c.what;
    EXPECT_EQ(rig.error().location.file, "bad.toml") << c.what;
    EXPECT_EQ(rig.error().location.line, c.line) << c.what << ": " << rig.error().to_string();
    EXPECT_NE(rig.error().to_string().find(c.says), std::string::npos)
        << c.what << ": " << rig.error().to_string();
    EXPECT_EQ(rig.error().to_string().find('\n'), std::string::npos) << c.what << ": one line";
  }
  EXPECT_FALSE(parse_rig_toml("[metadata]\nerror = 0.0\n", "empty.toml"));
  // Invalid UTF-8 is refused before toml11 sees it (it reads past its buffer on this one, which
  // fuzz_rig_toml found); so are control characters.
  const auto utf8 = parse_rig_toml("[cam]\nname = 'N|\xff'N\n", "utf8.toml");
  ASSERT_FALSE(utf8);
  EXPECT_EQ(utf8.error().location.line, 2);
  EXPECT_EQ(utf8.error().location.column, 11);
  EXPECT_FALSE(parse_rig_toml("[cam]\nname = \"a\x01\"\n", "ctrl.toml"));
  EXPECT_FALSE(parse_rig_toml("[cam]\nname = \"\xed\xa0\x80\"\n", "surrogate.toml"));
  // Deep nesting is refused before toml11 recurses into it (a fuzzing guard).
  const auto deep = parse_rig_toml(
      "[cam]\n# [[[[ in a comment\nname = \"[[[[\"\nsize = " + std::string(5000, '[') + "\n",
      "deep.toml");
  ASSERT_FALSE(deep);
  EXPECT_EQ(deep.error().location.line, 4) << deep.error().to_string();
}

TEST(Rig, MalformedYamlFailsAtTheValue) {
  const auto rig = parse_rig_opencv_yaml(
      "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n   "
      "rows: 3\n   cols: 3\n"
      "   dt: d\n   data: [ 1., 0., 3. ]\n",
      "bad.yml");
  ASSERT_FALSE(rig);
  EXPECT_EQ(rig.error().location.line, 5) << rig.error().to_string();  // the matrix
  const auto rational = parse_rig_opencv_yaml(
      "image_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: "
      "3\n   dt: d\n"
      "   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\ndistortion_coefficients: "
      "!!opencv-matrix\n"
      "   rows: 8\n   cols: 1\n   dt: d\n   data: [ 0., 0., 0., 0., 0., 0., 0., 0. ]\n",
      "rational.yml");
  ASSERT_FALSE(rational);
  EXPECT_EQ(rational.error().code, core::ErrorCode::kUnsupported);
  const auto chain = parse_rig_opencv_yaml(
      "a: 1\nb:\n" +
          [] {
            std::string s;
            for (int i = 0; i < 2000; ++i) s += "- ";
            return s;
          }() +
          "x\n",
      "chain.yml");
  ASSERT_FALSE(chain);
  EXPECT_EQ(chain.error().location.line, 3) << chain.error().to_string();
  const auto syntax = parse_rig_opencv_yaml("a: [1, 2\nb: 3\n", "syntax.yml");
  ASSERT_FALSE(syntax);
  EXPECT_GT(syntax.error().location.line, 0);
  const auto no_size = parse_rig_opencv_yaml(
      "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., "
      "320., 0., 500., 240., 0., 0., 1. ]\n",
      "nosize.yml");
  ASSERT_FALSE(no_size);
  EXPECT_NE(no_size.error().message.find("image size"), std::string::npos);
}

}  // namespace
}  // namespace kinema::io
