#pragma once
/// @file
/// The contract-violation channel. `KINEMA_ASSERT(cond, message)` checks a precondition that the
/// *caller* (not the input data) is responsible for; a violation is a bug. The handler is
/// configurable: by default it prints one line to stderr and aborts; tests install one that throws
/// or records. `KINEMA_DEBUG_ASSERT` is compiled only when NDEBUG is not defined (hot paths).

#include <string_view>

namespace kinema::core {

/// Where an assertion fired.
struct AssertionSite {
  const char* condition;  ///< The asserted expression as text.
  const char* file;
  int line;
  const char* function;
};

/// Signature of an assertion handler. If it returns, execution continues after the assertion.
using AssertionHandler = void (*)(const AssertionSite& site, std::string_view message);

/// Installs `handler` (nullptr restores the default) and returns the previous one. Thread-safe.
AssertionHandler set_assertion_handler(AssertionHandler handler) noexcept;

/// Calls the installed handler. Used by the macros; not normally called directly.
void assertion_failed(const AssertionSite& site, std::string_view message);

}  // namespace kinema::core

#define KINEMA_ASSERT(cond, message)                                                      \
  do {                                                                                    \
    if (!(cond)) [[unlikely]] {                                                           \
      ::kinema::core::assertion_failed({#cond, __FILE__, __LINE__, __func__}, (message)); \
    }                                                                                     \
  } while (false)

#ifdef NDEBUG
#define KINEMA_DEBUG_ASSERT(cond, message) \
  do {                                     \
  } while (false)
#else
#define KINEMA_DEBUG_ASSERT(cond, message) KINEMA_ASSERT(cond, message)
#endif
