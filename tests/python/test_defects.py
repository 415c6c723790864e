"""Defect builders: pre-broken bonds, an oblique crack, random faults with power-law lengths,
Weibull heterogeneity."""
import math

import numpy as np
import pytest

import mesolith as ml


def sample(**kw):
    scene = ml.Scene(dt=0.01)
    s = ml.lattice.triangular(scene, nx=25, ny=51, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2, eps_m=0.0075, **kw)
    return scene, s


def test_prebroken_fraction_and_seed():
    scene, s = sample()
    cut = ml.defects.prebroken(scene, s, 0.02, seed=3)
    assert len(cut) == round(0.02 * len(s.bonds))
    st = scene.interactions.state
    assert np.all(st[cut] == ml.LinkState.LOCKED) and np.sum(st != 0) == len(cut)
    scene2, s2 = sample()
    assert np.array_equal(ml.defects.prebroken(scene2, s2, 0.02, seed=3), cut)
    scene3, s3 = sample()
    assert not np.array_equal(ml.defects.prebroken(scene3, s3, 0.02, seed=4), cut)
    with pytest.raises(ml.ParameterError, match="fraction"):
        ml.defects.prebroken(scene3, s3, 1.5)
    with pytest.raises(ml.ParameterError, match="seed"):
        ml.defects.prebroken(scene3, s3, 0.1, seed=-1)


def test_oblique_crack_cuts_exactly_the_bonds_it_crosses():
    scene, s = sample()
    cut, (p0, p1) = ml.defects.oblique_crack(scene, s, length=40.0, angle=45.0)
    pos = scene.bodies.pos
    L = scene.interactions
    # Check every bond by an independent test: do the two segments properly intersect?
    def crosses(a, b, c, d):
        def orient(p, q, r):
            return np.sign((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]))
        return orient(a, b, c) != orient(a, b, d) and orient(c, d, a) != orient(c, d, b)
    expected = [k for k in range(len(L)) if crosses(pos[L.i[k]], pos[L.j[k]], p0, p1)]
    assert sorted(cut.tolist()) == expected
    assert len(cut) > 10  # a 40-long crack (10 r0) through a lattice cuts about 2.5 bonds per r0
    assert np.hypot(*(p1 - p0)) == pytest.approx(40.0)


def test_random_fault_lengths_follow_the_power_law():
    """Lengths from P(l) ~ l^-gamma on [lmin, lmax]: the empirical CDF matches the analytic one
    (Kolmogorov-Smirnov distance below 1.63/sqrt(n), the 1 % critical value)."""
    rng = np.random.default_rng(0)
    n, gamma, lmin, lmax = 4000, 2.5, 8.0, 80.0
    l = np.sort(ml.defects.power_law_lengths(rng, n, gamma, lmin, lmax))
    a = 1.0 - gamma
    cdf = (l ** a - lmin ** a) / (lmax ** a - lmin ** a)
    ks = np.max(np.abs(cdf - np.arange(1, n + 1) / n))
    assert ks < 1.63 / math.sqrt(n)
    assert l.min() >= lmin and l.max() <= lmax


def test_random_faults_count_and_cuts():
    scene, s = sample()
    f = ml.defects.random_faults(scene, s, density=0.002, gamma=2.0, lmin=8.0, lmax=40.0, seed=5)
    pos = scene.bodies.pos
    area = float(np.prod(pos.max(axis=0) - pos.min(axis=0)))
    assert len(f.length) == round(0.002 * area)
    assert np.all((f.angle >= 0) & (f.angle < 180))
    st = scene.interactions.state
    assert np.all(st[f.bonds] == ml.LinkState.LOCKED) and np.sum(st != 0) == len(f.bonds)
    with pytest.raises(ml.ParameterError, match="lmin"):
        ml.defects.random_faults(scene, s, density=0.002, gamma=2.0, lmin=10.0, lmax=5.0)


def test_weibull_heterogeneity_keeps_the_mean():
    scene, s = sample()
    Fr0 = scene.interactions.Fr0.copy()
    w = ml.defects.weibull(scene, s.bonds, modulus=3.0, seed=1)
    assert scene.interactions.Fr0 == pytest.approx(Fr0 * w)
    # Unit mean: the mean of n = 3749 factors of a Weibull(3) scaled by Gamma(1 + 1/3) has a
    # standard error 0.36/sqrt(n) = 0.006; 4 standard errors.
    assert abs(w.mean() - 1.0) < 0.024
    # Coefficient of variation of Weibull(3): sqrt(G(1+2/3)/G(1+1/3)^2 - 1) = 0.363.
    cv = math.sqrt(math.gamma(1 + 2 / 3) / math.gamma(1 + 1 / 3) ** 2 - 1)
    assert w.std() / w.mean() == pytest.approx(cv, rel=0.05)
    assert np.array_equal(ml.defects.weibull(sample()[0], s.bonds, 3.0, seed=1), w)
