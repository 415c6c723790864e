"""Fig. 12's stress drops, read locally: does the stress around an earthquake drop when it happens?

Wang et al. (2000), Fig. 12: "Modeled magnitudes of events and main compressive stress curves.
The stress drops correspond to earthquakes." Under the paper's stress control the sample's mean
stress follows the applied 0.2 t and cannot drop before the failure (doc/seismicity.md), so the
drops are looked for in the local stress: record.VirialStress over a grid of cells of side a
(--sides, in r0), the most compressive principal stress s1 of each cell every 10 steps.

For each earthquake before the stress peak (after t = 10, the end of the confinement ramp),
ml.seismic.local_stress_drops measures the drop of k = s1 / sigma (its centroid's cell, sigma
the sample's measured stress) from the --window before its start to the --window after its
end, and the same at random times within --null-span of it in the same cell (the null: the
vibration and the other earthquakes; and, second, the same windows in random other cells: what
the whole sample does then). ml.seismic.drop_significance compares them: the median
drops and the fraction of the earthquakes above the null's 90th percentile (10 % if the
earthquakes changed nothing), with its binomial p-value; per earthquake size (M on the shared
scale M = 2/3 log10(E / E_UNIT), E_UNIT the energy of a mean bond at its tensile limit: M >= 0
is an earthquake of at least one bond's worth), pooled over the seeds and per seed.

Writes summary.json (every side x window x M threshold, pooled and per seed), local_mt.png (the
first seed: M-t with the local stress of the cells of the largest earthquakes before the peak,
Fig. 12's pair of charts read locally), stack.png (k around the earthquakes of M >= 0 before
the peak, median over them and over the null windows, relative to k before). About 12 s per
run of 50 x 101 on one core with the four default grids (87 s for seeds 2-8), 7 s with one
(--sides 5 --windows 1: 48 s for seeds 2-8).

    ./dev run scripts/local_stress_drops.py --out out/local_stress_drops [--seeds 1 2 3 4]
        [--sides 2.5 5 10 20] [--windows 0.3 1 2] [--m-min -1 -0.5 0] [--strain-rate 2e-4]
"""
import argparse
import os
import time

import numpy as np

import mesolith as ml
import mesolith.experiments as ex
import mesolith.plot as mplot

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4])
p.add_argument("--sides", type=float, nargs="+", default=[2.5, 5.0, 10.0, 20.0], help="cell sides, r0")
p.add_argument("--windows", type=float, nargs="+", default=[0.3, 1.0, 2.0], help="averaging windows, time")
p.add_argument("--m-min", type=float, nargs="+", default=[-1.0, -0.5, 0.0],
               help="smallest M (shared scale, E_UNIT) of the earthquakes compared")
p.add_argument("--null-draws", type=int, default=20)
p.add_argument("--null-span", type=float, default=5.0, help="null windows start within this time of the earthquake")
p.add_argument("--t-min", type=float, default=10.0, help="earthquakes from this time on (the confinement ramp ends at 10)")
p.add_argument("--show-side", type=float, default=5.0, help="cell side of the figures (one of --sides)")
p.add_argument("--show-window", type=float, default=1.0, help="window of the figures (one of --windows)")
p.add_argument("--lmin", type=float, default=ex.SEISMIC["lmin_r0"], help="shortest fault, r0")
p.add_argument("--lmax", type=float, default=ex.SEISMIC["lmax_r0"], help="longest fault, r0")
ex.add_seismic_arguments(p, nx=50, ny=101)
args = p.parse_args()
for name, vals in (("--sides", args.sides), ("--windows", args.windows)):
    if not all(v > 0 and np.isfinite(v) for v in vals) or len(set(vals)) != len(vals):
        p.error("%s %s: each must be a finite number > 0, given once" % (name, " ".join("%g" % v for v in vals)))
if not (args.null_span > 0 and args.null_draws >= 1):
    p.error("--null-span must be > 0 and --null-draws >= 1")
for name, v, allowed in (("--show-side", args.show_side, args.sides), ("--show-window", args.show_window, args.windows)):
    if v not in allowed:
        p.error("%s %g is not one of %s" % (name, v, allowed))
out = ml.output_dir("out/local_stress_drops")
t0 = time.time()

pooled = {}   # (side, window, m_min) -> lists of drops and null rows over the seeds
per_seed = {}
runs = []
shown = None
kept = {}  # seed -> (catalog, grid of --show-side, t_peak) for the stack
for seed in args.seeds:
    ts0 = time.time()
    res = ex.seismicity_run(os.path.join(out, "runs", "seed_%d" % seed), "seismicity", density=args.density,
                            gamma=args.gamma, seed=seed, vtk_every=0, local_cell_r0=args.sides,
                            lmin_r0=args.lmin, lmax_r0=args.lmax,
                            **ex.seismic_options(args))
    cat, ser = res["catalog"], res["series"]
    tser, sig = ser["time"], ser["stress.axial"]
    t_peak = float(tser[int(np.argmax(sig))])
    E = np.maximum(cat["energy"], 0.0)
    with np.errstate(divide="ignore"):
        M = 2.0 / 3.0 * np.log10(E / ex.E_UNIT)
    pre = (cat["start_time"] >= args.t_min) & (cat["end_time"] < t_peak)
    runs.append({"seed": seed, "t_peak": t_peak, "peak": float(sig.max()), "earthquakes": int(len(E)),
                 "pre_peak": int(pre.sum()), "wall_s": time.time() - ts0,
                 "pre_peak_M_ge": {"%g" % m: int((pre & (M >= m)).sum()) for m in args.m_min}})
    for g in res["local"]:
        if g["side_r0"] == args.show_side:
            kept[seed] = (cat, g, t_peak)
        for w in args.windows:
            r = ml.seismic.local_stress_drops(cat, g, window=w, t_range=(args.t_min, t_peak),
                                              null_draws=args.null_draws, null_span=args.null_span, seed=seed)
            for m in args.m_min:
                sel = pre & (M >= m)
                key = (g["side_r0"], w, m)
                d = pooled.setdefault(key, {"drop": [], "null": [], "null_cells": []})
                d["drop"].append(r["drop"][sel])
                d["null"].append(r["null"][sel])
                d["null_cells"].append(r["null_cells"][sel])
                per_seed.setdefault(key, []).append(ml.seismic.drop_significance(r["drop"][sel], r["null"][sel]))
            if seed == args.seeds[0] and g["side_r0"] == args.show_side and w == args.show_window:
                shown = dict(grid=g, drops=r, cat=cat, M=M, pre=pre, t_peak=t_peak, series=ser)
    print("seed %d: %d earthquakes, %d before the peak at t = %.1f, %.1f s" % (
        seed, len(E), pre.sum(), t_peak, time.time() - ts0), flush=True)

table = []
for (side, w, m), d in sorted(pooled.items()):
    q = ml.seismic.drop_significance(np.concatenate(d["drop"]), np.concatenate(d["null"]))
    qc = ml.seismic.drop_significance(np.concatenate(d["drop"]), np.concatenate(d["null_cells"]))
    ps = per_seed[(side, w, m)]
    table.append(dict(side_r0=side, window=w, m_min=m, **q, above_per_seed=[s["above"] for s in ps],
                      median_per_seed=[s["median"] for s in ps], n_per_seed=[s["n"] for s in ps],
                      other_cells={k: qc[k] for k in ("null_median", "null_q", "above", "p")}))
    print("side %4.1f r0, window %.1f, M >= %4.1f: n %4d, drop median %+.4f (null %+.4f), null p90 %.4f, "
          "above it %.2f (p = %.1e); per seed %s; other cells: p90 %.4f, above %.2f" % (
              side, w, m, q["n"], q["median"], q["null_median"], q["null_q"], q["above"], q["p"],
              " ".join("%.2f" % s["above"] for s in ps), qc["null_q"], qc["above"]))


# Figures of the first seed at --show-side, --show-window: M-t with the local stress of the
# cells of its largest earthquakes before the peak (Fig. 12 read locally).
sh = shown
cat, M, pre, cells = sh["cat"], sh["M"], sh["pre"], sh["drops"]["cell"]
top = max(args.m_min)
big = pre & (M >= top) & np.isfinite(sh["drops"]["drop"])
show_cells = ml.seismic.cells_of_largest(cells, M, big)
marks = {c: [(cat["start_time"][i], "tab:red" if M[i] >= top else "0.6")
             for i in np.where(pre & (cells == c) & (M >= top - 1.0))[0]] for c in show_cells}
mplot.local_mt_chart(cat["start_time"], M, sh["series"], sh["grid"], show_cells, os.path.join(out, "local_mt.png"),
                     marks=marks, t_range=(args.t_min, sh["t_peak"] + 2.0), t_peak=sh["t_peak"],
                     title="Fig. 12 read locally: M-t (M = 2/3 log10(E / E_UNIT)) and k = s1 / sigma of the cells of "
                           "the largest earthquakes\nbefore the peak (seed %d, cells of %g r0; red: M >= %g in the "
                           "cell, grey: M >= %g)" % (args.seeds[0], args.show_side, top, top - 1.0))

# Stack: k(t_s + lag) / k before, over the earthquakes of M >= max(m_min) before the peak of
# every seed, and over random times of the same cells (the null), at --show-side.
lags = np.round(np.arange(-30, 51) / 10.0, 10)
stack, null_stack = [], []
for seed in args.seeds:
    cat, grid, t_peak = kept[seed]
    E = np.maximum(cat["energy"], 0.0)
    with np.errstate(divide="ignore"):
        M = 2.0 / 3.0 * np.log10(E / ex.E_UNIT)
    rows, nul = ml.seismic.local_stress_stack(cat, grid, M >= top, lags, window=args.show_window,
                                              t_range=(args.t_min, t_peak), seed=seed)
    stack.append(rows)
    null_stack.append(nul)
stack, null_stack = np.concatenate(stack), np.concatenate(null_stack)
mplot.local_stack(lags, stack, null_stack, os.path.join(out, "stack.png"), label="earthquakes, M >= %g" % top,
                  title="local stress around the earthquakes before the peak\n(cells of %g r0, seeds %s)"
                        % (args.show_side, " ".join(map(str, args.seeds))))

whole = [j for j, lag in enumerate(lags) if lag == round(lag)]
stack_numbers = {"earthquakes": len(stack), "null": len(null_stack),
                 "median_at_lag": {"%g" % lags[j]: float(np.nanmedian(stack[:, j])) if len(stack) else None
                                   for j in whole},
                 "null_median_at_lag": {"%g" % lags[j]: float(np.nanmedian(null_stack[:, j])) if len(null_stack)
                                        else None for j in whole}}
ex.write_summary(out, runs, {"options": vars(args), "E_unit": ex.E_UNIT, "table": table, "stack": stack_numbers,
                             "shown_cells": show_cells, "wall_seconds": time.time() - t0})
print("%.1f s" % (time.time() - t0))
