"""Uniaxial compression of the paper's homogeneous sample (Wang et al. 2000, Fig. 4).

25 particles per row, 51 rows, m = 1, r0 = 4, Kr = 1000, nu = 0.2, eta = 0.6, dt = 0.01;
sigma = 0.2 t on the top and bottom rows; fracture by criterion (7) with eps_m = 0.0075,
C = 0.5, D = 1/6, then friction states (rules a-h), contacts between fragments, viscosity
(eq. 11). The run stops when the measured axial stress (bond virial) has dropped to half its
peak, or at --t-end.

Writes into the output folder: stress_strain.csv (time series), stress_strain.png,
lattice.png (final state in the paper's style), failure.png (first break, peak, end),
vtk/uniaxial.pvd with its frames, summary.json.

    ./dev run scripts/uniaxial.py --out out/uniaxial [--t-end 200] [--vtk-every 500] [--elastic]
"""
import argparse
import os

import mesolith as ml
import mesolith.experiments as ex
import mesolith.plot as mplot

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--t-end", type=float, default=200.0, help="latest end time (sigma = 0.2 t)")
p.add_argument("--vtk-every", type=int, default=500, help="steps between VTK frames")
p.add_argument("--csv-every", type=int, default=10, help="steps between CSV rows")
p.add_argument("--elastic", action="store_true", help="no fracture (bonds unbreakable)")
p.add_argument("--eta", type=float, default=0.6, help="viscosity of eq. 11")
args = p.parse_args()
out = ml.output_dir("out/uniaxial")

scene = ml.Scene(dt=0.01)
sample = ml.lattice.triangular(scene, nx=25, ny=51, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2,
                               eps_m=None if args.elastic else 0.0075, C=0.5, D=1 / 6)
scene.engines = ex.compression_engines(sample, out=out, name="stress_strain", eta=args.eta,
                                       fracture=not args.elastic, csv_every=args.csv_every,
                                       vtk_every=args.vtk_every)
for e in scene.engines:
    if e._type == "record.VTK":
        e.name = "uniaxial"
run = ex.run_to_failure(scene, t_max=args.t_end, check_every=min(50, args.csv_every * 5))
snaps = run.pop("snapshots")

data = mplot.read_csv(os.path.join(out, "stress_strain.csv"))
strain = -data["strain.axial"]
mplot.stress_strain([("applied (load.Stress)", strain, data["axial.stress"]),
                     ("measured (bond virial)", strain, data["stress.axial"])],
                    os.path.join(out, "stress_strain.png"), title="uniaxial compression, 25 x 51, sigma = 0.2 t")
mplot.lattice(scene, os.path.join(out, "lattice.png"), title="t = %.1f" % scene.time)
ex.lattice_panels(snaps, os.path.join(out, "failure.png"), title="homogeneous sample, uniaxial compression")

e = scene.energy()
run.update(name="homogeneous", **ex.broken_counts(scene))
summary = ex.write_summary(out, [run], {
    "particles": int(sample.n), "bonds": int(len(sample.bonds)), "E": sample.E, "nu": sample.nu,
    "energy_balance_error": e["balance"] / max(e["boundary_work"], 1e-300),
})
print(summary)
