#pragma once
// Test sizes: the heaviest end-to-end tests run in full in Release and in a reduced size under the
// sanitizers, where code runs 5-20x slower (the asan-ubsan test preset sets KINEMA_TEST_REDUCED=1;
// docs/testing.md). A reduced test checks the same claims on less data, never weaker ones.

#include <cstdlib>
#include <string_view>

namespace kinema::test {

/// True when KINEMA_TEST_REDUCED is set to anything but "" or "0".
inline bool reduced() {
  const char* value = std::getenv("KINEMA_TEST_REDUCED");
  return value != nullptr && std::string_view(value) != "" && std::string_view(value) != "0";
}

/// `full` in a full run, `small` in a reduced one.
template <class T>
T test_size(T full, T small) {
  return reduced() ? small : full;
}

}  // namespace kinema::test
