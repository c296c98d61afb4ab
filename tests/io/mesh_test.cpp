#include "kinema/io/mesh.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

namespace kinema::io {
namespace {

using math::Vec3;

const char* const kSquareObj =
    "# a unit square as a quad, and a triangle with slashes and relative indices\n"
    "o square\r\n"
    "v 0 0 0\n"
    "v 1 0 0\n"
    "v 1 1 0\n"
    "v 0 1 0 1.0\n"
    "vt 0 0\n"
    "vn 0 0 1\n"
    "f 1 2 3 4\n"
    "v 2 0 0\n"
    "f 2/1/1 -1//1 3\n";

TEST(ObjReader, ReadsVerticesPolygonsAndRelativeIndices) {
  const auto mesh = parse_obj(kSquareObj, "square.obj");
  ASSERT_TRUE(mesh.has_value()) << mesh.error().to_string();
  ASSERT_EQ(mesh->vertices.size(), 5u);
  ASSERT_EQ(mesh->triangles.size(), 3u);
  EXPECT_EQ(mesh->triangles[0], (std::array<int, 3>{0, 1, 2}));
  EXPECT_EQ(mesh->triangles[1], (std::array<int, 3>{0, 2, 3}));
  EXPECT_EQ(mesh->triangles[2], (std::array<int, 3>{1, 4, 2}));
  EXPECT_EQ(mesh->vertices[4], Vec3(2, 0, 0));
}

TEST(ObjReader, NamesLineAndColumnOfBadInput) {
  struct Case {
    const char* text;
    std::int64_t line, column;
    const char* words;
  };
  const Case cases[] = {
      {"v 0 0 0\nv 1 0 x\n", 2, 7, "not a finite number"},
      {"v 0 0\n", 1, 1, "3 coordinates"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n", 4, 7, "outside"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", 4, 3, "outside"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 1 2\n", 4, 3, "outside"},
      {"v 0 0 0\nv 1 0 0\nf 1 2\n", 3, 1, "at least 3"},
      {"v 0 0 0\nbogus 1\n", 2, 1, "unknown OBJ statement"},
      {"v 0 0 0\n", 0, 0, "no faces"},
      {"v 1e999 0 0\n", 1, 3, "not a finite number"},
  };
  for (const Case& c : cases) {
    const auto mesh = parse_obj(c.text, "bad.obj");
    ASSERT_FALSE(mesh.has_value()) << c.text;
    EXPECT_EQ(mesh.error().code, core::ErrorCode::kParse);
    EXPECT_EQ(mesh.error().location.line, c.line) << c.text;
    EXPECT_EQ(mesh.error().location.column, c.column) << c.text;
    EXPECT_EQ(mesh.error().location.file, "bad.obj");
    EXPECT_NE(mesh.error().message.find(c.words), std::string::npos) << mesh.error().message;
  }
}

std::string ply_header(const char* format, int vertices, int faces,
                       const char* vertex_type = "float", const char* list = "uchar int") {
  return fmt::format(
      "ply\nformat {} 1.0\ncomment made by kinema tests\nelement vertex {}\nproperty {} "
      "x\nproperty {} y\n"
      "property {} z\nproperty uchar red\nelement face {}\nproperty list {} "
      "vertex_indices\nend_header\n",
      format, vertices, vertex_type, vertex_type, vertex_type, faces, list);
}

template <class T>
void put(std::string& out, T value, bool big) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  if (big != (std::endian::native == std::endian::big)) std::reverse(raw, raw + sizeof(T));
  out.append(raw, sizeof(T));
}

// The same square in all three encodings reads the same.
TEST(PlyReader, AsciiAndBothBinaryEncodingsAgree) {
  const std::string ascii =
      ply_header("ascii", 4, 1) + "0 0 0 255\n1 0 0 255\n1 1 0.5 255\n0 1 0 255\n4 0 1 2 3\n";
  const auto a = parse_ply(ascii, "square.ply");
  ASSERT_TRUE(a.has_value()) << a.error().to_string();
  for (bool big : {false, true}) {
    std::string bin = ply_header(big ? "binary_big_endian" : "binary_little_endian", 4, 1, "double",
                                 "uchar uint");
    const double xyz[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.5}, {0, 1, 0}};
    for (const auto& v : xyz) {
      for (double c : v) put(bin, c, big);
      put<std::uint8_t>(bin, 255, big);
    }
    put<std::uint8_t>(bin, 4, big);
    for (std::uint32_t i : {0u, 1u, 2u, 3u}) put(bin, i, big);
    const auto b = parse_ply(bin, "square.ply");
    ASSERT_TRUE(b.has_value()) << b.error().to_string();
    EXPECT_EQ(b->vertices, a->vertices);
    EXPECT_EQ(b->triangles, a->triangles);
  }
  ASSERT_EQ(a->triangles.size(), 2u);
  EXPECT_EQ(a->vertices[2], Vec3(1, 1, 0.5));
}

TEST(PlyReader, LocatesBadInput) {
  const std::string good = ply_header("ascii", 3, 1) + "0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1 2\n";
  ASSERT_TRUE(parse_ply(good).has_value());
  struct Case {
    std::string text;
    const char* words;
  };
  const Case cases[] = {
      {"plx\n", "not a PLY file"},
      {"ply\nformat ascii 2.0\n", "format line"},
      {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float16 x\n", "unknown PLY type"},
      {"ply\nformat ascii 1.0\nelement vertex 3\n", "end_header"},
      {ply_header("ascii", 3, 1) + "0 0 0 1\n1 0 0 1\n", "ends early"},
      {ply_header("ascii", 3, 1) + "0 0 0 1\n1 0 zz 1\n0 1 0 1\n3 0 1 2\n", "not a finite number"},
      {ply_header("ascii", 3, 1) + "0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1 5\n", "uses vertex 5"},
      {ply_header("ascii", 3, 1) + "0 0 0 1\n1 0 0 1\n0 1 0 1\n2 0 1\n", "at least 3"},
      {ply_header("ascii", 1000000000, 1) + "0 0 0 1\n", "claims"},
      {ply_header("binary_little_endian", 3, 1) + std::string(20, '\0'), "ends early"},
  };
  for (const Case& c : cases) {
    const auto mesh = parse_ply(c.text, "bad.ply");
    ASSERT_FALSE(mesh.has_value()) << c.text;
    EXPECT_EQ(mesh.error().code, core::ErrorCode::kParse);
    EXPECT_FALSE(mesh.error().location.empty());
    EXPECT_NE(mesh.error().message.find(c.words), std::string::npos) << mesh.error().message;
  }
  // The ASCII truncation names the body line; a binary one the byte offset.
  const auto ascii = parse_ply(ply_header("ascii", 3, 1) + "0 0 0 1\n1 0 zz 1\n", "bad.ply");
  EXPECT_EQ(ascii.error().location.line, 13);
  const auto binary =
      parse_ply(ply_header("binary_little_endian", 3, 1) + std::string(20, '\0'), "bad.ply");
  EXPECT_EQ(binary.error().location.byte_offset,
            static_cast<std::int64_t>(ply_header("binary_little_endian", 3, 1).size() +
                                      17));  // vertex 1 y
}

TEST(MeshFile, ReadsByExtensionAndAttachesTheFileToValidationErrors) {
  const auto dir = std::filesystem::temp_directory_path() / "kinema_mesh_test";
  std::filesystem::create_directories(dir);
  const auto write = [&](const char* name, const std::string& text) {
    std::ofstream(dir / name, std::ios::binary) << text;
    return dir / name;
  };
  const auto mesh = read_mesh(write("square.OBJ", kSquareObj));
  ASSERT_TRUE(mesh.has_value()) << mesh.error().to_string();
  EXPECT_EQ(mesh->face_count(), 3);
  const auto flipped =
      read_mesh(write("flip.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 3 4\n"));
  ASSERT_FALSE(flipped.has_value());
  EXPECT_EQ(flipped.error().location.file, (dir / "flip.obj").string());
  EXPECT_NE(flipped.error().message.find("same direction"), std::string::npos);
  EXPECT_EQ(read_mesh(write("mesh.stl", "solid")).error().code, core::ErrorCode::kUnsupported);
  EXPECT_EQ(read_mesh(dir / "missing.ply").error().code, core::ErrorCode::kIo);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace kinema::io
