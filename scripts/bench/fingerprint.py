"""SHA-256 fingerprint of a fracture run of the benchmark scene (scripts/bench/lattice.py
--case fracture): bodies, every link column, energies, published values and events after
`--steps` steps, advanced in chunks of `--chunk` steps. Two builds that give the same line give
the same bits.

    MESOLITH_BUILD_DIR=$PWD/build PYTHONPATH=$PWD/py /usr/bin/python3 scripts/bench/fingerprint.py --steps 18000
"""
import argparse
import hashlib
import os
import struct
import sys

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--nx", type=int, default=25)
p.add_argument("--ny", type=int, default=51)
p.add_argument("--steps", type=int, default=18000)
p.add_argument("--chunk", type=int, default=100)
p.add_argument("--threads", type=int, default=1)
p.add_argument("--every", type=int, default=1, help="contact.Grid every")
p.add_argument("--checkpoint-at", type=int, default=0, help="save and restore the scene at this step (0: never)")
p.add_argument("--parts", action="store_true", help="also print a hash per part")
args = p.parse_args()
os.environ["OMP_NUM_THREADS"] = str(args.threads)
here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "..", "py"))
import numpy as np  # noqa: E402
import mesolith as ml  # noqa: E402

scene = ml.Scene(dt=0.01)
sample = ml.lattice.triangular(scene, nx=args.nx, ny=args.ny, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2,
                               eps_m=0.0075, C=0.5, D=1 / 6, mu_s=0.6, mu_d=0.5)
scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), ml.friction.Coulomb(),
                 ml.load.Velocity(bodies=sample.bottom, velocity=(0.0, 0.01), dofs="xyt"),
                 ml.load.Velocity(bodies=sample.top, velocity=(0.0, -0.01), dofs="xyt", label="top"),
                 ml.fracture.Combined(), ml.contact.Grid(every=args.every), ml.friction.States()]
done = 0
while done < args.steps:
    n = min(args.chunk, args.steps - done)
    if args.checkpoint_at and done < args.checkpoint_at <= done + n:
        n = args.checkpoint_at - done
        scene.run(steps=n, progress=False)
        done += n
        path = "/tmp/fp_ck_%d.npz" % os.getpid()
        scene.save(path)
        scene = ml.Scene.load(path)
        os.remove(path)
        continue
    scene.run(steps=n, progress=False)
    done += n

parts = {}
b = scene.bodies
parts["bodies"] = b"".join(np.ascontiguousarray(getattr(b, c)).tobytes()
                           for c in ("pos", "vel", "force", "theta", "omega", "torque"))
L = scene.interactions
parts["links"] = b"".join(np.ascontiguousarray(getattr(L, c)).tobytes()
                          for c in ("i", "j", "state", "kind", "L0", "us0", "vt", "force", "geom", "material"))
parts["energy"] = repr(sorted(scene.energy().items())).encode()
parts["published"] = repr(sorted(scene.published().items())).encode()
ev = scene.events()
parts["events"] = b"".join(k.encode() + np.ascontiguousarray(ev[k]).tobytes() for k in sorted(ev))
h = hashlib.sha256()
for k in sorted(parts):
    h.update(k.encode())
    h.update(parts[k])
st = np.bincount(np.asarray(L.state), minlength=4)
print("step %d links %d states %s events %d sha256 %s" % (scene.step, len(L), list(st), len(ev["step"]),
                                                          h.hexdigest()))
if args.parts:
    for k in sorted(parts):
        print("  %-10s %s" % (k, hashlib.sha256(parts[k]).hexdigest()[:16]))
