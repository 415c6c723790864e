"""Uniaxial compression of a sample with a closed oblique crack (Wang et al. 2000, Fig. 6):
tensile wing cracks grow from the crack tips, along the load.

The paper's sample and loading as in scripts/uniaxial.py (25 x 51, rough platens, sigma =
0.2 t, eps_m = 0.0075, C = 0.5, eta = 0.6). The crack (the paper gives neither length nor
angle): the bonds crossing a segment of --length (default 40 = 10 r0) at --angle (default 45
degrees) through the centre become frictional contacts (state C, mu_s = 0.6).

Writes: oblique_crack.csv (time series), stress_strain.png, failure.png (peak, stages, end,
crack drawn), breaks.csv, vtk/oblique_crack.pvd, summary.json (peak, breaks, and per tip: the
tensile breaks within 3 r0 of it before the peak, the direction and sense of its wing).

    ./dev run scripts/oblique_crack.py --out out/oblique_crack [--length 40] [--angle 45]
"""
import argparse
import os

import mesolith as ml
import mesolith.experiments as ex
import mesolith.plot as mplot

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--length", type=float, default=40.0, help="crack length (10 r0)")
p.add_argument("--angle", type=float, default=45.0, help="crack angle from the x axis, degrees")
ex.add_run_arguments(p)
args = p.parse_args()
out = ml.output_dir("out/oblique_crack")

scene = ml.Scene(dt=ex.PAPER["dt"])
sample = ex.paper_sample(scene, eps_m=args.eps_m, C=args.C, rows=args.rows)
cut, (p0, p1) = ml.defects.oblique_crack(scene, sample, length=args.length, angle=args.angle)
scene.engines = ex.compression_engines(sample, out=out, name="oblique_crack", vtk_every=args.vtk_every,
                                       platens=args.platens)
run = ex.run_to_failure(scene, t_max=args.t_end)
snaps = run.pop("snapshots")
br = ex.breaks(scene)
ex.write_breaks(os.path.join(out, "breaks.csv"), br)

wings = ex.wing_measures(br, (p0, p1), sample.r0, until_step=run["step_at_peak"])
data = mplot.read_csv(os.path.join(out, "oblique_crack.csv"))
ex.stress_strain_figure([("measured (bond virial)", -data["strain.axial"], data["stress.axial"])],
                        os.path.join(out, "stress_strain.png"), marks=[(run["axial_strain_at_peak"],
                                                                        run["peak_axial_stress"])],
                        title="closed oblique crack, %g long, %g deg" % (args.length, args.angle))
ex.lattice_panels(snaps, os.path.join(out, "failure.png"),
                  keys=("first_break", "peak", "broken_0.02", "broken_0.05", "broken_0.1", "end"),
                  title="closed oblique crack, %g long, %g deg" % (args.length, args.angle))
run.update(name="oblique_crack", length=args.length, angle=args.angle, crack_bonds=int(len(cut)),
           tip0=p0.tolist(), tip1=p1.tolist(),
           breaks_before_peak=int((br["step"] <= run["step_at_peak"]).sum()),
           tensile_breaks_before_peak=int(((br["step"] <= run["step_at_peak"]) & (br["kind"] == 0)).sum()),
           breaks_near_tips_before_peak=[w["tensile_within_radius"] for w in wings], wings=wings,
           **ex.broken_counts(scene))
print(ex.write_summary(out, [run]))
