"""Per-engine cost of the throughput case L(nx, ny) robust to a busy machine: the run is cut into
chunks of --steps steps and each engine's cost is the minimum over the chunks of its nanoseconds
per particle-step (interference only adds time). Prints one JSON object with the minima and a
fingerprint of the final state (equal for builds that give the same bits). MESOLITH_PY picks
the Python package (default: this tree's py/), so an old build runs with its own package.

    MESOLITH_BUILD_DIR=build OMP_NUM_THREADS=1 /usr/bin/python3 scripts/bench/throughput_min.py --nx 200 --ny 400
"""
import argparse
import hashlib
import json
import os
import sys

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--nx", type=int, default=200)
p.add_argument("--ny", type=int, default=400)
p.add_argument("--chunks", type=int, default=40)
p.add_argument("--steps", type=int, default=10)
a = p.parse_args()
sys.path.insert(0, os.environ.get("MESOLITH_PY", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "py")))
import mesolith as ml  # noqa: E402

scene = ml.Scene(dt=0.01)
smp = ml.lattice.triangular(scene, nx=a.nx, ny=a.ny, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2, C=0.5, D=1 / 6,
                            mu_s=0.6, mu_d=0.5)
scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(),
                 ml.load.Velocity(bodies=smp.bottom, velocity=(0.0, 0.0), dofs="xyt"),
                 ml.load.Velocity(bodies=smp.top, velocity=(0.0, -0.001), dofs="xyt", label="top")]
scene.run(steps=20, progress=False)
per = {}
for c in range(a.chunks):
    scene.reset_timing()
    scene.run(steps=a.steps, progress=False)
    for t in scene.timing():
        per.setdefault(t["label"], []).append(1e9 * t["seconds"] / (a.steps * smp.n))
b = scene.bodies
h = hashlib.sha1(b.pos.tobytes() + b.vel.tobytes() + b.omega.tobytes() + scene.interactions.force.tobytes()).hexdigest()
mins = {k: min(v) for k, v in per.items()}
print(json.dumps({"nx": a.nx, "ny": a.ny, "steps": 20 + a.chunks * a.steps, "fingerprint": h[:16],
                  "min_ns_per_particle_step": mins, "sum_of_minima_ns": sum(mins.values())}))
