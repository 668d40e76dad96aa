#!/usr/bin/env bash
# dyra::core depends on Eigen, TBB and Random123 only (and fmt and Boost's headers, privately). Checks that no core
# source includes, directly or through any header, KDL, urdfdom, toml++, NLopt or MPI, nor a
# header of another dyra module (public or internal), and that the core library does not link
# those libraries.
#   core_boundary.sh CXX CORE_LIBRARY SOURCE_DIR EIGEN_INCLUDE_DIR OTHER_MODULE_HEADERS_REGEX SOURCE...
set -euo pipefail
cxx=$1 library=$2 source=$3 eigen=$4 other_modules=$5
shift 5
forbidden='/kdl/|urdf|console_bridge|toml\+\+|nlopt|/mpi\.h|openmpi'
status=0
for file in "$@"; do
  [[ "$file" == *.cpp ]] || continue
  deps=$("$cxx" -std=c++20 -M -I"$source/include" -I"$source/src" -I"$eigen" "$file")
  if hits=$(tr ' \\' '\n\n' <<<"$deps" | grep -E "$forbidden"); then
    echo "core_boundary.sh: $file includes $(tr '\n' ' ' <<<"$hits")" >&2
    status=1
  fi
  if hits=$(tr ' \\' '\n\n' <<<"$deps" | grep -E "$other_modules"); then
    echo "core_boundary.sh: $file includes another module's header: $(tr '\n' ' ' <<<"$hits")" >&2
    status=1
  fi
done
# What the library needs from outside: the shared libraries it names (shared build), and the
# symbols it leaves undefined (either build).
if [[ "$library" == *.so* ]] && needed=$(readelf -d "$library" | grep NEEDED | grep -E "$forbidden"); then
  echo "core_boundary.sh: $library links $needed" >&2
  status=1
fi
if symbols=$(nm -C --undefined-only "$library" | grep -E 'nlopt|KDL::|toml::|urdf|console_bridge|MPI_' | sort -u); then
  echo "core_boundary.sh: $library uses $(head -5 <<<"$symbols" | tr '\n' ';')" >&2
  status=1
fi
((status == 0)) && echo "core_boundary.sh: the core sources and $(basename "$library") stay inside the core"
exit $status
