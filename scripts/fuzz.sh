#!/usr/bin/env bash
# Builds the libFuzzer targets in the sanitizer build (scripts/sanitized_build.sh: clang, ASan +
# UBSan, so after ./test.sh --sanitize there is nothing left to build) and runs each for
# DYRA_FUZZ_SECONDS seconds (default 60), as many at once as there are cores, on a scratch copy of
# its seed corpus in fuzz/corpus/, so the committed corpus never changes. A crash, leak, hang (> 10 s
# per input), an exception other than the readers' ConfigError / std::invalid_argument, or UB is a
# finding: its input is kept in build-asan/findings/ and the script exits 1. Prints executions per
# target.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${DYRA_FUZZ_SECONDS:-60}"
targets=()
for corpus in fuzz/corpus/*/; do targets+=("fuzz_$(basename "$corpus")"); done
DYRA_BUILD_TARGETS="${targets[*]}" scripts/sanitized_build.sh
findings="$PWD/build-asan/findings"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
mkdir -p "$findings"
# One fuzzer per core at a time (each is single-threaded): the same seconds per target, half the wall
# time on two cores.
parallel="$(nproc)"
run_target() {
  local name="$1" corpus="fuzz/corpus/$1/"
  cp -r "$corpus" "$scratch/$name"
  if ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 "build-asan/fuzz/fuzz_$name" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$findings/${name}_" "$scratch/$name" >"$scratch/$name.log" 2>&1; then
    echo ok >"$scratch/$name.status"
  else
    echo finding >"$scratch/$name.status"
  fi
}
names=()
for corpus in fuzz/corpus/*/; do
  names+=("$(basename "$corpus")")
  while (($(jobs -rp | wc -l) >= parallel)); do wait -n || true; done
  run_target "${names[-1]}" &
done
wait || true
failed=0
for name in "${names[@]}"; do
  log="$scratch/$name.log"
  if [[ "$(cat "$scratch/$name.status" 2>/dev/null)" == ok ]]; then
    runs="$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')"
    printf 'fuzz %-12s %10s inputs in %ss, no finding\n' "$name" "$runs" "$seconds"
  else
    failed=1
    echo "fuzz $name: FINDING (input kept in $findings/); the fuzzer's report:" >&2
    grep -E -A25 'ERROR|SUMMARY|terminate|uncaught' "$log" | head -60 >&2 || tail -40 "$log" >&2
  fi
done
exit "$failed"
