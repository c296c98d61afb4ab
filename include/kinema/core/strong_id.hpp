#pragma once
/// @file
/// Strong integer ids (`JointId`, `MarkerId`, `CameraId`, …): an index that cannot be mixed up with
/// another kind of index or with a plain int. Declare one with a tag type:
/// `using JointId = kinema::core::StrongId<struct JointTag>;`

#include <compare>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>

namespace kinema::core {

/// An index of kind `Tag`. The default-constructed id is invalid.
template <class Tag, class Rep = std::int32_t>
class StrongId {
 public:
  using rep_type = Rep;

  constexpr StrongId() noexcept = default;
  constexpr explicit StrongId(Rep value) noexcept : value_(value) {}

  /// The invalid id (also the default).
  [[nodiscard]] static constexpr StrongId invalid() noexcept { return StrongId{}; }

  /// The raw index. Meaningful only when valid().
  [[nodiscard]] constexpr Rep value() const noexcept { return value_; }
  /// The index as size_t, for subscripting a container. Precondition: valid().
  [[nodiscard]] constexpr std::size_t index() const noexcept {
    return static_cast<std::size_t>(value_);
  }
  [[nodiscard]] constexpr bool valid() const noexcept { return value_ != kInvalid; }

  friend constexpr auto operator<=>(StrongId, StrongId) noexcept = default;

 private:
  static constexpr Rep kInvalid =
      std::numeric_limits<Rep>::is_signed ? static_cast<Rep>(-1) : std::numeric_limits<Rep>::max();
  Rep value_ = kInvalid;
};

}  // namespace kinema::core

template <class Tag, class Rep>
struct std::hash<kinema::core::StrongId<Tag, Rep>> {
  std::size_t operator()(kinema::core::StrongId<Tag, Rep> id) const noexcept {
    return std::hash<Rep>{}(id.value());
  }
};
