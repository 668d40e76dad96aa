#!/usr/bin/env bash
# Installs, builds (Release) and runs every test. With --sanitize, builds into build-asan with clang,
# AddressSanitizer and UBSan (scripts/sanitized_build.sh) and runs the same tests there. With --fuzz,
# runs every libFuzzer target of that build for DYRA_FUZZ_SECONDS (default 60) each (scripts/fuzz.sh).
set -euo pipefail
cd "$(dirname "$0")"
if [[ "${1:-}" == "--fuzz" ]]; then
  exec scripts/fuzz.sh
elif [[ "${1:-}" == "--sanitize" ]]; then
  scripts/sanitized_build.sh
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir build-asan --output-on-failure -j"$(nproc)"
else
  scripts/bootstrap.sh build
  ctest --test-dir build --output-on-failure -j"$(nproc)"
fi
