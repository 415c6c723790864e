"""Uniaxial compression of a sample with a closed oblique crack (Wang et al. 2000, Fig. 6):
tensile wing cracks grow from the crack tips.

    ./dev run scripts/oblique_crack.py --out out/oblique_crack [--length 40] [--angle 45]
"""
import argparse
import os

import numpy as np

import mesolith as ml
import mesolith.experiments as ex
import mesolith.plot as mplot

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--length", type=float, default=40.0, help="crack length (10 r0)")
p.add_argument("--angle", type=float, default=45.0, help="crack angle from the x axis, degrees")
p.add_argument("--t-end", type=float, default=200.0)
p.add_argument("--vtk-every", type=int, default=500)
args = p.parse_args()
out = ml.output_dir("out/oblique_crack")

scene = ml.Scene(dt=0.01)
sample = ml.lattice.triangular(scene, nx=25, ny=51, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2, eps_m=0.0075, C=0.5,
                               D=1 / 6)
cut, (p0, p1) = ml.defects.oblique_crack(scene, sample, length=args.length, angle=args.angle)
scene.engines = ex.compression_engines(sample, out=out, name="oblique_crack", vtk_every=args.vtk_every)
run = ex.run_to_failure(scene, t_max=args.t_end)
snaps = run.pop("snapshots")

# Breaks near the tips (within 3 r0) before the peak: the wing cracks start there.
ev = scene.events()
kinds = ev["kind"]
br = (kinds == 0) | (kinds == 1)
xy = np.stack([ev["x"], ev["y"]], axis=1)[br]
t = ev["time"][br]
near = [int(np.sum((np.hypot(*(xy - tip).T) < 3 * sample.r0) & (t <= run["time_at_peak"]))) for tip in (p0, p1)]
data = mplot.read_csv(os.path.join(out, "oblique_crack.csv"))
mplot.stress_strain([("measured (bond virial)", -data["strain.axial"], data["stress.axial"])],
                    os.path.join(out, "stress_strain.png"), title="closed oblique crack, %g deg" % args.angle)
ex.lattice_panels(snaps, os.path.join(out, "failure.png"), title="closed oblique crack, %g deg" % args.angle)
run.update(name="oblique_crack", crack_bonds=int(len(cut)), tip0=p0.tolist(), tip1=p1.tolist(),
           breaks_near_tips_before_peak=near, **ex.broken_counts(scene))
print(ex.write_summary(out, [run]))
