"""Body order and link compaction: alternating runs of scripts/bench/lattice.py, medians.

    /usr/bin/python3 scripts/bench/order.py --nx 200 --ny 400 --steps 300 --repeat 5 --order rows hilbert
    /usr/bin/python3 scripts/bench/order.py --nx 25 --ny 51 --steps 20000 --case fracture --compact 0 100 --repeat 3

Each configuration (an --order, or with --case fracture a --compact interval) runs in a fresh
process, the configurations alternating (A B A B ...) so that a change of machine load hits both;
the last line printed is one JSON object with the median particle-steps per second of each.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--nx", type=int, required=True)
p.add_argument("--ny", type=int, required=True)
p.add_argument("--steps", type=int, default=300)
p.add_argument("--warmup", type=int, default=20)
p.add_argument("--threads", type=int, default=1)
p.add_argument("--case", default="throughput")
p.add_argument("--repeat", type=int, default=3)
p.add_argument("--order", nargs="+", default=["rows", "hilbert"])
p.add_argument("--compact", type=int, nargs="+", default=[0])
args = p.parse_args()
bench = os.path.join(os.path.dirname(os.path.abspath(__file__)), "lattice.py")
configs = [(o, c) for o in args.order for c in args.compact]
runs = {c: [] for c in configs}
for rep in range(args.repeat):
    for (o, c) in configs:
        cmd = [sys.executable, bench, "--nx", str(args.nx), "--ny", str(args.ny), "--steps", str(args.steps),
               "--warmup", str(args.warmup), "--threads", str(args.threads), "--case", args.case, "--order", o,
               "--compact", str(c)]
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.strip().splitlines()[-1]
        r = json.loads(out)
        runs[(o, c)].append(r)
        print("%d %-8s compact=%-4d %.3f M particle-steps/s  steps %d  build %.1f s  %s" % (
            rep, o, c, r["particle_steps_per_s"] / 1e6, r["steps"], r["build_seconds"],
            {k: round(v, 2) for k, v in r["timing"].items()}), flush=True)
summary = {"nx": args.nx, "ny": args.ny, "case": args.case, "threads": args.threads, "steps": args.steps,
           "repeat": args.repeat, "median_particle_steps_per_s": {}, "runs": {}}
for (o, c), rs in runs.items():
    key = o if len(args.compact) == 1 else "%s/compact=%d" % (o, c)
    v = [r["particle_steps_per_s"] for r in rs]
    summary["median_particle_steps_per_s"][key] = statistics.median(v)
    summary["runs"][key] = v
    if args.case == "fracture":
        summary.setdefault("broken", {})[key] = [r.get("broken") for r in rs]
        summary.setdefault("links_parked", {})[key] = [r.get("links_parked") for r in rs]
        summary.setdefault("peak_stress", {})[key] = [r.get("peak_stress") for r in rs]
print(json.dumps(summary))
