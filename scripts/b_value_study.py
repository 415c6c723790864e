"""b-values of the seismicity model against the fault density c and the length exponent gamma
(Wang et al. 2000, Figs. 13-14).

The model of scripts/seismicity.py on the paper's 25 x 51 sample (sigma1 = 0.2 t, sigma2 =
0.2 sigma1 held after t = 10, random faults of P(l) ~ c l^-gamma between 2 r0 and 10 r0, Weibull
strengths of modulus 2, joining gap 3 and 1.5 r0), one run per (point, seed). Magnitudes on one
scale for all runs, M = 2/3 log10(E / E_unit). Besides the per-run estimators, 'common': the
maximum-likelihood b above one mc per series (GOF of the pooled magnitudes of its runs).
Per run: the Gutenberg-Richter b of the earthquakes with M >= 0 (M = 2/3 log10(E / E_ref),
see experiments.seismicity_run) by maximum likelihood (Aki-Utsu, Shi-Bolt error) above mc by
maximum curvature + 0.2 and above mc by goodness of fit (90 %), and by least squares above the
maximum-curvature mc. Per point: the mean over seeds and its standard error (std / sqrt(n)).
The c series is at gamma = --gamma, the gamma series at c = --density (the point shared
by both series is run once).

Writes: b_vs_c.png, b_vs_gamma.png (Figs. 13-14: mean +- standard error over seeds, both MLE
methods), fmd_c.png and fmd_gamma.png (the pooled FMD per point), runs/<name>_catalog.csv,
summary.json ({"c": {c: {method: {"per_seed", "mean", "error"}}}, "gamma": {...}, "runs"}).
Default: 4 densities x 5 seeds + 3 more gammas x 5 seeds = 35 runs, about 2 minutes.

    ./dev run scripts/b_value_study.py --out out/b_value_study [--seeds 1 2 3]
          [--densities 0.001 0.002 0.004 0.008] [--gammas 1.5 2 2.5 3]
"""
import argparse
import os
import time

import numpy as np

import mesolith as ml
import mesolith.experiments as ex
import mesolith.plot as mplot

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
p.add_argument("--densities", type=float, nargs="+", default=[0.001, 0.002, 0.004, 0.008])
p.add_argument("--gammas", type=float, nargs="+", default=[1.5, 2.0, 2.5, 3.0])
ex.add_seismic_arguments(p)  # --density, --gamma: the fixed value of the other series
args = p.parse_args()
args.c_fixed, args.gamma_fixed = args.density, args.gamma
out = ml.output_dir("out/b_value_study")
os.makedirs(os.path.join(out, "runs"), exist_ok=True)
METHODS = ("common", "gof", "maxc", "lsq")
# A magnitude scale shared by all runs (eq. 12 with c1 fixed): M = 2/3 log10(E / E_UNIT), E_UNIT
# the strain energy of a bond of mean strength at its tensile limit, Kr (r0 eps_m)^2 / 2. The
# per-run scale of the paper (smallest event at M = 0) differs from it by a shift, which leaves
# each run's b unchanged but would make a common mc meaningless.
E_UNIT = 0.5 * ex.PAPER["Kr"] * (ex.PAPER["r0"] * ex.DEFAULTS["eps_m"]) ** 2

cache, runs = {}, []
t0 = time.time()


def est(e):
    return None if e is None else {"b": e.b, "sigma": e.sigma if np.isfinite(e.sigma) else None, "mc": e.mc, "n": e.n}


def one(c, g, seed):
    key = (c, g, seed)
    if key not in cache:
        name = "c%g_gamma%g_seed%d" % (c, g, seed)
        res = ex.seismicity_run(os.path.join(out, "runs"), name, density=c, gamma=g, seed=seed, csv_every=50,
                                **ex.seismic_options(args))
        E = res["catalog"]["energy"]
        M = 2.0 / 3.0 * np.log10(E[E > 0] / E_UNIT)
        fits = ml.seismic.gr_fits(M)
        r = res["run"]
        r.update(name=name, n_events=int(M.size), b={m: est(e) for m, e in zip(("maxc", "gof", "lsq"), fits)})
        runs.append(r)
        cache[key] = (M, r)
        print("%s: %d faults, %d earthquakes, M %.2f to %.2f, b gof %s maxc %.2f lsq %.2f, %.1f s" % (
            name, r["faults"], M.size, M.min(), M.max(), "%.2f" % fits.gof.b if fits.gof else "-", fits.maxc.b,
            fits.lsq.b, r["wall_seconds"]), flush=True)
    return cache[key]


def trend(xs, mean, err):
    """Weighted least-squares slope of b against x (weights 1 / err^2) and its standard error,
    with the difference between the last and the first point and its error."""
    xs, mean, err = (np.asarray(a, float) for a in (xs, mean, err))
    ok = np.isfinite(mean) & np.isfinite(err) & (err > 0)
    if ok.sum() < 2:
        return None
    w = 1.0 / err[ok] ** 2
    X = np.stack([np.ones(ok.sum()), xs[ok]], axis=1)
    cov = np.linalg.inv(X.T @ (X * w[:, None]))
    coef = cov @ (X.T @ (w * mean[ok]))
    i, j = np.flatnonzero(ok)[[0, -1]]
    return {"slope": float(coef[1]), "slope_error": float(np.sqrt(cov[1, 1])),
            "last_minus_first": float(mean[j] - mean[i]), "last_minus_first_error": float(np.hypot(err[i], err[j]))}


def series(points, make):
    """Per point: per seed b of each method, mean, standard error. 'common': maximum likelihood
    above one mc for the whole series, the GOF (90 %) mc of the pooled magnitudes of all its
    runs (so that every point is fitted over the same magnitude range)."""
    mags = {x: [make(x, s)[0] for s in args.seeds] for x in points}
    mc_common = ml.seismic.mc_gof(np.concatenate([m for v in mags.values() for m in v]))
    table, pooled = {}, {}
    for x in points:
        per = {m: [] for m in METHODS}
        for seed, M in zip(args.seeds, mags[x]):
            r = make(x, seed)[1]
            c = ml.seismic.b_value(M, mc=mc_common) if np.sum(M >= mc_common) >= 2 else None
            r["b"]["common"] = est(c)
            for m in METHODS:
                per[m].append(None if r["b"][m] is None else r["b"][m]["b"])
        entry = {"n_common": [int(np.sum(M >= mc_common)) for M in mags[x]]}
        for m in METHODS:
            v = np.array([b for b in per[m] if b is not None], float)
            entry[m] = {"per_seed": per[m], "mean": float(v.mean()) if v.size else None,
                        "error": float(v.std(ddof=1) / np.sqrt(v.size)) if v.size > 1 else None}
        table["%g" % x] = entry
        pooled[x] = np.concatenate(mags[x])
    trends = {m: trend(points, [table["%g" % x][m]["mean"] or np.nan for x in points],
                       [table["%g" % x][m]["error"] or np.nan for x in points]) for m in METHODS}
    return table, pooled, {"mc_common": mc_common, "trend": trends}


by_c, pool_c, info_c = series(args.densities, lambda c, s: one(c, args.gamma_fixed, s))
by_g, pool_g, info_g = series(args.gammas, lambda g, s: one(args.c_fixed, g, s))
wall = time.time() - t0

plt = mplot._plt()
labels = {"common": "MLE, one mc per series (pooled GOF)", "gof": "MLE, mc by GOF 90 % per run",
          "maxc": "MLE, mc = maxc + 0.2", "lsq": "least squares"}
for key, table, xlab, fig_no, fixed in (("c", by_c, "fault density c (faults per unit area)", 13,
                                         "gamma = %g" % args.gamma_fixed),
                                        ("gamma", by_g, "length exponent gamma", 14, "c = %g" % args.c_fixed)):
    xs = np.array([float(k) for k in table])
    fig, ax = plt.subplots(figsize=(4.8, 3.4))
    for k, m in enumerate(METHODS):
        mean = np.array([table[x][m]["mean"] or np.nan for x in table], float)
        err = np.array([table[x][m]["error"] or 0.0 for x in table], float)
        off = (k - 1.5) * 0.012 * (xs.max() - xs.min())
        ax.errorbar(xs + off, mean, yerr=err, fmt="o-", ms=3, lw=1, capsize=2, label=labels[m])
        for x, b in zip(xs, [table[x][m]["per_seed"] for x in table]):
            ax.plot(np.full(len(b), x + off), [v for v in b], ".", ms=2, color="0.5")
    ax.set_xlabel(xlab)
    ax.set_ylabel("b-value (mean +- s.e. over %d seeds)" % len(args.seeds))
    ax.set_title("Fig. %d: b against %s (%s)" % (fig_no, key, fixed), fontsize=8)
    ax.legend(fontsize=6)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "b_vs_%s.png" % key), dpi=130)
    plt.close(fig)
for key, pool in (("c", pool_c), ("gamma", pool_g)):
    fig, ax = plt.subplots(figsize=(4.8, 3.4))
    for x, M in pool.items():
        edges, _, cum = ml.seismic.fmd(M)
        ax.semilogy(edges, cum / len(args.seeds), "o-", ms=2, lw=0.8, label="%s = %g" % (key, x))
    ax.set_xlabel("magnitude M = 2/3 log10(E / E_unit)")
    ax.set_ylabel("N(>= M) per run")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fmd_%s.png" % key), dpi=130)
    plt.close(fig)

ex.write_summary(out, runs, {"c": by_c, "gamma": by_g, "c_series": info_c, "gamma_series": info_g,
                             "seeds": args.seeds, "c_fixed": args.c_fixed, "gamma_fixed": args.gamma_fixed,
                             "wall_seconds": wall, "options": vars(args), "E_unit": E_UNIT,
                             "error": "standard error of the mean over seeds, std(ddof=1) / sqrt(n)"})
for key, table, info in (("c", by_c, info_c), ("gamma", by_g, info_g)):
    print("%s series: common mc %.2f" % (key, info["mc_common"]))
    for x, e in table.items():
        print(key, x, " ".join("%s %.2f +- %.2f" % (m, e[m]["mean"], e[m]["error"] or 0) for m in METHODS),
              "n_common", e["n_common"])
    for m in METHODS:
        tr = info["trend"][m]
        if tr:
            print("  trend %s: slope %.3g +- %.2g, last - first %.2f +- %.2f" % (
                m, tr["slope"], tr["slope_error"], tr["last_minus_first"], tr["last_minus_first_error"]))
print("wall %.0f s" % wall)
