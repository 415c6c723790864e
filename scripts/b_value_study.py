"""b-values of the seismicity model against the fault density c and the length exponent gamma
(Wang et al. 2000, Figs. 13-14).

The model of scripts/seismicity.py (sigma1 = 0.2 t, sigma2 = 0.2 sigma1 held after t = 10,
Weibull strengths of modulus 2, joining gap 3 and 1.5 r0) with random faults of
P(l) ~ c l^-gamma between --lmin and --lmax (in r0), one run per (point, seed). Four series:

  c:       b against c at gamma = --gamma (c = faults per unit area, the paper's "density");
  gamma:   b against gamma at c = --density: the same number of faults, their lengths change
           (the literal reading of P(l) = c l^-gamma with c the density of faults);
  gammaL:  b against gamma at a fixed total fault length: c(gamma) = c_fixed L(gamma_fixed) /
           L(gamma), L the mean length of the law (a control: fewer, longer faults at small
           gamma, so that only the shape of the population changes, not the cut length).
  gammaN:  b against gamma with n(l) = c l^-gamma (per unit area and unit length, l in r0) at
           fixed c: the number of faults c_fixed I(gamma) / I(gamma_fixed), I = int l^-gamma dl
           over [lmin, lmax], falls with gamma (the other reading of the paper's law).

Magnitudes on one scale for all runs, M = 2/3 log10(E / E_unit), E_unit the strain energy of a
bond of mean strength at its tensile limit. Estimators of b per point:

  common_maxc (the primary one): Aki-Utsu maximum likelihood above ONE mc per series, the
            maximum curvature + 0.2 of the pooled magnitudes of all the series' runs; per point
            the pooled catalog of its seeds (Shi-Bolt error and bootstrap error over seeds) and
            the mean of the per-run values (+- std / sqrt(n)). (GOF at 90 % puts the mc of a
            large pooled catalog inside a roll-off: see tests/python/test_seismic.py.)
  common_gof: the same with the GOF (90 %) mc of the series' pooled magnitudes.
  gof, maxc, lsq: per run, mc by GOF 90 % / maxc + 0.2, least squares above maxc + 0.2
            (mean over seeds +- standard error).

--window pre-peak: fit only the earthquakes that start before the peak of the measured stress
(the default fits the whole run, the macroscopic failure and the post-peak events included).

Trends: least-squares slope of b against log10 c (per decade) or against gamma, with the 95 %
percentile interval of a paired bootstrap over seeds (a seed is one strength field, shared by
the points of a series; for common_* the mc is chosen again in every replicate), and the
Student-t interval of the per-seed slopes; for common_*, the same with mc raised by 0.2, 0.4, 0.6
(summary.json mc_common.<series>.scan).

Writes: b_vs_c.png, b_vs_gamma.png, fmd_c.png, fmd_gamma.png, runs/<name>_catalog.csv and
runs/<name>_run.json, summary.json ({"c": {c: {method: {"per_seed", "mean", "error"}}},
"gamma": {...}, "gammaL": {...}, "gammaN": {...}, "trends": {series: {method: slope, ci, ...}}, "runs"}).
Default: 35 x 71, faults 2-20 r0, seeds 1 2, series c and gamma: 14 runs, about 2 minutes on 2
shared cores (125 s). The study of doc/seismicity.md (104 runs of 50 x 101, 12-33 s each, about
50 minutes with the analysis):

    ./dev run scripts/b_value_study.py --out out/b_full --nx 50 --ny 101 --lmax 32 \\
          --seeds 1 2 3 4 5 6 7 8 --series gamma c gammaL gammaN
--reuse: take the runs already in <out>/runs (same names) instead of running them again.
Variants of the model (experiments.add_seismic_arguments): --strain-rate (displacement control),
--eta, --fault-mu-s, --fault-mu-d, --fault-angles, --fault-spread, --weibull, --lam; with
--mechanisms, what the earthquakes are (fault slip or breaks; doc/seismicity.md, issue 5).
A slip's energy (issue 5): by default the energy its episode dissipates (onset spring energy +
friction work until it re-locks or departs; --slip-energy onset runs with the spring energy
only). --no-slip-work fits the onset-only catalog (the one before issue 5) rebuilt from each
run's micro-event log (seismic.rejoin slip_work=False, the catalog record.Catalog writes with
slip_work=False): the old and the new energies on the same runs, e.g. with --reuse.
--no-slip-hold: the new energies, but the slips joined as instantaneous micro-events at their
onsets (seismic.rejoin hold=False; what the friction work does to the energies, without the
earthquakes a sliding contact holds open).
--radiation R (in r0) books each earthquake's radiated energy (record.Catalog radiation_radius);
--energy radiated then fits magnitudes of that energy, M = 2/3 log10(E_radiated / E_unit).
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
p.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
p.add_argument("--densities", type=float, nargs="+", default=[0.001, 0.002, 0.004, 0.008])
p.add_argument("--gammas", type=float, nargs="+", default=[1.5, 2.0, 2.5, 3.0])
p.add_argument("--lmin", type=float, default=2.0, help="shortest fault, in r0")
p.add_argument("--lmax", type=float, default=20.0, help="longest fault, in r0")
p.add_argument("--series", nargs="+", default=["c", "gamma"], choices=["c", "gamma", "gammaL", "gammaN"])
p.add_argument("--boot", type=int, default=1000, help="bootstrap replicates")
p.add_argument("--reuse", action="store_true", help="reuse runs found in <out>/runs")
p.add_argument("--window", choices=["all", "pre-peak"], default="all",
               help="the earthquakes fitted: all of the run, or those starting before the stress peak")
p.add_argument("--mechanisms", action="store_true",
               help="per run, the shares of the earthquakes above the run's maxc + 0.2 whose energy is mostly "
                    "fault slip / breaks, and the fault-slip share of their energy (seismic.fault_involvement)")
p.add_argument("--no-slip-work", action="store_true",
               help="fit the onset-only catalog (slip energy = onset spring energy, before issue 5), rebuilt from "
                    "each run's micro-event log by seismic.rejoin(slip_work=False)")
p.add_argument("--no-slip-hold", action="store_true",
               help="fit the catalog rebuilt from each run's micro-event log with the slips' episode energy but "
                    "joined as instantaneous micro-events at their onsets (seismic.rejoin hold=False): the energy "
                    "part of the new slip energy without its joining part")
p.add_argument("--breaks-only", action="store_true",
               help="fit the catalog of the bond breaks alone, rebuilt from each run's micro-event log by "
                    "seismic.rejoin(slips=False): no slip is an event and none joins or holds an earthquake (for "
                    "open, frictionless faults, whose slips release no energy)")
p.add_argument("--mechanism-mc", type=float, default=None,
               help="with --mechanisms: count the earthquakes above this M instead of each run's maxc + 0.2")
ex.add_energy_argument(p)
ex.add_seismic_arguments(p, nx=35, ny=71)  # --density, --gamma: the fixed value of the other series
args = p.parse_args()
ex.check_energy_argument(p, args)
args.c_fixed, args.gamma_fixed = args.density, args.gamma
out = ml.output_dir("out/b_value_study")
rdir = os.path.join(out, "runs")
os.makedirs(rdir, exist_ok=True)
R0 = ex.PAPER["r0"]
E_UNIT = ex.E_UNIT
PER_RUN = ("gof", "maxc", "lsq")
cache, runs = {}, []
t0 = time.time()


def est(e):
    if e is None or not np.isfinite(e.b):
        return None
    return {"b": e.b, "sigma": e.sigma if np.isfinite(e.sigma) else None, "mc": e.mc, "n": e.n}


def mechanism(name, c, g, seed, cat, micro, keep, n_fault_bonds):
    """What the earthquakes above the run's maxc + 0.2 (of the fitted window) are: the faults
    are drawn again on a fresh lattice (the same seed gives the same faults). micro: the
    micro-event log of the catalog `cat` (its energies and earthquake column). The magnitudes, the
    earthquakes above mc and the rank correlation of energy and fault length are of --energy; the
    kinds (fault slip, break) and the fault-slip share are of the released energies."""
    sc = ml.Scene(dt=ex.PAPER["dt"])
    smp = ml.lattice.triangular(sc, nx=args.nx, ny=args.ny, r0=R0, mass=ex.PAPER["mass"], Kr=ex.PAPER["Kr"],
                                nu=ex.PAPER["nu"], eps_m=ex.DEFAULTS["eps_m"], C=ex.DEFAULTS["C"], D=ex.PAPER["D"],
                                rows=ex.DEFAULTS["rows"])
    fs = ml.defects.random_faults(sc, smp, c, g, args.lmin * R0, args.lmax * R0, seed=seed, angles=args.fault_angles,
                                  spread=args.fault_spread)
    if len(fs.bonds) != n_fault_bonds:
        raise RuntimeError("%s: the faults drawn again cut %d bonds, the run's %d" % (name, len(fs.bonds), n_fault_bonds))
    fi = ml.seismic.fault_involvement(micro, fs.fault_of_links, fs.length / R0, n_earthquakes=cat["id"].size)
    E = ex.catalog_energy(cat, args.energy, name)  # the fitted energy (magnitudes, the big ones, rho)
    M = np.full(E.size, -np.inf)
    M[keep] = 2.0 / 3.0 * np.log10(E[keep] / E_UNIT)
    mc = args.mechanism_mc if args.mechanism_mc is not None else ml.seismic.mc_maxc(M[keep], correction=0.2)
    big = keep & (M >= mc)
    fault = fi["fault_slip_energy"] > 0.5 * fi["energy"]
    brk = fi["break_energy"] > 0.5 * fi["energy"]
    fq = big & fault
    nan = float("nan")
    slips = (micro["mechanism"] == "slip") & (fs.fault_of_links(micro["link"]) >= 0)
    link_slip_E = np.asarray(micro["energy"], float)[slips]
    rho = nan
    if fq.sum() > 5:  # Spearman rank correlation of the longest slipping fault and the energy
        def rank(v):
            return np.argsort(np.argsort(v, kind="stable"), kind="stable").astype(float)
        rho = float(np.corrcoef(rank(fi["longest"][fq]), rank(E[fq]))[0, 1])
    return {"mc": float(mc), "n_above_mc": int(big.sum()), "fault_slip": float(fault[big].mean()),
            "break": float(brk[big].mean()), "fault_slip_energy": float(fi["fault_slip_energy"][big].sum() / cat["energy"][big].sum()),
            "fault_links_per_fault_slip_quake_median": float(np.median(fi["fault_slip_links"][fq])) if fq.any() else nan,
            "fault_links_per_fault_slip_quake_p90": float(np.percentile(fi["fault_slip_links"][fq], 90)) if fq.any() else nan,
            "M_max_fault_slip": float(M[fq].max()) if fq.any() else nan,
            "M95_fault_slip": float(np.percentile(M[fq], 95)) if fq.any() else nan,
            "M95_break": float(np.percentile(M[big & brk], 95)) if (big & brk).any() else nan,
            "rho_longest_fault_energy": rho,
            "fault_links_per_fault_slip_quake_max": float(fi["fault_slip_links"][fq].max()) if fq.any() else nan,
            # the slipping fault links of a fault-slip earthquake over the bonds its longest fault owns
            "fault_fraction_slipping_median": float(np.median(fi["fault_slip_links"][fq] / owned_by_longest(fs, fi, fq)))
            if fq.any() else nan,
            "energy_per_fault_link_slip_median": float(np.median(link_slip_E)) / E_UNIT if link_slip_E.size else nan,
            "energy_per_fault_link_slip_p99": float(np.percentile(link_slip_E, 99)) / E_UNIT if link_slip_E.size else nan}


def owned_by_longest(fs, fi, sel):
    """The number of cut bonds owned by the longest slipping fault of each selected earthquake."""
    order = np.argsort(fs.length)
    k = order[np.searchsorted(fs.length[order], fi["longest"][sel] * R0)]
    return np.maximum(np.bincount(fs.owner, minlength=fs.length.size)[k], 1)


def one(c, g, seed):
    """Magnitudes (E_unit scale) and the run record of one run (cached; --reuse: from disk)."""
    name = "c%.6g_gamma%g_l%g-%g_%dx%d_seed%d" % (c, g, args.lmin, args.lmax, args.nx, args.ny, seed)
    if name in cache:
        return cache[name]
    cpath, jpath = os.path.join(rdir, name + "_catalog.csv"), os.path.join(rdir, name + "_run.json")
    rebuilt_ids = None  # the earthquake of each micro-event where the catalog was rebuilt for another hold_vt
    if args.reuse and os.path.exists(cpath) and os.path.exists(jpath):
        with open(jpath) as f:
            r = json.load(f)
        cat = ml.seismic.read_catalog(cpath)
        booked = r.get("slip_energy", "onset")  # runs from before issue 5 booked the onset only
        if booked != args.slip_energy and not (args.no_slip_work and args.slip_energy == "episode"):
            raise RuntimeError("%s: the run booked slip energy %r, asked %r" % (name, booked, args.slip_energy))
        if float(r.get("hold_vt", 0.0)) != args.hold_vt:
            vpath = os.path.join(rdir, name + "_vt.csv")
            if not (r.get("vt_log") and os.path.exists(vpath)):
                raise RuntimeError("%s: the run's catalog was made with hold_vt %r, asked %r, and the run has no log "
                                   "of its slip checks to rebuild it from (--vt-log)" % (name, r.get("hold_vt", 0.0),
                                                                                         args.hold_vt))
            # the catalog of the asked hold_vt, rebuilt from the run's micro-event log and slip checks
            cat, rebuilt_ids = ml.seismic.rejoin(ml.seismic.read_catalog(os.path.join(rdir, name + "_micro.csv")),
                                                 gap=args.gap, distance=args.distance * R0, hold_vt=args.hold_vt,
                                                 vt_log=ml.seismic.read_catalog(vpath), labels=True)
            cat["id"] = np.arange(cat["energy"].size)
            r = dict(r, hold_vt=args.hold_vt, catalog="hold_vt %g, rebuilt from the slip checks (vt log)" % args.hold_vt)
        if (float(r.get("radiation_r0", 0.0)), int(r.get("radiation_coda", 30))) != (args.radiation, args.radiation_coda):
            raise RuntimeError("%s: the run booked the radiated energy with radius %g r0 and coda %d (0: none), asked "
                               "%g r0 and %d (--radiation, --radiation-coda)" % (
                                   name, float(r.get("radiation_r0", 0.0)), int(r.get("radiation_coda", 30)),
                                   args.radiation, args.radiation_coda))
        if (r.get("fault_strength"), r.get("fault_weibull", True)) != (args.fault_strength, not args.fault_uniform):
            raise RuntimeError("%s: the run was made with fault strength %r (Weibull on the faults: %r), asked %r (%r)"
                               " (--fault-strength, --fault-uniform)" % (name, r.get("fault_strength"),
                                                                         r.get("fault_weibull", True),
                                                                         args.fault_strength, not args.fault_uniform))
        made, asked = ex.friction_record(r), ex.seismic_options(args)["friction"]
        asked = ex.friction_options(asked)
        if made != asked:
            raise RuntimeError("%s: the run was made with the friction options %r, asked %r (no --reuse, or "
                               "another --out)" % (name, made, asked))
    else:
        res = ex.seismicity_run(rdir, name, density=c, gamma=g, lmin_r0=args.lmin, lmax_r0=args.lmax, seed=seed,
                                csv_every=50, **ex.seismic_options(args))
        r, cat = res["run"], res["catalog"]
        r.update(name=name, lmin_r0=args.lmin, lmax_r0=args.lmax)
        with open(jpath, "w") as f:
            json.dump(r, f, indent=1)
    micro = None
    if sum([args.no_slip_work, args.no_slip_hold, args.breaks_only]) > 1:
        raise RuntimeError("--no-slip-work, --no-slip-hold and --breaks-only are different catalogs: give one")
    if args.no_slip_work or args.no_slip_hold or args.breaks_only or args.mechanisms:
        micro = ml.seismic.read_catalog(os.path.join(rdir, name + "_micro.csv"))
        if rebuilt_ids is not None:
            micro = dict(micro, earthquake=rebuilt_ids)
    if args.no_slip_work and r.get("slip_energy", "onset") == "episode":
        cat, ids = ml.seismic.rejoin(micro, gap=args.gap, distance=args.distance * R0, slip_work=False, labels=True)
        cat["id"] = np.arange(cat["energy"].size)
        micro = dict(micro, energy=micro["onset_energy"], earthquake=ids)
        r = dict(r, catalog="onset-only, rejoined from the micro-event log")
    elif args.no_slip_hold:
        if r.get("slip_energy", "onset") != "episode":
            raise RuntimeError("%s: --no-slip-hold needs runs booked with the episode slip energy" % name)
        cat, ids = ml.seismic.rejoin(micro, gap=args.gap, distance=args.distance * R0, hold=False, labels=True)
        cat["id"] = np.arange(cat["energy"].size)
        micro = dict(micro, earthquake=ids)
        r = dict(r, catalog="episode energy, slips joined at their onsets, rejoined from the micro-event log")
    elif args.breaks_only:
        cat, ids = ml.seismic.rejoin(micro, gap=args.gap, distance=args.distance * R0, slips=False, labels=True)
        cat["id"] = np.arange(cat["energy"].size)
        micro = dict(micro, earthquake=ids)
        r = dict(r, catalog="bond breaks only, rejoined from the micro-event log")
    E = ex.catalog_energy(cat, args.energy, name)
    keep = E > 0
    if args.window == "pre-peak":
        keep &= cat["start_time"] < r["time_at_peak"]
    M = 2.0 / 3.0 * np.log10(E[keep] / E_UNIT)
    fits = ml.seismic.gr_fits(M)
    r = dict(r, n_events=int(M.size), b={m: est(getattr(fits, m)) for m in PER_RUN})
    if args.mechanisms:
        r["mechanism"] = mechanism(name, c, g, seed, cat, micro, keep, r["fault_bonds"])
    runs.append(r)
    cache[name] = (M, r)
    F2 = lambda fit: "%.2f" % fit.b if fit else "-"  # (no fit: too few earthquakes)
    print("%s: %d faults (%d cut bonds), %d earthquakes, M %s, b gof %s maxc %s lsq %s, %.1f s" % (
        name, r["faults"], r["fault_bonds"], M.size, "%.2f to %.2f" % (M.min(), M.max()) if M.size else "-",
        F2(fits.gof), F2(fits.maxc), F2(fits.lsq), r["wall_seconds"]), flush=True)
    return cache[name]


mean_len = lambda g: ml.defects.power_law_mean(g, args.lmin, args.lmax)
# n(l) = c l^-gamma faults per unit area and unit length (l in r0): their number is c times this
law_integral = lambda g: (np.log(args.lmax / args.lmin) if abs(g - 1) < 1e-12 else
                          (args.lmax ** (1 - g) - args.lmin ** (1 - g)) / (1 - g))
SERIES = {  # name: (points, (c, gamma) of a point, x of the trend, x label)
    "c": (args.densities, lambda x: (x, args.gamma_fixed), np.log10, "log10 c"),
    "gamma": (args.gammas, lambda x: (args.c_fixed, x), lambda x: x, "gamma"),
    "gammaL": (args.gammas, lambda x: (args.c_fixed * mean_len(args.gamma_fixed) / mean_len(x), x),
               lambda x: x, "gamma"),
    "gammaN": (args.gammas, lambda x: (args.c_fixed * law_integral(x) / law_integral(args.gamma_fixed), x),
               lambda x: x, "gamma"),
}


def analyse(key):
    pts, cg, fx, _ = SERIES[key]
    data = [[one(*cg(x), s) for s in args.seeds] for x in pts]
    mags = [[d[0] for d in row] for row in data]
    xs = fx(np.asarray(pts, float))
    table, trends = {}, {}
    for k, x in enumerate(pts):
        c, g = cg(x)
        rr = [d[1] for d in data[k]]
        table["%g" % x] = {"c": c, "gamma": g, "faults": [r["faults"] for r in rr],
                           "cut_bonds": [r["fault_bonds"] for r in rr],
                           "cut_fraction": float(np.mean([r["fault_bonds"] / r["bonds"] for r in rr])),
                           "mean_length_r0": mean_len(g), "n_events": [r["n_events"] for r in rr]}
        if args.mechanisms:
            table["%g" % x]["mechanism"] = {k: float(np.nanmean([r["mechanism"][k] for r in rr]))
                                            for k in rr[0]["mechanism"]}
    info = {"scan": {}}
    for method, mc in (("common_maxc", "maxc"), ("common_gof", "gof")):
        bt = ml.seismic.b_trend(mags, xs, mc=mc, n_boot=args.boot, seed=1)
        info[method] = bt["mc"]
        for k, x in enumerate(pts):
            pt = bt["points"][k]
            pb = pt["pooled"]
            table["%g" % x][method] = {
                "per_seed": pt["per_seed"], "n_per_seed": pt["n_per_seed"], "mean": pt["mean"], "error": pt["error"],
                "pooled": {"b": pb.b, "sigma": pb.sigma, "n": pb.n, "boot_error": pt["boot_error"]}, "mc": bt["mc"]}
        trends[method] = {"pooled": bt["slope"], "mean": bt["slope_mean"], "per_seed": bt["slope_per_seed"],
                          "shi_bolt": bt["slope_shi_bolt"]}
        # how the trend depends on where the fit starts: the same, with mc raised in steps of 0.2
        scan = []
        for dm in (0.0, 0.2, 0.4, 0.6):
            st = ml.seismic.b_trend(mags, xs, mc=bt["mc"] + dm, n_boot=200, seed=2)
            scan.append({"mc": bt["mc"] + dm, "pooled_b": [q["pooled"].b for q in st["points"]],
                         "n_min": int(min(min(q["n_per_seed"]) for q in st["points"])),
                         "slope": st["slope"], "per_seed": st["slope_per_seed"]})
        info["scan"][method] = scan
    for method in PER_RUN:
        vals = [[(d[1]["b"][method] or {"b": np.nan})["b"] for d in row] for row in data]
        for k, x in enumerate(pts):
            v = np.array([b for b in vals[k] if np.isfinite(b)])
            table["%g" % x][method] = {"per_seed": [float(b) for b in vals[k]],
                                       "mean": float(v.mean()) if v.size else None,
                                       "error": float(v.std(ddof=1) / np.sqrt(v.size)) if v.size > 1 else None}
        trends[method] = {"mean": ml.seismic.slope_bootstrap(vals, xs, n_boot=args.boot, seed=1),
                          "per_seed": ml.seismic.paired_slopes(vals, xs)}
    return table, trends, info, [np.concatenate(m) for m in mags]


results = {key: analyse(key) for key in args.series}
wall = time.time() - t0


def F(v):
    return "%+.3f" % v if v is not None and np.isfinite(v) else "nan"


# ---- figures ---------------------------------------------------------------------------------
plt = mplot._plt()
STYLE = {"common_maxc": ("MLE, one mc (pooled maxc+0.2), pooled seeds", "C0"),
         "common_gof": ("MLE, one mc (pooled GOF 90 %), pooled seeds", "C1"),
         "gof": ("MLE, GOF mc per run", "C2"), "maxc": ("MLE, maxc+0.2 per run", "C3"),
         "lsq": ("least squares per run", "C4")}


def panel(ax, key, title):
    pts, cg, fx, xlab = SERIES[key]
    table, trends, info, _ = results[key]
    xs = np.asarray(pts, float)
    span = np.ptp(fx(xs)) or 1.0
    for k, m in enumerate(STYLE):
        lab, col = STYLE[m]
        off = (k - 2) * 0.015 * span
        if m.startswith("common"):
            y = np.array([table["%g" % x][m]["pooled"]["b"] for x in pts])
            e = np.array([table["%g" % x][m]["pooled"]["boot_error"] for x in pts])
        else:
            y = np.array([table["%g" % x][m]["mean"] or np.nan for x in pts], float)
            e = np.array([table["%g" % x][m]["error"] or 0.0 for x in pts], float)
        X = fx(xs) + off
        s = trends[m]["pooled" if m.startswith("common") else "mean"]
        ax.errorbar(X, y, yerr=e, fmt="o-", ms=3, lw=1, capsize=2, color=col,
                    label="%s: slope %s [%s, %s]" % (lab, F(s["value"]), F(s["ci"][0]), F(s["ci"][1])))
        for xx, x in zip(X, pts):
            ax.plot(np.full(len(args.seeds), xx), table["%g" % x][m]["per_seed"], ".", ms=2, color=col, alpha=0.4)
    ax.set_xlabel(xlab + (" (c in faults per unit area)" if key == "c" else ""))
    ax.set_ylabel("b (%d seeds)" % len(args.seeds))
    ax.set_title(title, fontsize=7)
    ax.legend(fontsize=5)
    ax.grid(alpha=0.3)


size = "%d x %d, faults %g-%g r0" % (args.nx, args.ny, args.lmin, args.lmax)
if "c" in results:
    fig, ax = plt.subplots(figsize=(5.2, 3.8))
    panel(ax, "c", "Fig. 13: b against c (gamma = %g; %s)" % (args.gamma_fixed, size))
    fig.tight_layout()
    fig.savefig(os.path.join(out, "b_vs_c.png"), dpi=130)
    plt.close(fig)
gk = [k for k in ("gamma", "gammaL", "gammaN") if k in results]
if gk:
    fig, axs = plt.subplots(1, len(gk), figsize=(5.2 * len(gk), 3.8), squeeze=False)
    for ax, k in zip(axs[0], gk):
        panel(ax, k, "Fig. 14: b against gamma, %s" % (
            "c = %g (fixed number of faults)" % args.c_fixed if k == "gamma" else
            "fixed total length (c = %g at gamma = %g)" % (args.c_fixed, args.gamma_fixed) if k == "gammaL" else
            "n(l) = c l^-gamma, c fixed (fewer faults at larger gamma)"))
    fig.suptitle(size, fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "b_vs_gamma.png"), dpi=130)
    plt.close(fig)
for key in results:
    pts = SERIES[key][0]
    fig, ax = plt.subplots(figsize=(4.8, 3.4))
    for x, M in zip(pts, results[key][3]):
        edges, _, cum = ml.seismic.fmd(M)
        ax.semilogy(edges, cum / len(args.seeds), "o-", ms=2, lw=0.8, label="%s = %g" % (key.rstrip("L"), x))
    ax.axvline(results[key][2]["common_maxc"], color="0.3", ls="--", lw=0.8, label="common mc (maxc + 0.2)")
    ax.axvline(results[key][2]["common_gof"], color="0.6", ls=":", lw=0.8, label="common mc (GOF 90 %)")
    lo_mc = min(results[key][2]["common_maxc"], results[key][2]["common_gof"])
    ax.set_xlim(lo_mc - 1.5, max(M.max() for M in results[key][3]) + 0.2)  # around the fitted range
    ax.set_ylim(0.05, None)
    ax.set_xlabel("magnitude M = 2/3 log10(E / E_unit)")
    ax.set_ylabel("N(>= M) per run")
    ax.set_title(size, fontsize=7)
    ax.legend(fontsize=6)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fmd_%s.png" % key), dpi=130)
    plt.close(fig)

extra = {key: results[key][0] for key in results}
extra.update(trends={key: results[key][1] for key in results}, mc_common={key: results[key][2] for key in results},
             seeds=args.seeds, c_fixed=args.c_fixed, gamma_fixed=args.gamma_fixed, wall_seconds=wall,
             options=vars(args), E_unit=E_UNIT,
             error="per point: 'error' = std(ddof=1) / sqrt(n) over seeds; common*: 'pooled' = MLE of the "
                   "pooled seeds with Shi-Bolt sigma and bootstrap error over seeds",
             trend_x={"c": "log10 c", "gamma": "gamma", "gammaL": "gamma", "gammaN": "gamma"},
             trend_ci="95 %% percentile interval of a paired bootstrap over seeds (%d replicates)" % args.boot)
ex.write_summary(out, runs, extra)
for key in results:
    table, trends, info, _ = results[key]
    print("%s series: common mc %.2f (maxc + 0.2), %.2f (GOF 90 %%)" % (key, info["common_maxc"], info["common_gof"]))
    for x, e in table.items():
        print(" %s %s: %s faults, cut %.3f;" % (key, x, e["faults"][0], e["cut_fraction"]),
              " ".join("pooled-%s %.2f +- %.2f (SB %.2f)" % (m, e[m]["pooled"]["b"], e[m]["pooled"]["boot_error"],
                                                             e[m]["pooled"]["sigma"]) for m in ("common_maxc", "common_gof")),
              "|", " ".join("%s %.2f +- %.2f" % (m, e[m]["mean"] or np.nan, e[m]["error"] or 0)
                            for m in ("common_maxc", "common_gof") + PER_RUN),
              "| n", e["common_maxc"]["n_per_seed"])
        if "mechanism" in e:
            print("   mechanisms (mean over seeds, above the mc 'mc'):",
                  " ".join("%s %.3f" % kv for kv in e["mechanism"].items()))
    if len(table) < 2:  # one point: no trend
        continue
    for m, t in trends.items():
        for kind, sl in t.items():
            if kind == "shi_bolt":
                print("  slope %s (%s): %+.3f +- %.3f" % (m, kind, sl["value"], sl["error"]))
            else:
                print("  slope %s (%s): %s [%s, %s]%s" % (
                    m, kind, F(sl["value"]), F(sl["ci"][0]), F(sl["ci"][1]),
                    (" p>0 %.3f" % sl["p_positive"] if sl["p_positive"] is not None else " p>0 -") if "p_positive" in sl else " (%d of %d seeds rise)" % (
                        sl["positive"], sl["n"])))
    for m, sc in info["scan"].items():
        print("  mc scan %s:" % m, "; ".join("mc %.2f slope %s [%s, %s] per-seed %s [%s, %s] n>=%d" % (
            q["mc"], F(q["slope"]["value"]), F(q["slope"]["ci"][0]), F(q["slope"]["ci"][1]), F(q["per_seed"]["value"]),
            F(q["per_seed"]["ci"][0]), F(q["per_seed"]["ci"][1]), q["n_min"]) for q in sc))
print("wall %.0f s" % wall)
