"""Figures in the paper's style (matplotlib, Agg backend: no display needed)."""
import csv

import numpy as np


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def read_csv(path):
    """A CSV written by record.CSV as a dict of column name -> float array."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return {}
    head, body = rows[0], rows[1:]
    data = np.array([[float(x) for x in r] for r in body if r], dtype=float).reshape(-1, len(head))
    return {h: data[:, k] for k, h in enumerate(head)}


def lattice(scene, path, title=None, ax=None, linewidth=0.6, particles=False):
    """The sample as in the paper's figures: black lines for intact links, grey for broken but
    contacting (sliding, locked), nothing for departed ones."""
    from matplotlib.collections import LineCollection
    plt = _plt()
    own = ax is None
    if own:
        pos = scene.bodies.pos
        w = np.ptp(pos[:, 0]) or 1.0
        h = np.ptp(pos[:, 1]) or 1.0
        fig, ax = plt.subplots(figsize=(4.0, 4.0 * h / w + 0.4))
    pos = scene.bodies.pos
    L = scene.interactions
    st = L.state
    seg = np.stack([pos[L.i], pos[L.j]], axis=1)
    intact = st == 0
    contact = (st == 1) | (st == 2)
    ax.add_collection(LineCollection(seg[contact], colors="0.6", linewidths=linewidth))
    ax.add_collection(LineCollection(seg[intact], colors="k", linewidths=linewidth))
    if particles:
        ax.scatter(pos[:, 0], pos[:, 1], s=1, c="k")
    ax.set_aspect("equal")
    ax.autoscale()
    ax.axis("off")
    if title:
        ax.set_title(title, fontsize=9)
    if own:
        fig.tight_layout()
        fig.savefig(path, dpi=150)
        plt.close(fig)
    return ax


def stress_strain(curves, path, xlabel="axial strain (compression positive)", ylabel="axial stress",
                  title=None):
    """Stress-strain curves: `curves` is a list of (label, strain array, stress array)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5, 3.6))
    for label, e, s in curves:
        ax.plot(e, s, label=label, lw=1.2)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=10)
    if len(curves) > 1 or curves[0][0]:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


# ---- seismicity (Wang et al. 2000, Figs. 10-16) ---------------------------------------------

def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    _plt().close(fig)


def event_rate(times, path, width=1.0, t_range=None, title=None, logy=True):
    """Fig. 10: number of earthquakes per unit time against time (bins of `width`; logy: on a
    log scale, so that the early activity shows next to the final burst)."""
    from . import seismic
    plt = _plt()
    c, r = seismic.event_rate(times, width, t_range)
    fig, ax = plt.subplots(figsize=(5.2, 3.2))
    ax.bar(c, r, width=width, color="0.3")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel("time")
    ax.set_ylabel("earthquakes per unit time")
    if title:
        ax.set_title(title, fontsize=9)
    _save(fig, path)


def released_energy(times, energies, path, title=None, logy=True):
    """Fig. 11: cumulative released energy sum E and Benioff strain sum sqrt(E) against time
    (logy: both on log scales)."""
    from . import seismic
    plt = _plt()
    t, E, B = seismic.cumulative_release(times, energies)
    fig, ax = plt.subplots(figsize=(5.2, 3.2))
    ax.step(t, E, where="post", color="k", lw=1.1, label="energy sum E")
    ax.set_xlabel("time")
    ax.set_ylabel("cumulative released energy")
    ax2 = ax.twinx()
    ax2.step(t, B, where="post", color="tab:red", lw=1.0, label="Benioff strain sum sqrt(E)")
    ax2.set_ylabel("Benioff strain", color="tab:red")
    if logy:
        ax.set_yscale("log")
        ax2.set_yscale("log")
    h = ax.get_legend_handles_labels()[0] + ax2.get_legend_handles_labels()[0]
    ax.legend(h, [x.get_label() for x in h], fontsize=7, loc="upper left")
    if title:
        ax.set_title(title, fontsize=9)
    _save(fig, path)


def mt_chart(times, magnitudes, path, stress=None, title=None, mark=None):
    """Figs. 12 and 16: magnitude against time (vertical lines), with the axial stress
    (stress = (t, sigma), here the measured one) on a second axis; mark: a time to flag."""
    plt = _plt()
    t = np.asarray(times, float)
    m = np.asarray(magnitudes, float)
    base = np.floor(m.min()) if m.size else 0.0
    fig, ax = plt.subplots(figsize=(5.6, 3.3))
    ax.vlines(t, base, m, color="k", lw=0.5)
    ax.set_xlabel("time")
    ax.set_ylabel("magnitude M")
    ax.set_ylim(bottom=base)
    if mark is not None:
        ax.axvline(mark, color="tab:orange", ls=":", lw=1)
    if stress is not None:
        ax2 = ax.twinx()
        ax2.plot(stress[0], stress[1], color="tab:blue", lw=1.0)
        ax2.set_ylabel("axial stress", color="tab:blue")
    if title:
        ax.set_title(title, fontsize=9)
    _save(fig, path)


def local_mt_chart(times, magnitudes, series, local, cells, path, marks=None, t_range=None, t_peak=None,
                   title=None, m_floor=-2.0):
    """Fig. 12 read locally: M-t (vertical lines from m_floor) with the sample's stress (series:
    time, stress.axial), and below it one panel per cell of `cells` with k = s1 / sigma of that
    cell (seismic.local_stress_ratio); marks: {cell: [(time, colour), ...]}, the earthquakes to
    flag in each cell's panel; t_peak: a dotted line at the stress peak."""
    from . import seismic
    plt = _plt()
    t, M = np.asarray(times, float), np.asarray(magnitudes, float)
    tl, K = seismic.local_stress_ratio(local)
    fig, axes = plt.subplots(1 + len(cells), 1, figsize=(6.4, 2.0 + 1.5 * len(cells)), sharex=True)
    axes = np.atleast_1d(axes)
    keep = np.isfinite(M) & (M >= m_floor)
    axes[0].vlines(t[keep], m_floor, M[keep], color="k", lw=0.4)
    axes[0].set_ylim(bottom=m_floor)
    axes[0].set_ylabel("magnitude M")
    ax2 = axes[0].twinx()
    ax2.plot(series["time"], series["stress.axial"], color="tab:blue", lw=0.8)
    ax2.set_ylabel("sample stress", color="tab:blue", fontsize=7)
    nxc = int(local["cells_x"])
    lo_t, hi_t = (-np.inf, np.inf) if t_range is None else t_range
    for ax, c in zip(axes[1:], cells):
        ax.plot(tl, K[c], color="tab:blue", lw=0.7)
        for tm, col in (marks or {}).get(c, []):
            ax.axvline(tm, color=col, lw=0.6)
        vis = K[c][(tl > lo_t) & (tl < hi_t) & np.isfinite(K[c])]
        if vis.size:
            lo, hi = np.percentile(vis, [1, 99])
            ax.set_ylim(lo - 0.1 * (hi - lo + 1e-12), hi + 0.1 * (hi - lo + 1e-12))
        ax.set_ylabel("k, cell (%d, %d)" % (c % nxc, c // nxc), fontsize=7)
    for ax in axes:
        if t_peak is not None:
            ax.axvline(t_peak, color="tab:orange", ls=":", lw=1)
    if t_range is not None:
        axes[-1].set_xlim(*t_range)
    axes[-1].set_xlabel("time")
    if title:
        axes[0].set_title(title, fontsize=7)
    _save(fig, path)


def local_stack(lags, rows, null_rows, path, label="earthquakes", title=None):
    """Superposed epochs of the local stress (seismic.local_stress_stack): the median and the
    quartiles of k / k before against the time from the earthquakes' start, and of the null."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(4.8, 3.2))
    for a, col, lab in ((rows, "tab:red", "%s (%d)" % (label, len(rows))),
                        (null_rows, "0.4", "random times, same cells (%d)" % len(null_rows))):
        if len(a):
            ax.plot(lags, np.nanmedian(a, axis=0), color=col, lw=1.2, label=lab)
            ax.fill_between(lags, *np.nanpercentile(a, [25, 75], axis=0), color=col, alpha=0.15, lw=0)
    ax.axvline(0.0, color="k", lw=0.5)
    ax.set_xlabel("time from the earthquake's start")
    ax.set_ylabel("k / k before (median, quartiles)")
    if title:
        ax.set_title(title, fontsize=8)
    ax.legend(fontsize=6.5)
    _save(fig, path)


def fmd(magnitudes, path, fits=None, bin=0.1, title=None):
    """Frequency-magnitude distribution: log N(>=M) (dots) and the non-cumulative counts
    (bars), with the lines a - b M of `fits` (seismic.gr_fits) above their mc."""
    from . import seismic
    plt = _plt()
    edges, counts, cum = seismic.fmd(magnitudes, bin)
    fig, ax = plt.subplots(figsize=(4.8, 3.6))
    ax.bar(edges + 0.5 * bin, counts, width=bin, color="0.8", label="per bin")
    ax.semilogy(edges, cum, "ko", ms=2.5, label="cumulative N(>=M)")
    styles = {"maxc": ("tab:red", "MLE, mc maxc+0.2"), "gof": ("tab:blue", "MLE, mc GOF 90 %"),
              "lsq": ("tab:green", "least squares")}
    for name, est in ([] if fits is None else zip(fits._fields, fits)):
        if est is None:
            continue
        col, lab = styles[name]
        mm = np.linspace(est.mc, edges[-1] + bin, 20)
        err = "" if not np.isfinite(est.sigma) else " +- %.2f" % est.sigma
        ax.semilogy(mm, 10 ** (est.a - est.b * mm), color=col, lw=1.1,
                    label="%s: b = %.2f%s (mc %.2f, n %d)" % (lab, est.b, err, est.mc, est.n))
        ax.axvline(est.mc, color=col, ls=":", lw=0.7)
    ax.set_xlabel("magnitude M")
    ax.set_ylabel("number of earthquakes")
    ax.set_ylim(bottom=0.7)
    ax.legend(fontsize=6)
    if title:
        ax.set_title(title, fontsize=9)
    _save(fig, path)


def lurr(result, path, title=None, mark=None, expected=None):
    """Fig. 15: LURR (seismic.lurr) against the end time of its window, with its sampling
    error; the line LURR = 1 and, if given, the stationary expectation time_plus / time_minus."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.6, 3.3))
    ok = np.isfinite(result.lurr)
    ax.errorbar(result.t_end[ok], result.lurr[ok], yerr=np.where(np.isfinite(result.sigma[ok]), result.sigma[ok], 0),
                fmt="o", ms=2.5, color="k", ecolor="0.6", elinewidth=0.6)
    ax.plot(result.t_end, np.where(ok, result.lurr, np.nan), "-", lw=0.8, color="k")  # gaps where undefined
    inf = np.isinf(result.lurr)
    if inf.any():  # loading events only: drawn as triangles at the top
        top = np.nanmax(np.where(ok, result.lurr, np.nan)) if ok.any() else 10.0
        ax.plot(result.t_end[inf], np.full(inf.sum(), 2 * top), "^", color="tab:red", ms=4,
                label="loading events only (LURR = inf)")
        ax.legend(fontsize=7)
    ax.axhline(1.0, color="tab:blue", lw=0.8)
    if expected is not None:
        ax.plot(result.t_end, expected, color="tab:green", lw=0.8, ls="--", label="stationary: T+/T-")
        ax.legend(fontsize=7)
    if mark is not None:
        ax.axvline(mark, color="tab:orange", ls=":", lw=1)
    ax.set_yscale("log")
    ax.set_xlabel("time (end of window)")
    ax.set_ylabel("LURR")
    if title:
        ax.set_title(title, fontsize=9)
    _save(fig, path)
