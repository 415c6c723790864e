"""Load/Unload Response Ratio in the seismicity model (Wang et al. 2000, Figs. 15-16).

The model of scripts/seismicity.py on 25 x 51 (random faults c = 0.002, gamma = 2, Weibull
strengths of modulus 2, joining gap 3 and 1.5 r0, sigma2 = 0.2 sigma1 held after t = 10) with the axial stress sigma1 = 0.2 t + A sin(2 pi t / P), a
small sinusoidal perturbation (load.Stress amplitude, period; default A = 0.8, P = 5: 3 % of
the peak stress, a period of about 3 wave transits of the sample, slow enough for the sample
to follow). Each earthquake is classified as loading or unloading by the sign of the applied
axial stress rate 0.2 + A (2 pi / P) cos(2 pi t / P) at its start time, and
LURR = sum sqrt(E+) / sum sqrt(E-) (eq. 13) over sliding windows (--window, --step) is plotted
at the window's end. Because the ramp adds to the sinusoid, loading lasts longer than
unloading (T+ / T- = 1.29 for the defaults): a catalog that ignores the load gives
LURR = T+ / T-, drawn as the stationary expectation; the summary gives both the raw LURR and
LURR / (T+ / T-).

One run per --seeds (the fault population), files tagged _seed<N> when there are several.
Writes: lurr*.csv (series), lurr*_catalog.csv, lurr*_micro.csv, lurr*.png (Fig. 15),
mt*.png (Fig. 16: M-t with the applied axial stress), lurr_windows*.csv, summary.json (per
run: per window t_end, LURR, sigma, n+, n-; statistics of the windows ending within one
window length before the largest earthquake and of all earlier ones). Phases per seed: early (windows ending
before --early-fraction of the time of the largest earthquake), approach (from there to one
window before it), final window; the ratio of the approach and early medians and a sign test
over the seeds. About 35 s for the default 10 seeds. --radiation R --energy radiated: LURR and
the M-t chart of the earthquakes' radiated energies (record.Catalog radiation_radius).

    ./dev run scripts/lurr.py --out out/lurr [--seeds 1 2 3] [--amplitude 0.8] [--period 5]
                              [--window 10] [--step 1]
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
p.add_argument("--seeds", type=int, nargs="+", default=list(range(1, 11)), help="seeds of the fault population")
p.add_argument("--amplitude", type=float, default=0.8)
p.add_argument("--period", type=float, default=5.0)
p.add_argument("--window", type=float, default=10.0, help="LURR window length (time)")
p.add_argument("--step", type=float, default=1.0, help="LURR window step (time)")
ex.add_seismic_arguments(p)
ex.add_energy_argument(p)
p.add_argument("--max-strain", type=float, default=0.05)
p.add_argument("--early-fraction", type=float, default=0.6,
               help="early windows: ending before this fraction of the time of the largest earthquake")
args = p.parse_args()
ex.check_energy_argument(p, args)
out = ml.output_dir("out/lurr")

def num(v):
    return None if np.isnan(v) else ("inf" if np.isinf(v) else float(v))


def stats(mask, v):
    x = v[mask]
    f = x[np.isfinite(x)]
    return {"windows": int(mask.sum()), "windows_inf": int(np.isinf(x).sum()),
            "median": num(np.median(x)) if x.size else None, "mean_finite": float(np.mean(f)) if f.size else None,
            "min": num(np.min(x)) if x.size else None, "max": num(np.max(x)) if x.size else None,
            "last": num(x[-1]) if x.size else None}


runs = []
for seed in args.seeds:
    tag = "" if len(args.seeds) == 1 else "_seed%d" % seed
    t0 = time.time()
    res = ex.seismicity_run(out, "lurr" + tag, density=args.density, gamma=args.gamma, seed=seed,
                            amplitude=args.amplitude, period=args.period, max_strain=args.max_strain,
                            **ex.seismic_options(args))
    wall = time.time() - t0
    run, cat, ser = res["run"], res["catalog"], res["series"]
    # (the radiated energy's magnitudes are on the scale of the released ones)
    t, E = cat["start_time"], ex.catalog_energy(cat, args.energy)
    M = cat["M_radiated"] if args.energy == "radiated" else cat["M"]
    # a slip whose friction work came out < 0 (the trapezoidal rule at a velocity reversal: rare, of
    # round-off size) may leave an earthquake with E <= 0: it counts as 0 (sqrt(E), sum E) and has no M
    E = np.maximum(E, 0.0)
    rate = ml.seismic.load_rate(rate=0.2, amplitude=args.amplitude, period=args.period)
    up = ml.seismic.loading(t, rate)
    big = int(np.argmax(E))
    t_big = float(t[big])
    r = ml.seismic.lurr(t, E, up, window=args.window, step=args.step, t_range=(0.0, float(t.max()) + 1e-9), rate=rate)
    expected = r.time_plus / r.time_minus
    mplot.lurr(r, os.path.join(out, "lurr%s.png" % tag), mark=t_big, expected=expected,
               title="Fig. 15: LURR, window %g, step %g, seed %d (largest earthquake: dotted)" % (
                   args.window, args.step, seed))
    keep = M >= 0
    mplot.mt_chart(t[keep], M[keep], os.path.join(out, "mt%s.png" % tag), stress=(ser["time"], ser["axial.stress"]),
                   title="Fig. 16: M-t (M >= 0) and applied axial stress, seed %d" % seed, mark=t_big)
    with open(os.path.join(out, "lurr_windows%s.csv" % tag), "w") as f:
        f.write("t_start,t_end,lurr,sigma,n_plus,n_minus,time_plus,time_minus\n")
        for row in zip(r.t_start, r.t_end, r.lurr, r.sigma, r.n_plus, r.n_minus, r.time_plus, r.time_minus):
            f.write(",".join("%.6g" % v for v in row) + "\n")
    ok = ~np.isnan(r.lurr)  # inf: loading events only
    norm = r.lurr / expected
    # the windows ending within one window length before the largest earthquake (they hold the
    # start of the final cascade), and all windows ending before those
    before = ok & (r.t_end <= t_big) & (r.t_end > t_big - args.window)
    early_all = ok & (r.t_end <= t_big - args.window)
    # three phases: early (windows ending before 0.6 t_big, weak seismicity), the approach
    # (ending from 0.6 t_big to one window before the largest), the final window
    early = ok & np.isfinite(r.lurr) & (r.t_end <= args.early_fraction * t_big)
    approach = ok & np.isfinite(r.lurr) & (r.t_end > args.early_fraction * t_big) & (r.t_end <= t_big - args.window)
    med_e = float(np.median(norm[early])) if early.any() else float("nan")
    med_a = float(np.median(norm[approach])) if approach.any() else float("nan")
    run.update(wall_seconds_total=wall, amplitude=args.amplitude, period=args.period, window=args.window,
               step=args.step, largest={"time": t_big, "energy": float(E[big]), "M": float(M[big])},
               loading_fraction_of_events=float(up.mean()),
               stationary_expectation_T_plus_over_T_minus=float(np.nanmedian(expected)),
               lurr_before_final_window={"raw": stats(early_all, r.lurr), "normalised": stats(early_all, norm)},
               lurr_early={"raw": stats(early, r.lurr), "normalised": stats(early, norm)},
               lurr_approach={"raw": stats(approach, r.lurr), "normalised": stats(approach, norm)},
               approach_over_early=med_a / med_e if med_e > 0 else None,
               lurr_window_before_largest={"raw": stats(before, r.lurr), "normalised": stats(before, norm)},
               windows=[{"t_end": float(a), "lurr": num(b), "sigma": None if not np.isfinite(c) else float(c),
                         "n_plus": int(d), "n_minus": int(e)}
                        for a, b, c, d, e in zip(r.t_end, r.lurr, r.sigma, r.n_plus, r.n_minus)])
    runs.append(run)
    wb = run["lurr_window_before_largest"]["raw"]
    print("seed %d: largest at t = %.2f (M %.2f), peak %.2f at t = %.1f; LURR / (T+/T-) median: early %.2f, "
          "approach %.2f (ratio %.2f); final window: max %s, last %s; %.1f s" % (
              seed, t_big, M[big], run["peak_axial_stress"], run["time_at_peak"], med_e, med_a, med_a / med_e,
              wb["max"], wb["last"], wall), flush=True)
ratios = np.array([r["approach_over_early"] or np.nan for r in runs], float)
k = int(np.sum(ratios > 1))
n = int(np.sum(np.isfinite(ratios)))
from math import comb
p_sign = sum(comb(n, j) for j in range(k, n + 1)) / 2.0 ** n if n else float("nan")
early_meds = [r["lurr_early"]["normalised"]["median"] for r in runs]
print("approach / early median above 1 in %d of %d seeds (one-sided sign test p = %.3f); ratios %s; early medians %s"
      % (k, n, p_sign, np.round(ratios, 2).tolist(), np.round(np.array(early_meds, float), 2).tolist()))
ex.write_summary(out, runs, {"approach_over_early": ratios.tolist(), "rises": k, "seeds_with_ratio": n,
                             "sign_test_p": p_sign, "early_fraction": args.early_fraction,"definition": "LURR = sum sqrt(E+) / sum sqrt(E-), loading by the sign of the applied "
                             "axial stress rate at the earthquake's start time; inf: loading events only",
                             "seeds": args.seeds, "options": vars(args)})
