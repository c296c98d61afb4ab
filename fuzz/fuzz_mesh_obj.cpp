// Fuzzes the OBJ reader (see mesh_fuzz.hpp for what is checked).
#include "mesh_fuzz.hpp"

#include "kinema/io/mesh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz_mesh_reader(
      data, size, [](std::string_view bytes) { return kinema::io::parse_obj(bytes, "fuzz.obj"); });
}
