#!/usr/bin/env bash
# Model -> bounds -> config -> gamma bracket, for the planar elbow (the six inner loops of Table C1)
# and the P560 with its uncertain payload. Writes, per case, the bounds JSON, the emitted config and
# the bracket JSON into OUT_DIR, and results/bounds/summary.csv (tidy: one row per case).
# Usage: scripts/bounds_pipeline.sh [BUILD_DIR] [OUT_DIR]
# DYRA_PIPELINE_CASES="regex" reruns only the cases whose whole name matches (the summary is then
# rebuilt from every case's files in OUT_DIR), e.g. DYRA_PIPELINE_CASES='elbow_.*_proven'.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
out="${2:-results/bounds}"
mkdir -p "$out"
dyra="$build/dyra"

run_case() {  # name, bracket samples, bounds arguments...
  local name="$1" samples="$2"
  shift 2
  if [[ -n "${DYRA_PIPELINE_CASES:-}" && ! "$name" =~ ^(${DYRA_PIPELINE_CASES})$ ]]; then return 0; fi
  echo "== $name"
  "$dyra" bounds "$@" --json --force --emit-config "$out/$name.toml" --plot "$out/$name.png" > "$out/$name.bounds.json"
  "$dyra" gamma --bracket --config "$out/$name.toml" --samples "$samples" --json > "$out/$name.bracket.json"
}

# The tightest majorant of ||n_tilde||, then M_u in (B3); the cases named _minv use dyra's default.
for loop in PFL SID DS GC NID; do
  run_case "elbow_$loop" 92099 --model models/elbow.toml --estimate "$loop" --psi-method tightest
done
run_case elbow_AID 92099 --model models/elbow.toml --estimate AID:models/elbow_aid_estimate.toml --psi-method tightest
# alpha_Psi from ||M^-1 n_tilde|| itself (no M_u step).
for loop in SID DS; do
  run_case "elbow_${loop}_minv" 92099 --model models/elbow.toml --estimate "$loop" --psi-method tightest-minv
done
run_case elbow_AID_minv 92099 --model models/elbow.toml --estimate AID:models/elbow_aid_estimate.toml \
  --psi-method tightest-minv
# Proven radii where the branch-and-bound closes to its 1 % gap (README, "Proven bounds"): the
# certified ||Q|| of these rows holds end to end.
for loop in SID GC; do
  run_case "elbow_${loop}_minv_proven" 92099 --model models/elbow.toml --estimate "$loop" --psi-method tightest-minv \
    --proven on
done
run_case elbow_AID_minv_proven 92099 --model models/elbow.toml --estimate AID:models/elbow_aid_estimate.toml \
  --psi-method tightest-minv --proven on
# Table C1's own construction of alpha_Psi (see README): v_max = 9.8 reproduces its column.
for loop in SID DS; do
  run_case "elbow_${loop}_table_c1" 92099 --model models/elbow.toml --estimate "$loop" --psi-method table-c1 --vmax 9.8
done
run_case elbow_AID_table_c1 92099 --model models/elbow.toml --estimate AID:models/elbow_aid_estimate.toml \
  --psi-method table-c1 --vmax 9.8
# The P560 of section 5.2: the paper's structure (w_Psi on joints 1-3, q'_1..3 in x), and all joints.
run_case p560_paper_structure 10000 --model models/p560.toml --estimate payload:min=0.5,max=1.5 \
  --psi-joints 1,2,3 --psi-velocities 1,2,3 --kp 900 --kd 60 --psi-method tightest
run_case p560_all_joints 10000 --model models/p560.toml --estimate payload:min=0.5,max=1.5 --kp 900 --kd 60 \
  --psi-method tightest
run_case p560_all_joints_minv 10000 --model models/p560.toml --estimate payload:min=0.5,max=1.5 --kp 900 --kd 60 \
  --psi-method tightest-minv
# The gallery: a UR5 and a Panda from their published descriptions (models/*.urdf) with the overlays
# that add the armature URDF cannot carry; payloads as a user would give them, the default psi method.
run_case ur5_payload 10000 --model models/ur5_overlay.toml --estimate payload:min=0,max=0.5,offset=0.05 \
  --kp 900 --kd 60
run_case panda_payload 10000 --model models/panda_overlay.toml --estimate payload:min=0,max=1,offset=0.21 \
  --kp 900 --kd 60
# MJCF arms from MuJoCo Menagerie (models/*.xml, read by MuJoCo) with overlays for their velocity limits.
run_case iiwa14_payload 10000 --model models/iiwa14_overlay.toml --estimate payload:min=0,max=0.5,offset=0.145 \
  --kp 900 --kd 60
run_case gen3_payload 10000 --model models/gen3_overlay.toml --estimate payload:min=0,max=0.5,offset=-0.12 \
  --kp 900 --kd 60
run_case ur5e_payload 10000 --model models/ur5e_overlay.toml --estimate payload:min=0,max=0.5,offset=0.05 \
  --kp 900 --kd 60
# Menagerie's Panda, the same arm as panda_payload's URDF: the same bounds.
run_case panda_menagerie_payload 10000 --model models/panda_menagerie_overlay.toml \
  --estimate payload:min=0,max=1,offset=0.21 --kp 900 --kd 60
# Along the section 5.2 task trajectory only (as the paper's step 2 obtains its numbers).
run_case p560_trajectory 10000 --model models/p560.toml --estimate payload:min=0.5,max=1.5 \
  --psi-joints 1,2,3 --psi-velocities 1,2,3 --kp 900 --kd 60 --trajectory models/p560_trajectory.toml \
  --psi-method tightest

python3 - "$out" <<'PY'
import csv, json, os, sys
out = sys.argv[1]
rows = []
for name in sorted(f[:-len(".bounds.json")] for f in os.listdir(out) if f.endswith(".bounds.json")):
    b = json.load(open(os.path.join(out, name + ".bounds.json")))
    g = json.load(open(os.path.join(out, name + ".bracket.json")))
    radii = b.get("radii_source", "searched")
    if radii == "proven":  # the emitted config carries the proven values
        p = b["proven"]
        bound = [p["alpha_M"]["proven"], p["M_u"]["proven"], p["tightest_minv"]["alpha0"],
                 p["tightest_minv"]["alpha1"], p["alpha_Psi"]]
    else:
        bound = [b["alpha_M"]["value"], b["M_u"]["value"], b["alpha0"], b["alpha1"], b["alpha_Psi"]]
    rows.append([name, b["estimate"], b["psi_method"], b["v_max"], radii] + bound +
                [g.get("gamma_lower"), g.get("gamma_hat"), g.get("gamma_upper"), g.get("q_bound_certified"),
                 b["version"]])
header = ["case", "estimate", "psi_method", "v_max", "radii", "alpha_M", "M_u", "alpha0", "alpha1", "alpha_Psi",
          "gamma_lower", "gamma_hat", "gamma_upper", "q_bound_certified", "version"]
tmp = os.path.join(out, "summary.csv.tmp")
with open(tmp, "w", newline="") as f:  # quoted where a field holds a comma (payload:min=..,max=..)
    w = csv.writer(f, lineterminator="\n")
    w.writerow(header)
    for r in rows:
        w.writerow(str(v) for v in r)
os.replace(tmp, os.path.join(out, "summary.csv"))
for r in rows:
    print(f"{r[0]:<28} {r[4]:<8} alpha_M {r[5]:<10.6g} alpha_Psi {r[9]:<10.6g} gamma_upper {str(r[12]):<14} ||Q|| < {r[13]}")
PY
