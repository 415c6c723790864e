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
    start = mc_maxc(m, bin) - 5 * bin
    best, bestR = None, -np.inf
    for mc in np.arange(max(start, m.min()), m.max(), bin):
        est = _mle(m, mc, dm)
        if est.n < 25 or not np.isfinite(est.b):
            break
        edges = np.arange(mc, m.max() + bin, bin)
        obs = np.array([np.sum(m >= e - 1e-12) for e in edges], float)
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


def read_catalog(path):
    """A CSV written by record.Catalog (the catalog or the micro-event log) as a dict of
    column name -> NumPy array (numbers as float64 or int64, words as str)."""
    import csv
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise _mesolith.ParameterError("read_catalog: %s is empty" % path)
    head, body = rows[0], [r for r in rows[1:] if r]
    out = {}
    for k, name in enumerate(head):
        col = [r[k] for r in body]
        try:
            vals = np.array([float(x) for x in col], dtype=float)
            if name in ("id", "start_step", "end_step", "links", "tensile", "shear", "slip", "step", "link", "i", "j",
                        "earthquake"):
                vals = vals.astype(np.int64)
            out[name] = vals
        except ValueError:
            out[name] = np.array(col, dtype=str)
    return out
