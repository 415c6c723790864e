"""Uniaxial compression of the paper's homogeneous sample (Wang et al. 2000, Fig. 4).

25 x 51 particles (outline rows="outset", see mesolith.experiments), m = 1, r0 = 4, Kr = 1000,
nu = 0.2, eta = 0.6, dt = 0.01; sigma = 0.2 t on the top and bottom rows, whose lateral motion
is blocked (rough platens); fracture by criterion (7) with eps_m = 0.0075, C = 0.5, D = 1/6,
then friction states (rules a-h), contacts between fragments, viscosity (eq. 11). The run
stops when the measured axial stress (bond virial) has dropped to half its peak, or the axial
shortening exceeds 5 %, or at --t-end.

Writes into the output folder: stress_strain.csv (time series), stress_strain.png,
lattice.png (final state in the paper's style), failure.png (first break, peak, stages, end),
breaks.csv (every bond break: step, time, link, kind, x, y), vtk/uniaxial.pvd with its
frames, summary.json (peak stress, strain at the peak, breaks, steps, wall seconds, and the
measures of the X pattern: damage of the four triangles cut by the diagonals, breaks along
the diagonals).

    ./dev run scripts/uniaxial.py --out out/uniaxial [--t-end 400] [--vtk-every 500] [--elastic]
"""
import argparse
import os


import mesolith as ml
import mesolith.experiments as ex
import mesolith.plot as mplot

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
ex.add_run_arguments(p)
p.add_argument("--csv-every", type=int, default=10, help="steps between CSV rows")
p.add_argument("--elastic", action="store_true", help="no fracture (bonds unbreakable)")
p.add_argument("--eta", type=float, default=0.6, help="viscosity of eq. 11")
p.add_argument("--max-strain", type=float, default=0.05, help="stop when the axial shortening exceeds it")
args = p.parse_args()
out = ml.output_dir("out/uniaxial")

scene = ml.Scene(dt=ex.PAPER["dt"])
sample = ex.paper_sample(scene, eps_m=args.eps_m, C=args.C, rows=args.rows, elastic=args.elastic)
pos0 = scene.bodies.pos.copy()
scene.engines = ex.compression_engines(sample, out=out, name="stress_strain", eta=args.eta,
                                       fracture=not args.elastic, csv_every=args.csv_every,
                                       vtk_every=args.vtk_every, vtk_name="uniaxial", platens=args.platens)
run = ex.run_to_failure(scene, t_max=args.t_end, max_strain=args.max_strain, check_every=min(10, args.csv_every))
snaps = run.pop("snapshots")

data = mplot.read_csv(os.path.join(out, "stress_strain.csv"))
strain = -data["strain.axial"]
ex.stress_strain_figure([("applied (load.Stress)", strain, data["axial.stress"]),
                         ("measured (bond virial)", strain, data["stress.axial"])],
                        os.path.join(out, "stress_strain.png"), title="uniaxial compression, 25 x 51, sigma = 0.2 t",
                        marks=[None, (run["axial_strain_at_peak"], run["peak_axial_stress"])])
mplot.lattice(scene, os.path.join(out, "lattice.png"), title="t = %.1f" % scene.time)
ex.lattice_panels(snaps, os.path.join(out, "failure.png"),
                  keys=("peak", "broken_0.02", "broken_0.05", "broken_0.1", "broken_0.2", "end"),
                  title="homogeneous sample, uniaxial compression (%s platens)" % args.platens)

br = ex.breaks(scene)
ex.write_breaks(os.path.join(out, "breaks.csv"), br)

e = scene.energy()
run.update(name="homogeneous", rows=args.rows, platens=args.platens, eps_m=args.eps_m, C=args.C,
           **ex.broken_counts(scene))
if len(br["step"]):
    run["x_pattern"] = ex.x_measures(sample, pos0, br, snaps["end"])
summary = ex.write_summary(out, [run], {
    "particles": int(sample.n), "bonds": int(len(sample.bonds)), "E": sample.E, "nu": sample.nu,
    "energy_balance_error": e["balance"] / max(e["boundary_work"], 1e-300),
})
print(summary)
