#!/usr/bin/env python3
"""bench/run.sh --check: ratios that do not depend on the machine's speed, against the floors of
bench/thresholds.toml. Each ratio compares two runs made one after the other in this process, so a
slower or faster machine moves both. Writes Google Benchmark's JSON shape (the timings as
benchmarks, each checked ratio with its floor as counters) and exits 1 naming every ratio below its
floor. Usage: bench/check.py BUILD_DIR OUT_JSON"""
import datetime
import json
import os
import subprocess
import sys
import tomllib

build, out = sys.argv[1], sys.argv[2]
dyra = os.path.join(build, "dyra")
thresholds = tomllib.load(open("bench/thresholds.toml", "rb"))
benchmarks, failures = [], []


def run(args):
    result = subprocess.run([dyra] + args + ["--json"], capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(f"bench check: dyra {' '.join(args)} failed ({result.returncode}): {result.stderr.strip()}")
    return json.loads(result.stdout)


def timing(name, seconds, **counters):
    benchmarks.append({"name": name, "run_name": name, "run_type": "iteration", "repetitions": 1,
                       "repetition_index": 0, "threads": 1, "iterations": 1, "real_time": seconds,
                       "cpu_time": seconds, "time_unit": "s", **counters})


def check(name, ratio, floor, what):
    benchmarks.append({"name": name, "run_name": name, "run_type": "aggregate", "aggregate_name": "ratio",
                       "repetitions": 1, "threads": 1, "iterations": 1, "real_time": ratio, "cpu_time": ratio,
                       "time_unit": "s", "ratio": ratio, "floor": floor, "passed": int(ratio >= floor)})
    status = "ok" if ratio >= floor else "BELOW FLOOR"
    print(f"  {name:<44} {ratio:8.3f}  floor {floor:6.2f}  {status}  ({what})")
    if ratio < floor:
        failures.append(f"{name} = {ratio:.3f} < {floor} ({what}; bench/thresholds.toml)")


# 1. The certified engine against the reference engine (every norm computed): same samples, same
#    gamma_hat to the last digit, and the certified one faster by at least the floor.
cases = thresholds["certified_over_reference"]
engine_runs = {
    "elbow_aid": ["--config", "configs/elbow_aid.toml", "--samples", "92099"],
    "p560": ["--config", "configs/p560.toml", "--samples", "9206"],
    "fig8_aid_stiff": ["--config", "configs/fig8_aid.toml", "--set", "controller.Kp=10", "--set",
                       "controller.Kd=5000", "--samples", "9206"],
    "fig8_aid_slowest": ["--config", "configs/fig8_aid.toml", "--set", "controller.Kp=170.9975", "--set",
                         "controller.Kd=10000", "--samples", "9206"],
}
for name, args in engine_runs.items():
    # The fastest of up to two alternating pairs: the second only when the first falls below the floor
    # (on 2026-12-20 a neighbour on the virtual machine took p560's ratio to 2.77 once, reruns 4.07
    # and 4.11), so a quiet machine runs each case once.
    pairs = []
    for _ in range(2):
        pairs.append((run(["gamma"] + args + ["--threads", "2"]), run(["gamma"] + args + ["--threads", "2", "--reference"])))
        certified = min((c for c, _ in pairs), key=lambda r: r["seconds"])
        reference = min((r for _, r in pairs), key=lambda r: r["seconds"])
        if reference["seconds"] / certified["seconds"] >= cases[name]:
            break
    for c, r in pairs:
        if c["gamma_hat"] != r["gamma_hat"] or c["unstable"] != r["unstable"]:
            failures.append(f"{name}: the certified engine gives gamma_hat {c['gamma_hat']}, the reference "
                            f"{r['gamma_hat']} (they must be equal)")
    timing(f"gamma/{name}/certified", certified["seconds"], samples=certified["samples"])
    timing(f"gamma/{name}/reference", reference["seconds"], samples=reference["samples"])
    check(f"certified_over_reference/{name}", reference["seconds"] / certified["seconds"], cases[name],
          "reference seconds / certified seconds")

# 2. Two threads against one on the same run (the samples and the answer are the same). The fastest
#    of three alternating runs each: on a virtual machine a neighbour can take the second core for a
#    second, which one run would count as a lost thread.
elbow = ["gamma", "--config", "configs/elbow_aid.toml", "--samples", "92099"]
runs = {1: [], 2: []}
for _ in range(3):
    for threads in (1, 2):
        runs[threads].append(run(elbow + ["--threads", str(threads)]))
one, two = (min(runs[t], key=lambda r: r["seconds"]) for t in (1, 2))
if len({r["gamma_hat"] for r in runs[1] + runs[2]}) != 1:
    failures.append(f"threads: gamma_hat differs between 1 and 2 threads: {[r['gamma_hat'] for r in runs[1]]} on 1, "
                    f"{[r['gamma_hat'] for r in runs[2]]} on 2 (must be equal)")
timing("gamma/elbow_aid/threads_1", one["seconds"])
timing("gamma/elbow_aid/threads_2", two["seconds"])
if (os.cpu_count() or 1) >= 2:
    check("threads/elbow_aid_1_over_2", one["seconds"] / two["seconds"], thresholds["threads"]["elbow_aid_1_over_2"],
          "1-thread seconds / 2-thread seconds")
else:
    print("  threads/elbow_aid_1_over_2: one core only, not checked")

# 3. dyra's H-infinity norm against SLICOT AB13DD on the same random systems (compare_slicot).
slicot_json = out + ".slicot.json"
subprocess.run([os.path.join(build, "bench", "compare_slicot"), "--systems-per-size",
                str(thresholds["hinf_over_ab13dd"]["systems_per_size"]), "--json", slicot_json],
               check=True, capture_output=True)
rows = json.load(open(slicot_json))
os.remove(slicot_json)
for row in rows:
    key = f"states_{row['states']}"
    timing(f"hinf/dyra/{row['states']}", row["dyra_us_per_system"] * 1e-6)
    timing(f"hinf/ab13dd/{row['states']}", row["ab13dd_us_per_system"] * 1e-6)
    if key in thresholds["hinf_over_ab13dd"]:
        check(f"hinf_over_ab13dd/{key}", row["speedup"], thresholds["hinf_over_ab13dd"][key],
              "AB13DD seconds / dyra seconds")

revision = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], capture_output=True, text=True).stdout.strip()
report = {"context": {"date": datetime.datetime.utcnow().strftime("%Y-%m-%dT%H:%M:%SZ"),
                      "host_name": os.uname().nodename, "executable": dyra, "num_cpus": os.cpu_count(),
                      "library_build_type": "release", "dyra_revision": revision or "unknown",
                      "thresholds": "bench/thresholds.toml"},
          "benchmarks": benchmarks}
tmp = out + ".tmp"
json.dump(report, open(tmp, "w"), indent=2)
os.replace(tmp, out)
print(f"wrote {out}")
if failures:
    print("bench check: FAILED", file=sys.stderr)
    for f in failures:
        print("  " + f, file=sys.stderr)
    sys.exit(1)
print("bench check: every ratio at or above its floor")
