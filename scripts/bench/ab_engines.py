"""Per-engine A/B timing of two builds on a scripts/bench/lattice.py case: runs A and B
alternately (A B, B A, A B, ...), and prints, per engine and for the time outside the engines
(wall time of the stepping minus the sum of the engine timers: the step loop, the Python
`scene.run` loop and the failure check), microseconds per step of A and B (medians over the runs)
and the median of the per-pair ratios B / A.

    /usr/bin/python3 scripts/bench/ab_engines.py --a /tmp/baseB/build --b build --pairs 5 -- \\
        --nx 25 --ny 51 --steps 20000 --case fracture --threads 1
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

here = os.path.dirname(os.path.abspath(__file__))
p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--a", required=True)
p.add_argument("--b", required=True)
p.add_argument("--pairs", type=int, default=5)
p.add_argument("--json", help="write every run and the summary here")
p.add_argument("rest", nargs=argparse.REMAINDER)
a = p.parse_args()
rest = a.rest[1:] if a.rest[:1] == ["--"] else a.rest


def run(build):
    env = dict(os.environ, MESOLITH_BUILD_DIR=os.path.abspath(build), OMP_NUM_THREADS="1")
    out = subprocess.run([sys.executable, os.path.join(here, "lattice.py")] + rest, env=env,
                         capture_output=True, text=True, check=True)
    d = json.loads(out.stdout.strip().splitlines()[-1])
    st = d["steps"]
    us = {k: v / st * 1e6 for k, v in d["timing"].items()}
    us["(outside the engines)"] = (d["wall_seconds"] - sum(d["timing"].values())) / st * 1e6
    us["(whole step)"] = d["wall_seconds"] / st * 1e6
    return d, us


runs = {"a": [], "b": []}
for r in range(a.pairs):
    for key in (("a", "b") if r % 2 == 0 else ("b", "a")):
        d, us = run(getattr(a, key))
        runs[key].append({"result": d, "us_per_step": us, "loadavg": os.getloadavg()[0]})
        print("%s pair %d: %.2f us/step, %d steps, load %.2f" % (key, r, us["(whole step)"], d["steps"],
                                                                   os.getloadavg()[0]), flush=True)
names = list(runs["a"][0]["us_per_step"])
summary = {}
print("%-24s %10s %10s %10s" % ("us per step", "A", "B", "B/A"))
for n in names:
    A = [x["us_per_step"][n] for x in runs["a"]]
    B = [x["us_per_step"][n] for x in runs["b"]]
    ratio = statistics.median(b / a_ if a_ > 0 else float("nan") for a_, b in zip(A, B))
    summary[n] = {"a": statistics.median(A), "b": statistics.median(B), "ratio_median_of_pairs": ratio}
    print("%-24s %10.3f %10.3f %10.3f" % (n, summary[n]["a"], summary[n]["b"], ratio))
if a.json:
    with open(a.json, "w") as f:
        json.dump({"args": rest, "a": a.a, "b": a.b, "pairs": a.pairs, "runs": runs, "summary": summary}, f, indent=1)
