#!/usr/bin/env bash
# Builds and runs every test: first a Release build (warnings as errors), then the same suite
# under AddressSanitizer + UndefinedBehaviorSanitizer in a second build tree. Installs what is
# missing first. Non-zero exit on any failure. Usage: scripts/test.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
"$root/scripts/install-deps.sh"
"$root/scripts/install-npm.sh"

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
# Fuzz smoke: every libFuzzer target (clang, ASan + UBSan) runs for a short while on a scratch copy
# of its seed corpus. A crash fails the script, leaves the reproducer in build/fuzz/findings/ and
# prints it in base64 (a CI log is then enough to replay it). The seed is fixed, so that a run can be
# repeated; KINEMA_FUZZ_SEED=0 lets libFuzzer pick one.
fuzz_seconds="${KINEMA_FUZZ_SECONDS:-30}"
fuzz_seed="${KINEMA_FUZZ_SEED:-1}"
echo "=== kinema: fuzz (${fuzz_seconds} s per target, seed ${fuzz_seed})"
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$jobs"
for target in build/fuzz/fuzz/fuzz_*; do
  [ -f "$target" ] && [ -x "$target" ] || continue
  name="$(basename "$target")"
  corpus="build/fuzz/corpus/$name"
  findings="build/fuzz/findings/$name"
  mkdir -p "$corpus" "$findings"
  cp -n tests/data/fuzz/"$name"/* "$corpus"/ 2>/dev/null || true
  "$target" "$corpus" -max_total_time="$fuzz_seconds" -max_len=4096 -print_final_stats=0 -seed="$fuzz_seed" \
      -artifact_prefix="$findings/" >"build/fuzz/$name.log" 2>&1 || {
    tail -40 "build/fuzz/$name.log"
    for unit in "$findings"/*; do
      [ -f "$unit" ] || continue
      echo "--- $unit (base64):"
      base64 -w 0 "$unit"
      echo
    done
    echo "kinema: fuzz target $name failed; reproducer in $findings/" >&2
    exit 1
  }
  echo "$name: $(ls "$corpus" | wc -l) corpus entries, no crash"
done
echo "=== kinema: all suites passed"
