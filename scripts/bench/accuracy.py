"""Speed against accuracy for the paper's uniaxial fracture run (doc/accuracy.md).

The run of scripts/uniaxial.py (experiments.paper_sample + compression_engines + run_to_failure,
25 x 51, sigma = 0.2 t, eta = 0.6, fracture, friction, collider), stopped a little after the peak
(axial shortening --max-strain, default 3 %; the peak is at about 2.55 %) to keep the cost down.
Each knob is varied alone against a reference run at dt = dt_crit / --ref-div (64), viscosity
tolerance 1e-10, force re-evaluation on, collider every step:

* time step dt = dt_crit / 2, 4, 8, 16, 32 and the paper's 0.01 (dt_crit = ml.critical_dt);
* viscosity tolerance 1e-3 ... 1e-10 (solver 'auto', the fixed point here), and solver 'cg';
* scene.reevaluate_forces off;
* collider interval ml.contact.Grid(every = 5, 20);
* the presets ml.presets.fast / default / accurate, applied through ml.presets.apply;

the knob runs at dt = dt_crit / --knob-div (4). Errors against the reference: RMS of the measured
axial stress (bond virial) on a common strain grid up to the reference peak strain, over the
reference peak stress; relative error of the peak stress; relative error of the broken-bond count
(at the end); the broken-bond pattern, 1 - |A & B| / |A | B| of the sets of broken bonds at the
end (Jaccard distance); the energy closure error |balance| / boundary work at the end. Cost: wall
seconds of the run (one thread per run; --jobs runs in parallel processes). Writes
<out>/accuracy.json, <out>/accuracy.csv and the Pareto figures doc/figures/accuracy_<quantity>.png
(with --figures, else <out>).

With --engine-costs, instead: the wall seconds per engine (scene.timing()) of three variants of the
run at the paper's dt = 0.01, one thread, to t = 180 (past the peak): elastic only (no fracture),
fracture without viscosity (eta = 0), and the full run; writes <out>/engine_costs.json.

    MESOLITH_BUILD_DIR=build PYTHONPATH=py OMP_NUM_THREADS=1 python3 scripts/bench/accuracy.py \
        --out out/accuracy --jobs 2 --figures doc/figures
"""
import argparse
import json
import multiprocessing as mp
import os
import tempfile
import time

import numpy as np

QUANTITIES = [("curve", "RMS stress-strain error / peak (to the peak)"),
              ("curve_post", "RMS stress-strain error / peak (after the peak)"),
              ("peak", "peak stress error (rel.)"),
              ("broken", "broken-bond count error (rel.)"), ("pattern", "pattern: 1 - Jaccard of broken bonds"),
              ("pattern_peak", "pattern at the peak strain: 1 - Jaccard"),
              ("energy", "energy closure |balance| / work")]


def run_case(case):
    """One run; case: dict(name, group, div or dt, tol, solver, reeval, grid_every, max_strain)."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import mesolith as ml
    import mesolith.experiments as ex
    import mesolith.plot as mplot
    scene = ml.Scene(dt=0.01)
    sample = ex.paper_sample(scene)
    tmp = tempfile.mkdtemp(prefix="acc_")
    eng = ex.compression_engines(sample, out=None)
    scene.engines = eng
    dtc = ml.critical_dt(scene)
    if case.get("preset"):
        case = dict(case, div=1.0 / ml.presets.PRESETS[case["preset"]]["safety"])
    dt = case["dt"] if case.get("dt") else dtc / case["div"]
    scene.dt = dt
    every = max(1, int(round(0.05 / dt)))  # a CSV row every 0.05 time units
    eng = ex.compression_engines(sample, out=tmp, name="run", csv_every=every)
    for e in eng:
        kind = repr(e)
        if kind.startswith("ml.damping.Pairwise"):
            e.tolerance = case["tol"]
            e.solver = case["solver"]
            e.max_iter = 1000
        if kind.startswith("ml.contact.Grid"):
            e.every = case["grid_every"]
        if kind.startswith("ml.record.CSV"):
            e.flush_every = 1
    eng.append(ml.record.CSV(path=os.path.join(tmp, "iter.csv"), every=every, flush_every=1,
                             columns=["time", "damping.Pairwise.iterations", "damping.Pairwise.solver"]))
    scene.engines = eng
    scene.reevaluate_forces = case["reeval"]
    if case.get("preset"):  # the preset through the API: dt, tolerance, solver, re-evaluation, collider
        got = ml.presets.apply(scene, case["preset"])
        case = dict(case, tol=got["tolerance"], solver=got["solver"], reeval=got["reevaluate_forces"],
                    grid_every=got["collider_every"])
        assert abs(scene.dt / dt - 1.0) < 1e-4, (scene.dt, dt)
        dt = scene.dt
    scene.reset_timing()
    t0 = time.time()
    run = ex.run_to_failure(scene, t_max=400.0, max_strain=case["max_strain"], check_every=10)
    wall = time.time() - t0
    run.pop("snapshots")
    data = mplot.read_csv(os.path.join(tmp, "run.csv"))
    it = mplot.read_csv(os.path.join(tmp, "iter.csv"))
    br = ex.breaks(scene)
    en = scene.energy()
    p = scene.published()
    return dict(case, dt=dt, dt_crit=dtc, wall=wall, steps=run["steps"], peak=run["peak_axial_stress"],
                peak_strain=run["axial_strain_at_peak"], broken=int(len(np.unique(br["link"]))),
                links=sorted(int(k) for k in np.unique(br["link"])),
                energy=abs(en["balance"]) / max(en["boundary_work"], 1e-300),
                iterations=float(np.mean(it["damping.Pairwise.iterations"])),
                cg_fraction=float(np.mean(it["damping.Pairwise.solver"])),
                break_link=br["link"].tolist(), break_time=br["time"].tolist(), csv_time=data["time"].tolist(),
                strain=(-data["strain.axial"]).tolist(), stress=data["stress.axial"].tolist(),
                timing=[(t["label"], t["seconds"], t["calls"]) for t in scene.timing()])


def errors(r, ref):
    s_ref, y_ref = np.asarray(ref["strain"]), np.asarray(ref["stress"])
    s, y = np.asarray(r["strain"]), np.asarray(r["stress"])
    grid = np.linspace(0.0, ref["peak_strain"], 400)
    o, o_ref = np.argsort(s, kind="stable"), np.argsort(s_ref, kind="stable")
    d = np.interp(grid, s[o], y[o]) - np.interp(grid, s_ref[o_ref], y_ref[o_ref])
    hi = min(s.max(), s_ref.max())
    post = np.linspace(ref["peak_strain"], hi, 200)
    dp = np.interp(post, s[o], y[o]) - np.interp(post, s_ref[o_ref], y_ref[o_ref])
    A, B = set(r["links"]), set(ref["links"])

    def at_peak(x):  # the bonds broken before the axial strain reached the reference peak strain
        strain_at = np.interp(np.asarray(x["break_time"]), np.asarray(x["csv_time"]), np.asarray(x["strain"]))
        return set(np.asarray(x["break_link"], dtype=int)[strain_at <= ref["peak_strain"]].tolist())

    Ap, Bp = at_peak(r), at_peak(ref)
    return dict(curve=float(np.sqrt(np.mean(d * d)) / ref["peak"]), peak=abs(r["peak"] / ref["peak"] - 1.0),
                broken=abs(r["broken"] - ref["broken"]) / max(ref["broken"], 1),
                pattern=1.0 - len(A & B) / len(A | B) if (A | B) else 0.0,
                pattern_peak=1.0 - len(Ap & Bp) / len(Ap | Bp) if (Ap | Bp) else 0.0,
                curve_post=float(np.sqrt(np.mean(dp * dp)) / ref["peak"]), broken_at_peak=len(Ap), energy=r["energy"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="out/accuracy")
    ap.add_argument("--figures", default=None, help="folder of the Pareto figures (default: --out)")
    ap.add_argument("--jobs", type=int, default=1, help="runs in parallel (each one thread)")
    ap.add_argument("--ref-div", type=float, default=64.0, help="reference dt = dt_crit / ref_div")
    ap.add_argument("--knob-div", type=float, default=4.0, help="dt of the knob runs = dt_crit / knob_div")
    ap.add_argument("--divs", type=float, nargs="+", default=[2, 4, 8, 16, 32])
    ap.add_argument("--tols", type=float, nargs="+", default=[1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-10])
    ap.add_argument("--max-strain", type=float, default=0.03)
    ap.add_argument("--quick", action="store_true", help="a smoke test: tiny scan, short run")
    ap.add_argument("--engine-costs", action="store_true", help="only the cost per engine of three variants")
    a = ap.parse_args()
    if a.engine_costs:
        return engine_costs(a.out)
    if a.quick:
        a.ref_div, a.divs, a.tols, a.max_strain = 4.0, [2], [1e-3], 0.004
    os.makedirs(a.out, exist_ok=True)
    fig_dir = a.figures or a.out
    base = dict(tol=1e-10, solver="auto", reeval=True, grid_every=1, max_strain=a.max_strain)
    cases = [dict(base, name="reference dt_crit/%g" % a.ref_div, group="reference", div=a.ref_div)]
    cases += [dict(base, name="dt_crit/%g" % d, group="dt", div=d) for d in a.divs]
    cases.append(dict(base, name="dt = 0.01 (paper)", group="dt", dt=0.01))
    kb = dict(base, div=a.knob_div)
    cases += [dict(kb, name="tol %g" % t, group="tolerance", tol=t) for t in a.tols]
    cases += [dict(kb, name="cg tol 1e-6", group="solver", solver="cg", tol=1e-6),
              dict(kb, name="fixed_point tol 1e-6", group="solver", solver="fixed_point", tol=1e-6),
              dict(kb, name="reevaluate off", group="reevaluate", reeval=False),
              dict(kb, name="Grid every 5", group="collider", grid_every=5),
              dict(kb, name="Grid every 20", group="collider", grid_every=20)]
    cases += [dict(base, name="preset %s" % n, group="preset", preset=n, div=d)
              for n, d in (("fast", 2.0), ("default", 4.0), ("accurate", 32.0))]
    if a.quick:
        cases = cases[:2] + cases[-6:-4] + cases[-3:-2]
    order = sorted(range(len(cases)), key=lambda k: cases[k].get("div", 1.9))[::-1]  # long runs first
    t0 = time.time()
    if a.jobs > 1:
        with mp.get_context("fork").Pool(a.jobs, maxtasksperchild=1) as pool:
            res = pool.map(run_case, [cases[k] for k in order], chunksize=1)
    else:
        res = [run_case(cases[k]) for k in order]
    results = [None] * len(cases)
    for k, r in zip(order, res):
        results[k] = r
    ref = results[0]
    knob_base = next((r for r in results if r["group"] == "tolerance" and r["tol"] == 1e-10), None)
    rows = []
    for r in results:
        e = errors(r, ref)
        eb = errors(r, knob_base) if (knob_base is not None and r.get("div") == a.knob_div) else {}
        eb.pop("broken_at_peak", None)
        rows.append(dict(name=r["name"], group=r["group"], dt=r["dt"], dt_over_crit=r["dt"] / r["dt_crit"],
                         tol=r["tol"], solver=r["solver"], reevaluate=r["reeval"], grid_every=r["grid_every"],
                         wall=r["wall"], steps=r["steps"], us_per_step=1e6 * r["wall"] / max(r["steps"], 1),
                         peak=r["peak"], peak_strain=r["peak_strain"], broken=r["broken"],
                         iterations=r["iterations"], cg_fraction=r["cg_fraction"], broken_at_peak=e.pop("broken_at_peak"),
                         errors=e,
                         errors_vs_knob_base={k: v for k, v in eb.items() if k != "energy"},
                         timing=r["timing"]))
    summary = dict(dt_crit=ref["dt_crit"], reference=rows[0]["name"], max_strain=a.max_strain,
                   knob_dt=ref["dt_crit"] / a.knob_div, total_wall=time.time() - t0, runs=rows)
    with open(os.path.join(a.out, "accuracy.json"), "w") as f:
        json.dump(summary, f, indent=1)
    with open(os.path.join(a.out, "accuracy.csv"), "w") as f:
        f.write("name,dt,dt/dt_crit,wall_s,us_per_step,iterations,peak,broken,broken_at_peak," + ",".join(q for q, _ in QUANTITIES) + "\n")
        for r in rows:
            f.write("%s,%.6g,%.4g,%.2f,%.1f,%.2f,%.4f,%d,%d," % (r["name"], r["dt"], r["dt_over_crit"], r["wall"],
                                                                  r["us_per_step"], r["iterations"], r["peak"],
                                                                  r["broken"], r["broken_at_peak"]))
            f.write(",".join("%.3e" % r["errors"][q] for q, _ in QUANTITIES) + "\n")
    figures(rows, fig_dir)
    print("dt_crit = %.6g, total %.0f s" % (ref["dt_crit"], summary["total_wall"]))
    print("%-24s %8s %8s %5s %8s %6s %5s " % ("run", "dt", "wall", "iter", "peak", "broken", "@pk")
          + " ".join("%9s" % q[:9] for q, _ in QUANTITIES))
    for r in rows:
        print("%-24s %8.5f %8.2f %5.2f %8.3f %6d %5d " % (r["name"], r["dt"], r["wall"], r["iterations"], r["peak"],
                                                         r["broken"], r["broken_at_peak"])
              + " ".join("%9.2e" % r["errors"][q] for q, _ in QUANTITIES))


def engine_costs(out, t_end=180.0):
    import mesolith as ml
    import mesolith.experiments as ex
    os.makedirs(out, exist_ok=True)
    res = {}
    for name, elastic, eta in (("elastic only", True, 0.6), ("fracture, no viscosity", False, 0.0),
                               ("full (fracture + viscosity)", False, 0.6)):
        scene = ml.Scene(dt=0.01)
        sample = ex.paper_sample(scene, elastic=elastic)
        scene.engines = ex.compression_engines(sample, out=None, eta=eta, fracture=not elastic)
        scene.reset_timing()
        t0 = time.time()
        steps = int(round(t_end / scene.dt))
        scene.run(steps=steps)
        wall = time.time() - t0
        tm = [(t["label"], t["seconds"], t["calls"]) for t in scene.timing()]
        res[name] = dict(steps=steps, wall=wall, us_per_step=1e6 * wall / steps, engines=tm,
                         broken=ex.broken_counts(scene) if not elastic else {})
        print("%s: %d steps, %.2f s, %.1f us/step" % (name, steps, wall, 1e6 * wall / steps))
        for lab, sec, calls in tm:
            print("   %-22s %8.3f s %7d calls %6.2f us/step" % (lab, sec, calls, 1e6 * sec / steps))
    with open(os.path.join(out, "engine_costs.json"), "w") as f:
        json.dump(res, f, indent=1)
    return res


def figures(rows, fig_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mesolith.experiments import save_small
    os.makedirs(fig_dir, exist_ok=True)
    marks = {"reference": ("k", "*"), "dt": ("C0", "o"), "tolerance": ("C1", "s"), "solver": ("C2", "^"),
             "reevaluate": ("C3", "D"), "collider": ("C4", "v"), "preset": ("C5", "P")}
    for q, label in QUANTITIES:
        fig, ax = plt.subplots(figsize=(4.6, 3.4))
        for g, (c, m) in marks.items():
            rs = [r for r in rows if r["group"] == g and (g != "reference" or q == "energy")]
            if not rs:
                continue
            x = [r["wall"] for r in rs]
            y = [max(r["errors"][q], 1e-12) for r in rs]  # 0 drawn at 1e-12
            ax.scatter(x, y, c=c, marker=m, s=22, label=g)
            if g == "dt":
                for r, xx, yy in zip(rs, x, y):
                    ax.annotate("%.2g" % r["dt_over_crit"], (xx, yy), fontsize=6, xytext=(2, 2),
                                textcoords="offset points")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall seconds (1 thread)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=6)
        ax.set_title("accuracy: %s (labels: dt / dt_crit)" % q, fontsize=8)
        fig.tight_layout()
        save_small(fig, os.path.join(fig_dir, "accuracy_%s.png" % q), dpi=90)
        plt.close(fig)


if __name__ == "__main__":
    main()
