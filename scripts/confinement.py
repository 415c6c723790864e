"""Effect of confining pressure (Wang et al. 2000, Figs. 7-8): sigma1 = 0.2 t on top and
bottom, sigma2 = lambda sigma1 on the sides for t < 10 and constant after (so sigma2 = 2
lambda from t = 10 on), for lambda = 0, 0.1, 0.2, 0.4, 0.6; the paper's sample and loading
otherwise as in scripts/uniaxial.py (rough platens; the corner bodies, whose lateral motion
the platens block, take no confining load).

Writes: lambda_<l>.csv (time series), lambda_<l>.png (failure sequence), breaks_lambda_<l>.csv,
vtk/lambda_<l>.pvd, stress_strain.png (the curves of all lambda in one figure, Fig. 8),
patterns.png (the end states side by side, Fig. 7), summary.json (per run: peak, strain at
the peak, breaks, steps, wall seconds, the X measures and the orientation of the shear bands).

    ./dev run scripts/confinement.py --out out/confinement [--lambdas 0 0.1 0.2 0.4 0.6]
"""
import argparse
import os


import mesolith as ml
import mesolith.experiments as ex
import mesolith.plot as mplot

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--lambdas", type=float, nargs="+", default=[0.0, 0.1, 0.2, 0.4, 0.6])
ex.add_run_arguments(p, vtk_every=1000)
p.add_argument("--max-strain", type=float, default=0.05)
args = p.parse_args()
out = ml.output_dir("out/confinement")

runs, curves, marks, ends = [], [], [], []
for lam in args.lambdas:
    scene = ml.Scene(dt=ex.PAPER["dt"])
    sample = ex.paper_sample(scene, eps_m=args.eps_m, C=args.C, rows=args.rows)
    pos0 = scene.bodies.pos.copy()
    name = "lambda_%g" % lam
    scene.engines = ex.compression_engines(sample, out=out, name=name, lam=lam, hold_after=10.0,
                                           vtk_every=args.vtk_every, platens=args.platens)
    run = ex.run_to_failure(scene, t_max=args.t_end, max_strain=args.max_strain)
    snaps = run.pop("snapshots")
    br = ex.breaks(scene)
    ex.write_breaks(os.path.join(out, "breaks_%s.csv" % name), br)
    ex.lattice_panels(snaps, os.path.join(out, name + ".png"),
                      keys=("peak", "broken_0.02", "broken_0.05", "broken_0.1", "broken_0.2", "end"),
                      title="lambda = %g" % lam)
    ends.append(("lambda = %g" % lam, snaps["end"]))
    data = mplot.read_csv(os.path.join(out, name + ".csv"))
    curves.append(("lambda = %g" % lam, -data["strain.axial"], data["stress.axial"]))
    marks.append((run["axial_strain_at_peak"], run["peak_axial_stress"]))
    run.update(name=name, **{"lambda": lam}, confining_stress=2.0 * lam, **ex.broken_counts(scene))
    if len(br["step"]):
        run["x_pattern"] = ex.x_measures(sample, pos0, br, snaps["end"])
        run["shear_bands"] = ex.band_angles(br, sample.r0, n=int(0.05 * len(sample.bonds)))
    runs.append(run)
    print(name, {k: v for k, v in run.items() if k not in ("x_pattern", "shear_bands")}, flush=True)

ex.stress_strain_figure(curves, os.path.join(out, "stress_strain.png"), marks=marks,
                        title="sigma2 = lambda sigma1 (t < 10), then constant; measured axial stress")
ex.end_states_figure(ends, os.path.join(out, "patterns.png"), title="end states (axial strain %g %%)"
                     % (100 * args.max_strain))
peaks = [r["peak_axial_stress"] for r in runs]
print(ex.write_summary(out, runs, {"lambdas": args.lambdas, "peaks": peaks,
                                   "peak_increasing_with_lambda": all(b > a for a, b in zip(peaks, peaks[1:]))}))
