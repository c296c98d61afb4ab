#pragma once
/// @file
/// Triangle mesh files: Wavefront OBJ and PLY (ASCII and binary), read into a
/// path::TriangleMeshDesc, and a file reader that picks the format by extension and validates the
/// mesh. Coordinates are taken as metres in the world frame (neither format records units).
///
/// Hand-written (docs/DEPENDENCIES.md): Debian's tinyobjloader accepts malformed numbers as 0 and
/// out-of-range relative indices without a word; Debian has no PLY library.

#include <filesystem>
#include <string_view>

#include "kinema/core/result.hpp"
#include "kinema/path/surface_mesh.hpp"

namespace kinema::io {

/// OBJ: `v x y z [w]` vertices and `f` faces with `i`, `i/t`, `i//n` or `i/t/n` corners (1-based,
/// or negative = relative to the last vertex so far); polygons are split into a fan of triangles.
/// `vt`, `vn`, `vp`, `o`, `g`, `s`, `usemtl`, `mtllib`, `l`, `p` and comments are skipped. Errors
/// (kParse, with `name`:line:column): a malformed number, a vertex with fewer than three
/// coordinates, a face with fewer than three corners, an index of 0 or outside the vertices defined
/// so far, an unknown statement.
[[nodiscard]] core::Result<path::TriangleMeshDesc> parse_obj(std::string_view text,
                                                             std::string_view name = "<obj>");

/// PLY 1.0, `ascii`, `binary_little_endian` or `binary_big_endian`: the `vertex` element's x, y, z
/// properties (any scalar type) and the `face` element's `vertex_indices` (or `vertex_index`) list
/// (any integer types); polygons are fanned; other elements and properties are skipped. Errors
/// (kParse): in the header with the line, in an ASCII body with the line, in a binary body with
/// the byte offset — a bad magic or format line, an unknown type, counts that the file cannot hold,
/// a missing x/y/z or face list, a truncated body, an index outside the vertices, a polygon of
/// fewer than three corners.
[[nodiscard]] core::Result<path::TriangleMeshDesc> parse_ply(std::string_view bytes,
                                                             std::string_view name = "<ply>");

/// Reads `file` (.obj or .ply, by extension, case-insensitive) and builds the validated mesh.
/// Errors: kIo (unreadable), kUnsupported (another extension), the parser's errors, and the mesh
/// validation's (kInvalidArgument, naming the triangle) with the file name attached.
[[nodiscard]] core::Result<path::SurfaceMesh> read_mesh(const std::filesystem::path& file);

}  // namespace kinema::io
