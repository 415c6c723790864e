"""Process CPU time per step of lattice.py's scenes on one thread: the throughput case L(nx, ny)
(the minimum over three runs of --steps steps after a 10-step warm-up), or the fracture case
L(25, 51) (six segments of --steps steps from step 20, before the sample fails; per engine the
minimum over the segments of scene.timing()). CPU time is what a busy shared machine disturbs
least (a process waiting for a core accrues none), so it separates builds or SIMD levels where
the wall times of lattice.py scatter. Prints one JSON line.

    MESOLITH_SIMD=avx512 MESOLITH_BUILD_DIR=$PWD/build /usr/bin/python3 scripts/bench/cpu_steps.py --nx 200 --ny 400
    MESOLITH_SIMD=avx512 MESOLITH_BUILD_DIR=$PWD/build /usr/bin/python3 scripts/bench/cpu_steps.py --case fracture --steps 2000
"""
import argparse
import json
import os
import sys
import time

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--nx", type=int, default=200)
p.add_argument("--ny", type=int, default=400)
p.add_argument("--steps", type=int, default=40)
p.add_argument("--case", choices=("throughput", "fracture"), default="throughput")
p.add_argument("--geometry-table", choices=("auto", "on", "off"), default="auto",
               help="bond.Linear's geometry_table")
args = p.parse_args()
os.environ["OMP_NUM_THREADS"] = "1"
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "py"))
import mesolith as ml  # noqa: E402

fracture = args.case == "fracture"
if fracture:
    args.nx, args.ny = 25, 51
s = ml.Scene(dt=0.01)
smp = ml.lattice.triangular(s, nx=args.nx, ny=args.ny, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2,
                            eps_m=0.0075 if fracture else None, C=0.5, D=1 / 6, mu_s=0.6, mu_d=0.5)
v = 0.01 if fracture else 0.0
engines = [ml.integrate.Verlet(), ml.bond.Linear(geometry_table=args.geometry_table)] + ([ml.friction.Coulomb()] if fracture else [])
engines += [ml.load.Velocity(bodies=smp.bottom, velocity=(0.0, v), dofs="xyt"),
            ml.load.Velocity(bodies=smp.top, velocity=(0.0, -0.01 if fracture else -0.001), dofs="xyt", label="top")]
if fracture:
    engines += [ml.fracture.Combined(), ml.contact.Grid(), ml.friction.States()]
s.engines = engines
s.run(steps=20 if fracture else 10, progress=False)
best, engines_us = float("inf"), {}
for _ in range(6 if fracture else 3):
    s.reset_timing()
    t0 = time.process_time()
    s.run(steps=args.steps, progress=False)
    best = min(best, time.process_time() - t0)
    for e in s.timing():
        engines_us[e["label"]] = min(engines_us.get(e["label"], float("inf")), 1e6 * e["seconds"] / args.steps)
try:
    level = ml.simd()
except AttributeError:  # a build from before the switch
    level = "none"
print(json.dumps({"simd": level, "case": args.case, "particles": int(smp.n), "cpu_us_per_step": 1e6 * best / args.steps,
                  "particle_steps_per_cpu_s": smp.n * args.steps / best,
                  "engine_us_per_step_min": {k: round(x, 2) for k, x in engines_us.items()}}))
