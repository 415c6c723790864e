"""Uniaxial compression of a sample with 2 % randomly pre-broken bonds (Wang et al. 2000,
Fig. 5): the pre-broken bonds are frictional contacts (state C) from the start.

    ./dev run scripts/defects.py --out out/defects [--fraction 0.02] [--seed 1]
"""
import argparse
import os

import mesolith as ml
import mesolith.experiments as ex
import mesolith.plot as mplot

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--fraction", type=float, default=0.02, help="fraction of pre-broken bonds")
p.add_argument("--seed", type=int, default=1, help="seed of the defect positions")
p.add_argument("--t-end", type=float, default=200.0)
p.add_argument("--vtk-every", type=int, default=500)
args = p.parse_args()
out = ml.output_dir("out/defects")

scene = ml.Scene(dt=0.01)
sample = ml.lattice.triangular(scene, nx=25, ny=51, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2, eps_m=0.0075, C=0.5,
                               D=1 / 6)
cut = ml.defects.prebroken(scene, sample, args.fraction, seed=args.seed)
scene.engines = ex.compression_engines(sample, out=out, name="defects", vtk_every=args.vtk_every)
run = ex.run_to_failure(scene, t_max=args.t_end)
snaps = run.pop("snapshots")
data = mplot.read_csv(os.path.join(out, "defects.csv"))
mplot.stress_strain([("measured (bond virial)", -data["strain.axial"], data["stress.axial"])],
                    os.path.join(out, "stress_strain.png"), title="%.0f %% pre-broken bonds" % (100 * args.fraction))
ex.lattice_panels(snaps, os.path.join(out, "failure.png"), title="%.0f %% pre-broken bonds" % (100 * args.fraction))
run.update(name="defects_%g" % args.fraction, prebroken=int(len(cut)), seed=args.seed, **ex.broken_counts(scene))
print(ex.write_summary(out, [run]))
