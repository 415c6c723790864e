"""Where the bytes of the benchmark scene L(nx, ny) go: resident memory (VmRSS) and the peak
(VmHWM, reset before each stage through /proc/self/clear_refs) at each stage of building and
stepping the throughput scene of scripts/bench/lattice.py, and the bytes of every column of the
scene (NumPy views of the C++ columns). The last line printed is one JSON object.

    /usr/bin/python3 scripts/bench/memory.py --nx 700 --ny 1400 --steps 20
"""
import argparse
import json
import os
import sys

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--nx", type=int, default=700)
p.add_argument("--ny", type=int, default=1400)
p.add_argument("--steps", type=int, default=20)
args = p.parse_args()
os.environ["OMP_NUM_THREADS"] = "1"

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "..", "py"))


def status():
    out = {}
    with open("/proc/self/status") as f:
        for line in f:
            k, _, v = line.partition(":")
            if k in ("VmRSS", "VmHWM"):
                out[k] = int(v.split()[0]) * 1024
    return out


def reset_peak():
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
    except OSError:
        pass


stages = []


def stage(name):
    s = status()
    stages.append({"stage": name, "rss": s["VmRSS"], "peak_since_last": s["VmHWM"]})
    reset_peak()


reset_peak()
import numpy as np  # noqa: E402
import mesolith as ml  # noqa: E402
from mesolith import lattice  # noqa: E402

stage("import")
scene = ml.Scene(dt=0.01)
stage("scene")
sample = ml.lattice.triangular(scene, nx=args.nx, ny=args.ny, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2,
                               C=0.5, D=1 / 6, mu_s=0.6, mu_d=0.5)
stage("lattice.triangular")
scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(),
                 ml.load.Velocity(bodies=sample.bottom, velocity=(0.0, 0.0), dofs="xyt"),
                 ml.load.Velocity(bodies=sample.top, velocity=(0.0, -0.001), dofs="xyt", label="top")]
stage("engines")
scene.run(steps=1, progress=False)
stage("first step")
scene.run(steps=args.steps, progress=False)
stage("%d steps" % args.steps)
n, m = sample.n, len(scene.interactions)

cols = {}
for name in ml.scene.Bodies._columns:
    a = getattr(scene.bodies, name)
    cols["bodies." + name] = int(a.nbytes)
lazy = ("us0", "vt")  # the friction history: reading it would create it (it is empty here)
# The arms: no columns while every link's are 0.5 * L0 (reading them computes an array; reading
# L0, a writable view, gives them columns, after the stages measured above).
arms_stored = bool(scene._s.link_arms_stored())
for name in ml.scene.Interactions._columns:
    if name in lazy:
        continue
    if name in ("arm_i", "arm_j") and not arms_stored:
        cols["interactions." + name] = 0
        continue
    a = getattr(scene.interactions, name)
    cols["interactions." + name] = int(a.nbytes)
base = stages[0]["rss"]
result = {
    "nx": args.nx, "ny": args.ny, "particles": n, "links": m,
    "stages": stages,
    "columns_bytes": cols,
    "arms_stored": arms_stored,
    "peak_rss_bytes": max(s["peak_since_last"] for s in stages),
    "baseline_rss_bytes": base,
    # The stable ids (lazy columns: none while every id is its row).
    "ids_stored": {"bodies": bool(scene._s.body_ids_stored()), "links": bool(scene._s.link_ids_stored())},
}
w = max(len(k) for k in cols)
for s in stages:
    print("%-22s rss %8.1f MB (%6.0f B/particle above import)  peak in stage %8.1f MB (%6.0f B/particle)"
          % (s["stage"], s["rss"] / 1e6, (s["rss"] - base) / n, s["peak_since_last"] / 1e6,
             (s["peak_since_last"] - base) / n))
for k, v in cols.items():
    print("%-*s %10d B  %6.1f B/particle  %6.1f B/link" % (w, k, v, v / n, v / m))
print(json.dumps(result))
