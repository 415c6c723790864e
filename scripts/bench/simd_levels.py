"""Side-by-side timing of a baseline build and this build at each SIMD level (MESOLITH_SIMD=
scalar, avx2, avx512) on one lattice.py case: the configurations run in turn, round after round
(the order rotated each round), so the machine's load hits all alike; prints per configuration
the median particle-steps/s and per-engine seconds per step, and the median of the per-round
ratios to the baseline.

    /usr/bin/python3 scripts/bench/simd_levels.py --base /tmp/baseA/build --build build --reps 3 -- \\
        --nx 200 --ny 400 --steps 200 --threads 1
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
p.add_argument("--base", required=True, help="build directory of the baseline")
p.add_argument("--build", required=True, help="build directory of this version")
p.add_argument("--levels", default="scalar,avx2,avx512")
p.add_argument("--reps", type=int, default=3)
p.add_argument("--json", help="also write the summary here")
p.add_argument("rest", nargs=argparse.REMAINDER)
a = p.parse_args()
rest = a.rest[1:] if a.rest[:1] == ["--"] else a.rest
configs = [("base", a.base, None)] + [(lv, a.build, lv) for lv in a.levels.split(",")]


def run(build, level):
    env = dict(os.environ, MESOLITH_BUILD_DIR=os.path.abspath(build))
    env.pop("MESOLITH_SIMD", None)
    if level:
        env["MESOLITH_SIMD"] = level
    out = subprocess.run([sys.executable, os.path.join(here, "lattice.py")] + rest, env=env, capture_output=True,
                         text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


res = {c[0]: [] for c in configs}
for r in range(a.reps):
    order = configs[r % len(configs):] + configs[:r % len(configs)]
    for name, build, level in order:
        d = run(build, level)
        res[name].append(d)
        print("round %d %-7s %8.3f M particle-steps/s" % (r, name, d["particle_steps_per_s"] / 1e6), flush=True)
summary = {"date": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()), "args": rest, "reps": a.reps,
           "loadavg_end": os.getloadavg()[0], "configs": {}}
for name, _, _ in configs:
    runs = res[name]
    steps = runs[0]["steps"]
    summary["configs"][name] = {
        "particle_steps_per_s_median": statistics.median(d["particle_steps_per_s"] for d in runs),
        "ratio_to_base_median": statistics.median(d["particle_steps_per_s"] / b["particle_steps_per_s"]
                                                  for d, b in zip(runs, res["base"])),
        "us_per_step_median": {e: 1e6 * statistics.median(d["timing"].get(e, 0.0) for d in runs) / steps
                               for e in runs[0]["timing"]},
    }
print(json.dumps(summary))
if a.json:
    with open(a.json, "w") as f:
        json.dump(summary, f, indent=1)
