#pragma once
/// @file
/// `Result<T>`: a value or an `Error`, for functions whose failure is caused by untrusted input.
/// C++20 has no std::expected; this is the small subset kinema needs. Accessing the value of a
/// failed result (or the error of a successful one) is a broken contract and trips KINEMA_ASSERT.

#include <cstdlib>
#include <type_traits>
#include <utility>
#include <variant>

#include "kinema/core/assert.hpp"
#include "kinema/core/error.hpp"

namespace kinema::core {

/// Either a `T` or an `Error`. Construct from a T (success) or from an Error (failure).
template <class T>
class [[nodiscard]] Result {
  static_assert(!std::is_same_v<std::remove_cvref_t<T>, Error>, "Result<Error> is ambiguous");

 public:
  // NOLINTBEGIN(google-explicit-constructor): implicit conversion is the point of a result type.
  Result(const T& value) : state_(std::in_place_index<0>, value) {}
  Result(T&& value) : state_(std::in_place_index<0>, std::move(value)) {}
  Result(Error error) : state_(std::in_place_index<1>, std::move(error)) {}
  // NOLINTEND(google-explicit-constructor)

  /// True on success.
  [[nodiscard]] bool has_value() const noexcept { return state_.index() == 0; }
  [[nodiscard]] explicit operator bool() const noexcept { return has_value(); }

  /// The value. Precondition: has_value().
  [[nodiscard]] T& value() & { return *checked(); }
  [[nodiscard]] const T& value() const& { return *checked(); }
  [[nodiscard]] T&& value() && { return std::move(*checked()); }
  [[nodiscard]] T& operator*() & { return value(); }
  [[nodiscard]] const T& operator*() const& { return value(); }
  [[nodiscard]] T* operator->() { return &value(); }
  [[nodiscard]] const T* operator->() const { return &value(); }

  /// The value, or `fallback` on failure.
  [[nodiscard]] T value_or(T fallback) const& {
    return has_value() ? value() : std::move(fallback);
  }

  /// The error. Precondition: !has_value().
  [[nodiscard]] const Error& error() const& {
    KINEMA_ASSERT(!has_value(), "Result::error() called on a success");
    return error_unchecked();
  }

 private:
  // The value's address; a contract violation if there is none. Should the installed handler
  // return, abort: there is no value to hand out.
  [[nodiscard]] T* checked() { return const_cast<T*>(static_cast<const Result*>(this)->checked()); }
  [[nodiscard]] const T* checked() const {
    const T* v = std::get_if<0>(&state_);
    if (v == nullptr) [[unlikely]] {
      KINEMA_ASSERT(v != nullptr,
                    "Result::value() called on an error: " + error_unchecked().message);
      std::abort();
    }
    return v;
  }
  [[nodiscard]] const Error& error_unchecked() const {
    static const Error kNone{};
    const Error* e = std::get_if<1>(&state_);
    return e != nullptr ? *e : kNone;
  }
  std::variant<T, Error> state_;
};

/// Success-or-error for operations that produce nothing.
template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error)
      : error_(std::move(error)), failed_(true) {}  // NOLINT(google-explicit-constructor)

  [[nodiscard]] bool has_value() const noexcept { return !failed_; }
  [[nodiscard]] explicit operator bool() const noexcept { return has_value(); }
  [[nodiscard]] const Error& error() const& {
    KINEMA_ASSERT(failed_, "Result::error() called on a success");
    return error_;
  }

 private:
  Error error_;
  bool failed_ = false;
};

/// `Result<void>` success value, for readability: `return ok();`.
[[nodiscard]] inline Result<void> ok() { return {}; }

}  // namespace kinema::core

/// Evaluates a Result expression; on error returns the error from the enclosing function.
#define KINEMA_TRY(expr)                                        \
  do {                                                          \
    auto&& kinema_try_result_ = (expr);                         \
    if (!kinema_try_result_) return kinema_try_result_.error(); \
  } while (false)
