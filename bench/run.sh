#!/usr/bin/env bash
# End-to-end benchmark: dyra gamma at 92 099 samples for elbow_aid, elbow_sid and p560 (2 threads),
# dyra refine (elbow, P560) and dyra margin (elbow), dyra's H-infinity norm against SLICOT AB13DD,
# and the Google Benchmark micro suite.
# Writes results/bench.json (machine-readable, with the git revision) and prints a table.
#   bench/run.sh           full run (a few minutes)
#   bench/run.sh --quick   smoke version (well under 60 s): fewer samples and systems, no micro suite
#   bench/run.sh --check   ratios that do not depend on the machine's speed (certified vs reference
#                          engine, 1 vs 2 threads, dyra's H-infinity vs AB13DD) against the floors in
#                          bench/thresholds.toml; exits 1 below a floor. Writes build/bench_check.json
#                          (Google Benchmark's JSON shape). About a minute; .ci/run runs it.
# Needs a built tree (./run.sh or ./test.sh builds build/).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${DYRA_BUILD_DIR:-build}
quick=0
[[ "${1:-}" == "--quick" ]] && quick=1
for exe in "$build/dyra" "$build/bench/compare_slicot" "$build/bench/dyra_micro"; do
  [[ -x "$exe" ]] || { echo "bench/run.sh: $exe not found; build first (./test.sh builds them)" >&2; exit 2; }
done
if [[ "${1:-}" == "--check" ]]; then
  exec python3 bench/check.py "$build" "${DYRA_BENCH_CHECK_OUT:-$build/bench_check.json}"
fi
samples=92099
systems=2500
if ((quick)); then samples=9206; systems=100; fi
threads=2
out=results/bench.json
mkdir -p results
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

for config in elbow_aid elbow_sid p560; do
  /usr/bin/time -f '%M' -o "$tmp/$config.rss" \
    "$build/dyra" gamma --config "configs/$config.toml" --samples "$samples" --threads "$threads" --json \
    > "$tmp/$config.json"
done
# Worst-case refinement and margins (issue targets: refine elbow <= 3 s, P560 <= 30 s, margin <= 30 s).
refine_samples=()
((quick)) && refine_samples=(--samples "$samples")
"$build/dyra" refine --config configs/elbow_aid.toml --threads "$threads" --json "${refine_samples[@]}" \
  > "$tmp/refine_elbow.json"
"$build/dyra" refine --config configs/p560.toml --threads "$threads" --json > "$tmp/refine_p560.json"
"$build/dyra" margin --config configs/elbow_aid.toml --set uncertainty.alpha_Psi=0 --axis uncertainty.alpha_M \
  --threads "$threads" --json > "$tmp/margin_elbow.json"
# Certified upper bounds (targets: elbow <= 0.5 s, P560 <= 10 s; the P560 at 0.9 x its bounds, where a
# certificate exists: at the paper's bounds there is none and the answer takes 0.02 s).
"$build/dyra" certify --config configs/elbow_aid.toml --json > "$tmp/certify_elbow.json"
"$build/dyra" certify --config configs/p560.toml --set uncertainty.alpha_M=0.30942 --set uncertainty.alpha_Psi=35.6643 \
  --json > "$tmp/certify_p560.json"
# Bounds from robot models (targets, ours: elbow <= 2 s, P560 <= 30 s; one thread).
"$build/dyra" bounds --model models/elbow.toml --estimate AID:models/elbow_aid_estimate.toml --json \
  > "$tmp/bounds_elbow.json"
"$build/dyra" bounds --model models/p560.toml --estimate payload:min=0.5,max=1.5 --psi-joints 1,2,3 \
  --psi-velocities 1,2,3 --json > "$tmp/bounds_p560.json"
# Step 5 (targets: one P560 10-s simulation <= 0.2 s on one core; the 1 000-run Figure 9 <= 3 min on
# 2 cores; peak memory <= 200 MiB). The quick run simulates 2 runs per threshold instead of 50.
/usr/bin/time -f '%M' -o "$tmp/simulate_p560.rss" \
  "$build/dyra" simulate --config configs/p560.toml --model models/p560.toml --estimate payload:min=0.5,max=1.5 \
  --trajectory models/p560_trajectory.toml --json > "$tmp/simulate_p560.json"
# A network Q against a linear one on the same loop (target: the elbow's 10-s simulation with the
# network design's Q <= 3x the continuous linear design's time; the fastest of 5 runs each).
elbow_run=(--config configs/elbow_aid.toml --model models/elbow.toml --estimate AID:models/elbow_aid_estimate.toml
  --trajectory models/elbow_trajectory_c.toml --duration 10 --json)
for k in 1 2 3 4 5; do
  "$build/dyra" simulate "${elbow_run[@]}" --q results/design_elbow_network_q.toml > "$tmp/simulate_elbow_network_$k.json"
  "$build/dyra" simulate "${elbow_run[@]}" --q results/design_elbow_continuous_q.toml --continuous-controller \
    > "$tmp/simulate_elbow_linear_$k.json"
done
study=configs/fig9.toml
if ((quick)); then
  sed 's/^runs_per_threshold = 50/runs_per_threshold = 2/' configs/fig9.toml > "$tmp/fig9_quick.toml"
  study="$tmp/fig9_quick.toml"
fi
/usr/bin/time -f '%M' -o "$tmp/qstudy_fig9.rss" \
  "$build/dyra" qstudy --config "$study" --threads "$threads" --quiet --json > "$tmp/qstudy_fig9.json"
# Designing Q (target: the P560 design of configs/design_p560.toml <= 10 min on 2 cores; the quick run
# stops after 30 evaluations).
design_budget=()
((quick)) && design_budget=(--budget 30)
/usr/bin/time -f '%M' -o "$tmp/design_p560.rss" \
  "$build/dyra" design --config configs/design_p560.toml --threads "$threads" --quiet --json "${design_budget[@]}" \
  > "$tmp/design_p560.json"
# Designing a network Q (target: configs/design_elbow_network.toml <= 10 min on 2 cores).
/usr/bin/time -f '%M' -o "$tmp/design_elbow_network.rss" \
  "$build/dyra" design --config configs/design_elbow_network.toml --threads "$threads" --quiet --json \
  "${design_budget[@]}" > "$tmp/design_elbow_network.json"
"$build/bench/compare_slicot" --systems-per-size "$systems" --json "$tmp/slicot.json" > "$tmp/slicot.txt"
if ((!quick)); then
  "$build/bench/dyra_micro" --benchmark_min_time=0.2 --benchmark_format=json > "$tmp/micro.json" 2>/dev/null
else
  echo '{}' > "$tmp/micro.json"
fi

revision=$(git rev-parse --short=12 HEAD 2>/dev/null || echo unknown)
git diff --quiet 2>/dev/null || revision="$revision-dirty"
python3 - "$tmp" "$out" "$revision" "$quick" "$samples" "$threads" <<'PY'
import json, sys, datetime, os
tmp, out, revision, quick, samples, threads = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4] == "1", int(sys.argv[5]), int(sys.argv[6])
targets = {"elbow_aid": 1.0, "elbow_sid": 1.5, "p560": 10.0}
runs = []
for config in ["elbow_aid", "elbow_sid", "p560"]:
    j = json.load(open(os.path.join(tmp, config + ".json")))
    rss_kib = int(open(os.path.join(tmp, config + ".rss")).read().split()[-1])
    stable = j["samples_checked"] - j["unstable"]
    decided = j["certified"] + j["norms_computed"]
    runs.append({
        "config": config, "samples": j["samples"], "threads": j["threads"], "seconds": j["seconds"],
        "samples_per_second": j["samples"] / j["seconds"], "gamma_hat": j["gamma_hat"],
        "unstable": j["unstable"], "records": j["norms_computed"],
        "certified": j["certified"],
        "certificate_hit_rate": (j["certified"] / decided) if decided else None,
        "peak_rss_mib": rss_kib / 1024.0, "target_seconds": targets[config] * samples / 92099,
        "version": j["version"],
    })
worst_case = []
for name, target in [("refine_elbow", 3.0), ("refine_p560", 30.0), ("margin_elbow", 30.0),
                     ("certify_elbow", 0.5), ("certify_p560", 10.0), ("bounds_elbow", 2.0),
                     ("bounds_p560", 30.0)]:
    j = json.load(open(os.path.join(tmp, name + ".json")))
    value = j.get("gamma_lower", j.get("upper", j.get("gamma_upper", j.get("alpha_Psi"))))
    worst_case.append({"run": name, "seconds": j["seconds"], "target_seconds": target,
                       "evaluations": j["evaluations"], "result": value,
                       "destabilizing": j.get("destabilizing", None)})
simulation = []
for name, target, key in [("simulate_p560", 0.2, "error_l2"), ("qstudy_fig9", 180.0 if not quick else 180.0 * 40 / 1000, "runs")]:
    j = json.load(open(os.path.join(tmp, name + ".json")))
    rss_kib = int(open(os.path.join(tmp, name + ".rss")).read().split()[-1])
    simulation.append({"run": name, "seconds": j["seconds"], "target_seconds": target, "result": j[key],
                       "peak_rss_mib": rss_kib / 1024.0, "target_peak_rss_mib": 200.0,
                       "threads": j.get("threads", 1)})
d = json.load(open(os.path.join(tmp, "design_p560.json")))
rss_kib = int(open(os.path.join(tmp, "design_p560.rss")).read().split()[-1])
design = d["designs"][0]
simulation.append({"run": "design_p560", "seconds": design["seconds"],
                   # 10 min for the config's 1 500 evaluations, pro rata for the quick run's 30
                   "target_seconds": 600.0 * design["evaluations"] / 1500,
                   "result": design["improvement"], "peak_rss_mib": rss_kib / 1024.0, "target_peak_rss_mib": 200.0,
                   "threads": design["threads"]})
fastest = lambda name: min((json.load(open(os.path.join(tmp, f"{name}_{k}.json"))) for k in range(1, 6)),
                           key=lambda j: j["seconds"])
net, lin = fastest("simulate_elbow_network"), fastest("simulate_elbow_linear")
simulation.append({"run": "simulate_elbow_network", "seconds": net["seconds"], "target_seconds": 3.0 * lin["seconds"],
                   "result": net["error_l2"], "linear_seconds": lin["seconds"], "linear_result": lin["error_l2"],
                   "threads": 1})
d = json.load(open(os.path.join(tmp, "design_elbow_network.json")))
rss_kib = int(open(os.path.join(tmp, "design_elbow_network.rss")).read().split()[-1])
design = d["designs"][0]
simulation.append({"run": "design_elbow_network", "seconds": design["seconds"],
                   # 10 min for the config's 2 000 evaluations, pro rata for the quick run's 30
                   "target_seconds": 600.0 * design["evaluations"] / 2000,
                   "result": design["improvement"], "peak_rss_mib": rss_kib / 1024.0, "target_peak_rss_mib": 200.0,
                   "threads": design["threads"]})
slicot = json.load(open(os.path.join(tmp, "slicot.json")))
micro = json.load(open(os.path.join(tmp, "micro.json")))
report = {"revision": revision, "date": datetime.datetime.utcnow().strftime("%Y-%m-%dT%H:%M:%SZ"),
          "quick": quick, "machine": os.uname().nodename, "cores": os.cpu_count(),
          "gamma_runs": runs, "worst_case_runs": worst_case, "simulation_runs": simulation, "hinf_vs_slicot": slicot,
          # A benchmark that reported an error has no meaningful time: keep its message instead.
          "micro": [{"name": b["name"], "error": b["error_message"]} if b.get("error_occurred") else
                    {"name": b["name"], "real_time_ns": b["real_time"]} for b in micro.get("benchmarks", [])]}
tmp_out = out + ".tmp"
json.dump(report, open(tmp_out, "w"), indent=2)
os.replace(tmp_out, out)
print(f"dyra bench  revision {revision}  {'QUICK ' if quick else ''}{samples} samples, {threads} threads")
print(f"{'config':<10} {'wall s':>8} {'target s':>9} {'samples/s':>11} {'records':>8} {'cert. hit':>10} {'RSS MiB':>8} {'gamma_hat':>14}")
for r in runs:
    hit = f"{100 * r['certificate_hit_rate']:.3f}%" if r["certificate_hit_rate"] is not None else "-"
    g = r["gamma_hat"] if isinstance(r["gamma_hat"], str) else f"{r['gamma_hat']:.6g}"
    print(f"{r['config']:<10} {r['seconds']:>8.3f} {r['target_seconds']:>9.2f} {r['samples_per_second']:>11.0f} "
          f"{r['records']:>8} {hit:>10} {r['peak_rss_mib']:>8.1f} {g:>14}")
print()
print(f"{'run':<14} {'wall s':>8} {'target s':>9} {'evaluations':>12} {'result':>22}")
for r in worst_case:
    print(f"{r['run']:<14} {r['seconds']:>8.3f} {r['target_seconds']:>9.1f} {r['evaluations']:>12} {str(r['result']):>22}")
print()
print(f"{'run':<22} {'wall s':>8} {'target s':>9} {'RSS MiB':>8} {'result':>22}")
for r in simulation:
    rss = f"{r['peak_rss_mib']:>8.1f}" if "peak_rss_mib" in r else f"{'-':>8}"
    print(f"{r['run']:<22} {r['seconds']:>8.3f} {r['target_seconds']:>9.3f} {rss} {str(r['result']):>22}")
print()
print(f"{'states':>6} {'systems':>8} {'dyra err':>10} {'AB13DD err':>11} {'dyra us':>9} {'AB13DD us':>10} {'speedup':>8}")
for s in slicot:
    print(f"{s['states']:>6} {s['systems']:>8} {s['dyra_max_relative_error']:>10.2e} {s['ab13dd_max_relative_error']:>11.2e} "
          f"{s['dyra_us_per_system']:>9.1f} {s['ab13dd_us_per_system']:>10.1f} {s['speedup']:>7.2f}x")
print(f"\nwrote {out}")
PY
