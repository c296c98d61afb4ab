#!/usr/bin/env bash
# Builds and runs every test; docs/testing.md says what runs where, and why:
#  1. installs what is missing: Debian packages with the test oracles (scripts/install-deps.sh
#     --tests) and the npm oracles (scripts/install-npm.sh);
#  2. checks that the tree is formatted (clang-format-14, scripts/check-format.sh);
#  3. Release (g++, warnings as errors): the whole suite with every oracle, the examples and the
#     benchmarks' smoke runs;
#  4. asan-ubsan (clang, AddressSanitizer + UndefinedBehaviorSanitizer, the libraries instrumented
#     for libFuzzer): the suite again, its heaviest end-to-end tests in a reduced size, every fuzz
#     seed replayed;
#  5. libFuzzer on every target, two at a time within a fixed budget (scripts/fuzz.sh).
# Ends with a table of where the time went (also when a stage fails). Non-zero exit on any failure.
# Environment: KINEMA_FUZZ_BUDGET (seconds of fuzzing in all, default 240), KINEMA_FUZZ_SEED.
# Usage: scripts/test.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
jobs="$(nproc 2>/dev/null || echo 2)"
export CTEST_OUTPUT_ON_FAILURE=1
# Tests that read ../shared/data skip with a message where it is absent.

stage_names=()
stage_seconds=()
current=""
begin() {
  current="$1"
  stage_start=$SECONDS
  echo "=== kinema: $1"
}
end() {
  stage_names+=("$current")
  stage_seconds+=($((SECONDS - stage_start)))
  current=""
}
report() {
  local rc=$?
  if [ -n "$current" ]; then
    stage_names+=("$current (FAILED)")
    stage_seconds+=($((SECONDS - stage_start)))
  fi
  echo "=== kinema: where the time went"
  printf '  %-44s %8s %8s\n' stage seconds minutes
  for i in "${!stage_names[@]}"; do
    printf '  %-44s %8d %8.1f\n' "${stage_names[$i]}" "${stage_seconds[$i]}" \
      "$(awk "BEGIN { print ${stage_seconds[$i]} / 60 }")"
  done
  printf '  %-44s %8d %8.1f\n' total "$SECONDS" "$(awk "BEGIN { print $SECONDS / 60 }")"
  if command -v ccache >/dev/null 2>&1; then
    echo "  ccache: $(ccache --print-stats 2>/dev/null | awk -F'\t' '
      $1 == "direct_cache_hit" || $1 == "preprocessed_cache_hit" { hit += $2 }
      $1 == "cache_miss" { miss = $2 } END { printf "%d hits, %d misses since the last zeroing", hit, miss }')"
  fi
  if [ "$rc" -eq 0 ]; then echo "=== kinema: all suites passed"; else echo "=== kinema: FAILED (exit $rc)"; fi
}
trap report EXIT

configure() {
  local preset="$1"
  shift
  mkdir -p build
  if ! cmake --preset "$preset" -DKINEMA_WERROR=ON "$@" >"build/configure-$preset.log" 2>&1; then
    cat "build/configure-$preset.log"
    return 1
  fi
}

begin "install (Debian packages, npm oracles)"
"$root/scripts/install-deps.sh" --tests
"$root/scripts/install-npm.sh"
end

begin "format check (clang-format-14)"
"$root/scripts/check-format.sh"
end

begin "release: configure + build"
configure release -DKINEMA_BUILD_TESTS=ON -DKINEMA_BUILD_BENCHMARKS=ON -DKINEMA_BUILD_EXAMPLES=ON
cmake --build --preset release -j "$jobs"
end

begin "release: tests"
ctest --preset release -j "$jobs" --timeout 900 --no-tests=error
end

begin "asan-ubsan: configure + build"
configure asan-ubsan
cmake --build --preset asan-ubsan -j "$jobs"
end

begin "asan-ubsan: tests (reduced end-to-end)"
ctest --preset asan-ubsan -j "$jobs" --timeout 900 --no-tests=error
end

begin "fuzzing (${KINEMA_FUZZ_BUDGET:-240} s budget, 2 at a time)"
"$root/scripts/fuzz.sh" build/asan-ubsan
end
