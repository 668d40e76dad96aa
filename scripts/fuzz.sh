#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan, -O1 with line tables only as OSS-Fuzz builds
# them; under GCC the same change compiles src/hinf.cpp in 0.59 of the time) into build-fuzz and
# runs each for DYRA_FUZZ_SECONDS seconds (default 60) on a scratch copy of its seed corpus in
# fuzz/corpus/, so the committed corpus never changes. A crash, leak, hang (> 10 s per input), an
# exception other than the readers' ConfigError / std::invalid_argument, or UB is a finding: its
# input is kept in build-fuzz/findings/ and the script exits 1. Prints executions per target.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${DYRA_FUZZ_SECONDS:-60}"
DYRA_EXTRA_PACKAGES="clang libclang-rt-14-dev" CC=clang CXX=clang++ scripts/bootstrap.sh build-fuzz \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" -DDYRA_FUZZ=ON \
  -DDYRA_BUILD_TESTS=OFF -DDYRA_BUILD_BENCH=OFF -DDYRA_WITH_MPI=OFF
findings="$PWD/build-fuzz/findings"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
mkdir -p "$findings"
failed=0
for corpus in fuzz/corpus/*/; do
  name="$(basename "$corpus")"
  target="build-fuzz/fuzz/fuzz_$name"
  cp -r "$corpus" "$scratch/$name"
  log="$scratch/$name.log"
  if ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 "$target" -max_total_time="$seconds" -timeout=10 \
    -rss_limit_mb=4096 -max_len=65536 -print_final_stats=1 -artifact_prefix="$findings/${name}_" \
    "$scratch/$name" >"$log" 2>&1; then
    runs="$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')"
    printf 'fuzz %-12s %10s inputs in %ss, no finding\n' "$name" "$runs" "$seconds"
  else
    failed=1
    echo "fuzz $name: FINDING (input kept in $findings/); the fuzzer's report:" >&2
    grep -E -A25 'ERROR|SUMMARY|terminate|uncaught' "$log" | head -60 >&2 || tail -40 "$log" >&2
  fi
done
exit "$failed"
