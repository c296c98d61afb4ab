#!/usr/bin/env bash
# Builds and runs every test: first a Release build (warnings as errors), then the same suite
# under AddressSanitizer + UndefinedBehaviorSanitizer in a second build tree. Installs what is
# missing first. Non-zero exit on any failure. Usage: scripts/test.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
"$root/scripts/install-deps.sh"

jobs="$(nproc 2>/dev/null || echo 2)"
export CTEST_OUTPUT_ON_FAILURE=1
# Tests that read ../shared/data skip with a message where it is absent.

run_suite() {
  local preset="$1"
  echo "=== kinema: configure + build ($preset)"
  cmake --preset "$preset" -DKINEMA_WERROR=ON >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  echo "=== kinema: test ($preset)"
  ctest --preset "$preset" -j "$jobs"
}

run_suite release
ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1" \
UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
  run_suite asan-ubsan
echo "=== kinema: all suites passed"
