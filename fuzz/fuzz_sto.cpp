// Fuzzes the .sto/.mot reader: any bytes either fail with a non-empty error, or give a table whose
// values fill whole rows of its labels and which, written (when it can be), reads back with as many
// rows and labels.
#include <cstdint>
#include <string_view>

#include "kinema/io/sto.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto table = kinema::io::parse_sto(text, "fuzz.sto");
  if (!table) {
    if (table.error().message.empty()) __builtin_trap();
    return 0;
  }
  if (table->labels.empty() && !table->values.empty()) __builtin_trap();
  if (!table->labels.empty() && table->values.size() % table->labels.size() != 0) __builtin_trap();
  const auto written = kinema::io::format_sto(*table);
  if (!written) return 0;
  const auto back = kinema::io::parse_sto(*written, "fuzz_back.sto");
  if (!back || back->labels != table->labels || back->rows() != table->rows()) __builtin_trap();
  return 0;
}
