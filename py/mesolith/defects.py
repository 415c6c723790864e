"""Defects in a sample: randomly pre-broken bonds, a closed oblique crack, populations of
random faults with power-law lengths, and Weibull heterogeneity of bond strengths.

A cut bond becomes a frictional contact: state LOCKED (C), still touching (r = r0), so it
transmits compression and static friction but no tension, shear beyond mu_s |Fr| or moment
(Table 1 of Wang et al. 2000)."""
from dataclasses import dataclass

import numpy as np

from . import _mesolith
from .scene import LinkState


def _rng(seed):
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise _mesolith.ParameterError("seed = %r is out of range: allowed an int >= 0" % (seed,))
    return np.random.default_rng(int(seed))


def _intact(scene, bonds):
    bonds = np.asarray(bonds, dtype=np.int64)
    st = scene.interactions.state
    return bonds[st[bonds] == LinkState.INTACT]


def cut(scene, bonds, state=LinkState.LOCKED):
    """Turns the given intact bonds into frictional contacts (default state LOCKED)."""
    bonds = _intact(scene, bonds)
    st = scene.interactions.state
    st[bonds] = int(state)
    scene._s.invalidate()
    return bonds


def prebroken(scene, sample, fraction, seed=0):
    """Pre-breaks round(fraction * number of bonds) randomly chosen bonds of `sample` (Fig. 5:
    2 %). Returns their interaction ids (sorted)."""
    try:
        fraction = float(fraction)
    except (TypeError, ValueError):
        raise _mesolith.ParameterError("fraction must be a float (got %r)" % (fraction,)) from None
    if not (0.0 <= fraction <= 1.0):
        raise _mesolith.ParameterError("fraction = %r is out of range: allowed 0 <= fraction <= 1" % fraction)
    rng = _rng(seed)
    bonds = np.asarray(sample.bonds)
    k = int(round(fraction * len(bonds)))
    chosen = np.sort(rng.choice(bonds, size=k, replace=False))
    return cut(scene, chosen)


def segment_cuts(scene, p0, p1, bonds=None):
    """Ids of the bonds whose centre-to-centre segment crosses the segment p0-p1."""
    L = scene.interactions
    pos = scene.bodies.pos
    ids = np.arange(len(L)) if bonds is None else np.asarray(bonds, dtype=np.int64)
    a = pos[L.i[ids]]
    b = pos[L.j[ids]]
    p0 = np.asarray(p0, float)
    p1 = np.asarray(p1, float)

    def cross(u, v):
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]

    d = p1 - p0
    e = b - a
    den = cross(np.broadcast_to(d, e.shape), e)
    ok = np.abs(den) > 1e-300
    with np.errstate(divide="ignore", invalid="ignore"):
        t = cross(a - p0, e) / den      # along the crack
        u = cross(a - p0, np.broadcast_to(d, e.shape)) / den  # along the bond
    hit = ok & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    return ids[hit]


def oblique_crack(scene, sample, length, angle, center=None):
    """A closed straight crack (Fig. 6): the bonds crossing the segment of `length` centred at
    `center` (default: the sample centre) at `angle` degrees from the x axis become frictional
    contacts. Returns (their ids, (p0, p1))."""
    length = float(length)
    if not (length > 0):
        raise _mesolith.ParameterError("length = %r is out of range: allowed length > 0" % length)
    pos = scene.bodies.pos[np.asarray(sample.ids)]
    c = pos.mean(axis=0) if center is None else np.asarray(center, float)
    th = np.radians(float(angle))
    half = 0.5 * length * np.array([np.cos(th), np.sin(th)])
    p0, p1 = c - half, c + half
    return cut(scene, segment_cuts(scene, p0, p1, sample.bonds)), (p0, p1)


@dataclass
class FaultSet:
    """A population of random faults: per fault its end points, length and angle (degrees),
    and the interaction ids of all bonds they cut; owner[k]: the index of the (longest) fault
    that cuts bonds[k]."""
    p0: np.ndarray
    p1: np.ndarray
    length: np.ndarray
    angle: np.ndarray
    bonds: np.ndarray
    owner: np.ndarray = None

    def fault_of_links(self, links):
        """The fault index of each link id in `links` (-1 for a link no fault cut)."""
        links = np.asarray(links, dtype=np.int64)
        out = np.full(links.shape, -1, np.int64)
        if self.bonds.size:
            k = np.clip(np.searchsorted(self.bonds, links), 0, self.bonds.size - 1)
            hit = self.bonds[k] == links
            out[hit] = self.owner[k[hit]]
        return out


def power_law_lengths(rng, n, gamma, lmin, lmax):
    """n lengths from P(l) ~ l^-gamma on [lmin, lmax] (inverse transform)."""
    u = rng.random(n)
    if abs(gamma - 1.0) < 1e-12:
        return lmin * (lmax / lmin) ** u
    a = 1.0 - gamma
    return (lmin ** a + u * (lmax ** a - lmin ** a)) ** (1.0 / a)


def power_law_mean(gamma, lmin, lmax):
    """The mean length of P(l) ~ l^-gamma on [lmin, lmax] (the law of power_law_lengths)."""
    def integral(k):  # int_lmin^lmax l^(k - gamma) dl
        a = k + 1.0 - gamma
        return np.log(lmax / lmin) if abs(a) < 1e-12 else (lmax ** a - lmin ** a) / a
    return float(integral(1.0) / integral(0.0))


def random_faults(scene, sample, density, gamma, lmin, lmax, seed=0, angles=None, spread=0.0, strength=None):
    """Faults of random position (uniform over the sample) and orientation (uniform in
    [0, 180) degrees) whose lengths follow P(l) = c l^-gamma between lmin and lmax (the
    seismicity model of Fig. 9). `density` c is the number of faults per unit area, so the
    sample of area A gets round(c A) faults. angles: instead of uniform orientations, fault
    sets at these angles (degrees from the x axis), each fault in one of them (at random) plus
    a uniform scatter of +- spread degrees; the draws of positions and lengths are the same as
    with uniform orientations (the set and scatter come from a separate stream). strength: None
    (default) cuts the bonds, which become locked frictional contacts (closed faults); a factor
    0 < strength < 1 leaves them intact with their strengths Fr0, Fs0, M0 multiplied by it
    (weak faults: planes of weakened rock that break before the rock around them). Returns a
    FaultSet."""
    if strength is not None:
        try:
            strength = float(strength)
        except (TypeError, ValueError):
            raise _mesolith.ParameterError("strength must be a float or None (got %r)" % (strength,)) from None
        if not 0.0 < strength < 1.0:
            raise _mesolith.ParameterError("strength = %r is out of range: allowed 0 < strength < 1 (None: cut "
                                           "faults)" % strength)
    for name, v in (("density", density), ("gamma", gamma), ("lmin", lmin), ("lmax", lmax)):
        try:
            float(v)
        except (TypeError, ValueError):
            raise _mesolith.ParameterError("%s must be a float (got %r)" % (name, v)) from None
    density, gamma, lmin, lmax = float(density), float(gamma), float(lmin), float(lmax)
    if not density >= 0:
        raise _mesolith.ParameterError("density = %r is out of range: allowed density >= 0" % density)
    if not gamma > 0:
        raise _mesolith.ParameterError("gamma = %r is out of range: allowed gamma > 0" % gamma)
    if not (0 < lmin <= lmax):
        raise _mesolith.ParameterError("lmin, lmax = %r, %r are out of range: allowed 0 < lmin <= lmax" % (lmin, lmax))
    rng = _rng(seed)
    pos = scene.bodies.pos[np.asarray(sample.ids)]
    lo, hi = pos.min(axis=0), pos.max(axis=0)
    area = float(np.prod(hi - lo))
    n = int(round(density * area))
    lengths = power_law_lengths(rng, n, gamma, lmin, lmax)
    centres = lo + rng.random((n, 2)) * (hi - lo)
    uniform = rng.random(n) * 180.0
    if angles is None:
        angles = uniform
    else:
        sets = np.atleast_1d(np.asarray(angles, float))
        if sets.size == 0 or not np.all(np.isfinite(sets)) or not (0.0 <= float(spread) <= 90.0):
            raise _mesolith.ParameterError("angles = %r, spread = %r are out of range: allowed finite angles and "
                                           "0 <= spread <= 90" % (angles, spread))
        r2 = np.random.default_rng([int(seed), 7])
        angles = (sets[r2.integers(0, sets.size, n)] + (2.0 * r2.random(n) - 1.0) * float(spread)) % 180.0
    th = np.radians(angles)
    half = 0.5 * lengths[:, None] * np.stack([np.cos(th), np.sin(th)], axis=1)
    p0, p1 = centres - half, centres + half
    cut_ids = [segment_cuts(scene, a, b, sample.bonds) for a, b in zip(p0, p1)]
    allcut = np.unique(np.concatenate(cut_ids)) if cut_ids else np.zeros(0, np.int64)
    owner = np.full(allcut.size, -1, np.int64)
    for f in np.argsort(lengths, kind="stable"):  # the longest fault that cuts a bond owns it
        owner[np.searchsorted(allcut, cut_ids[f])] = f
    if strength is None:
        cut(scene, allcut)
    else:  # weak faults: the bonds stay intact, weaker
        L = scene.interactions
        for col in ("Fr0", "Fs0", "M0"):
            L.set(col, L.get(col, allcut) * strength, allcut)
        scene._s.invalidate()
    return FaultSet(p0=p0, p1=p1, length=lengths, angle=angles, bonds=allcut, owner=owner)


def weibull(scene, bonds, modulus, seed=0, strengths=True, stiffness=False):
    """Heterogeneity: multiplies the strengths (Fr0, Fs0, M0; and, if asked, the stiffnesses
    Kr, Ks, Km) of each bond by a factor drawn from a Weibull distribution of shape `modulus`,
    scaled to unit mean, so the mean strength is kept. Returns the factors."""
    from math import gamma as G
    try:
        modulus = float(modulus)
    except (TypeError, ValueError):
        raise _mesolith.ParameterError("modulus must be a float (got %r)" % (modulus,)) from None
    if not modulus > 0:
        raise _mesolith.ParameterError("modulus = %r is out of range: allowed modulus > 0" % modulus)
    rng = _rng(seed)
    bonds = np.asarray(bonds, dtype=np.int64)
    w = rng.weibull(modulus, size=len(bonds)) / G(1.0 + 1.0 / modulus)
    L = scene.interactions
    cols = (("Fr0", "Fs0", "M0") if strengths else ()) + (("Kr", "Ks", "Km") if stiffness else ())
    for col in cols:
        L.set(col, L.get(col, bonds) * w, bonds)
    scene._s.invalidate()
    return w
