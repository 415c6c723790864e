"""Cost per engine of the paper's uniaxial fracture run (experiments.paper_sample +
compression_engines, viscosity eta = 0.6 unless --eta), robust to a busy machine: the run is cut
into chunks of --steps steps and each engine's cost is the minimum over the chunks of its
microseconds per step (interference only adds time). Prints one JSON object: the minima, their
sum and a fingerprint of the final state (equal for builds that give the same bits).

    MESOLITH_BUILD_DIR=build OMP_NUM_THREADS=1 /usr/bin/python3 scripts/bench/engine_min.py --chunks 150 --steps 40
"""
import argparse
import hashlib
import json
import os
import sys

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--chunks", type=int, default=150)
p.add_argument("--steps", type=int, default=40)
p.add_argument("--eta", type=float, default=0.6)
a = p.parse_args()
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "py"))
import mesolith as ml  # noqa: E402
import mesolith.experiments as ex  # noqa: E402

scene = ml.Scene(dt=0.01)
sample = ex.paper_sample(scene)
scene.engines = ex.compression_engines(sample, out=None, eta=a.eta, fracture=True)
per = {}
for c in range(a.chunks):
    scene.reset_timing()
    scene.run(steps=a.steps, progress=False)
    for t in scene.timing():
        per.setdefault(t["label"], []).append(1e6 * t["seconds"] / a.steps)
b = scene.bodies
h = hashlib.sha1(b.pos.tobytes() + b.vel.tobytes() + b.omega.tobytes() + scene.interactions.state.tobytes()).hexdigest()
mins = {k: min(v) for k, v in per.items()}
print(json.dumps({"steps": a.chunks * a.steps, "fingerprint": h[:16], "min_us_per_step": mins,
                  "sum_of_minima_us": sum(mins.values())}))
