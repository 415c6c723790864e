"""How fast the lattice stops ringing after a bond break: the energy the damping removes per step
(the ledger's dissipated['viscous'], written every step by a record.CSV beside the seismicity
run) against the steps since the last bond break, before the stress peak. It is the measurement
behind record.Catalog's radiated energy (doc/theory.md 6.3, doc/seismicity.md "The radiated
energy"): if the damped energy per step falls far below its level after a break once the
lattice is quiet, the damped energy is the waves' energy.

    ./dev run scripts/damping_after_breaks.py --out out/damping_after_breaks [--seed 1]

Default: the 25 x 51 pilot sample of doc/seismicity.md (c = 0.002, gamma = 1.5, faults 2-16 r0,
Weibull 2, stress control), about 3 s. Writes damped.csv (step, energy_dissipated_viscous) and
summary.json (per bin of steps since the last break: steps, mean and median damped energy per
step; the ratios of the first bin to the last).
"""
import argparse
import json
import os

import numpy as np

import mesolith as ml
import mesolith.experiments as ex
import mesolith.plot as mplot

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--seed", type=int, default=1)
p.add_argument("--nx", type=int, default=25)
p.add_argument("--ny", type=int, default=51)
p.add_argument("--gamma", type=float, default=1.5)
p.add_argument("--lmax", type=float, default=16.0, help="longest fault, in r0")
p.add_argument("--bins", type=int, nargs="+", default=[0, 30, 100, 300],
               help="lower edges of the bins of steps since the last break (the last bin is open)")
args = p.parse_args()
out = ml.output_dir("out/damping_after_breaks")
csv = ml.record.CSV(path=os.path.join(out, "damped.csv"), every=1, columns=["step", "energy_dissipated_viscous"])
res = ex.seismicity_run(out, "s", nx=args.nx, ny=args.ny, gamma=args.gamma, lmin_r0=2.0, lmax_r0=args.lmax,
                        seed=args.seed, extra_engines=[csv])
ser = mplot.read_csv(os.path.join(out, "damped.csv"))
step = np.asarray(ser["step"], np.int64)
dv = np.diff(np.concatenate([[0.0], ser["energy_dissipated_viscous"]]))  # per step (the first from 0)
micro = ml.seismic.read_catalog(os.path.join(out, "s_micro.csv"))
breaks = np.sort(np.asarray(micro["step"], np.int64)[np.asarray(micro["mechanism"]) != "slip"])
k = np.searchsorted(breaks, step, side="right") - 1  # the last break at or before each step
since = np.where(k >= 0, step - breaks[np.maximum(k, 0)], -1)
pre = (step < res["run"]["step_at_peak"]) & (since >= 0)
edges = list(args.bins) + [np.inf]
rows = []
for lo, hi in zip(edges[:-1], edges[1:]):
    m = pre & (since >= lo) & (since < hi)
    rows.append({"since_break_from": lo, "since_break_below": None if np.isinf(hi) else hi, "steps": int(m.sum()),
                 "damped_per_step": float(dv[m].mean()) if m.any() else None,
                 "damped_per_step_median": float(np.median(dv[m])) if m.any() else None})
    print("steps since the last break %s-%s: %d steps, damped energy per step: mean %s, median %s" % (
        lo, "" if np.isinf(hi) else hi, m.sum(), "%.3g" % dv[m].mean() if m.any() else "-",
        "%.3g" % np.median(dv[m]) if m.any() else "-"))
ratio = {}
for key in ("damped_per_step", "damped_per_step_median"):
    first, last = rows[0][key], rows[-1][key]
    ratio[key] = first / last if first and last else None
print("first bin / last bin: mean %s, median %s" % tuple("%.0f" % r if r else "-" for r in ratio.values()))
with open(os.path.join(out, "summary.json"), "w") as f:
    json.dump({"bins": rows, "first_over_last": ratio, "run": res["run"], "options": vars(args)}, f, indent=1,
              default=str)
