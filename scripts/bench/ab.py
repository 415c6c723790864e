"""A/B timing of two builds of mesolith on the same lattice.py case, run alternately
(A B B A A B ...), with medians and the median of the pair ratios B/A.

    /usr/bin/python3 scripts/bench/ab.py --a build-base --b build --reps 6 -- --nx 25 --ny 51 --case fracture --steps 30000

Everything after `--` goes to scripts/bench/lattice.py (or to --script). Prints one line per run and
a JSON summary last (per build: particle-steps/s and per-engine seconds, medians).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--a", required=True, help="build directory A (the baseline)")
p.add_argument("--b", required=True, help="build directory B")
p.add_argument("--reps", type=int, default=6)
p.add_argument("--script", default=os.path.join(here, "lattice.py"),
               help="benchmark script printing a JSON object with particle_steps_per_s and timing as its last line")
p.add_argument("--json", help="also write the summary here (doc/performance.md lists results/ab_*.json)")
p.add_argument("--note", default="", help="what A and B are, for the report")
p.add_argument("rest", nargs=argparse.REMAINDER)
a = p.parse_args()
rest = a.rest[1:] if a.rest[:1] == ["--"] else a.rest


def run(build):
    env = dict(os.environ, MESOLITH_BUILD_DIR=os.path.abspath(build), OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "1"))
    out = subprocess.run([sys.executable, a.script] + rest, env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


res = {"a": [], "b": []}
for r in range(a.reps):
    for key in (("a", "b") if r % 2 == 0 else ("b", "a")):
        d = run(getattr(a, key))
        res[key].append(d)
        print("%s %-12s %8.3f M/s  %s" % (key, getattr(a, key), d["particle_steps_per_s"] / 1e6,
                                         d.get("hash", "")), flush=True)
ratios = [y["particle_steps_per_s"] / x["particle_steps_per_s"] for x, y in zip(res["a"], res["b"])]
summary = {"date": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()), "note": a.note,
           "script": os.path.relpath(a.script, os.path.join(here, "..", "..")) if a.script.startswith("/work") else a.script,
           "loadavg_end": os.getloadavg()[0], "args": rest, "reps": a.reps, "ratio_b_over_a_median": statistics.median(ratios), "ratios": ratios}
for key in ("a", "b"):
    runs = res[key]
    summary[key] = {
        "build": getattr(a, key),
        "particle_steps_per_s_median": statistics.median(d["particle_steps_per_s"] for d in runs),
        "min": min(d["particle_steps_per_s"] for d in runs), "max": max(d["particle_steps_per_s"] for d in runs),
        "timing_median_s": {e: statistics.median(d["timing"].get(e, 0.0) for d in runs) for e in runs[0]["timing"]},
        "steps": runs[0]["steps"],
    }
print(json.dumps(summary))
if a.json:
    with open(a.json, "w") as f:
        json.dump(summary, f, indent=1)
