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


def test_weak_faults_keep_their_bonds_intact_and_weaker():
    """random_faults(strength=s): the same faults (same draws), their bonds intact with Fr0,
    Fs0, M0 times s, the other bonds untouched; s outside (0, 1) raises."""
    scene, s = sample()
    before = {k: getattr(scene.interactions, k).copy() for k in ("Fr0", "Fs0", "M0", "Kr")}
    f = ml.defects.random_faults(scene, s, density=0.002, gamma=2.0, lmin=8.0, lmax=40.0, seed=5, strength=0.4)
    scene2, s2 = sample()
    g = ml.defects.random_faults(scene2, s2, density=0.002, gamma=2.0, lmin=8.0, lmax=40.0, seed=5)
    assert np.array_equal(f.bonds, g.bonds) and np.array_equal(f.length, g.length)
    assert np.all(scene.interactions.state == 0)  # nothing cut
    other = np.setdiff1d(np.arange(len(before["Fr0"])), f.bonds)
    for k in ("Fr0", "Fs0", "M0"):
        now = getattr(scene.interactions, k)
        assert np.allclose(now[f.bonds], 0.4 * before[k][f.bonds], rtol=1e-15, atol=0)
        assert np.array_equal(now[other], before[k][other])
    assert np.array_equal(scene.interactions.Kr, before["Kr"])  # as stiff as the rock
    for bad in (0.0, 1.0, -0.5, "x"):
        with pytest.raises(ml.ParameterError, match="strength"):
            ml.defects.random_faults(scene, s, density=0.002, gamma=2.0, lmin=8.0, lmax=40.0, strength=bad)


def test_seismicity_run_weak_uniform_faults_have_one_strength(tmp_path):
    """seismicity_run(fault_strength=s, fault_weibull=False): every fault bond has s times the
    mean strength Kr r0 eps_m, the rock keeps its Weibull factors (the same as without faults'
    weakening); with fault_weibull=True the faults carry the factors too."""
    import mesolith.experiments as ex
    kw = dict(nx=12, ny=25, seed=3, t_max=8.0, vtk_every=0, weibull=2.0, lmin_r0=2.0, lmax_r0=8.0)
    u = ex.seismicity_run(str(tmp_path / "u"), fault_strength=0.5, fault_weibull=False, **kw)
    w = ex.seismicity_run(str(tmp_path / "w"), fault_strength=0.5, **kw)
    fb = u["faults"].bonds
    Fr0_mean = 1000.0 * 4.0 * 0.0075
    assert len(fb) > 0
    Lu, Lw = u["scene"].interactions, w["scene"].interactions
    assert np.allclose(Lu.Fr0[fb], 0.5 * Fr0_mean, rtol=1e-12)
    assert np.ptp(Lw.Fr0[fb]) > 0.1 * Fr0_mean  # scattered by the Weibull factors
    rock = np.setdiff1d(np.asarray(u["sample"].bonds), fb)
    assert np.array_equal(Lu.Fr0[rock], Lw.Fr0[rock])
    assert u["run"]["fault_strength"] == 0.5 and u["run"]["fault_weibull"] is False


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
