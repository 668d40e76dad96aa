#!/usr/bin/env bash
# Installs the build tree into a scratch prefix, builds examples/consumer (a C++-only project that
# finds the whole package without COMPONENTS) against it, and checks that its programs (one linking
# dyra::core only, one every module) give the installed dyra program's gamma_hat, bit for bit, and
# load the installed libraries, not the build tree's; and that COMPONENTS core alone configures.
# With PYTHON, the installed Python module too: import dyra from the prefix gives the same gamma_hat.
#   consumer.sh BUILD_DIR SOURCE_DIR SCRATCH_DIR [PYTHON]
set -euo pipefail
build=$1 source=$2 scratch=$3 python=${4:-}
fail() { echo "consumer.sh: $*" >&2; exit 1; }
rm -rf "$scratch"
mkdir -p "$scratch"
prefix=$scratch/prefix
cmake --install "$build" --prefix "$prefix" >"$scratch/install.log"
for f in include/dyra/core/montecarlo.hpp bin/dyra; do [[ -e "$prefix/$f" ]] || fail "install did not write $f"; done
ls "$prefix"/lib*/cmake/dyra/dyraConfig.cmake >/dev/null || fail "install did not write dyraConfig.cmake"

cmake -S "$source/examples/consumer" -B "$scratch/consumer" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_BUILD_TYPE=Release >"$scratch/configure.log" || { cat "$scratch/configure.log"; fail "configure failed"; }
cmake --build "$scratch/consumer" >"$scratch/build.log" 2>&1 || { cat "$scratch/build.log"; fail "build failed"; }

[[ -x "$scratch/consumer/elbow_gamma_all" ]] || fail "find_package(dyra) without COMPONENTS gave no dyra::dyra"
cmake -S "$source/examples/consumer" -B "$scratch/consumer_core" -DCMAKE_PREFIX_PATH="$prefix" \
  -DDYRA_CONSUMER_COMPONENTS=core >"$scratch/configure_core.log" ||
  { cat "$scratch/configure_core.log"; fail "configure with COMPONENTS core failed"; }

# The consumer compiled against the installed headers, not the source tree's.
cmake --build "$scratch/consumer" --target clean >/dev/null
cmake --build "$scratch/consumer" -v 2>&1 | grep -E '(c\+\+|g\+\+).* -c ' >"$scratch/compile.txt"
grep -q -- "$prefix/include" "$scratch/compile.txt" || fail "the consumer did not compile against $prefix/include"
if grep -q -- "$source/include" "$scratch/compile.txt"; then fail "the consumer compiled against the source tree"; fi
# Shared modules: both programs load the installed ones, and the consumer the core alone. (A static
# core links alone or not at all: the link above is that check.)
if ls "$prefix"/lib*/libdyra_core.so >/dev/null 2>&1; then
  for exe in "$scratch/consumer/elbow_gamma" "$prefix/bin/dyra"; do
    libs=$(ldd "$exe" | grep libdyra_ || true)
    [[ -n "$libs" ]] || fail "$exe links no dyra library"
    if grep -v -F "$prefix/" <<<"$libs"; then fail "$exe loads dyra libraries from outside $prefix"; fi
  done
  if ldd "$scratch/consumer/elbow_gamma" | grep -E 'libdyra_(search|robot|io|mpi)'; then
    fail "the consumer pulled in more than dyra::core"
  fi
fi

samples=3000
ours=$("$scratch/consumer/elbow_gamma" $samples | awk '$1 == "gamma_hat" {print $2}')
all=$("$scratch/consumer/elbow_gamma_all" $samples | awk '$1 == "gamma_hat" {print $2}')
[[ "$all" == "$ours" ]] || fail "gamma_hat differs: dyra::core $ours, dyra::dyra '$all'"
json=$("$prefix/bin/dyra" gamma --config "$source/configs/elbow_aid.toml" --samples $samples --json)
theirs=$(sed -n 's/.*"gamma_hat": *\([^,}]*\).*/\1/p' <<<"$json")
[[ -n "$ours" && -n "$theirs" ]] || fail "no gamma_hat (consumer: '$ours', dyra: '$theirs')"
awk -v a="$ours" -v b="$theirs" 'BEGIN { exit !(a + 0 == b + 0) }' ||
  fail "gamma_hat differs: consumer $ours, dyra gamma $theirs"
echo "consumer.sh: installed package OK, gamma_hat $ours from both"

if [[ -n "$python" ]]; then
  module=$(ls "$prefix"/lib*/python3/dist-packages/dyra*.so 2>/dev/null | head -1)
  [[ -n "$module" ]] || fail "install did not write the Python module"
  from_python=$(cd "$scratch" && PYTHONPATH=$(dirname "$module") "$python" -c "
import dyra, sys
assert dyra.__file__.startswith('$prefix'), dyra.__file__
print(repr(dyra.gamma(dyra.load_config('$source/configs/elbow_aid.toml'), samples=$samples)['gamma_hat']))")
  awk -v a="$from_python" -v b="$theirs" 'BEGIN { exit !(a + 0 == b + 0) }' ||
    fail "gamma_hat differs: installed Python module $from_python, dyra gamma $theirs"
  echo "consumer.sh: installed Python module OK, gamma_hat $from_python"
fi
