#!/usr/bin/env bash
# cpack -G DEB on the build tree, then checks the package: its dependencies come from the libraries
# it links, it holds the CMake package, and the dyra it unpacks runs (`dyra --version` names this
# build's version).
#   deb.sh BUILD_DIR SCRATCH_DIR
set -euo pipefail
build=$1 scratch=$2
fail() { echo "deb.sh: $*" >&2; exit 1; }
rm -rf "$scratch"
mkdir -p "$scratch"
cpack -G DEB --config "$build/CPackConfig.cmake" -B "$scratch" >"$scratch/cpack.log" 2>&1 ||
  { cat "$scratch/cpack.log"; fail "cpack failed"; }
deb=$(ls "$scratch"/dyra_*.deb 2>/dev/null | head -1)
[[ -n "$deb" ]] || fail "cpack wrote no .deb"
depends=$(dpkg-deb -f "$deb" Depends)
for needed in libtbb libnlopt liborocos-kdl liburdfdom; do
  grep -q "$needed" <<<"$depends" || fail "Depends lacks $needed: $depends"
done
dpkg-deb -c "$deb" >"$scratch/contents.txt"
for f in usr/bin/dyra cmake/dyra/dyraConfig.cmake include/dyra/core/montecarlo.hpp libdyra_core; do
  grep -q -F "$f" "$scratch/contents.txt" || fail "the package has no $f"
done
dpkg-deb -x "$deb" "$scratch/root"
version=$("$scratch/root/usr/bin/dyra" --version)
expected=$("$build/dyra" --version)
[[ "$version" == "$expected" ]] || fail "unpacked dyra --version says '$version', the build '$expected'"
echo "deb.sh: $(basename "$deb") OK ($version)"
