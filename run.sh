#!/usr/bin/env bash
# Installs, builds and runs dyra's main job: the six Table C1 inner loops at gains (43), p = 0.9999,
# delta = 1e-4 (92 099 samples each): gamma_hat with the bracket around it (gamma_lower, gamma_upper,
# the certified ||Q|| bound). Writes results/table_c1.csv. Builds only the dyra program; ./test.sh
# builds the rest.
#   ./run.sh                 the Table C1 job
#   ./run.sh figures         the paper's Figures 6-9 (results/fig*.csv and .png), resumable
#   ./run.sh design          Q designed inside the certified set: the P560, its Pareto study, the elbow;
#                            the elbow and the P560 also in continuous time, linear and network Q
#                            (results/design_*)
#   ./run.sh bounds          alpha_M, alpha_Psi from the robot models (Table C1, P560) and the configs
#                            they give (results/bounds/), then gamma --bracket on each
#   ./run.sh gamma ...       any other arguments go to the dyra binary
set -euo pipefail
cd "$(dirname "$0")"
DYRA_BUILD_TARGETS=dyra_cli scripts/bootstrap.sh build
mkdir -p results
if (($# == 0)); then
  ./build/dyra table configs/elbow_{pfl,aid,sid,ds,gc,nid}.toml --bracket --out results/table_c1.csv --force
  echo "wrote results/table_c1.csv"
elif [[ "$1" == "figures" ]]; then
  # The paper's Figures 6-8 at p = 0.9999, delta = 1e-4. Each sweep resumes where it stopped, so an
  # interrupted run picks up on the next call. Pass further options (e.g. --threads 8) after "figures".
  shift
  for fig in fig6a fig6b fig7 fig7_certified fig8_aid fig8_sid fig8_ds; do
    echo "== $fig"
    ./build/dyra sweep --config "configs/$fig.toml" --out "results/$fig.csv" --resume "$@"
    ./build/dyra plot "results/$fig.csv" --out "results/$fig.png" --force
  done
  # Figure 9: closed-loop simulations of K(Q) with random Q (P560: the paper's gamma_hat, dyra's
  # certified gamma for the paper's structure and for the tightest-minv bounds; the planar elbow).
  # A finished study is kept (delete its CSV to rerun it); an interrupted one resumes from its .partial.
  for study in fig9 fig9_certified fig9_certified_minv fig9_elbow; do
    echo "== $study"
    if [[ -f "results/$study.csv" ]]; then echo "results/$study.csv exists; kept"; continue; fi
    ./build/dyra qstudy --config "configs/$study.toml" --out "results/$study.csv" --plot "results/$study.png" \
      --best-q "results/${study}_best_q.toml" --json --force --resume "$@" > "results/$study.json"
  done
elif [[ "$1" == "design" ]]; then
  # Step 5 designed (configs/design_*.toml): each writes its Q file, CSV and JSON (the Pareto study
  # also its plot). About 35 minutes on 2 cores (the two P560 designs in continuous time, 6 each).
  shift
  ./build/dyra design --config configs/design_p560.toml --out-q results/design_p560_q.toml \
    --out results/design_p560.csv --json --force "$@" > results/design_p560.json
  ./build/dyra design --config configs/design_pareto.toml --out results/design_pareto.csv \
    --plot results/design_pareto.png --json --force "$@" > results/design_pareto.json
  ./build/dyra design --config configs/design_elbow.toml --out-q results/design_elbow_q.toml \
    --out results/design_elbow.csv --json --force "$@" > results/design_elbow.json
  # The elbow in continuous time, linear and network Q (the network is compared with the linear one).
  ./build/dyra design --config configs/design_elbow_continuous.toml --out-q results/design_elbow_continuous_q.toml \
    --out results/design_elbow_continuous.csv --json --force "$@" > results/design_elbow_continuous.json
  ./build/dyra design --config configs/design_elbow_network.toml --out-q results/design_elbow_network_q.toml \
    --out results/design_elbow_network.csv --json --force "$@" > results/design_elbow_network.json
  ./build/dyra design --config configs/design_p560_continuous.toml --out-q results/design_p560_continuous_q.toml \
    --out results/design_p560_continuous.csv --json --force "$@" > results/design_p560_continuous.json
  ./build/dyra design --config configs/design_p560_network.toml --out-q results/design_p560_network_q.toml \
    --out results/design_p560_network.csv --json --force "$@" > results/design_p560_network.json
  echo "wrote results/design_*"
elif [[ "$1" == "bounds" ]]; then
  scripts/bounds_pipeline.sh build results/bounds
else
  ./build/dyra "$@"
fi
