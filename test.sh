#!/usr/bin/env bash
# Installs, builds (Release) and runs every test. With --sanitize, builds into build-asan with
# AddressSanitizer and UBSan and runs the same tests there, at -O1 with line tables only (-g1): the
# sanitizers' usual setting, and it compiles in 0.59 of -O2 -g's time (src/hinf.cpp: 247 s against
# 422 s of CPU), which is most of what CI spends. With --fuzz, runs every libFuzzer target
# for DYRA_FUZZ_SECONDS (default 60) each (scripts/fuzz.sh).
set -euo pipefail
cd "$(dirname "$0")"
if [[ "${1:-}" == "--fuzz" ]]; then
  exec scripts/fuzz.sh
elif [[ "${1:-}" == "--sanitize" ]]; then
  scripts/bootstrap.sh build-asan -DDYRA_SANITIZE=ON -DDYRA_BUILD_BENCH=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG"
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir build-asan --output-on-failure -j"$(nproc)"
else
  scripts/bootstrap.sh build
  ctest --test-dir build --output-on-failure -j"$(nproc)"
fi
