#!/usr/bin/env bash
# Installs, builds and runs dyra's main job: gamma_hat for the six Table C1 inner loops at gains (43),
# p = 0.9999, delta = 1e-4 (92 099 samples each). Writes results/table_c1.csv.
set -euo pipefail
cd "$(dirname "$0")"
scripts/bootstrap.sh build
mkdir -p results
if (($# == 0)); then
  ./build/dyra table configs/elbow_{pfl,aid,sid,ds,gc,nid}.toml --out results/table_c1.csv
  echo "wrote results/table_c1.csv"
else
  ./build/dyra "$@"
fi
