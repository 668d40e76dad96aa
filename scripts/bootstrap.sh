#!/usr/bin/env bash
# Installs the Debian packages dyra needs (only the missing ones) and builds into $1 (default build/).
# Usage: scripts/bootstrap.sh [BUILD_DIR] [extra cmake args...]
# DYRA_BUILD_TARGETS="t1 t2" builds only those targets (./run.sh builds only the dyra program).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build git pkg-config gfortran
  libeigen3-dev libnlopt-dev libnlopt-cxx-dev libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libfmt-dev
  libtbb-dev librandom123-dev libgtest-dev libgmock-dev libbenchmark-dev
  libslicot-dev liblapack-dev libblas-dev gnuplot-nox
  libopenmpi-dev openmpi-bin
  liborocos-kdl-dev liburdfdom-dev libboost-dev libmpfr-dev libmujoco-dev
  pybind11-dev python3-numpy python3-dev
)
# Extra packages for one job (scripts/fuzz.sh asks for clang and its libFuzzer runtime).
read -r -a extra <<<"${DYRA_EXTRA_PACKAGES:-}"
packages+=("${extra[@]}")
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "dyra: installing ${missing[*]}" >&2
  SUDO=""
  [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

build_dir="${1:-build}"
shift || true
# Ninja for a new build directory: it starts a module's files while the modules it links to are
# still compiling (Make waits for each library), which keeps two cores busy with unity batches. A
# directory configured before keeps its generator.
generator=()
[[ -f "$build_dir/CMakeCache.txt" ]] || generator=(-G Ninja)
cmake -S . -B "$build_dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DDYRA_BUILD_TESTS=ON -DDYRA_BUILD_BENCH=ON "$@" >/dev/null
read -r -a targets <<<"${DYRA_BUILD_TARGETS:-}"
if ((${#targets[@]})); then
  cmake --build "$build_dir" -j"$(nproc)" --target "${targets[@]}"
else
  cmake --build "$build_dir" -j"$(nproc)"
fi
