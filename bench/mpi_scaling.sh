#!/usr/bin/env bash
# MPI scaling of dyra sweep: a 32-point grid (AID region, 20 000 samples per point), run as
#   one process without MPI, mpirun -np 1, and mpirun -np 2, one thread per rank each time.
# Prints the wall times, the throughput ratio (target >= 1.8x) and the MPI layer's overhead on one
# rank (target <= 2 %), and checks that every row equals the single-process one.
# Needs a build with DYRA_WITH_MPI (./run.sh builds it when Open MPI is installed).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${DYRA_BUILD_DIR:-build}
samples=${1:-20000}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/grid.toml" <<TOML
[model]
name = "mpi scaling"
dof = 2
[uncertainty]
alpha_M = 0.2523
alpha_Psi = 9.092
[controller]
Kp = 1000.0
Kd = 63.3
[sampling]
samples = $samples
[[sweep.axis]]
key = "uncertainty.alpha_M"
from = 0.05
to = 0.5
steps = 8
[[sweep.axis]]
key = "uncertainty.alpha_Psi"
from = 1
to = 30
steps = 4
TOML
mpi=(mpirun --oversubscribe)
[[ $(id -u) -eq 0 ]] && mpi+=(--allow-run-as-root)
wall() { local start end; start=$(date +%s.%N); "$@" > /dev/null; end=$(date +%s.%N); echo "$end - $start" | bc -l; }
t_plain=$(wall "$build/dyra" sweep --config "$tmp/grid.toml" --out "$tmp/plain.csv" --quiet --threads 1)
t_one=$(wall "${mpi[@]}" -np 1 "$build/dyra" sweep --config "$tmp/grid.toml" --out "$tmp/one.csv" --quiet --threads 1)
t_two=$(wall "${mpi[@]}" -np 2 "$build/dyra" sweep --config "$tmp/grid.toml" --out "$tmp/two.csv" --quiet --threads 1)
rows() { grep -v '^#' "$1" | awk -F, 'NR > 1 { NF--; print }' OFS=,; }
same=yes
cmp -s <(rows "$tmp/plain.csv") <(rows "$tmp/two.csv") || same=NO
cmp -s <(rows "$tmp/plain.csv") <(rows "$tmp/one.csv") || same=NO
printf 'points 32, samples %s per point, 1 thread per rank\n' "$samples"
printf '  no MPI          %8.2f s\n' "$t_plain"
printf '  mpirun -np 1    %8.2f s   overhead %+.1f %%\n' "$t_one" "$(echo "100 * ($t_one - $t_plain) / $t_plain" | bc -l)"
printf '  mpirun -np 2    %8.2f s   speedup vs -np 1 %.2fx, vs no MPI %.2fx\n' "$t_two" \
  "$(echo "$t_one / $t_two" | bc -l)" "$(echo "$t_plain / $t_two" | bc -l)"
printf '  rows identical to the single process (seconds column aside): %s\n' "$same"
