"""Uniaxial compression of a sample with 2 % randomly pre-broken bonds (Wang et al. 2000,
Fig. 5): the pre-broken bonds are frictional contacts (state C) from the start.

The paper's sample and loading as in scripts/uniaxial.py (25 x 51, rough platens, sigma =
0.2 t, eps_m = 0.0075, C = 0.5, eta = 0.6). With several --seeds, one run per seed (the
defect positions), each with its own figure; the summary lists them all with the measures of
a vertical split (ex.split_measures: the cloud of the first 5 % of breaks and its largest
connected cluster, their principal axes, aspect ratios, extent) and counts the seeds that
split vertically (ex.is_vertical_split: one crack holding 80 % of those breaks, within 15
degrees of vertical, aspect ratio >= 3, at least 20 r0 tall; the criterion of
tests/python/test_experiments.py). The default seed, 4, is one of the 7 of seeds 1-10 that
split so (--seeds 1 2 3 4 5 6 7 8 9 10 shows them all).

Writes: defects[_seed<N>].csv (time series), stress_strain.png (all seeds), failure[_seed<N>].png,
seeds.png (with several seeds: each sample when 5 % of its bonds have broken),
breaks[_seed<N>].csv, vtk/defects[_seed<N>].pvd, summary.json.

    ./dev run scripts/defects.py --out out/defects [--fraction 0.02] [--seeds 4] [--vtk-every 500]
"""
import argparse
import os

import mesolith as ml
import mesolith.experiments as ex
import mesolith.plot as mplot

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--fraction", type=float, default=0.02, help="fraction of pre-broken bonds")
p.add_argument("--seeds", type=int, nargs="+", default=[4], help="seeds of the defect positions")
ex.add_run_arguments(p)
args = p.parse_args()
out = ml.output_dir("out/defects")

runs, curves, marks, stages = [], [], [], []
for seed in args.seeds:
    tag = "" if len(args.seeds) == 1 else "_seed%d" % seed
    scene = ml.Scene(dt=ex.PAPER["dt"])
    sample = ex.paper_sample(scene, eps_m=args.eps_m, C=args.C, rows=args.rows)
    cut = ml.defects.prebroken(scene, sample, args.fraction, seed=seed)
    scene.engines = ex.compression_engines(sample, out=out, name="defects" + tag, vtk_every=args.vtk_every,
                                           platens=args.platens)
    run = ex.run_to_failure(scene, t_max=args.t_end)
    snaps = run.pop("snapshots")
    br = ex.breaks(scene)
    ex.write_breaks(os.path.join(out, "breaks%s.csv" % tag), br)
    split = ex.split_measures(sample, br) if len(br["step"]) >= 3 else None
    ex.lattice_panels(snaps, os.path.join(out, "failure%s.png" % tag),
                      keys=("peak", "broken_0.02", "broken_0.05", "broken_0.1", "broken_0.2", "end"),
                      title="%g %% pre-broken bonds, seed %d" % (100 * args.fraction, seed))
    stage = snaps.get("broken_0.05", snaps["end"])
    vertical = ex.is_vertical_split(split)
    stages.append(("seed %d%s" % (seed, ", split" if vertical else ""), stage))
    data = mplot.read_csv(os.path.join(out, "defects%s.csv" % tag))
    curves.append(("seed %d" % seed, -data["strain.axial"], data["stress.axial"]))
    marks.append((run["axial_strain_at_peak"], run["peak_axial_stress"]))
    run.update(name="defects_%g_seed%d" % (args.fraction, seed), prebroken=int(len(cut)), seed=seed,
               breaks_before_peak=int((br["step"] <= run["step_at_peak"]).sum()), split=split,
               vertical_split=vertical,
               **ex.broken_counts(scene))
    runs.append(run)
    print({k: v for k, v in run.items()}, flush=True)

if len(args.seeds) > 1:
    ex.end_states_figure(stages, os.path.join(out, "seeds.png"),
                         title="%g %% pre-broken bonds: 5 %% of the bonds broken" % (100 * args.fraction))
ex.stress_strain_figure(curves, os.path.join(out, "stress_strain.png"), marks=marks,
                        title="%g %% pre-broken bonds (measured, bond virial)" % (100 * args.fraction))
summary = ex.write_summary(out, runs, {"fraction": args.fraction, "seeds": args.seeds,
                                       "vertical_splits": sum(r["vertical_split"] for r in runs),
                                       "vertical_split_criterion": ex.SPLIT})
print({k: v for k, v in summary.items() if k != "runs"})
