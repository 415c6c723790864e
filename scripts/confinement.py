"""Effect of confining pressure (Wang et al. 2000, Figs. 7-8): sigma1 = 0.2 t on top and
bottom, sigma2 = lambda sigma1 on the sides for t < 10 and constant after, for lambda = 0,
0.1, 0.2, 0.4, 0.6; all stress-strain curves in one figure.

    ./dev run scripts/confinement.py --out out/confinement [--lambdas 0 0.1 0.2 0.4 0.6]
"""
import argparse
import os

import mesolith as ml
import mesolith.experiments as ex
import mesolith.plot as mplot

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--lambdas", type=float, nargs="+", default=[0.0, 0.1, 0.2, 0.4, 0.6])
p.add_argument("--t-end", type=float, default=400.0)
p.add_argument("--vtk-every", type=int, default=0)
args = p.parse_args()
out = ml.output_dir("out/confinement")

runs, curves = [], []
for lam in args.lambdas:
    scene = ml.Scene(dt=0.01)
    sample = ml.lattice.triangular(scene, nx=25, ny=51, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2, eps_m=0.0075, C=0.5,
                                   D=1 / 6)
    name = "lambda_%g" % lam
    scene.engines = ex.compression_engines(sample, out=out, name=name, lam=lam, hold_after=10.0,
                                           vtk_every=args.vtk_every)
    run = ex.run_to_failure(scene, t_max=args.t_end)
    snaps = run.pop("snapshots")
    ex.lattice_panels(snaps, os.path.join(out, name + ".png"), title="lambda = %g" % lam)
    data = mplot.read_csv(os.path.join(out, name + ".csv"))
    curves.append(("lambda = %g" % lam, -data["strain.axial"], data["stress.axial"]))
    run.update(name=name, **{"lambda": lam}, **ex.broken_counts(scene))
    runs.append(run)
    print(name, {k: v for k, v in run.items() if k != "snapshots"}, flush=True)
mplot.stress_strain(curves, os.path.join(out, "stress_strain.png"),
                    title="confining pressure sigma2 = lambda sigma1 (t < 10), then constant")
peaks = [r["peak_axial_stress"] for r in runs]
print(ex.write_summary(out, runs, {"peak_increasing_with_lambda": all(b > a for a, b in zip(peaks, peaks[1:]))}))
