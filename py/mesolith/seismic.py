"""Statistics of event catalogs: Gutenberg-Richter b-values and magnitudes of completeness.

b_value: the Aki (1965) - Utsu (1966) maximum-likelihood estimator above a magnitude of
completeness mc, with the Shi and Bolt (1982) standard error; mc by maximum curvature or by
goodness of fit (Wiemer and Wyss 2000); the least-squares fit of log10 N(>=M) for comparison.
"""
import math
from collections import namedtuple

import numpy as np

from . import _mesolith

BValue = namedtuple("BValue", "b sigma mc n a")
LOG10E = math.log10(math.e)


def _mags(magnitudes):
    m = np.asarray(magnitudes, dtype=float).ravel()
    if m.size and not np.all(np.isfinite(m)):
        raise _mesolith.ParameterError("magnitudes must be finite numbers")
    return m


def mc_maxc(magnitudes, bin=0.1, correction=0.0):
    """Magnitude of completeness by maximum curvature: the centre of the most populated bin of
    the non-cumulative frequency-magnitude distribution (plus `correction`, often +0.2)."""
    m = _mags(magnitudes)
    if m.size == 0:
        raise _mesolith.ParameterError("mc_maxc: the catalog is empty")
    if not bin > 0:
        raise _mesolith.ParameterError("bin = %r is out of range: allowed bin > 0" % (bin,))
    lo = math.floor(m.min() / bin) * bin
    edges = np.arange(lo, m.max() + 2 * bin, bin)
    counts, _ = np.histogram(m, edges)
    k = int(np.argmax(counts))
    return float(edges[k] + 0.5 * bin + correction) if bin else float(edges[k])


def _mle(m, mc, dm):
    sel = m[m >= mc - 1e-12]
    n = sel.size
    if n < 2:
        return BValue(float("nan"), float("nan"), mc, n, float("nan"))
    mean = sel.mean()
    b = LOG10E / (mean - (mc - 0.5 * dm))
    # Shi and Bolt (1982): sigma_b = 2.30 b^2 sqrt(sum (M - mean)^2 / (n (n - 1))).
    sigma = 2.30 * b * b * math.sqrt(np.sum((sel - mean) ** 2) / (n * (n - 1)))
    a = math.log10(n) + b * mc
    return BValue(float(b), float(sigma), float(mc), int(n), float(a))


def mc_gof(magnitudes, bin=0.1, level=90.0, dm=0.0):
    """Magnitude of completeness by goodness of fit (Wiemer and Wyss 2000): the smallest trial mc
    (in steps of `bin`) at which a Gutenberg-Richter law with the maximum-likelihood b explains
    the cumulative counts above it with residual R >= level percent (90 or 95); falls back to
    the best fit when no trial reaches the level."""
    m = _mags(magnitudes)
    if m.size == 0:
        raise _mesolith.ParameterError("mc_gof: the catalog is empty")
    ms = np.sort(m)  # N(>= e) by bisection: the counts of the loop below, fast on large catalogs
    start = mc_maxc(m, bin) - 5 * bin
    best, bestR = None, -np.inf
    for mc in np.arange(max(start, m.min()), m.max(), bin):
        est = _mle(m, mc, dm)
        if est.n < 25 or not np.isfinite(est.b):
            break
        edges = np.arange(mc, m.max() + bin, bin)
        obs = (m.size - np.searchsorted(ms, edges - 1e-12, side="left")).astype(float)
        syn = 10 ** (est.a - est.b * edges)
        R = 100.0 - 100.0 * np.sum(np.abs(obs - syn)) / np.sum(obs)
        if R >= level:
            return float(mc)
        if R > bestR:
            best, bestR = float(mc), R
    if best is None:
        raise _mesolith.ParameterError("mc_gof: too few events above any trial magnitude of completeness")
    return best


def b_value(magnitudes, mc=None, dm=0.0, method="maxc", bin=0.1):
    """Gutenberg-Richter b-value by maximum likelihood (Aki 1965, Utsu 1966):
    b = log10(e) / (mean(M >= mc) - (mc - dm/2)), with dm the binning of the magnitudes (0 for
    continuous magnitudes, as mesolith's), and its standard error by Shi and Bolt (1982).
    mc=None: found by `method` ('maxc': maximum curvature; 'gof': goodness of fit at 90 %).
    Returns BValue(b, sigma, mc, n, a) with n the number of events at or above mc and a the
    intercept of log10 N(>=M) = a - b M."""
    m = _mags(magnitudes)
    if m.size < 2:
        raise _mesolith.ParameterError("b_value needs at least 2 magnitudes (got %d)" % m.size)
    if dm < 0:
        raise _mesolith.ParameterError("dm = %r is out of range: allowed dm >= 0" % (dm,))
    if mc is None:
        if method == "maxc":
            mc = mc_maxc(m, bin)
        elif method == "gof":
            mc = mc_gof(m, bin, dm=dm)
        else:
            raise _mesolith.ParameterError("method = %r is out of range: allowed 'maxc', 'gof'" % (method,))
    est = _mle(m, float(mc), dm)
    if est.n < 2:
        raise _mesolith.ParameterError("b_value: fewer than 2 events at or above mc = %g" % mc)
    return est


def b_value_lsq(magnitudes, mc, bin=0.1):
    """Least-squares fit of log10 N(>=M) = a - b M over the bins at or above mc (for comparison
    with the maximum-likelihood estimate; biased by the correlated cumulative counts)."""
    m = _mags(magnitudes)
    edges = np.arange(mc, m.max() + 1e-12, bin)
    N = np.array([np.sum(m >= e - 1e-12) for e in edges], float)
    keep = N > 0
    if keep.sum() < 2:
        raise _mesolith.ParameterError("b_value_lsq: fewer than 2 populated bins above mc")
    slope, intercept = np.polyfit(edges[keep], np.log10(N[keep]), 1)
    return BValue(float(-slope), float("nan"), float(mc), int(np.sum(m >= mc - 1e-12)), float(intercept))


def synthetic_catalog(n, b, mc=0.0, seed=0, rolloff=None):
    """n magnitudes of a Gutenberg-Richter law with the given b above mc (exponential with rate
    b ln 10). rolloff=(m50, width): events are kept with the detection probability of a
    cumulative normal of centre m50 and standard deviation width (an incomplete catalog)."""
    rng = np.random.default_rng(seed)
    beta = b * math.log(10.0)
    if rolloff is None:
        return mc + rng.exponential(1.0 / beta, size=n)
    m50, width = rolloff
    out = []
    while len(out) < n:
        cand = mc + rng.exponential(1.0 / beta, size=2 * n)
        p = 0.5 * (1.0 + np.vectorize(math.erf)((cand - m50) / (width * math.sqrt(2.0))))
        out.extend(cand[rng.random(cand.size) < p])
    return np.asarray(out[:n])


_INT_COLUMNS = ("id", "start_step", "end_step", "links", "tensile", "shear", "slip", "step", "link", "i", "j",
                "earthquake", "micro")


def read_catalog(path):
    """A CSV written by record.Catalog (the catalog, the micro-event log or the log of the slip
    checks, vt_path) as a dict of column name -> NumPy array (numbers as float64 or int64, words
    as str)."""
    import csv
    with open(path, newline="") as f:
        head = next(csv.reader(f), None)
    if not head:
        raise _mesolith.ParameterError("read_catalog: %s is empty" % path)
    import warnings
    try:  # every column a number (the catalog, the slip checks): NumPy's parser, the same values
        with warnings.catch_warnings():  # (a file of the header alone: no rows, no warning)
            warnings.simplefilter("ignore", UserWarning)
            data = np.loadtxt(path, delimiter=",", skiprows=1, dtype=float, ndmin=2)
        if data.shape[0] and data.shape[1] != len(head):
            raise ValueError("columns")
        data = data.reshape(-1, len(head))
        return {name: (data[:, k].astype(np.int64) if name in _INT_COLUMNS else data[:, k].copy())
                for k, name in enumerate(head)}
    except ValueError:
        pass
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head, body = rows[0], [r for r in rows[1:] if r]
    out = {}
    for k, name in enumerate(head):
        col = [r[k] for r in body]
        try:
            vals = np.array([float(x) for x in col], dtype=float)
            if name in _INT_COLUMNS:
                vals = vals.astype(np.int64)
            out[name] = vals
        except ValueError:
            out[name] = np.array(col, dtype=str)
    return out


# ---- the seismicity of a run (Wang et al. 2000, Figs. 10-16) ---------------------------------

FMDFit = namedtuple("FMDFit", "maxc gof lsq")
LURR = namedtuple("LURR", "t_start t_end lurr sigma n_plus n_minus s_plus s_minus time_plus time_minus")


def _times(times):
    t = np.asarray(times, dtype=float).ravel()
    if t.size and not np.all(np.isfinite(t)):
        raise _mesolith.ParameterError("times must be finite numbers")
    return t


def energy_of_magnitude(magnitudes, c1=0.0, c2=2.0 / 3.0):
    """Inverse of eq. 12, M = c1 + c2 log10 E: E = 10^((M - c1) / c2)."""
    return 10.0 ** ((_mags(magnitudes) - c1) / c2)


def event_rate(times, width, t_range=None):
    """Number of earthquakes per unit time (Fig. 10) in consecutive bins of `width` over
    t_range (default: from 0 to the last event). Returns (bin centres, rate)."""
    t = _times(times)
    if not width > 0:
        raise _mesolith.ParameterError("width = %r is out of range: allowed width > 0" % (width,))
    lo, hi = (0.0, float(t.max()) if t.size else width) if t_range is None else map(float, t_range)
    edges = lo + width * np.arange(int(math.ceil((hi - lo) / width - 1e-9)) + 1)
    if edges[-1] < hi:
        edges = np.append(edges, edges[-1] + width)
    counts, _ = np.histogram(t, edges)
    return 0.5 * (edges[1:] + edges[:-1]), counts / width


def cumulative_release(times, energies):
    """Cumulative released energy sum E and Benioff strain sum sqrt(E) (Fig. 11) after each
    earthquake, in time order. Returns (sorted times, cumulative E, cumulative sqrt(E))."""
    t = _times(times)
    E = np.asarray(energies, dtype=float).ravel()
    if E.shape != t.shape:
        raise _mesolith.ParameterError("times and energies must have the same length (%d, %d)" % (t.size, E.size))
    if np.any(E < 0):
        raise _mesolith.ParameterError("energies must be >= 0")
    o = np.argsort(t, kind="stable")
    return t[o], np.cumsum(E[o]), np.cumsum(np.sqrt(E[o]))


def fmd(magnitudes, bin=0.1):
    """Frequency-magnitude distribution: bin lower edges (multiples of `bin`), the number of
    events in each bin and the cumulative number N(>= edge)."""
    m = _mags(magnitudes)
    if m.size == 0:
        raise _mesolith.ParameterError("fmd: the catalog is empty")
    lo = math.floor(m.min() / bin + 1e-9) * bin
    edges = lo + bin * np.arange(int(math.floor((m.max() - lo) / bin + 1e-9)) + 1)
    counts, _ = np.histogram(m, np.append(edges, edges[-1] + bin))
    cum = np.array([np.sum(m >= e - 1e-12) for e in edges])
    return edges, counts, cum


def gr_fits(magnitudes, bin=0.1, correction=0.2, dm=0.0):
    """The Gutenberg-Richter b three ways: maximum likelihood above mc by maximum curvature
    (+ `correction`, 0.2 after Woessner and Wiemer 2005), maximum likelihood above mc by
    goodness of fit (90 %), and least squares of log10 N(>=M) above the maximum-curvature mc.
    Returns FMDFit(maxc, gof, lsq) of BValue (None where a method has too few events)."""
    m = _mags(magnitudes)

    def attempt(f):
        try:
            return f()
        except _mesolith.ParameterError:
            return None
    mc1 = mc_maxc(m, bin, correction=correction) if m.size else None
    maxc = attempt(lambda: b_value(m, mc=mc1, dm=dm))
    gof = attempt(lambda: b_value(m, method="gof", bin=bin, dm=dm))
    lsq = attempt(lambda: b_value_lsq(m, mc1, bin=bin))
    return FMDFit(maxc, gof, lsq)


def load_rate(rate=0.0, amplitude=0.0, period=1.0, hold_after=math.inf):
    """The rate d sigma / dt of a load.Stress with these parameters, sigma(t) = sigma0 +
    rate min(t, hold_after) + amplitude sin(2 pi t / period), as a function of t (array)."""
    w = 2.0 * math.pi / period

    def f(t):
        t = np.asarray(t, dtype=float)
        return np.where(t < hold_after, rate, 0.0) + amplitude * w * np.cos(w * t)
    return f


def loading(times, rate):
    """True for the events at times when the load increases (d sigma / dt > 0), False when it
    decreases. `rate`: a function of t (see load_rate) or a pair (t grid, sigma on it), whose
    numerical derivative is interpolated at the event times."""
    t = _times(times)
    if callable(rate):
        r = np.asarray(rate(t), dtype=float)
    else:
        tg, sg = (np.asarray(a, dtype=float) for a in rate)
        r = np.interp(t, tg, np.gradient(sg, tg))
    return r > 0


def lurr(times, energies, is_loading, window, step, t_range=None, m=0.5, rate=None, min_events=1):
    """Load/Unload Response Ratio (eq. 13; Yin et al. 1995) over sliding windows:
    LURR = sum E+^m / sum E-^m over the events of [t_start, t_end) released while the load
    increases (is_loading True) and decreases; m = 1/2: Benioff strain. Windows of length
    `window` start every `step` from t_range[0] (default: 0 to the last event). sigma: the
    sampling error of the ratio for a compound Poisson catalog (delta method:
    (sigma/LURR)^2 = sum E+^2m / (sum E+^m)^2 + sum E-^2m / (sum E-^m)^2). With `rate` (a
    function of t, see load_rate), time_plus and time_minus are the durations of loading and
    unloading in each window: a stationary catalog gives LURR = time_plus / time_minus, 1 only
    when both are equal. Windows with fewer than min_events loading or unloading events get
    LURR = nan, except those with events of one kind only: LURR = inf (loading only) or 0
    (unloading only).
    Returns LURR of arrays."""
    t = _times(times)
    E = np.asarray(energies, dtype=float).ravel()
    L = np.asarray(is_loading, dtype=bool).ravel()
    if not (t.shape == E.shape == L.shape):
        raise _mesolith.ParameterError("times, energies and is_loading must have the same length")
    if not (window > 0 and step > 0):
        raise _mesolith.ParameterError("window = %r, step = %r are out of range: allowed > 0" % (window, step))
    lo, hi = (0.0, float(t.max()) if t.size else window) if t_range is None else map(float, t_range)
    starts = lo + step * np.arange(max(1, int(math.floor((hi - lo - window) / step + 1e-9)) + 1))
    x = E ** m
    out = {k: [] for k in LURR._fields}
    for s in starts:
        w = (t >= s) & (t < s + window)
        p, q = w & L, w & ~L
        sp, sm = float(x[p].sum()), float(x[q].sum())
        ok = p.sum() >= min_events and q.sum() >= min_events and sm > 0
        y = sp / sm if ok else float("nan")
        if p.sum() >= min_events and sp > 0 and q.sum() == 0:
            y = float("inf")  # loading events only: the ratio is unbounded
        elif q.sum() >= min_events and sm > 0 and p.sum() == 0:
            y = 0.0  # unloading events only
        sig = (y * math.sqrt(np.sum(x[p] ** 2) / sp ** 2 + np.sum(x[q] ** 2) / sm ** 2) if ok and sp > 0
               else float("nan"))
        if rate is not None:
            tg = s + (np.arange(4000) + 0.5) * (window / 4000)
            up = np.asarray(rate(tg)) > 0
            tp = float(window * up.mean())
            tm = window - tp
        else:
            tp = tm = float("nan")
        for k, v in zip(LURR._fields, (s, s + window, y, sig, int(p.sum()), int(q.sum()), sp, sm, tp, tm)):
            out[k].append(v)
    return LURR(*(np.asarray(out[k]) for k in LURR._fields))


def poisson_times(n, t_end, seed=0):
    """n event times of a stationary Poisson process on [0, t_end) (sorted uniform times)."""
    rng = np.random.default_rng(seed)
    return np.sort(rng.random(n) * t_end)


def rejoin(micro, gap=1, distance=0.0, slips=True, slip_work=True, labels=False, hold=True, hold_vt=0.0,
           vt_log=None):
    """The earthquakes of a micro-event log (read_catalog of record.Catalog's micro_path) under
    another joining rule, by record.Catalog's own rule: a micro-event joins the open earthquakes
    that hold one of its particles (or a micro-event within `distance`) and whose last
    micro-event ends at most `gap` steps before it (a slip ends where its episode ends,
    end_step of the log); one that joins several merges them. Lets a study compare catalog
    rules without rerunning the simulation. slip_work=False: the slips as instantaneous
    micro-events with their onset spring energy only (onset_energy of the log: the catalog
    record.Catalog writes with slip_work=False, to round-off). Returns a dict like
    read_catalog's of the catalog (start_time, end_time, start_step, end_step, x, y, energy,
    links, tensile, shear, slip, slip_work; and radiated, the sum of its micro-events', where the
    log has that column (record.Catalog radiation_radius > 0); no magnitudes), in the order of the
    first micro-events. Logs without end_step and slip_work (before issue 5) are read as
    instantaneous micro-events without friction work. labels=True: returns (catalog, ids), ids
    the index in the catalog of the earthquake of each micro-event of the log (-1 for the slips
    left out by slips=False), the log's 'earthquake' column for this rule (fault_involvement).
    hold=False (with slip_work): a slip keeps its episode's energy but joins as an instantaneous
    micro-event at its onset (it does not hold its earthquake open while it slides): separates
    the effect of the friction work on the energies from its effect on the joining.
    hold_vt: record.Catalog's hold_vt (0: the hold of issue 5, the present rule). With hold_vt > 0
    a slip extends its earthquake only at the catalog calls where its contact slides faster than
    hold_vt (and while the earthquake is open by the gap rule), so the catalog depends on |Vt| of
    each sliding contact at every call of its episode, which the micro-event log does not carry
    (it has each episode's onset and end only). vt_log: the checks that record.Catalog(vt_path=...)
    writes (read_catalog of that file: step, time, micro, vt); with it the catalog of any hold_vt
    is rebuilt (its end_step and end_time are the earthquakes' last extension, as
    record.Catalog's). Without it hold_vt > 0 is accepted only where it changes nothing (no slip
    of the rule holds an earthquake past its onset step: slips=False, slip_work=False,
    hold=False, a log before issue 5 or one whose episodes all end at their onset step) and
    raises a ParameterError otherwise."""
    if gap < 0 or distance < 0:
        raise _mesolith.ParameterError("gap = %r, distance = %r are out of range: allowed >= 0" % (gap, distance))
    if not (hold_vt >= 0 and math.isfinite(hold_vt)):
        raise _mesolith.ParameterError("hold_vt = %r is out of range: allowed a finite hold_vt >= 0" % (hold_vt,))
    mech = np.asarray(micro["mechanism"])
    replay = False  # hold_vt > 0 with slips that hold: the earthquakes extended by vt_log's fast checks
    if hold_vt > 0 and slips and slip_work and hold and "end_step" in micro:
        sl = mech == "slip"
        if np.any(np.asarray(micro["end_step"])[sl] > np.asarray(micro["step"])[sl]):
            if vt_log is None:
                raise _mesolith.ParameterError(
                    "rejoin: hold_vt = %r cannot be rebuilt from a micro-event log alone: record.Catalog's hold_vt "
                    "cut depends on |Vt| of each sliding contact at every catalog call of its episode, and the log "
                    "carries each episode's onset and end only; give vt_log=read_catalog(<the vt_path of "
                    "record.Catalog>) (record.Catalog(vt_path=...) writes those checks), run the simulation with "
                    "record.Catalog(hold_vt=...) (--hold-vt), or rejoin with hold_vt=0 or hold=False" % (hold_vt,))
            replay = True
    if replay:
        try:
            cs = np.asarray(vt_log["step"], np.int64)
            ct = np.asarray(vt_log["time"], float)
            cm = np.asarray(vt_log["micro"], np.int64)
            cv = np.asarray(vt_log["vt"], float)
        except (KeyError, TypeError, ValueError):
            raise _mesolith.ParameterError("rejoin: vt_log must hold the columns step, time, micro, vt "
                                           "(read_catalog of record.Catalog's vt_path)")
        if not (cs.size == ct.size == cm.size == cv.size):
            raise _mesolith.ParameterError("rejoin: vt_log's columns differ in length")
        if cm.size and (cm.min() < 0 or cm.max() >= mech.size or np.any(mech[cm] != "slip")):
            raise _mesolith.ParameterError("rejoin: vt_log names micro-events that are not slips of this log "
                                           "(micro must be a row of the micro-event log it was written with)")
        if np.any(np.diff(cs) < 0):
            raise _mesolith.ParameterError("rejoin: vt_log's steps decrease (it must be in the order written)")
        fast = np.abs(cv) > hold_vt  # record.Catalog: std::fabs(vt) > hold_vt
        cs, ct, cm = cs[fast].tolist(), ct[fast].tolist(), cm[fast].tolist()
    use = np.ones(mech.size, bool) if slips else (mech != "slip")
    step = np.asarray(micro["step"])[use]
    tm = np.asarray(micro["time"], float)[use]
    E = np.asarray(micro["energy"], float)[use]
    if slip_work and "end_step" in micro:
        # (replay: a slip joins at its onset; the fast checks extend its earthquake below)
        end = np.asarray(micro["end_step"])[use] if hold and not replay else step
        tend = np.asarray(micro["end_time"], float)[use] if hold and not replay else tm
        W = np.asarray(micro["slip_work"], float)[use]
    else:
        end, tend, W = step, tm, np.zeros(step.size)
        if "onset_energy" in micro:
            E = np.asarray(micro["onset_energy"], float)[use]
    bi, bj = np.asarray(micro["i"])[use], np.asarray(micro["j"])[use]
    x, y = np.asarray(micro["x"], float)[use], np.asarray(micro["y"], float)[use]
    kind = mech[use]
    link = np.asarray(micro["link"])[use]
    n = step.size
    # The joining, micro-event by micro-event (record.Catalog's rule). An earthquake is named by
    # its first micro-event (its root); merged earthquakes are united under the older root
    # (union-find). An earthquake is open at step s while s - last <= gap (last: the latest end
    # of its micro-events); a closed one never reopens (steps do not decrease and a closed
    # earthquake is not extended), so openness is checked where an earthquake is met. The open
    # earthquakes hold disjoint particles (a micro-event on a particle of an open earthquake
    # joins it), so a particle's latest earthquake is the only open one it can be in; the
    # distance rule looks at the micro-events in the 3 x 3 cells (of side >= distance) around
    # the micro-event's place.
    parent = list(range(n))
    last = [0] * n
    last_t = [0.0] * n  # (replay) the time of each earthquake's last activity

    def find(q):
        r = q
        while parent[r] != r:
            r = parent[r]
        while parent[q] != r:  # path compression
            parent[q], q = r, parent[q]
        return r

    body_eq = {}  # particle -> an earthquake (root at the time) that holds it
    cell = distance * (1.0 + 1e-9)  # |dx| <= distance: the cells differ by at most 1
    grid = {}     # cell -> micro-events in it (those of closed earthquakes dropped when met)
    d2 = distance * distance
    stepl, endl, tml = step.tolist(), end.tolist(), tm.tolist()
    bil, bjl, xl, yl = bi.tolist(), bj.tolist(), x.tolist(), y.tolist()
    nc, ci = (len(cs), 0) if replay else (0, 0)

    def checks_before(s):
        # The fast checks of the catalog calls before step s (a call's checks come after the
        # micro-events of its step): each extends its slip's earthquake while that is open.
        nonlocal ci
        while ci < nc and cs[ci] < s:
            q = find(cm[ci])
            if cs[ci] - last[q] <= gap:
                last[q] = max(last[q], cs[ci])
                last_t[q] = max(last_t[q], ct[ci])
            ci += 1

    for k in range(n):
        s = stepl[k]
        if replay:
            checks_before(s)
        hit = set()
        for b in (bil[k], bjl[k]):
            q = body_eq.get(b)
            if q is not None:
                q = find(q)
                if s - last[q] <= gap:
                    hit.add(q)
        if distance > 0:
            cx, cy = math.floor(xl[k] / cell), math.floor(yl[k] / cell)
            for key in ((cx + a, cy + c) for a in (-1, 0, 1) for c in (-1, 0, 1)):
                groups = grid.get(key)
                if not groups:
                    continue
                # A cell's micro-events by earthquake (keyed by a root, found again here: merges
                # rename them): one find per earthquake, and none of an earthquake already hit
                # is measured (a fault contact slipping at every step would otherwise make the
                # cell's list, and the scan, grow with the episode).
                found = [(r, find(r), ms) for r, ms in groups.items()]
                changed = False
                for r, q, ms in found:
                    if s - last[q] > gap:
                        changed = True  # closed for good: dropped below
                        continue
                    changed |= q != r
                    if q not in hit:
                        xk, yk = xl[k], yl[k]
                        for m in ms:
                            if (xl[m] - xk) ** 2 + (yl[m] - yk) ** 2 <= d2:
                                hit.add(q)
                                break
                if changed:
                    renamed = {}
                    for r, q, ms in found:
                        if s - last[q] <= gap:
                            renamed[q] = renamed[q] + ms if q in renamed else ms
                    grid[key] = renamed
            kcell = (cx, cy)
        if hit:
            q = min(hit)  # the oldest; the others merge into it
            for h in hit:
                if h != q:
                    parent[h] = q
                    last[q] = max(last[q], last[h])
                    last_t[q] = max(last_t[q], last_t[h])
            parent[k] = q
        else:
            q = k
            last_t[q] = tml[k]
        last[q] = max(last[q], s, endl[k])
        last_t[q] = max(last_t[q], tml[k])
        body_eq[bil[k]] = body_eq[bjl[k]] = q
        if distance > 0:
            grid.setdefault(kcell, {}).setdefault(q, []).append(k)
    if replay:
        checks_before(math.inf)
    root = np.fromiter((find(k) for k in range(n)), np.int64, n)
    roots, label = np.unique(root, return_inverse=True)  # in the order of their first micro-events
    nq = roots.size
    order = np.argsort(label, kind="stable")  # each earthquake's micro-events, in log order
    first = np.searchsorted(label[order], np.arange(nq))

    def per(a, ufunc):
        return ufunc.reduceat(np.asarray(a)[order], first) if nq else np.zeros(0, np.asarray(a).dtype)

    def total(a):  # sums in log order
        return np.bincount(label, weights=np.asarray(a, float), minlength=nq)

    e = np.maximum(E, 0.0)  # centroid weights, as record.Catalog's (a slip's E may be < 0)
    w = total(e)
    cnt = np.bincount(label, minlength=nq)
    with np.errstate(invalid="ignore", divide="ignore"):
        cxm = np.where(w > 0, total(e * x) / w, total(x) / cnt)
        cym = np.where(w > 0, total(e * y) / w, total(y) / cnt)
    pairs = np.unique(np.stack([label, np.asarray(link, np.int64)]), axis=1) if n else np.zeros((2, 0), np.int64)
    cat = {"start_time": per(tm, np.minimum), "end_time": per(tend, np.maximum),
           "start_step": per(np.asarray(step, np.int64), np.minimum).astype(np.int64),
           "end_step": per(np.asarray(end, np.int64), np.maximum).astype(np.int64),
           "x": cxm, "y": cym, "energy": total(E), "links": np.bincount(pairs[0], minlength=nq).astype(np.int64),
           "tensile": np.bincount(label, weights=kind == "tensile", minlength=nq).astype(np.int64),
           "shear": np.bincount(label, weights=kind == "shear", minlength=nq).astype(np.int64),
           "slip": np.bincount(label, weights=kind == "slip", minlength=nq).astype(np.int64),
           "slip_work": total(W)}
    if "radiated" in micro:  # (record.Catalog radiation_radius) the radiated energy of its micro-events
        cat["radiated"] = total(np.asarray(micro["radiated"], float)[use])
    if replay:  # the earthquakes' last activity, micro-event or fast check (record.Catalog's lastStep, t1)
        cat["end_step"] = np.asarray([last[r] for r in roots.tolist()], np.int64)
        cat["end_time"] = np.asarray([last_t[r] for r in roots.tolist()], float)
    if not labels:
        return cat
    ids = np.full(mech.size, -1, np.int64)
    ids[np.flatnonzero(use)] = label
    return cat, ids


# ---- b against a parameter: one mc per series, trends with a bootstrap over seeds -----------

def common_mc(magnitudes, method="gof", bin=0.1, correction=0.2):
    """One magnitude of completeness for a whole series: of the pooled magnitudes, by goodness of
    fit (90 %, 'gof') or maximum curvature + `correction` ('maxc')."""
    m = np.concatenate([np.asarray(x, float).ravel() for x in magnitudes]) if len(magnitudes) else np.zeros(0)
    if method == "gof":
        return mc_gof(m, bin)
    if method == "maxc":
        return mc_maxc(m, bin, correction=correction)
    raise _mesolith.ParameterError("method = %r is out of range: allowed 'gof', 'maxc'" % (method,))


def _slope(x, y):
    ok = np.isfinite(y)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.asarray(x, float)[ok], np.asarray(y, float)[ok], 1)[0])


def _series_b(mags, mc):
    """b per point of the pooled magnitudes (over the seeds) above mc and per (point, seed)."""
    pooled, per = [], []
    for runs in mags:
        allm = np.concatenate(runs)
        e = _mle(allm, mc, 0.0)
        pooled.append(e)
        per.append([_mle(np.asarray(r, float), mc, 0.0) for r in runs])
    return pooled, per


def b_trend(mags, x, mc="gof", n_boot=1000, seed=0, level=95.0):
    """b against a parameter x with one mc for the series. `mags[i][s]`: the magnitudes of the
    run of point i (parameter x[i]) and seed s; the seeds are paired (seed s shares its
    randomness, here the strength field, between points), so the bootstrap resamples seeds, the
    same draw for all points. mc: a number, or 'gof' / 'maxc' (common_mc of all runs, chosen
    again in every bootstrap replicate so that its choice is part of the error).
    Returns a dict: mc; per point "pooled" (maximum likelihood of all seeds' events above mc,
    BValue with the Shi-Bolt sigma), "per_seed" (b of each run above mc), "mean" and "error"
    (mean over seeds, std / sqrt(n)), "boot_error" (bootstrap standard deviation of the pooled
    b); "slope" (least squares of the pooled b against x) and "slope_mean" (of the mean
    per-seed b), each with "ci" (the bootstrap percentile interval at `level` %), "boot_error"
    and "p_positive" (fraction of replicates with a slope above 0); "slope_per_seed" (the
    slope of each seed's b against x: mean, standard error, 95 % Student-t interval, "positive"
    the number of seeds with a rising b); "slope_shi_bolt" (weighted least squares of the pooled
    b with the Shi-Bolt sigmas: the error if all events were independent). With few seeds (5-8)
    the bootstrap interval is too narrow by about sqrt((n - 1) / n) and itself noisy; the t
    interval of the per-seed slopes is the one with the right coverage for small n."""
    x = np.asarray(x, float)
    mags = [[np.asarray(r, float).ravel() for r in runs] for runs in mags]
    nseed = len(mags[0])
    if len(mags) != x.size or any(len(r) != nseed for r in mags):
        raise _mesolith.ParameterError("b_trend: mags must be points x seeds (the same seeds at every point)")

    def pick(sub):
        return float(mc) if not isinstance(mc, str) else common_mc([r for runs in sub for r in runs], mc)

    def stats(sub):
        m0 = pick(sub)
        pooled, per = _series_b(sub, m0)
        pb = np.array([e.b for e in pooled])
        mb = np.array([np.nanmean([e.b for e in row]) if np.any(np.isfinite([e.b for e in row])) else np.nan
                       for row in per])
        return m0, pooled, per, pb, mb

    m0, pooled, per, pb, mb = stats(mags)
    rng = np.random.default_rng(seed)
    bp, bs_p, bs_m = [], [], []
    for _ in range(int(n_boot)):
        idx = rng.integers(0, nseed, nseed)
        _, _, _, qb, qm = stats([[runs[k] for k in idx] for runs in mags])
        bp.append(qb)
        bs_p.append(_slope(x, qb))
        bs_m.append(_slope(x, qm))
    bp, bs_p, bs_m = np.array(bp).reshape(-1, x.size), np.array(bs_p), np.array(bs_m)
    lo, hi = 0.5 * (100 - level), 100 - 0.5 * (100 - level)

    def summary(value, reps):
        reps = reps[np.isfinite(reps)]
        if reps.size == 0:
            return {"value": value, "ci": [None, None], "boot_error": None, "p_positive": None}
        return {"value": value, "ci": [float(np.percentile(reps, lo)), float(np.percentile(reps, hi))],
                "boot_error": float(reps.std(ddof=1)) if reps.size > 1 else None,
                "p_positive": float(np.mean(reps > 0))}

    per_b = np.array([[e.b for e in row] for row in per], float)  # points x seeds
    per_seed_slope = paired_slopes(per_b, x)
    # the slope of the pooled b by weighted least squares with the Shi-Bolt sigmas (events
    # independent: no seed-to-seed variance; compare with the bootstrap)
    sig = np.array([e.sigma for e in pooled], float)
    ok = np.isfinite(pb) & np.isfinite(sig) & (sig > 0)
    if ok.sum() >= 2:
        w = 1.0 / sig[ok] ** 2
        X = np.stack([np.ones(ok.sum()), x[ok]], axis=1)
        cov = np.linalg.inv(X.T @ (X * w[:, None]))
        sb = {"value": float((cov @ (X.T @ (w * pb[ok])))[1]), "error": float(math.sqrt(cov[1, 1]))}
    else:
        sb = {"value": float("nan"), "error": float("nan")}

    points = []
    for i in range(x.size):
        b_seed = np.array([e.b for e in per[i]], float)
        v = b_seed[np.isfinite(b_seed)]
        col = bp[:, i][np.isfinite(bp[:, i])] if bp.size else np.zeros(0)
        points.append({"x": float(x[i]), "pooled": pooled[i], "per_seed": [float(b) for b in b_seed],
                       "n_per_seed": [int(e.n) for e in per[i]],
                       "mean": float(v.mean()) if v.size else float("nan"),
                       "error": float(v.std(ddof=1) / math.sqrt(v.size)) if v.size > 1 else float("nan"),
                       "boot_error": float(col.std(ddof=1)) if col.size > 1 else float("nan")})
    return {"mc": m0, "points": points, "slope": summary(_slope(x, pb), bs_p),
            "slope_mean": summary(_slope(x, mb), bs_m), "slope_per_seed": per_seed_slope,
            "slope_shi_bolt": sb, "n_boot": int(n_boot), "level": level}


def paired_slopes(values, x):
    """The classic paired analysis of a trend: one least-squares slope per seed (its values
    against x; values[i][s]: point i, seed s, NaN: none), their mean, standard error and 95 %
    Student-t interval, and "positive": how many seeds have a rising value."""
    per_b = np.asarray(values, float)
    x = np.asarray(x, float)
    seed_slopes = np.array([_slope(x, per_b[:, k]) for k in range(per_b.shape[1])])
    ss = seed_slopes[np.isfinite(seed_slopes)]
    out = {"value": float("nan"), "error": float("nan"), "ci": [None, None],
           "per_seed": [float(v) for v in seed_slopes], "positive": int(np.sum(ss > 0)), "n": int(ss.size)}
    if ss.size > 1:
        se = float(ss.std(ddof=1) / math.sqrt(ss.size))
        half = _t975(ss.size - 1) * se
        out.update(value=float(ss.mean()), error=se, ci=[float(ss.mean() - half), float(ss.mean() + half)])
    return out


_T975 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145,
         2.131, 2.120, 2.110, 2.101, 2.093, 2.086)


def _t975(df):
    """The 97.5 % quantile of Student's t with df degrees of freedom (1.96 beyond the table)."""
    return _T975[df - 1] if 1 <= df <= len(_T975) else 1.96


def slope_bootstrap(values, x, n_boot=1000, seed=0, level=95.0):
    """Least-squares slope of the mean over seeds of per-run values against x, with the paired
    bootstrap over seeds of b_trend. values[i][s]: point i, seed s (NaN: no estimate).
    Returns {"value", "ci", "boot_error", "p_positive"}."""
    v = np.asarray(values, float)
    x = np.asarray(x, float)

    def mean(a):
        with np.errstate(all="ignore"):
            import warnings
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                return np.nanmean(a, axis=1)
    rng = np.random.default_rng(seed)
    reps = np.array([_slope(x, mean(v[:, rng.integers(0, v.shape[1], v.shape[1])])) for _ in range(int(n_boot))])
    reps = reps[np.isfinite(reps)]
    lo, hi = 0.5 * (100 - level), 100 - 0.5 * (100 - level)
    return {"value": _slope(x, mean(v)), "ci": [float(np.percentile(reps, lo)), float(np.percentile(reps, hi))]
            if reps.size else [None, None], "boot_error": float(reps.std(ddof=1)) if reps.size > 1 else None,
            "p_positive": float(np.mean(reps > 0)) if reps.size else None}


# ---- what the earthquakes are: mechanisms and the faults that slip in them -------------------

def fault_involvement(micro, fault_of_link, fault_length, n_earthquakes=None):
    """Per earthquake of a micro-event log (read_catalog of record.Catalog's micro_path, with its
    'earthquake' column), how much of it is slip on the pre-existing faults. fault_of_link(links)
    gives the fault index of each link id (-1: not a fault; defects.FaultSet.fault_of_links),
    fault_length the length of each fault. Returns a dict of arrays indexed by earthquake id:
    'energy' (all micro-events), 'break_energy' (tensile and shear breaks), 'slip_energy'
    (slips anywhere), 'fault_slip_energy' (slips of fault links), 'faults' (number of distinct
    faults with a slip), 'longest' (length of the longest fault with a slip, 0 if none) and
    'fault_slip_links' (distinct fault links that slipped)."""
    eq = np.asarray(micro["earthquake"], np.int64)
    n = int(n_earthquakes if n_earthquakes is not None else (eq.max() + 1 if eq.size else 0))
    if eq.size and (eq.min() < 0 or eq.max() >= n):
        raise _mesolith.ParameterError("fault_involvement: earthquake ids outside [0, %d)" % n)
    mech = np.asarray(micro["mechanism"])
    E = np.asarray(micro["energy"], float)
    links = np.asarray(micro["link"], np.int64)
    f = np.asarray(fault_of_link(links), np.int64)
    length = np.asarray(fault_length, float)
    slip = mech == "slip"
    fs = slip & (f >= 0)
    out = {"energy": np.bincount(eq, weights=E, minlength=n),
           "break_energy": np.bincount(eq[~slip], weights=E[~slip], minlength=n),
           "slip_energy": np.bincount(eq[slip], weights=E[slip], minlength=n),
           "fault_slip_energy": np.bincount(eq[fs], weights=E[fs], minlength=n),
           "faults": np.zeros(n, np.int64), "longest": np.zeros(n), "fault_slip_links": np.zeros(n, np.int64)}
    if fs.any():
        qf = np.unique(np.stack([eq[fs], f[fs]]), axis=1)      # distinct (earthquake, fault) pairs
        out["faults"] = np.bincount(qf[0], minlength=n).astype(np.int64)
        np.maximum.at(out["longest"], qf[0], length[qf[1]])
        ql = np.unique(np.stack([eq[fs], links[fs]]), axis=1)  # distinct (earthquake, link) pairs
        out["fault_slip_links"] = np.bincount(ql[0], minlength=n).astype(np.int64)
    return out


def gr_quality(magnitudes, mc):
    """How well the magnitudes above mc follow one Gutenberg-Richter law: n, the Aki-Utsu b,
    span = Mmax - mc, and the Kolmogorov-Smirnov statistic sqrt(n) D of the exponential law of
    that b above mc (the 5 % rejection level is about 1.36 for a known law; lower with a fitted
    b, Lilliefors: about 1.08). Returns a dict (b, n, span, ks); ks = nan with fewer than 2."""
    m = np.asarray(magnitudes, float).ravel()
    m = np.sort(m[np.isfinite(m) & (m >= mc - 1e-12)])
    n = m.size
    if n < 2:
        return {"b": float("nan"), "n": int(n), "span": float("nan"), "ks": float("nan")}
    beta = 1.0 / (m.mean() - mc)
    F = 1.0 - np.exp(-beta * (m - mc))
    k = np.arange(1, n + 1)
    D = max(np.max(k / n - F), np.max(F - (k - 1) / n))
    return {"b": float(beta * LOG10E), "n": int(n), "span": float(m[-1] - mc), "ks": float(np.sqrt(n) * D)}


def local_stress_cells(local):
    """The s1 columns of a local-stress grid (one of experiments.seismicity_run(local_cell_r0=...)'s
    "local": record.VirialStress with cells_x, cells_y and a label) as an array (cells, records),
    cell index iy * cells_x + ix; and the sample's stress of the same records."""
    ser, nxc, nyc = local["series"], int(local["cells_x"]), int(local["cells_y"])
    prefix = local["label"]
    try:
        S = np.array([ser["%s.cell_%d_%d.s1" % (prefix, ix, iy)] for iy in range(nyc) for ix in range(nxc)], float)
    except KeyError as e:
        raise _mesolith.ParameterError("local_stress_cells: the series has no column %s" % e) from None
    return S.reshape(nxc * nyc, -1), np.asarray(ser["stress.axial"], float)


def local_stress_ratio(local):
    """k = s1 / sigma of every cell of a local-stress grid (cells, records): the cell's most
    compressive stress over the sample's measured axial stress, NaN where sigma <= 0 or the cell
    is empty; dividing by sigma removes the loading ramp. Returns (times, k)."""
    S, g = local_stress_cells(local)
    with np.errstate(divide="ignore", invalid="ignore"):
        K = np.where(g > 0, S / g, np.nan)
    return np.asarray(local["series"]["time"], float), K


def local_cell_of(local, x, y):
    """The cell index (iy * cells_x + ix) of each point of a local-stress grid, -1 outside."""
    xe, ye = np.asarray(local["x_edges"], float), np.asarray(local["y_edges"], float)
    ix = np.searchsorted(xe, np.asarray(x, float), side="right") - 1
    iy = np.searchsorted(ye, np.asarray(y, float), side="right") - 1
    inside = (ix >= 0) & (ix < len(xe) - 1) & (iy >= 0) & (iy < len(ye) - 1)
    return np.where(inside, iy * int(local["cells_x"]) + ix, -1)


def cells_of_largest(cell, magnitudes, select, n=3):
    """The cells (local_stress_drops' "cell") of the largest selected earthquakes, largest
    first, each cell once, at most n: the cells a local M-t chart shows."""
    m = np.where(np.asarray(select, bool) & (np.asarray(cell) >= 0), np.asarray(magnitudes, float), -np.inf)
    out = []
    for i in np.argsort(-m, kind="stable"):
        if not np.isfinite(m[i]) or len(out) == n:
            break
        if int(cell[i]) not in out:
            out.append(int(cell[i]))
    return out


def local_stress_stack(catalog, local, select, lags, window=1.0, t_range=None, seed=0):
    """Superposed epochs of the local stress: for each selected earthquake (boolean or index
    array `select`), k of its centroid's cell at t_s + lags over its mean in [t_s - window, t_s);
    and the same at one random time (uniform in t_range shortened by the lags, same cell) per
    earthquake, the null. Earthquakes whose lags leave t_range, outside the grid or with k <= 0
    before are left out. Returns (rows, null_rows), arrays (n, len(lags))."""
    t, K = local_stress_ratio(local)
    lags = np.asarray(lags, float)
    lo, hi = (float(t[0]), float(t[-1])) if t_range is None else (float(t_range[0]), float(t_range[1]))
    lo, hi = lo - min(lags.min(), 0.0) + window, hi - max(lags.max(), 0.0)
    cell = local_cell_of(local, catalog["x"], catalog["y"])
    ts = np.asarray(catalog["start_time"], float)
    idx = np.arange(ts.size)[np.asarray(select)] if np.asarray(select).dtype == bool else np.asarray(select, int)
    rng = np.random.default_rng(seed)
    rows, null = [], []
    for i in idx:
        if cell[i] < 0 or not (lo <= ts[i] < hi):
            continue
        for t_ref, dest in ((ts[i], rows), (rng.uniform(lo, hi), null)):
            before = (t >= t_ref - window) & (t < t_ref)
            kb = np.nanmean(K[cell[i], before]) if before.any() else np.nan
            if kb > 0:
                dest.append(np.interp(t_ref + lags, t, K[cell[i]]) / kb)
    return np.array(rows).reshape(-1, lags.size), np.array(null).reshape(-1, lags.size)


def local_stress_drops(catalog, local, window=1.0, t_range=None, null_draws=20, null_span=5.0, seed=0):
    """The local stress drop of each earthquake (the stress drops of Fig. 12, read locally).

    For an earthquake from t_s to t_e with its centroid in cell c of the local-stress grid, the
    stress of the cell relative to the sample's, k(t) = s1_c(t) / sigma(t) (sigma: the measured
    axial stress of the whole sample; dividing by it removes the loading ramp), is averaged over
    the records in [t_s - window, t_s) and (t_e, t_e + window]; the drop is
    (k_before - k_after) / k_before (> 0: the cell unloaded). NaN where it cannot be measured:
    the centroid outside the grid, t_s - window or t_e + window outside t_range (default: the
    series), no record in a window, or k_before <= 0.
    The null: for each earthquake, null_draws windows of the same duration in the same cell at
    random start times within null_span of t_s (uniform; draws whose windows overlap the
    earthquake's own, |offset| < duration + 2 window, are drawn again; seeded): the drops that
    the stress's own fluctuation (vibration, other earthquakes) gives at that place and time.
    A second null, "null_cells": the earthquake's own windows in null_draws other cells drawn
    at random (uniform over the grid's other cells): what the whole sample does at that time.
    Returns {"cell": (n,) int (-1 outside), "drop": (n,), "null": (n, null_draws),
    "null_cells": (n, null_draws)}."""
    if not (window > 0 and math.isfinite(window)):
        raise _mesolith.ParameterError("window = %r is out of range: allowed a finite window > 0" % (window,))
    if not (null_span > 0 and math.isfinite(null_span)):
        raise _mesolith.ParameterError("null_span = %r is out of range: allowed a finite null_span > 0" % (null_span,))
    if isinstance(null_draws, bool) or int(null_draws) != null_draws or null_draws < 1:
        raise _mesolith.ParameterError("null_draws = %r is out of range: allowed an int >= 1" % (null_draws,))
    null_draws = int(null_draws)
    t, K = local_stress_ratio(local)
    if t.size == 0:
        raise _mesolith.ParameterError("local_stress_drops: the local-stress series is empty")
    if np.any(np.diff(t) <= 0):
        raise _mesolith.ParameterError("local_stress_drops: the series' times must increase")
    lo, hi = (float(t[0]), float(t[-1])) if t_range is None else (float(t_range[0]), float(t_range[1]))
    # running sums for window means: sum over records [a, b) = C[:, b] - C[:, a]
    Kz = np.nan_to_num(K)
    C = np.concatenate([np.zeros((K.shape[0], 1)), np.cumsum(Kz, axis=1)], axis=1)
    Cn = np.concatenate([np.zeros((K.shape[0], 1)), np.cumsum(np.isfinite(K), axis=1)], axis=1)
    ts, te = np.asarray(catalog["start_time"], float), np.asarray(catalog["end_time"], float)
    cell = local_cell_of(local, catalog["x"], catalog["y"])

    def drops(c, a, b):  # vectorized over earthquakes (arrays of equal shape)
        ok = (c >= 0) & (a - window >= lo) & (b + window <= hi)
        cc = np.where(ok, c, 0)
        i0, i1 = np.searchsorted(t, a - window, "left"), np.searchsorted(t, a, "left")
        j0, j1 = np.searchsorted(t, b, "right"), np.searchsorted(t, b + window, "right")
        nb, na = Cn[cc, i1] - Cn[cc, i0], Cn[cc, j1] - Cn[cc, j0]
        with np.errstate(divide="ignore", invalid="ignore"):
            kb = (C[cc, i1] - C[cc, i0]) / nb
            ka = (C[cc, j1] - C[cc, j0]) / na
            d = (kb - ka) / kb
        return np.where(ok & (nb > 0) & (na > 0) & (kb > 0), d, np.nan)

    drop = drops(cell, ts, te)
    rng = np.random.default_rng(seed)
    dur = te - ts
    off = np.empty((ts.size, null_draws))
    need = np.ones(off.shape, bool)
    guard = (dur + 2.0 * window)[:, None]
    for _ in range(1000):  # redraw the offsets that overlap the earthquake's windows
        if not need.any():
            break
        off[need] = rng.uniform(-null_span, null_span, int(need.sum()))
        need = np.abs(off) < guard
    if need.any():  # null_span too short for this earthquake: those draws stay unmeasured
        off[need] = np.nan
    a = ts[:, None] + off
    null = drops(np.repeat(cell[:, None], null_draws, axis=1), a, a + dur[:, None])
    null[np.isnan(off)] = np.nan
    # the other null: the earthquake's own windows in random other cells (drawn after the first
    # null, so that one does not depend on it)
    n_cells = K.shape[0]
    other = rng.integers(0, max(n_cells - 1, 1), size=(ts.size, null_draws))
    other = np.where(other >= cell[:, None], other + 1, other) if n_cells > 1 else np.full(other.shape, -1)
    other = np.where(cell[:, None] >= 0, other, -1)
    null_cells = drops(other, np.repeat(ts[:, None], null_draws, axis=1), np.repeat(te[:, None], null_draws, axis=1))
    return {"cell": cell, "drop": drop, "null": null, "null_cells": null_cells}


def drop_significance(drop, null, quantile=90.0):
    """How the drops of a selection of earthquakes compare with their null (local_stress_drops'
    "drop" and "null" rows of the same earthquakes): n (measured drops), the medians of both,
    the null's `quantile` percentile q, the fraction f of the drops above q, and the one-sided
    binomial p-value of seeing at least that many above q if the drops were the null's
    (expected fraction 1 - quantile / 100)."""
    d = np.asarray(drop, float).ravel()
    nu = np.asarray(null, float).ravel()
    d, nu = d[np.isfinite(d)], nu[np.isfinite(nu)]
    if d.size == 0 or nu.size == 0:
        return {"n": int(d.size), "median": float("nan"), "null_median": float("nan"), "null_q": float("nan"),
                "above": float("nan"), "p": float("nan")}
    q = float(np.percentile(nu, quantile))
    k, n, p0 = int((d > q).sum()), int(d.size), 1.0 - quantile / 100.0
    # P[X >= k], X ~ Binomial(n, p0), summed in logs
    lp = [math.lgamma(n + 1) - math.lgamma(j + 1) - math.lgamma(n - j + 1) + j * math.log(p0)
          + (n - j) * math.log1p(-p0) for j in range(k, n + 1)]
    m = max(lp)
    p = math.exp(m) * sum(math.exp(v - m) for v in lp)
    return {"n": n, "median": float(np.median(d)), "null_median": float(np.median(nu)), "null_q": q,
            "above": k / n, "p": min(1.0, p)}
