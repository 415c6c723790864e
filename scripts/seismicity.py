"""The seismicity model of Wang et al. (2000), Figs. 9-12: a sample with random faults under
increasing axial load and confining pressure; its earthquakes.

A 50 x 101 sample (4 times the paper's 25 x 51; --nx, --ny) of the paper's lattice and
bond law, bond strengths with Weibull heterogeneity of modulus 2 (--weibull; 0: uniform), random faults
(mesolith.defects.random_faults: uniform positions and directions, lengths P(l) ~ c l^-gamma
between 2 r0 and 10 r0, c = 0.002 faults per unit area by default: 139 faults), sigma1 = 0.2 t,
sigma2 = 0.2 sigma1 for t < 10 then constant (experiments.compression_engines lam=0.2,
hold_after=10). record.Catalog joins the micro-events (bond breaks, slips: onset spring energy + friction work of the
episode, --slip-energy onset for the spring energy only) within
1.5 r0 and 3 steps (--distance, --gap) into earthquakes; M = 2/3 log10(E / E_ref) (eq. 12), E_ref the
energy of the smallest earthquake with a bond break (see experiments.seismicity_run). The run
stops as run_to_failure does (stress below half its peak, 5 % shortening, or --t-end).

Writes: seismicity.csv (time series), seismicity_catalog.csv, seismicity_micro.csv,
faults.png (Fig. 9: the sample with its faults), failure.png (stages), rate.png (Fig. 10),
energy.png (Fig. 11: cumulative energy and Benioff strain), mt.png (Fig. 12: M-t with the
axial stress), local_mt.png (Fig. 12 read locally: the stress of the cells of 5 r0 where the
largest earthquakes before the peak are, --local-cell; summary.json "local_stress_drops": the
drops of the cells' stress at the earthquakes against random times, ml.seismic.local_stress_drops),
fmd.png (frequency-magnitude distribution with b three ways), vtk/ frames,
summary.json (with "onset_only": the same numbers for the catalog with the old slip energy,
the onset spring energy only, rebuilt from the micro-event log by seismic.rejoin; and the
friction-work part of the catalog's energy; with --radiation R, "radiated_catalog": the same numbers
for the earthquakes' radiated energies, the background share, the failure's radiated energy, and
radiated over released per earthquake by kind before and after the failure; and radiated.png,
radiated against released energy). About 25 s for the default (50 x 101) on one core (see doc/seismicity.md)

    ./dev run scripts/seismicity.py --out out/seismicity [--seed 1] [--density 0.002] [--gamma 2]
                                    [--nx 25 --ny 51] [--vtk-every 500]
"""
import argparse
import json
import os
import time

import numpy as np

import mesolith as ml
import mesolith.experiments as ex
import mesolith.plot as mplot

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--seed", type=int, default=1, help="seed of the fault population")
ex.add_seismic_arguments(p, nx=50, ny=101)
p.add_argument("--vtk-every", type=int, default=500)
p.add_argument("--rate-bin", type=float, default=2.0, help="time bin of the event rate (Fig. 10)")
p.add_argument("--local-cell", type=float, default=5.0,
               help="side (r0) of the cells of the local stresses (Fig. 12 read locally); 0: none")
args = p.parse_args()
out = ml.output_dir("out/seismicity")

t0 = time.time()
res = ex.seismicity_run(out, "seismicity", density=args.density, gamma=args.gamma, seed=args.seed,
                        vtk_every=args.vtk_every, local_cell_r0=args.local_cell, **ex.seismic_options(args))
wall = time.time() - t0
run, cat, ser = res["run"], res["catalog"], res["series"]
t, E, M = cat["start_time"], cat["energy"], cat["M"]
# a slip whose friction work came out < 0 (the trapezoidal rule at a velocity reversal: rare, of
# round-off size) may leave an earthquake with E <= 0: it counts as 0 (sqrt(E), sum E) and has no M
E = np.maximum(E, 0.0)
title = "%d x %d, %d faults (c = %g, gamma = %g), seed %d" % (args.nx, args.ny, run["faults"], args.density,
                                                              args.gamma, args.seed)

# Fig. 9: the sample and its faults at the start; the failure stages.
snaps = res["snapshots"]
sc = res["scene"]
ex.lattice_panels(snaps, os.path.join(out, "failure.png"), title=title)
plt = mplot._plt()
fig, ax = plt.subplots(figsize=(3.2, 4.6))
first = snaps.get("first_break", snaps["end"])
sn0 = dict(first, state=np.where(np.isin(np.arange(len(first["state"])), res["faults"].bonds), 2, 0))
ex.draw_lattice(ax, dict(sn0, pos=sc.bodies.pos * 0 + first["pos"]))
for a, b in zip(res["faults"].p0, res["faults"].p1):
    ax.plot([a[0], b[0]], [a[1], b[1]], color="tab:red", lw=1.0)
ax.set_title("Fig. 9: random faults\n" + title, fontsize=6.5)
fig.tight_layout()
fig.savefig(os.path.join(out, "faults.png"), dpi=130)
plt.close(fig)

mplot.event_rate(t, os.path.join(out, "rate.png"), width=args.rate_bin, title="Fig. 10: event rate; " + title)
mplot.released_energy(t, E, os.path.join(out, "energy.png"), title="Fig. 11: released energy; " + title)
big = int(np.argmax(E))
keep = M >= 0
mplot.mt_chart(t[keep], M[keep], os.path.join(out, "mt.png"), stress=(ser["time"], ser["stress.axial"]),
               title="Fig. 12: M-t (M >= 0) and measured axial stress", mark=t[big])
mb = M[keep]
fits = ml.seismic.gr_fits(mb)
mplot.fmd(mb, os.path.join(out, "fmd.png"), fits=fits, title="FMD; " + title)


def est(e):
    return None if e is None else {"b": e.b, "sigma": e.sigma if np.isfinite(e.sigma) else None, "mc": e.mc,
                                   "n": e.n, "a": e.a}


run.update(wall_seconds_total=wall, largest={"time": float(t[big]), "energy": float(E[big]), "M": float(M[big]),
                                              "links": int(cat["links"][big])},
           earthquakes_M_ge_0=int(keep.sum()), slip_only_earthquakes=int(np.sum((cat["tensile"] + cat["shear"]) == 0)),
           magnitude_range=[float(mb.min()), float(mb.max())],
           b={"maxc_plus_0.2": est(fits.maxc), "gof_90": est(fits.gof), "least_squares": est(fits.lsq)})

def catalog_numbers(c, M):
    """Counts, the largest earthquake and the b fits of a catalog with magnitudes M."""
    e = np.maximum(c["energy"], 0.0)
    k = int(np.argmax(e))
    ok = M >= 0
    f = ml.seismic.gr_fits(M[ok])
    brk = (c["tensile"] + c["shear"]) > 0
    order = np.sort(M[np.isfinite(M)])[::-1]
    return {"earthquakes": int(e.size), "with_breaks": int(brk.sum()), "slip_only": int((~brk).sum()),
            "earthquakes_M_ge_0": int(ok.sum()),
            "M_ge_0_before_peak": int(np.sum(ok & (c["start_time"] < run["time_at_peak"]))), "largest": {"time": float(c["start_time"][k]), "energy": float(e[k]),
                                                             "M": float(M[k]), "links": int(c["links"][k])},
            "second_M": float(order[1]) if order.size > 1 else None,
            "slip_only_M_max": float(M[~brk].max()) if (~brk).any() else None,
            "slip_only_energy_max": float(e[~brk].max()) if (~brk).any() else None,
            "b": {"maxc_plus_0.2": est(f.maxc), "gof_90": est(f.gof), "least_squares": est(f.lsq)}}


run["new"] = catalog_numbers(cat, M)
if "slip_work" in cat:
    run["slip_work_of_catalog_energy"] = float(np.sum(cat["slip_work"]) / np.sum(E))
if args.slip_energy == "episode":  # the old catalog (onset spring energy only) of the same run
    micro = ml.seismic.read_catalog(os.path.join(out, "seismicity_micro.csv"))
    old = ml.seismic.rejoin(micro, gap=args.gap, distance=args.distance * ex.PAPER["r0"], slip_work=False)
    ob = (old["tensile"] + old["shear"]) > 0
    e_ref_old = float(old["energy"][ob].min())
    with np.errstate(divide="ignore", invalid="ignore"):
        M_old = 2.0 / 3.0 * np.log10(old["energy"] / e_ref_old)
    run["onset_only"] = dict(catalog_numbers(old, M_old), e_ref=e_ref_old)
if "radiated" in cat:  # --radiation: the radiated energy of each earthquake (record.Catalog radiation_radius)
    Er = cat["radiated"]
    ok = (E > 0) & (Er > 0)
    brk = (cat["tensile"] + cat["shear"]) > 0
    before = t < t[big]  # before the largest earthquake (the failure)

    def ratio_stats(m):  # radiated over released per earthquake, and the sums, of a selection
        q = Er[m] / E[m]
        return {"earthquakes": int(m.sum()), "median": float(np.median(q)) if m.any() else None,
                "p10": float(np.percentile(q, 10)) if m.any() else None,
                "p90": float(np.percentile(q, 90)) if m.any() else None,
                "radiated": float(Er[m].sum()), "released": float(E[m].sum())}

    run["radiated_catalog"] = dict(
        catalog_numbers(dict(cat, energy=Er), cat["M_radiated"]), radiated_over_released=float(Er.sum() / E.sum()),
        background_fraction=float(run["radiated_background"] / run["damped"]),
        largest_radiated_over_released=float(Er[big] / E[big]), largest_share_of_radiated=float(Er[big] / Er.sum()),
        log_correlation=float(np.corrcoef(np.log10(E[ok]), np.log10(Er[ok]))[0, 1]),
        ratio={"breaks_before": ratio_stats(ok & brk & before), "slip_only_before": ratio_stats(ok & ~brk & before),
               "breaks_after": ratio_stats(ok & brk & ~before), "slip_only_after": ratio_stats(ok & ~brk & ~before)},
        magnitudes="M = 2/3 log10(E_radiated / e_ref), e_ref as above")
    fig, ax = plt.subplots(figsize=(4.2, 3.6))
    ax.loglog(E[ok & brk], Er[ok & brk], ".", ms=2, color="k", label="with a break")
    ax.loglog(E[ok & ~brk], Er[ok & ~brk], ".", ms=2, color="tab:orange", label="slip only")
    lo, hi = E[ok].min(), E[ok].max()
    ax.loglog([lo, hi], [lo, hi], "--", color="0.5", lw=0.8, label="radiated = released")
    ax.set_xlabel("released energy E (catalog)")
    ax.set_ylabel("radiated energy (damped, within %g r0)" % args.radiation)
    ax.legend(fontsize=6)
    ax.set_title("radiated against released energy per earthquake\n" + title, fontsize=6.5)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "radiated.png"), dpi=130)
    plt.close(fig)
if args.local_cell > 0:  # Fig. 12 read locally (doc/seismicity.md, "Local stress drops")
    grid = res["local"][0]
    t_peak = float(ser["time"][int(np.argmax(ser["stress.axial"]))])
    with np.errstate(divide="ignore"):
        Mu = 2.0 / 3.0 * np.log10(E / ex.E_UNIT)  # the shared scale: M >= 0 is at least one bond's energy
    pre = (t >= 10.0) & (cat["end_time"] < t_peak)
    dr = ml.seismic.local_stress_drops(cat, grid, window=1.0, t_range=(10.0, t_peak), seed=args.seed)
    run["local_stress_drops"] = {
        "cell_r0": args.local_cell, "window": 1.0, "t_range": [10.0, t_peak],
        "M_unit_ge": {"%g" % m: ml.seismic.drop_significance(dr["drop"][pre & (Mu >= m)], dr["null"][pre & (Mu >= m)])
                      for m in (-1.0, -0.5, 0.0)},
        "M_unit_ge_vs_other_cells": {"%g" % m: ml.seismic.drop_significance(dr["drop"][pre & (Mu >= m)],
                                                                            dr["null_cells"][pre & (Mu >= m)])
                                     for m in (-1.0, -0.5, 0.0)},
        "magnitudes": "M = 2/3 log10(E / E_UNIT), E_UNIT = %g" % ex.E_UNIT}
    big_pre = pre & (Mu >= 0.0) & np.isfinite(dr["drop"])
    cells = ml.seismic.cells_of_largest(dr["cell"], Mu, big_pre)
    marks = {c: [(t[i], "tab:red" if Mu[i] >= 0 else "0.6") for i in np.where(pre & (dr["cell"] == c) & (Mu >= -1))[0]]
             for c in cells}
    mplot.local_mt_chart(t, Mu, ser, grid, cells, os.path.join(out, "local_mt.png"), marks=marks,
                         t_range=(10.0, t_peak + 2.0), t_peak=t_peak,
                         title="Fig. 12 read locally: M-t (M = 2/3 log10(E / E_UNIT)) and k = s1 / sigma of the cells "
                               "of the largest earthquakes before the peak\n(cells of %g r0; red: M >= 0 in the cell, "
                               "grey: M >= -1); %s" % (args.local_cell, title))
ex.write_summary(out, [run], {"model": dict(ex.SEISMIC, density=args.density, gamma=args.gamma, gap=args.gap,
                                            weibull=args.weibull, distance_r0=args.distance),
                              "magnitudes": "M = 2/3 log10(E / e_ref), e_ref the smallest earthquake with a break"})
print(json.dumps(run, indent=1))
