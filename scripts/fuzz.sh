#!/usr/bin/env bash
# Fuzzes every libFuzzer target of a build (default build/asan-ubsan: clang, ASan + UBSan, the
# libraries instrumented for coverage) within a fixed total budget, two targets at a time. Each
# target starts from a scratch copy of its seed corpus (tests/data/fuzz/<target>/), which libFuzzer
# replays first, then mutates for its share of the budget. A crash, a leak, a UB report or an input
# slower than 60 s fails the script: the reproducer stays in BUILD/fuzz/findings/<target>/ and is
# printed in base64, so that a CI log alone is enough to replay it.
# Environment: KINEMA_FUZZ_BUDGET (total seconds, default 240), KINEMA_FUZZ_JOBS (targets at a
# time, default 2), KINEMA_FUZZ_SEED (default 1, so that a run can be repeated; 0: libFuzzer picks).
# Usage: scripts/fuzz.sh [BUILD_DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
build="${1:-build/asan-ubsan}"
budget="${KINEMA_FUZZ_BUDGET:-240}"
parallel="${KINEMA_FUZZ_JOBS:-2}"
seed="${KINEMA_FUZZ_SEED:-1}"
targets=()
for t in "$build"/fuzz/fuzz_*; do
  [ -f "$t" ] && [ -x "$t" ] && targets+=("$t")
done
if [ ${#targets[@]} -eq 0 ]; then
  echo "kinema: no fuzz targets in $build/fuzz (configure with the asan-ubsan preset)" >&2
  exit 1
fi
seconds=$(( budget * parallel / ${#targets[@]} ))
[ "$seconds" -lt 5 ] && seconds=5
echo "kinema: fuzzing ${#targets[@]} targets, $parallel at a time, ${seconds} s each (seed $seed)"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

fuzz_one() {
  local target="$1" name corpus findings
  name="$(basename "$target")"
  corpus="$build/fuzz/corpus/$name"
  findings="$build/fuzz/findings/$name"
  rm -rf "$findings"
  mkdir -p "$corpus" "$findings"
  cp -n "tests/data/fuzz/$name"/* "$corpus"/ 2>/dev/null || true
  local rc=0
  "$target" "$corpus" -max_total_time="$seconds" -max_len=4096 -timeout=60 -print_final_stats=1 \
      -seed="$seed" -artifact_prefix="$findings/" >"$build/fuzz/$name.log" 2>&1 || rc=$?
  echo "$rc" >"$build/fuzz/$name.status"
}

for target in "${targets[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$parallel" ]; do wait -n || true; done
  fuzz_one "$target" &
done
wait

failed=0
for target in "${targets[@]}"; do
  name="$(basename "$target")"
  rc="$(cat "$build/fuzz/$name.status" 2>/dev/null || echo missing)"
  runs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$build/fuzz/$name.log" | tail -1)"
  if [ "$rc" = "0" ]; then
    echo "$name: ${runs:-?} runs, $(ls "$build/fuzz/corpus/$name" | wc -l) corpus entries, no finding"
    continue
  fi
  failed=1
  echo "--- $name failed (exit $rc); the end of its log:"
  tail -40 "$build/fuzz/$name.log"
  for unit in "$build/fuzz/findings/$name"/*; do
    [ -f "$unit" ] || continue
    echo "--- $unit (base64):"
    base64 -w 0 "$unit"
    echo
  done
done
if [ "$failed" -ne 0 ]; then
  echo "kinema: fuzzing found a failure; reproducers in $build/fuzz/findings/" >&2
  exit 1
fi
