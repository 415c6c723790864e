"""Uniaxial compression of the paper's homogeneous sample (Wang et al. 2000, Fig. 4).

25 particles per row, 51 rows, m = 1, r0 = 4, Kr = 1000, nu = 0.2, dt = 0.01; the stress
sigma = 0.2 t is applied on the top and bottom rows. Elastic for now: the fracture criterion
(eq. 7), friction states and viscosity come with the constitutive-model engines.

Writes into the output folder: stress_strain.csv (time series), stress_strain.png, lattice.png
(final state in the paper's style), vtk/uniaxial.pvd with its frames, summary.json.

    ./dev run scripts/uniaxial.py --out out/uniaxial [--t-end 50] [--vtk-every 500]
"""
import argparse
import json
import math
import os
import time

import numpy as np

import mesolith as ml
import mesolith.plot as mplot

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--t-end", type=float, default=50.0, help="end time (sigma = 0.2 t_end at the end)")
p.add_argument("--vtk-every", type=int, default=500, help="steps between VTK frames")
p.add_argument("--csv-every", type=int, default=10, help="steps between CSV rows")
args = p.parse_args()
out = ml.output_dir("out/uniaxial")

scene = ml.Scene(dt=0.01)
sample = ml.lattice.triangular(scene, nx=25, ny=51, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2)
rate = 0.2
os.makedirs(os.path.join(out, "vtk"), exist_ok=True)
scene.engines = [
    ml.integrate.Verlet(),
    ml.bond.Linear(),
    ml.load.Stress(bodies=sample.top, direction=(0.0, -1.0), rate=rate, label="axial"),
    ml.load.Stress(bodies=sample.bottom, direction=(0.0, 1.0), rate=rate, label="axial_bottom"),
    ml.record.SampleStrain(top=sample.top, bottom=sample.bottom, left=sample.left, right=sample.right),
    ml.record.CSV(path=os.path.join(out, "stress_strain.csv"), every=args.csv_every,
                  columns=["time", "step", "axial.stress", "strain.axial", "strain.lateral", "energy_kinetic",
                           "energy_strain", "energy_boundary_work", "energy_balance"]),
    ml.record.VTK(directory=os.path.join(out, "vtk"), name="uniaxial", every=args.vtk_every),
]
steps = int(round(args.t_end / scene.dt))
t0 = time.time()
scene.run(steps=steps)
wall = time.time() - t0

data = mplot.read_csv(os.path.join(out, "stress_strain.csv"))
strain = -data["strain.axial"]
stress = data["axial.stress"]
mplot.stress_strain([("", strain, stress)], os.path.join(out, "stress_strain.png"),
                    title="uniaxial compression, 25 x 51, sigma = 0.2 t (elastic)")
mplot.lattice(scene, os.path.join(out, "lattice.png"), title="t = %.1f" % scene.time)

# Apparent modulus from the boundary (applied stress over axial strain), fitted over the
# second half of the ramp, against the calibrated E of the sample.
half = slice(len(strain) // 2, None)
E_boundary = float(np.polyfit(strain[half], stress[half], 1)[0])
e = scene.energy()
summary = {
    "runs": [{
        "name": "homogeneous",
        "peak_axial_stress": float(stress.max()),
        "axial_strain_at_peak": float(strain[np.argmax(stress)]),
        "bonds_broken_tension": 0,
        "bonds_broken_shear": 0,
        "steps": steps,
        "wall_seconds": wall,
    }],
    "particles": int(sample.n),
    "bonds": int(len(sample.bonds)),
    "E_input": sample.E,
    "E_boundary": E_boundary,
    "E_boundary_deficit": 1.0 - E_boundary / sample.E,
    "energy_balance_error": e["balance"] / max(e["boundary_work"], 1e-300),
    "note": "elastic: the fracture criterion and friction states are not yet in the engine list",
}
with open(os.path.join(out, "summary.json"), "w") as f:
    json.dump(summary, f, indent=2)
print(json.dumps(summary, indent=2))
