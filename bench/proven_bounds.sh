#!/usr/bin/env bash
# Proven bounds against issue 35's targets (2 cores): every Table C1 inner loop of the planar elbow
# (tightest-minv, v_max 10) at a 0.1 % gap, the P560 with its uncertain payload at 1 %, and the
# gallery's UR5 and Panda (their overlays and payloads, as scripts/bounds_pipeline.sh) at 5 %, each
# `dyra bounds --proven on` with a box and a time budget per bound. Writes results/proven_bounds.csv
# (tidy: one row per case and bound: searched, proven, gap, the gap asked for, boxes, seconds,
# within the gap) and prints it. Targets: elbow <= 2 s; P560 <= 5 min; UR5, Panda <= 15 min each.
# Not part of .ci/run (it takes several minutes by design).
#   bench/proven_bounds.sh [BOXES] [SECONDS]   (defaults 200000 boxes, 120 s per bound)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${DYRA_BUILD_DIR:-build}
boxes=${1:-200000}
seconds=${2:-120}
[[ -x "$build/dyra" ]] || { echo "bench/proven_bounds.sh: $build/dyra not found; build first" >&2; exit 2; }
mkdir -p results
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run() {  # name, gap, bounds arguments...
  local name="$1" gap="$2"
  shift 2
  echo "$gap" > "$tmp/$name.gap"
  "$build/dyra" bounds "$@" --proven on --gap "$gap" --proven-boxes "$boxes" --proven-seconds "$seconds" --json \
    > "$tmp/$name.json"
}
for loop in PFL SID DS GC NID; do
  run "elbow_$loop" 0.001 --model models/elbow.toml --estimate "$loop" --psi-method tightest-minv --vmax 10
done
run elbow_AID 0.001 --model models/elbow.toml --estimate AID:models/elbow_aid_estimate.toml \
  --psi-method tightest-minv --vmax 10
run p560_payload 0.01 --model models/p560.toml --estimate payload:min=0.5,max=1.5 --psi-method tightest-minv
run ur5_payload 0.05 --model models/ur5_overlay.toml --estimate payload:min=0,max=0.5,offset=0.05 --kp 900 --kd 60
run panda_payload 0.05 --model models/panda_overlay.toml --estimate payload:min=0,max=1,offset=0.21 --kp 900 --kd 60
python3 - "$tmp" results/proven_bounds.csv <<'PY'
import json, os, sys
tmp, out = sys.argv[1], sys.argv[2]
rows = []
for name in sorted(f[:-5] for f in os.listdir(tmp) if f.endswith(".json")):
    d = json.load(open(os.path.join(tmp, name + ".json")))
    p = d["proven"]
    for bound, v in (("alpha_M", p["alpha_M"]), ("M_u", p["M_u"]), ("alpha_Psi", p["tightest_minv"]["alpha_Psi"])):
        rows.append([name, bound, v["searched"], v["proven"], v["gap"], float(open(os.path.join(tmp, name + ".gap")).read()), v["boxes"],
                     round(v["seconds"], 3), v["within_tolerance"], d["version"]])
header = ["case", "bound", "searched", "proven", "gap", "gap_asked", "boxes", "seconds", "within_gap", "version"]
with open(out + ".tmp", "w") as f:
    f.write(",".join(header) + "\n")
    for r in rows:
        f.write(",".join(str(x) for x in r) + "\n")
os.replace(out + ".tmp", out)
print(f"{'case':<14} {'bound':<10} {'searched':>12} {'proven':>12} {'gap':>9} {'asked':>6} {'boxes':>7} {'seconds':>8}")
num = lambda x, spec: format(x, spec) if isinstance(x, (int, float)) else str(x)  # inf comes as a string
for r in rows:
    print(f"{r[0]:<14} {r[1]:<10} {num(r[2], '>12.6g')} {num(r[3], '>12.6g')} {num(r[4], '>9.3g')} {r[5]:>6} {r[6]:>7} {r[7]:>8}")
PY
