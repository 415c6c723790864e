"""The shared benchmark scene L(nx, ny) (../shared/bench/SCENE.md) in mesolith.

Triangular lattice, r0 = 4, m = 1, Kr = 1000, Ks = Kr/3 (nu = 0.2), Km = 2133.3 (eq. 4 with
E = sqrt(3)(1 - nu) Kr), dt = 0.01, no damping, rotation included; bottom row fixed.
  --case throughput: bonds unbreakable, top row moving down at 0.001;
  --case fracture:   bonds break at Fr = 30 (Kr r0 0.0075), Fs = 15 (and M = D r0 Fr0 = 20), broken
                     links in contact interact by friction, top and bottom rows move toward each
                     other at 0.01 each until the sample fails (stress < 50 % of its peak).
Figure of merit: particle-steps per second of stepping alone (construction and a short
warm-up excluded). The last line printed is one JSON object.

    /usr/bin/python3 scripts/bench/lattice.py --nx 200 --ny 400 --steps 300 --threads 1
"""
import argparse
import json
import os
import resource
import sys
import time

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--nx", type=int, default=200)
p.add_argument("--ny", type=int, default=400)
p.add_argument("--steps", type=int, default=300)
p.add_argument("--warmup", type=int, default=20)
p.add_argument("--threads", type=int, default=1)
p.add_argument("--case", choices=("throughput", "fracture"), default="throughput")
p.add_argument("--law", choices=("linear", "central"), default="linear",
               help="bond law: the full physics (bond.Linear) or central forces only (bond.Central, no rotation)")
p.add_argument("--order", choices=("rows", "hilbert", "morton", "random"), default="rows",
               help="body order in memory: rows (as built, row by row), a space-filling curve (scene.reorder), "
                    "or random (a seeded shuffle: bodies added in no particular order)")
p.add_argument("--geometry-table", choices=("auto", "on", "off"), default="auto",
               help="the bond engine's geometry_table (n0 and L0 through a table of distinct values)")
p.add_argument("--compact", type=int, default=0,
               help="fracture case: park departed broken bonds every N steps (contact.Grid compact_every; 0 = never)")
args = p.parse_args()
os.environ["OMP_NUM_THREADS"] = str(args.threads)  # before the module (and OpenMP) loads

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "..", "py"))
import mesolith as ml  # noqa: E402

t_build = time.time()
scene = ml.Scene(dt=0.01)
Kr, nu = 1000.0, 0.2
fracture = args.case == "fracture"
sample = ml.lattice.triangular(scene, nx=args.nx, ny=args.ny, r0=4.0, mass=1.0, Kr=Kr, nu=nu,
                               eps_m=0.0075 if fracture else None, C=0.5, D=1 / 6, mu_s=0.6, mu_d=0.5,
                               order=None if args.order in ("rows", "random") else args.order)
if args.order == "random":
    import numpy as np
    body_row, link_row = scene.reorder(np.random.default_rng(1).permutation(len(scene.bodies)))
    for g in ("ids", "top", "bottom", "left", "right"):
        setattr(sample, g, body_row[getattr(sample, g)])
    sample.bonds = link_row[sample.bonds]
t_build = time.time() - t_build
if args.law == "central" and fracture:
    p.error("--law central is for the throughput case")
bond = ml.bond.Linear if args.law == "linear" else ml.bond.Central
engines = [ml.integrate.Verlet(), bond(geometry_table=args.geometry_table)]
if args.law == "central":
    scene.bodies.block(sample.ids, "t", omega=0.0)  # no rotation in a central-force lattice
if fracture:
    engines += [ml.friction.Coulomb()]
engines += [ml.load.Velocity(bodies=sample.bottom, velocity=(0.0, 0.01 if fracture else 0.0), dofs="xyt"),
            ml.load.Velocity(bodies=sample.top, velocity=(0.0, -0.01 if fracture else -0.001), dofs="xyt",
                             label="top")]
if fracture:
    engines += [ml.fracture.Combined(), ml.contact.Grid(compact_every=args.compact), ml.friction.States()]
scene.engines = engines
scene.run(steps=args.warmup, progress=False)
scene.reset_timing()

t0 = time.time()
if fracture:
    peak = [0.0]

    def failed(s):
        f = -s.published()["top.fy"] / (args.nx * 4.0)  # force of the sample on the top row per width
        peak[0] = max(peak[0], f)
        return peak[0] > 0 and f < 0.5 * peak[0]

    scene.run(until=failed, check_every=100, max_steps=args.steps, progress=False)
else:
    scene.run(steps=args.steps, progress=False)
wall = time.time() - t0
steps = scene.step - args.warmup
result = {
    "program": "mesolith",
    "case": args.case,
    "law": args.law,
    "nx": args.nx,
    "ny": args.ny,
    "particles": int(sample.n),
    "bonds": int(len(sample.bonds)),
    "steps": int(steps),
    "threads": args.threads,
    "order": args.order,
    "compact": args.compact,
    "wall_seconds": wall,
    "build_seconds": t_build,
    "particle_steps_per_s": sample.n * steps / wall,
    "peak_rss_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
    "timing": {e["label"]: e["seconds"] for e in scene.timing()},
}
if fracture:
    result["peak_stress"] = peak[0]
    result["broken"] = int(sum(scene.published().get(k, 0) for k in ("fracture.broken_tension",
                                                                     "fracture.broken_shear")))
    result["links_in_store"] = len(scene.interactions)
    result["links_parked"] = scene.parked_links
print(json.dumps(result))
