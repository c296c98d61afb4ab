#pragma once
// Private to io: the pieces of the C3D reader shared between its files.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/error.hpp"
#include "kinema/core/result.hpp"
#include "kinema/io/c3d.hpp"

namespace kinema::io {

/// How analog samples are scaled: value = (raw − offset[c]) · scale[c] · gen_scale.
struct C3dAnalogScaling {
  std::vector<double> scale;      // per channel (SCALE, SCALE2 …; 1 where absent)
  std::vector<double> offset;     // per channel (|OFFSET|, OFFSET2 …; 0 where absent)
  double gen_scale = 1.0;         // GEN_SCALE
  bool unsigned_samples = false;  // ANALOG:FORMAT "UNSIGNED": integer samples are 0…65,535
};

/// The header block's fields, as stored (the data layout follows them).
struct C3dHeader {
  std::size_t parameter_block = 0;
  std::size_t points = 0;
  std::size_t analog_values_per_frame = 0;  // channels × samples per frame
  std::size_t first_frame = 0;              // 1-based
  std::size_t last_frame = 0;
  int max_gap = 0;
  float scale = 0.0f;
  std::size_t data_block = 0;
  std::size_t analog_samples_per_frame = 0;
  float rate = 0.0f;
  std::vector<C3dEvent> events;
  C3dAnalogScaling analog;  // derived from the parameters (derive_metadata)
};

namespace detail {

/// `s` without trailing blanks and NULs.
[[nodiscard]] std::string trim_c3d_text(std::string_view s);
/// kParse at `name`, byte `offset`.
[[nodiscard]] core::Error c3d_error(std::string_view name, std::size_t offset, std::string message);
/// The strings of GROUP:NAME, NAME2, NAME3 … concatenated (how files hold more than 255
/// labels), cut or padded with "" to `count`.
[[nodiscard]] std::vector<std::string> strings_of(const C3dFile& f, std::string_view group,
                                                  std::string_view name, std::size_t count);
/// The numbers of GROUP:NAME, NAME2 … concatenated, cut or padded with `fill` to `count`.
[[nodiscard]] std::vector<double> numbers_of(const C3dFile& f, std::string_view group,
                                             std::string_view name, std::size_t count, double fill);
/// The analog scaling the parameters of `f` describe for `channels` channels.
[[nodiscard]] C3dAnalogScaling analog_scaling_of(const C3dFile& f, std::size_t channels);
/// Labels, units, rates, analog scaling, events and force platforms from the header and the
/// parameters.
[[nodiscard]] core::Result<void> derive_metadata(C3dFile& file, C3dHeader& header,
                                                 std::string_view name);
}  // namespace detail
}  // namespace kinema::io
