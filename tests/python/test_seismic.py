"""The b-value estimator on synthetic Gutenberg-Richter catalogs of known b."""
import math

import numpy as np
import pytest

import mesolith as ml


@pytest.mark.parametrize("b_true", [0.8, 1.0, 1.5])
def test_aki_utsu_recovers_known_b(b_true):
    """3000 continuous magnitudes above mc = 0, 10 seeds: the estimate lies within two of its
    (Shi-Bolt) standard errors of the truth in at least 8 of 10 seeds (a 95 % interval gives 9.5
    of 10 on average), and the mean over seeds is within 3 % of the truth (the MLE's bias is
    b/n, 0.03 %; its scatter over 10 seeds about 0.6 %)."""
    est = [ml.seismic.b_value(ml.seismic.synthetic_catalog(3000, b_true, seed=s), mc=0.0) for s in range(10)]
    inside = sum(abs(e.b - b_true) < 2 * e.sigma for e in est)
    assert inside >= 8
    assert abs(np.mean([e.b for e in est]) / b_true - 1.0) < 0.03
    for e in est:
        assert e.n == 3000 and e.mc == 0.0
        # Shi-Bolt sigma ~ b / sqrt(n) for an exponential sample.
        assert e.sigma == pytest.approx(b_true / np.sqrt(3000), rel=0.1)


def test_least_squares_fit_agrees_roughly():
    m = ml.seismic.synthetic_catalog(5000, 1.0, seed=4)
    lsq = ml.seismic.b_value_lsq(m, mc=0.0)
    assert lsq.b == pytest.approx(1.0, rel=0.1)  # biased and noisier than the MLE, but close


def test_bad_catalogs():
    with pytest.raises(ml.ParameterError, match="at least 2"):
        ml.seismic.b_value([1.0])
    with pytest.raises(ml.ParameterError, match="finite"):
        ml.seismic.b_value([1.0, float("nan"), 2.0])
    with pytest.raises(ml.ParameterError, match="method"):
        ml.seismic.b_value([1.0, 2.0, 3.0], method="eyeball")


# ---- magnitude of completeness on catalogs with a known detection roll-off -----------------

def _rolloff_mode(b, m50, width):
    """The mode of the non-cumulative FMD of a GR law (b) seen through a cumulative-normal
    detection Phi((m - m50) / width): where d/dm [exp(-beta m) Phi] = 0, i.e.
    beta width Phi(z) = phi(z), z = (m - m50) / width (solved by bisection)."""
    from math import erf, exp, log, pi, sqrt
    beta = b * log(10.0)
    f = lambda z: beta * width * 0.5 * (1 + erf(z / sqrt(2))) - exp(-z * z / 2) / sqrt(2 * pi)
    lo, hi = -5.0, 5.0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) < 0 else (lo, mid)
    return m50 + 0.5 * (lo + hi) * width


@pytest.mark.parametrize("m50,width", [(1.0, 0.2), (0.8, 0.15), (1.0, 0.3)])
def test_mc_maxc_finds_the_mode_of_a_rolled_off_catalog(m50, width):
    """Maximum curvature estimates the mode of the FMD (its definition), which for a detection
    roll-off of centre m50 and width w lies at m50 + z w, z solving beta w Phi(z) = phi(z)
    (z = 0.60 for b = 1, w = 0.2). Tolerance: mc_maxc returns bin centres (bin 0.1), so the
    estimate is off the mode by up to half a bin from binning plus about a bin from the noise
    of the flat top of the histogram (5000 events); 0.11 in each of 10 seeds (0.21 for w = 0.3,
    one seed of which finds 0.85), 0.06 for the
    mean over seeds (measured: 1.08 for a mode of 1.12, 0.94 for 0.93, 1.04 for 1.05)."""
    mode = _rolloff_mode(1.0, m50, width)
    est = [ml.seismic.mc_maxc(ml.seismic.synthetic_catalog(5000, 1.0, seed=s, rolloff=(m50, width)))
           for s in range(10)]
    # The wider roll-off has a flatter top (curvature ~ 1 / w^2): one more bin of noise.
    assert all(abs(e - mode) <= 0.11 + 0.1 * (width > 0.25) for e in est), (mode, est)
    assert abs(np.mean(est) - mode) <= 0.06


def test_mc_maxc_plus_correction_is_the_95_percent_detection_magnitude():
    """The 'true' mc most catalogs mean is the magnitude above which (nearly) all events are
    detected; here the 95 % detection magnitude m95 = m50 + 1.645 w (1.33 for m50 = 1, w = 0.2).
    Woessner and Wiemer (2005) found maximum curvature low by about 0.2 and recommend
    mc = maxc + 0.2: for w = 0.2 that lands on m95 (mode 1.12 + 0.2 = 1.32). Tolerance 0.1 per
    seed (one bin: the bin-centre output plus the flat-top noise, as above), 0.06 on the mean.
    The agreement depends on the width: for w = 0.3, m95 = 1.49 and maxc + 0.2 = 1.24 (too
    low by 0.25; not asserted), for w = 0.15 m95 = 1.05 and maxc + 0.2 = 1.14 (too high)."""
    m50, w = 1.0, 0.2
    m95 = m50 + 1.645 * w
    cats = [ml.seismic.synthetic_catalog(5000, 1.0, seed=s, rolloff=(m50, w)) for s in range(10)]
    est = [ml.seismic.mc_maxc(m, correction=0.2) for m in cats]
    assert all(abs(e - m95) <= 0.1 for e in est), (m95, est)
    assert abs(np.mean(est) - m95) <= 0.06
    # Above it the catalog is complete enough for the MLE: b within 3 of its Shi-Bolt errors
    # in every seed, and the mean over seeds within 3 % of the truth (measured: 1.003).
    bs = [ml.seismic.b_value(m, mc=e) for m, e in zip(cats, est)]
    assert all(abs(x.b - 1.0) < 3 * x.sigma for x in bs)
    assert abs(np.mean([x.b for x in bs]) - 1.0) < 0.03
    # Goodness of fit at 90 % stops lower, at the mode or below (0.95 here): 90 % residual
    # is reached before the roll-off is fully left behind; it is never above m95.
    gof = [ml.seismic.mc_gof(m) for m in cats]
    assert all(g <= m95 for g in gof)
    # gr_fits: the three estimates together; the least squares b is near the MLE.
    fit = ml.seismic.gr_fits(cats[0])
    assert fit.maxc.mc == pytest.approx(est[0])
    assert fit.lsq.b == pytest.approx(fit.maxc.b, rel=0.15)


# ---- LURR ------------------------------------------------------------------------------------

def _stationary(b, seed, T=400.0, n=16000):
    t = ml.seismic.poisson_times(n, T, seed=seed)
    E = ml.seismic.energy_of_magnitude(ml.seismic.synthetic_catalog(n, b, seed=seed + 1))
    rate = ml.seismic.load_rate(amplitude=0.5, period=1.0)
    return t, E, ml.seismic.loading(t, rate), rate


@pytest.mark.parametrize("seed", [3, 5])
def test_lurr_of_a_stationary_catalog_is_one_within_its_sampling_error(seed):
    """A stationary Poisson catalog (uniform times, GR magnitudes, E = 10^(1.5 M)) under a pure
    sinusoidal load (loading and unloading half of the time each) knows nothing of the load:
    loading and unloading events are exchangeable, so log LURR is symmetric about 0 and
    LURR = 1 is its median. 40 disjoint windows of 10 periods, 400 events each on average.

    b = 1: sqrt(E) = 10^(0.75 M) is Pareto with index b / 0.75 = 1.33, of infinite variance:
    each sum is dominated by its largest event and the delta-method sigma is no good measure
    (measured z-scores: mean -0.6 to -0.3, spread 1.3-1.5). Asserted instead: the mean of
    log LURR over the windows within 3 of its standard errors of 0 (measured -0.02 +- 0.08,
    -0.04 +- 0.06), the fraction of windows with LURR > 1 within 3 binomial sigma (0.24) of
    1/2 (measured 0.38, 0.48).
    b = 2: index 2.67, finite variance: the z-scores (LURR - 1) / sigma have |mean| < 0.5 and
    spread 0.6-1.5 (measured -0.22 / 1.11 and -0.04 / 0.92), at most 10 % beyond 2.5 sigma."""
    t, E, up, rate = _stationary(1.0, seed)
    assert abs(up.mean() - 0.5) < 0.02
    r = ml.seismic.lurr(t, E, up, window=10.0, step=10.0, t_range=(0.0, 400.0), rate=rate)
    assert len(r.lurr) == 40 and np.all(r.n_plus > 100) and np.all(r.n_minus > 100)
    assert np.allclose(r.time_plus, 5.0, atol=0.03) and np.allclose(r.time_minus, 5.0, atol=0.03)
    lg = np.log(r.lurr)
    assert abs(lg.mean()) < 3 * lg.std() / np.sqrt(len(lg)), (lg.mean(), lg.std())
    assert abs(np.mean(r.lurr > 1) - 0.5) < 3 * 0.5 / np.sqrt(len(lg))
    t, E, up, rate = _stationary(2.0, seed)
    r = ml.seismic.lurr(t, E, up, window=10.0, step=10.0, t_range=(0.0, 400.0))
    z = (r.lurr - 1.0) / r.sigma
    assert abs(z.mean()) < 0.5 and 0.6 < z.std() < 1.5, (z.mean(), z.std())
    assert np.mean(np.abs(z) > 2.5) <= 0.1
    # The whole catalog as one window: 1 within 2 sigma.
    whole = ml.seismic.lurr(t, E, up, window=400.0, step=400.0, t_range=(0.0, 400.0))
    assert abs(whole.lurr[0] - 1.0) < 2 * whole.sigma[0]


def test_lurr_sees_a_loading_response_and_the_ramp_bias():
    """Events twice as likely while loading give LURR about 2; under a ramp plus a sinusoid,
    loading lasts longer than unloading and a stationary catalog gives time_plus / time_minus
    (not 1), which lurr reports with `rate`."""
    T, n = 200.0, 8000
    t = ml.seismic.poisson_times(n, T, seed=7)
    E = np.ones(n)
    pure = ml.seismic.load_rate(amplitude=1.0, period=2.0)
    up = ml.seismic.loading(t, pure)
    keep = up | (np.random.default_rng(8).random(n) < 0.5)
    r = ml.seismic.lurr(t[keep], E[keep], up[keep], window=T, step=T, t_range=(0, T))
    assert r.lurr[0] == pytest.approx(2.0, rel=0.08)
    ramp = ml.seismic.load_rate(rate=1.0, amplitude=1.0, period=2.0 * np.pi)  # rate + cos t
    up = ml.seismic.loading(t, ramp)
    r = ml.seismic.lurr(t, E, up, window=T, step=T, t_range=(0, T), rate=ramp)
    # loading while cos t > -1: always except at isolated instants -> all loading
    assert r.n_minus[0] == 0 and r.lurr[0] == np.inf  # loading events only
    ramp = ml.seismic.load_rate(rate=0.5, amplitude=1.0, period=2.0 * np.pi)  # cos t > -0.5: 2/3 of the time
    up = ml.seismic.loading(t, ramp)
    r = ml.seismic.lurr(t, E, up, window=T, step=T, t_range=(0, T), rate=ramp)
    ratio = r.time_plus[0] / r.time_minus[0]
    assert ratio == pytest.approx(2.0, rel=0.02)
    assert r.lurr[0] == pytest.approx(ratio, rel=0.1)
    # a tabulated load gives the same classification as the function
    tg = np.linspace(0, T, 200001)
    sg = 0.5 * tg + np.sin(tg)
    assert np.mean(ml.seismic.loading(t, (tg, sg)) == up) > 0.999


def test_rate_and_release_series():
    t = np.array([0.5, 1.5, 1.7, 3.2])
    c, r = ml.seismic.event_rate(t, 1.0, t_range=(0, 4))
    assert list(c) == [0.5, 1.5, 2.5, 3.5] and list(r) == [1, 2, 0, 1]
    ts, E, B = ml.seismic.cumulative_release([2.0, 1.0], [4.0, 9.0])
    assert list(ts) == [1.0, 2.0] and list(E) == [9.0, 13.0] and list(B) == [3.0, 5.0]
    edges, counts, cum = ml.seismic.fmd([0.0, 0.05, 0.12, 0.31], bin=0.1)
    assert list(counts) == [2, 1, 0, 1] and list(cum) == [4, 2, 1, 1]


def test_seismicity_run_small_sample(tmp_path):
    """The Fig. 9 model on a small sample (15 x 25, 1 s): faults cut bonds, the catalog's
    magnitudes put the smallest earthquake with a break at M = 0 (slip-only ones may be below),
    the energies add up to the ledger's released energy plus the friction work of the slip
    episodes, and the axial load carries the sinusoidal perturbation asked for."""
    import mesolith.experiments as ex
    res = ex.seismicity_run(str(tmp_path), "s", nx=15, ny=25, density=0.004, seed=2, amplitude=0.3, period=4.0,
                            t_max=400.0)
    run, cat, ser = res["run"], res["catalog"], res["series"]
    assert run["faults"] > 0 and run["fault_bonds"] > 0 and run["earthquakes"] > 10
    brk = (cat["tensile"] + cat["shear"]) > 0
    assert cat["M"][brk].min() == pytest.approx(0.0, abs=1e-12)
    # The catalog and the ledger agree: every break's released strain energy, every slip's onset
    # spring energy (released) and the friction work of the slip episodes (slip_work, a part of
    # dissipated_friction), to the round-off of sums in different orders (rel 1e-9).
    e = res["scene"].energy()
    assert 0 < e["slip_work"] <= e["dissipated_friction"]
    assert cat["energy"].sum() == pytest.approx(e["released"] + e["slip_work"], rel=1e-9)
    assert cat["slip_work"].sum() == pytest.approx(e["slip_work"], rel=1e-9)
    t = ser["time"]
    applied = 0.2 * t + 0.3 * np.sin(2 * np.pi * t / 4.0)
    assert ser["axial.stress"] == pytest.approx(applied, abs=1e-9)
    assert run["stop"] != "stress dropped below 0.50 of the peak" or run["peak_axial_stress"] > 3.0


def test_lurr_undefined_windows():
    """No event in a window: nan; unloading events only: 0; loading only: inf."""
    r = ml.seismic.lurr([0.5, 2.5, 4.5], [1.0, 1.0, 1.0], [True, False, True], window=1.0, step=1.0, t_range=(0, 5))
    assert np.isinf(r.lurr[0]) and np.isnan(r.lurr[1]) and r.lurr[2] == 0.0 and np.isinf(r.lurr[4])
    assert list(r.n_plus) == [1, 0, 0, 0, 1] and list(r.n_minus) == [0, 0, 1, 0, 0]


def _micro(rows):
    """A micro-event log as read_catalog gives it: rows of (step, i, j, mechanism, energy, x, y)."""
    cols = list(zip(*rows))
    return {"step": np.array(cols[0]), "time": 0.01 * np.array(cols[0], float), "link": np.arange(len(rows)),
            "i": np.array(cols[1]), "j": np.array(cols[2]), "mechanism": np.array(cols[3]),
            "energy": np.array(cols[4], float), "x": np.array(cols[5], float), "y": np.array(cols[6], float)}


def test_rejoin_hand_made_sequences():
    """seismic.rejoin's rule: sharing a particle within `gap` steps joins; a step gap beyond it or
    no shared particle (beyond `distance`) splits; a micro-event touching two earthquakes merges
    them."""
    m = _micro([(1, 0, 1, "tensile", 1.0, 0, 0), (2, 1, 2, "shear", 2.0, 4, 0), (5, 2, 3, "slip", 4.0, 8, 0),
                (5, 10, 11, "tensile", 8.0, 20, 0)])
    c = ml.seismic.rejoin(m, gap=1)
    assert list(c["energy"]) == [3.0, 4.0, 8.0] and list(c["tensile"]) == [1, 0, 1]
    c = ml.seismic.rejoin(m, gap=3)  # step 5 is 3 after step 2: joins; (10, 11) shares nothing
    assert list(c["energy"]) == [7.0, 8.0] and list(c["links"]) == [3, 1]
    c = ml.seismic.rejoin(m, gap=3, distance=12.0)  # (20, 0) is 12 from (8, 0)
    assert list(c["energy"]) == [15.0]
    merge = _micro([(1, 0, 1, "tensile", 1.0, 0, 0), (1, 5, 6, "tensile", 1.0, 20, 0), (2, 1, 5, "shear", 1.0, 10, 0)])
    c = ml.seismic.rejoin(merge, gap=1)
    assert list(c["energy"]) == [3.0] and c["start_step"][0] == 1 and c["end_step"][0] == 2
    assert list(ml.seismic.rejoin(m, gap=3, slips=False)["energy"]) == [3.0, 8.0]


def _rejoin_by_definition(step, end, bi, bj, x, y, gap, distance):
    """The joining rule stated directly, for the test below: micro-events k < l are linked when,
    at l's step, the earthquake of k is still open (its latest end within `gap` steps of l) and k
    shares a particle with l or lies within `distance`; the earthquakes are the connected groups
    built in log order. Quadratic: for small logs only. Returns each micro-event's group, numbered
    in the order of first micro-events."""
    n = len(step)
    group = list(range(n))
    for l in range(n):
        last = {}
        for k in range(l):  # the latest end of each earthquake so far
            last[group[k]] = max(last.get(group[k], -10**9), end[k], step[k])
        hit = {group[k] for k in range(l) if step[l] - last[group[k]] <= gap and
               ({bi[k], bj[k]} & {bi[l], bj[l]} or (x[k] - x[l]) ** 2 + (y[k] - y[l]) ** 2 <= distance ** 2)}
        if hit:
            g = min(hit)
            group = [g if q in hit else q for q in group]
            group[l] = g
    firsts = sorted(set(group))
    return [firsts.index(g) for g in group]


def _random_micro_log(rng, n, steps, particles, size, slips):
    """A random micro-event log for the rejoin tests: n micro-events in `steps` steps on
    `particles` particles within size x size; with slips, a third of them slips holding up to 6
    steps on 30 links, otherwise bond breaks on links of their own."""
    step = np.sort(rng.integers(0, steps, n))
    bi = rng.integers(0, particles, n)
    bj = (bi + 1 + rng.integers(0, particles - 1, n)) % particles
    if slips:
        mech = rng.choice(["tensile", "shear", "slip"], n)
        end = np.where(mech == "slip", step + rng.integers(0, 7, n), step)
    else:
        mech, end = np.array(["tensile"] * n), step
    x, y = rng.random(n) * size, rng.random(n) * size
    link = rng.integers(0, 30, n) if slips else np.arange(n)
    return {"step": step, "time": 0.01 * step, "link": link, "i": bi, "j": bj, "mechanism": mech,
            "energy": rng.random(n), "x": x, "y": y, "end_step": end, "end_time": 0.01 * end,
            "slip_work": np.zeros(n)}


def test_rejoin_matches_the_rule_stated_directly():
    """seismic.rejoin (particle map and a grid of cells for the distance rule) gives the groups of
    the rule written out pairwise, on random logs dense enough to merge, split and close
    earthquakes (micro-events on 12 particles within 10 x 10, slips holding up to 6 steps)."""
    rng = np.random.default_rng(5)
    for trial in range(30):
        micro = _random_micro_log(rng, n=60, steps=40, particles=12, size=10.0, slips=True)
        gap, distance = int(rng.integers(0, 4)), float(rng.choice([0.0, 0.5, 1.5]))
        c, ids = ml.seismic.rejoin(micro, gap=gap, distance=distance, labels=True)
        ref = _rejoin_by_definition(*(micro[k] for k in ("step", "end_step", "i", "j", "x", "y")), gap, distance)
        assert list(ids) == ref, (trial, gap, distance)
        assert c["energy"] == pytest.approx(np.bincount(ref, weights=micro["energy"]), rel=1e-12)
        assert list(c["links"]) == [len(set(micro["link"][np.asarray(ref) == q])) for q in range(max(ref) + 1)]


def test_rejoin_distance_rule_sees_every_micro_event_of_an_earthquake():
    """rejoin keeps a cell's micro-events by earthquake and measures an earthquake's until one is
    within the distance: the groups still match the rule written out pairwise where the joins go
    by distance (micro-events on 400 particles, rarely shared, crowded in 6 x 6 so that a cell
    holds several micro-events of one earthquake, the nearest not always the first); and a
    hand-made case where only an earthquake's second micro-event in the cell is near."""
    rng = np.random.default_rng(11)
    for trial in range(12):
        micro = _random_micro_log(rng, n=120, steps=60, particles=400, size=6.0, slips=False)
        gap, distance = int(rng.integers(1, 4)), float(rng.choice([0.6, 1.0]))
        c, ids = ml.seismic.rejoin(micro, gap=gap, distance=distance, labels=True)
        ref = _rejoin_by_definition(*(micro[k] for k in ("step", "end_step", "i", "j", "x", "y")), gap, distance)
        assert list(ids) == ref, (trial, gap, distance)
    # Micro-events 0 and 1 (one earthquake: they share particle 1) lie in the same cell (side 2);
    # 2 shares no particle, is 2.3 from 0 and 0.9 from 1: it joins them through 1.
    micro = {"step": np.array([0, 0, 1]), "time": np.array([0.0, 0.0, 0.01]), "link": np.arange(3),
             "i": np.array([0, 1, 5]), "j": np.array([1, 2, 6]), "mechanism": np.array(["tensile"] * 3),
             "energy": np.ones(3), "x": np.array([0.1, 1.5, 2.4]), "y": np.array([0.1, 0.1, 0.1])}
    c, ids = ml.seismic.rejoin(micro, gap=1, distance=2.0, labels=True)
    assert list(ids) == [0, 0, 0]


def test_rejoin_reproduces_the_engine_catalog_and_heterogeneity_loads_the_catalog(tmp_path):
    """On a 15 x 25 run (about 1 s each) rejoin with the engine's gap and distance gives the
    engine's catalog (same energies, link counts); and Weibull strength heterogeneity (modulus
    2) makes the sample fail earlier with many more earthquakes with bond breaks before the
    peak than uniform strengths (a uniform 15 x 25 sample breaks almost nothing before its
    runaway: measured 0-5 earthquakes with breaks before the peak, 40-100 with modulus 2)."""
    import mesolith.experiments as ex
    pre = {}
    for w in (None, 2.0):
        res = ex.seismicity_run(str(tmp_path), "w%s" % w, nx=15, ny=25, density=0.004, seed=3, weibull=w)
        cat, run = res["catalog"], res["run"]
        if w:
            micro = ml.seismic.read_catalog(str(tmp_path / ("w%s_micro.csv" % w)))
            c = ml.seismic.rejoin(micro, gap=ex.SEISMIC["gap"], distance=ex.SEISMIC["distance_r0"] * ex.PAPER["r0"])
            assert len(c["energy"]) == len(cat["energy"])
            assert np.allclose(np.sort(c["energy"]), np.sort(cat["energy"]), rtol=1e-12)
            assert sorted(c["links"]) == sorted(cat["links"])
        brk = (cat["tensile"] + cat["shear"]) > 0
        pre[w] = (int(np.sum(brk & (cat["end_time"] < run["time_at_peak"] - 0.5))), run["peak_axial_stress"])
    assert pre[2.0][0] >= 20 and pre[2.0][0] >= 5 * max(1, pre[None][0]), pre
    assert pre[2.0][1] < 0.9 * pre[None][1], pre


# ---- the b-value study: fault lengths, one mc per series, trends with a bootstrap over seeds ----

@pytest.mark.parametrize("gamma", [1.5, 2.0, 3.0])
def test_power_law_mean_is_the_mean_of_the_sampled_lengths(gamma):
    rng = np.random.default_rng(3)
    l = ml.defects.power_law_lengths(rng, 400000, gamma, 2.0, 32.0)
    assert l.min() >= 2.0 and l.max() <= 32.0
    m = ml.defects.power_law_mean(gamma, 2.0, 32.0)
    assert abs(l.mean() - m) < 4 * l.std() / np.sqrt(l.size)
    # more short faults at larger gamma: the mean falls
    assert ml.defects.power_law_mean(gamma + 0.5, 2.0, 32.0) < m


def test_mc_gof_by_bisection_matches_the_direct_counts():
    def direct(m, bin=0.1, level=90.0):
        start = ml.seismic.mc_maxc(m, bin) - 5 * bin
        best, bestR = None, -np.inf
        for mc in np.arange(max(start, m.min()), m.max(), bin):
            e = ml.seismic._mle(m, mc, 0.0)
            if e.n < 25:
                break
            edges = np.arange(mc, m.max() + bin, bin)
            obs = np.array([np.sum(m >= x - 1e-12) for x in edges], float)
            R = 100.0 - 100.0 * np.sum(np.abs(obs - 10 ** (e.a - e.b * edges))) / np.sum(obs)
            if R >= level:
                return float(mc)
            if R > bestR:
                best, bestR = float(mc), R
        return best
    for seed in range(4):
        m = ml.seismic.synthetic_catalog(3000, 1.2, mc=0.0, seed=seed, rolloff=(0.6, 0.25))
        assert ml.seismic.mc_gof(m) == direct(m)


def _scaled(base, f, mc=0.0):
    """The catalog `base` with its magnitudes above mc shrunk by f: the MLE b above mc times f."""
    return [mc + (m - mc) / f for m in base]


def test_b_trend_recovers_a_known_slope_and_pairs_the_seeds():
    # 6 seeds of very different b (1.0 to 2.0), the same catalogs at each point with b times
    # (1 + 0.1 x): with a fixed mc the pooled b of any resample of the seeds is b0 (1 + 0.1 x),
    # b0 between the smallest and the largest seed's b, so every replicate of the paired
    # bootstrap has a slope of 0.1 b0 in [0.1 min b, 0.1 max b] (an unpaired resampling, with
    # a seed-to-seed spread of b ten times the step between points, would not)
    base = [ml.seismic.synthetic_catalog(600, b, mc=0.0, seed=s) for s, b in enumerate(np.linspace(1, 2, 6))]
    x = np.array([0.0, 1.0, 2.0, 3.0])
    mags = [_scaled(base, 1 + 0.1 * xi) for xi in x]
    t = ml.seismic.b_trend(mags, x, mc=0.0, n_boot=200)
    b0 = t["points"][0]["pooled"].b
    bs = np.array(t["points"][0]["per_seed"])
    assert bs.std() > 0.2  # the seeds do differ
    assert t["slope"]["value"] == pytest.approx(0.1 * b0, rel=1e-9)
    lo, hi = t["slope"]["ci"]
    assert 0.1 * bs.min() <= lo < 0.1 * b0 < hi <= 0.1 * bs.max()
    assert t["slope"]["p_positive"] == 1.0
    # the paired t analysis: every seed rises by 0.1 of its b
    ps = t["slope_per_seed"]
    assert ps["positive"] == 6 and ps["per_seed"] == pytest.approx(list(0.1 * bs))
    assert ps["ci"][0] < 0.1 * bs.mean() < ps["ci"][1]
    per = [p["per_seed"] for p in t["points"]]
    s = ml.seismic.slope_bootstrap(per, x, n_boot=200)
    assert s["value"] == pytest.approx(t["slope_mean"]["value"])
    assert 0.1 * bs.min() <= s["ci"][0] < s["value"] < s["ci"][1] <= 0.1 * bs.max()


def _rolled_off_series(slope, width=0.1):
    # independent catalogs, 4 points x 5 seeds of 800 events, b = 1.2 + slope x, detection
    # roll-off Phi((m - 0.5) / width)
    x = np.array([0.0, 1.0, 2.0, 3.0])
    return x, [[ml.seismic.synthetic_catalog(800, 1.2 + slope * xi, mc=0.0, seed=100 * i + s,
                                             rolloff=(0.5, width)) for s in range(5)] for i, xi in enumerate(x)]


@pytest.mark.parametrize("slope", [0.0, 0.15])
def test_b_trend_with_a_common_maxc_mc_on_rolled_off_catalogs(slope):
    # the series' mc by maximum curvature + 0.2 of the pooled magnitudes lies above the 95 %
    # detection magnitude (0.66), each point's pooled b is within 3 Shi-Bolt sigma of the truth,
    # and the slope is found: within 3 of its Shi-Bolt errors, inside the t interval of the
    # per-seed slopes, and (slope 0.15) with both intervals above 0
    x, mags = _rolled_off_series(slope)
    t = ml.seismic.b_trend(mags, x, mc="maxc", n_boot=150)
    assert 0.66 <= t["mc"] <= 1.0
    for xi, p in zip(x, t["points"]):
        assert abs(p["pooled"].b - (1.2 + slope * xi)) < 3 * p["pooled"].sigma
        assert p["boot_error"] > 0
    assert abs(t["slope"]["value"] - slope) < 3 * t["slope_shi_bolt"]["error"]
    lo, hi = t["slope_per_seed"]["ci"]
    assert lo < slope < hi
    if slope > 0:
        assert lo > 0 and t["slope"]["ci"][0] > 0 and t["slope_per_seed"]["positive"] == 5


def test_a_gof_mc_of_a_pooled_catalog_sits_in_the_roll_off_and_flattens_the_trend():
    # why the study's first common mc is maxc + 0.2: GOF at 90 % accepts the pooled catalog
    # below its 95 % detection magnitude (0.66), where the roll-off lowers b the more the larger
    # b is, so the slope comes out 5-25 % low
    x, mags = _rolled_off_series(0.15)
    g = ml.seismic.b_trend(mags, x, mc="gof", n_boot=20)
    m = ml.seismic.b_trend(mags, x, mc="maxc", n_boot=20)
    assert g["mc"] < 0.66 <= m["mc"]
    assert g["points"][3]["pooled"].b < 1.65 - 3 * g["points"][3]["pooled"].sigma
    assert g["slope"]["value"] < 0.95 * 0.15 < m["slope"]["value"]


# ---- what the earthquakes are: fault slip against breaks; the loading variants -----------------

def test_fault_involvement_hand_made():
    """Two earthquakes: 0 = a break plus slips of links 0 and 1 (fault 1, length 8) and of link 5
    (no fault); 1 = a slip of link 2 (fault 0, length 3) twice. The energies split by mechanism
    and by fault, and 'longest' / 'faults' / 'fault_slip_links' count the faults that slipped."""
    m = {"earthquake": np.array([0, 0, 0, 0, 1, 1]), "link": np.array([9, 0, 1, 5, 2, 2]),
         "mechanism": np.array(["tensile", "slip", "slip", "slip", "slip", "slip"]),
         "energy": np.array([4.0, 1.0, 2.0, 8.0, 0.5, 0.25])}
    fault_of = {0: 1, 1: 1, 2: 0}
    f = ml.seismic.fault_involvement(m, lambda L: np.array([fault_of.get(int(k), -1) for k in L]), [3.0, 8.0])
    assert list(f["energy"]) == [15.0, 0.75]
    assert list(f["break_energy"]) == [4.0, 0.0]
    assert list(f["slip_energy"]) == [11.0, 0.75]
    assert list(f["fault_slip_energy"]) == [3.0, 0.75]
    assert list(f["faults"]) == [1, 1] and list(f["longest"]) == [8.0, 3.0]
    assert list(f["fault_slip_links"]) == [2, 1]
    with pytest.raises(ml.ParameterError, match="earthquake ids"):
        ml.seismic.fault_involvement(m, lambda L: -np.ones(len(L), int), [1.0], n_earthquakes=1)


def test_fault_owner_is_the_longest_fault_that_cuts_the_bond():
    """FaultSet.owner: every cut bond belongs to a fault that cuts it, the longest of those;
    fault_of_links gives -1 for uncut links."""
    sc = ml.Scene(dt=0.01)
    smp = ml.lattice.triangular(sc, nx=20, ny=30, r0=4.0, Kr=1000.0, nu=0.2, eps_m=0.0075)
    fs = ml.defects.random_faults(sc, smp, 0.01, 1.5, 8.0, 40.0, seed=5)
    assert fs.owner.shape == fs.bonds.shape and fs.owner.min() >= 0
    sc2 = ml.Scene(dt=0.01)
    smp2 = ml.lattice.triangular(sc2, nx=20, ny=30, r0=4.0, Kr=1000.0, nu=0.2, eps_m=0.0075)
    cuts = [set(ml.defects.segment_cuts(sc2, a, b, smp2.bonds).tolist()) for a, b in zip(fs.p0, fs.p1)]
    shared = 0
    for k, f in zip(fs.bonds, fs.owner):
        assert k in cuts[f]
        others = [g for g in range(len(cuts)) if k in cuts[g]]
        shared += len(others) > 1
        assert fs.length[f] == max(fs.length[g] for g in others)
    assert shared > 0  # the test sees crossing faults
    uncut = np.setdiff1d(np.asarray(smp.bonds), fs.bonds)[:5]
    assert list(fs.fault_of_links(uncut)) == [-1] * 5
    assert list(fs.fault_of_links(fs.bonds[:3])) == list(fs.owner[:3])


def test_displacement_control_and_fault_friction(tmp_path):
    """strain_rate: the platens approach at the given strain rate (measured shortening rate within
    2 % of it before the peak) and the measured stress rises then falls with no axial stress
    engine; fault_mu_s / fault_mu_d set the friction of the fault contacts only."""
    import mesolith.experiments as ex
    import mesolith.plot as mplot
    res = ex.seismicity_run(str(tmp_path), "d", nx=15, ny=25, density=0.004, seed=3, strain_rate=5e-4,
                            fault_mu_s=0.3, fault_mu_d=0.2, t_max=60.0)
    ser = mplot.read_csv(str(tmp_path / "d.csv"))
    t, eps = ser["time"], -ser["strain.axial"]
    early = (t > 2.0) & (t < 0.8 * res["run"]["time_at_peak"])
    rate = np.polyfit(t[early], eps[early], 1)[0]
    assert rate == pytest.approx(5e-4, rel=0.02)
    assert "axial.stress" not in ser and res["run"]["peak_axial_stress"] > 1.0
    L = res["scene"].interactions
    fb = res["faults"].bonds
    assert np.all(L.get("mu_s", fb) == 0.3) and np.all(L.get("mu_d", fb) == 0.2)
    other = np.setdiff1d(np.asarray(res["sample"].bonds), fb)
    assert np.all(L.get("mu_s", other) == 0.6) and np.all(L.get("mu_d", other) == 0.5)


def test_fault_sets_at_given_angles_keep_positions_and_lengths():
    """random_faults(angles=..., spread=...): every fault lies within spread of one of the sets
    (both sets used), and the centres and lengths are those of the uniform draw of the same seed."""
    def faults(**kw):
        sc = ml.Scene(dt=0.01)
        smp = ml.lattice.triangular(sc, nx=20, ny=30, r0=4.0, Kr=1000.0, nu=0.2, eps_m=0.0075)
        return ml.defects.random_faults(sc, smp, 0.01, 2.0, 8.0, 40.0, seed=4, **kw)
    u, o = faults(), faults(angles=[60.0, 120.0], spread=10.0)
    assert np.allclose(u.length, o.length)
    assert np.allclose(0.5 * (u.p0 + u.p1), 0.5 * (o.p0 + o.p1))
    d = np.minimum(np.abs(o.angle - 60.0), np.abs(o.angle - 120.0))
    assert d.max() <= 10.0 + 1e-9 and np.any(np.abs(o.angle - 60.0) <= 10) and np.any(np.abs(o.angle - 120.0) <= 10)
    assert not np.allclose(u.angle, o.angle)
    with pytest.raises(ml.ParameterError, match="spread"):
        faults(angles=[60.0], spread=100.0)


def test_gr_quality_accepts_one_law_and_rejects_two():
    """gr_quality: on 2000 magnitudes of one G-R law sqrt(n) D stays below 1.36 in at least 9 of
    10 seeds and b is recovered; a mixture of two laws (b = 0.7 and 2.5, half each) is rejected
    (ks > 1.36) in every seed; span is Mmax - mc."""
    ok = [ml.seismic.gr_quality(ml.seismic.synthetic_catalog(2000, 1.2, seed=s), 0.0) for s in range(10)]
    assert sum(q["ks"] < 1.36 for q in ok) >= 9
    assert abs(np.mean([q["b"] for q in ok]) - 1.2) < 0.03
    for s in range(10):
        m = np.concatenate([ml.seismic.synthetic_catalog(1000, 0.7, seed=s), ml.seismic.synthetic_catalog(1000, 2.5, seed=100 + s)])
        q = ml.seismic.gr_quality(m, 0.0)
        assert q["ks"] > 1.36 and q["span"] == pytest.approx(m.max())
    assert np.isnan(ml.seismic.gr_quality([0.5], 0.0)["ks"])


# ---- the energy of a slip: onset spring energy + the friction work of its episode (issue 5) ----

def _sliding_contact(tmp_path, x0, w, slide_steps, slip_work=True):
    """Two particles (radius 1, r0 = 2, Kr = 1000, Kt = Ks = Kr/3, mu_s = 0.6, mu_d = 0.4; body 0
    fixed, body 1 prescribed): a collider-style contact pushed in to x = x0 at rest locks (rule
    h), body 1 then moves along +y at w until the static spring reaches mu_s |Fr| (slip onset,
    C -> B), slides on for slide_steps steps and stops (Vt = 0: it re-locks, rule c). Returns
    the scene, the catalog and the micro-event log, and the y of body 1 at every step."""
    KR, KS, MU_S, MU_D = 1000.0, 1000.0 / 3.0, 0.6, 0.4
    s = ml.Scene(dt=0.01)
    s.bodies.add((0.0, 0.0), mass=1.0, radius=1.0)
    s.bodies.add((2.0, 0.0), mass=1.0, radius=1.0)
    s.interactions.contact(0, 1, Kr=KR, Ks=KS, mu_s=MU_S, mu_d=MU_D)
    s.bodies.pos[1] = (x0 + 0.001, 0.0)
    s.bodies.fix([0])
    s.bodies.block([1], "xyt", velocity=(-0.1, 0.0), omega=0.0)
    cpath, mpath = str(tmp_path / "cat.csv"), str(tmp_path / "micro.csv")
    s.engines = [ml.integrate.Verlet(), ml.friction.Coulomb(), ml.friction.States(),
                 ml.record.Catalog(path=cpath, micro_path=mpath, gap=1, slip_work=slip_work)]
    s.run(steps=1)
    assert int(s.interactions.state[0]) == 2
    s.bodies.vel[1] = (0.0, w)
    ys, onset = [0.0], None
    for n in range(2000):
        s.run(steps=1)
        ys.append(float(s.bodies.pos[1, 1]))
        if onset is None and int(s.interactions.state[0]) == 1:
            onset = len(ys) - 1
        if onset is not None and len(ys) - 1 == onset + slide_steps:
            break
    assert onset is not None and onset > 20
    assert s.published()["friction.episodes"] == 1
    s.bodies.vel[1] = (0.0, 0.0)
    s.run(steps=3)
    assert int(s.interactions.state[0]) == 2
    return s, ml.seismic.read_catalog(cpath), ml.seismic.read_catalog(mpath), np.array(ys), onset, (KR, KS, MU_D)


def test_slip_energy_is_the_onset_spring_energy_plus_the_sliding_friction_work(tmp_path):
    """A single contact slipping a known distance under a known normal force: body 1 at x = x0
    moves along y, so the bond direction turns by phi = atan(y / x0), the shear coordinate is
    s = L0 phi (no spins) and the normal force N = Kr (L0 - sqrt(x0^2 + y^2)). The friction
    work of the episode, from the onset (y_on) to the stop (y_end), is W = mu_d int N ds =
    mu_d Kr L0 int (L0 - x0 / cos phi) dphi = mu_d Kr L0 [L0 phi - x0 artanh(sin phi)] between
    the two angles (closed form).

    Asserted: the engine's episode work (micro-event slip_work, the ledger's slip_work) equals W
    within rel 1e-6: friction.Coulomb integrates by the trapezoidal rule between steps
    (dphi = 5e-5), whose error for this smooth N(phi) is (phi1 - phi0) dphi^2 / 12 max|N''| ~
    1e-11 relative; and to 1e-10 it equals the same trapezoidal sum over the step positions.
    The slip is one micro-event and one earthquake from the onset step to the re-lock step
    (the episode's steps joined), its energy the onset spring energy (released) + W; the
    ledger's slip_work is a part of dissipated_friction (here all of it), and the balance
    closes."""
    x0, w, slide = 1.99, 0.01, 300
    s, cat, micro, ys, onset, (KR, KS, MU_D) = _sliding_contact(tmp_path, x0, w, slide)
    L0 = 2.0
    e = s.energy()
    assert len(micro["step"]) == 1 and len(cat["energy"]) == 1
    assert micro["mechanism"][0] == "slip"
    on_step = int(micro["step"][0])
    end_step = int(micro["end_step"][0])
    phi0, phi1 = math.atan2(ys[onset], x0), math.atan2(ys[onset + slide], x0)

    def F(phi):
        return L0 * phi - x0 * math.atanh(math.sin(phi))
    W = MU_D * KR * L0 * (F(phi1) - F(phi0))
    assert W > 0.05
    phis = np.arctan2(ys[onset:onset + slide + 1], x0)
    N = KR * (L0 - np.hypot(x0, ys[onset:onset + slide + 1]))
    W_trap = float(np.sum(0.5 * (N[1:] + N[:-1]) * MU_D * L0 * np.diff(phis)))
    work = float(micro["slip_work"][0])
    assert work == pytest.approx(W, rel=1e-6)
    assert work == pytest.approx(W_trap, rel=1e-10)
    assert e["slip_work"] == pytest.approx(work, rel=1e-12)
    assert e["slip_work"] == pytest.approx(e["dissipated_friction"], rel=1e-12)
    assert cat["energy"][0] == pytest.approx(e["released"] + work, rel=1e-12)
    assert micro["energy"][0] == pytest.approx(e["released"] + work, rel=1e-12)
    # the onset spring energy: (mu_s N)^2 / (2 Kt) at the onset, to the overshoot of the step
    # that crosses the threshold (ds grows by L0 w dt / x0 = 1e-4 per step, ds ~ 0.018: < 2 %)
    N_on = KR * (L0 - math.hypot(x0, ys[onset]))
    assert e["released"] == pytest.approx((0.6 * N_on) ** 2 / (2 * KS), rel=0.02)
    # one earthquake lasting the episode: from the onset to the step it re-locked
    assert cat["start_step"][0] == on_step and cat["end_step"][0] == end_step == on_step + slide + 1
    assert cat["slip"][0] == 1 and cat["links"][0] == 1
    ev = s.events()
    kinds = [ml.Scene.EVENT_KINDS[k] for k in ev["kind"]]
    assert kinds == ["slip_onset", "slip_end"]
    assert ev["energy"][1] == work and ev["step"][1] == end_step


def test_slip_energy_old_behaviour_switch(tmp_path):
    """record.Catalog(slip_work=False) is the catalog before issue 5: a slip is the onset spring
    energy only and an instantaneous micro-event; the simulation is the same (the catalog only
    reads), the ledger still books slip_work. On the small seismicity run both catalogs come from
    one run each: 'onset' gives energies summing to the ledger's released energy (rel 1e-9),
    its slip onset energies are the new log's onset_energy (exactly), and rejoin of the
    new log with slip_work=False gives the old catalog."""
    s, cat, micro, ys, onset, _ = _sliding_contact(tmp_path, 1.99, 0.01, 300, slip_work=False)
    e = s.energy()
    assert micro["slip_work"][0] == 0.0 and micro["end_step"][0] == micro["step"][0]
    assert cat["energy"][0] == e["released"] and e["slip_work"] > 0.05
    assert cat["end_step"][0] == cat["start_step"][0]
    import mesolith.experiments as ex
    kw = dict(nx=15, ny=25, density=0.004, seed=3, weibull=2.0)
    new = ex.seismicity_run(str(tmp_path), "new", **kw)
    old = ex.seismicity_run(str(tmp_path), "old", slip_energy="onset", **kw)
    assert np.array_equal(new["series"]["axial.stress"], old["series"]["axial.stress"])
    eo = old["scene"].energy()
    assert old["catalog"]["energy"].sum() == pytest.approx(eo["released"], rel=1e-9)
    assert np.all(old["catalog"]["slip_work"] == 0.0)
    mn = ml.seismic.read_catalog(str(tmp_path / "new_micro.csv"))
    mo = ml.seismic.read_catalog(str(tmp_path / "old_micro.csv"))
    assert np.array_equal(mn["step"], mo["step"]) and np.array_equal(mn["link"], mo["link"])
    assert np.array_equal(mn["onset_energy"], mo["energy"])
    assert np.array_equal(mn["energy"], mn["onset_energy"] + mn["slip_work"])
    c = ml.seismic.rejoin(mn, gap=ex.SEISMIC["gap"], distance=ex.SEISMIC["distance_r0"] * ex.PAPER["r0"],
                          slip_work=False)
    assert len(c["energy"]) == len(old["catalog"]["energy"])
    assert np.allclose(c["energy"], old["catalog"]["energy"], rtol=1e-9)
    assert np.array_equal(c["end_step"], old["catalog"]["end_step"])
    # labels: the earthquake of each micro-event, the old log's own column
    _, ids = ml.seismic.rejoin(mn, gap=ex.SEISMIC["gap"], distance=ex.SEISMIC["distance_r0"] * ex.PAPER["r0"],
                               slip_work=False, labels=True)
    assert np.array_equal(ids, mo["earthquake"])
    # the new energies: more, as each slip now carries its friction work
    assert new["catalog"]["energy"].sum() > old["catalog"]["energy"].sum()
    with pytest.raises(ml.ParameterError, match="slip_energy"):
        ex.seismicity_run(str(tmp_path), "bad", slip_energy="work", **kw)
    with pytest.raises(ml.ParameterError, match="slip_work"):
        ml.record.Catalog(path="x.csv", slip_work="yes")


class _Events(ml.PyEngine):
    """Appends hand-made link events at given steps: {step: [(link, kind, energy), ...]}."""
    role = "state"

    def __init__(self, plan):
        super().__init__()
        self.plan = plan

    def action(self, scene):
        for link, kind, energy in self.plan.get(scene.step, ()):
            scene.add_event(link, kind, energy)


@pytest.mark.parametrize("slip_work", [True, False])
def test_a_slip_episode_keeps_its_earthquake_open(tmp_path, slip_work):
    """Joining with slip episodes (gap 3, distance 0): particles 0-1-2-3 in a row, links 0 (0-1),
    1 (1-2), 2 (2-3). A slip onset on link 0 at step 10 (energy 1), a break of link 1 at step 30
    (energy 2: shares particle 1, 20 steps later, while link 0 still slides), the slip's end at
    step 40 (friction work 5), a break of link 2 at step 43 (shares particle 2 with the
    earthquake, 3 steps after its last activity) and one of link 0 again at step 50 (10 steps
    after the end: a new earthquake).

    Asserted: with slip_work, one earthquake of energy 1 + 2 + 5 + 4 = 12 from step 10 to 43,
    then the break at 50 alone; without (the old rule) the slip is instantaneous, each event is
    more than 3 steps after the one before: four earthquakes of 1, 2, 4, 8. rejoin of the
    micro-event log gives the same catalog."""
    s = ml.Scene(dt=0.01)
    for k in range(4):
        s.bodies.add((2.0 * k, 0.0), mass=1.0, radius=1.0)
    for k in range(3):
        s.interactions.bond(k, k + 1, 1000.0, 300.0, 100.0, 10.0, 5.0, 3.0, L0=2.0)
    s.bodies.fix([0, 1, 2, 3])
    plan = {10: [(0, "slip_onset", 1.0)], 30: [(1, "tensile_break", 2.0)], 40: [(0, "slip_end", 5.0)],
            43: [(2, "tensile_break", 4.0)], 50: [(0, "shear_break", 8.0)]}
    cpath, mpath = str(tmp_path / "c.csv"), str(tmp_path / "m.csv")
    s.engines = [ml.integrate.Verlet(), ml.bond.Linear(), _Events(plan),
                 ml.record.Catalog(path=cpath, micro_path=mpath, gap=3, slip_work=slip_work)]
    s.run(steps=60)
    cat, micro = ml.seismic.read_catalog(cpath), ml.seismic.read_catalog(mpath)
    if slip_work:
        assert list(cat["energy"]) == [12.0, 8.0]
        assert list(cat["start_step"]) == [10, 50] and list(cat["end_step"]) == [43, 50]
        assert list(cat["slip_work"]) == [5.0, 0.0] and list(cat["links"]) == [3, 1]
        assert list(micro["end_step"]) == [40, 30, 43, 50]
    else:
        assert list(cat["energy"]) == [1.0, 2.0, 4.0, 8.0]
        assert list(micro["end_step"]) == [10, 30, 43, 50]
    c = ml.seismic.rejoin(micro, gap=3)
    for k in ("energy", "start_step", "end_step", "links", "slip_work"):
        assert np.array_equal(c[k], cat[k]), k
    c, ids = ml.seismic.rejoin(micro, gap=3, labels=True)
    assert np.array_equal(ids, micro["earthquake"])
    assert list(ml.seismic.rejoin(micro, gap=3, slips=False, labels=True)[1]) == [-1, 0, 1, 2]
    # hold=False: the episode's energy, but the slip joins as an instantaneous micro-event at its onset
    c = ml.seismic.rejoin(micro, gap=3, hold=False)
    assert list(c["energy"]) == ([6.0, 2.0, 4.0, 8.0] if slip_work else [1.0, 2.0, 4.0, 8.0])
    assert list(c["end_step"]) == [10, 30, 43, 50]


def test_rejoin_hold_vt_is_refused_where_the_log_cannot_determine_it(tmp_path):
    """record.Catalog's hold_vt cut depends on |Vt| of each sliding contact at every catalog
    call of its episode, which the micro-event log does not carry: on a 15 x 25 run (relock 3,
    so that episodes last) the engine's micro-event logs with hold_vt 0 and 0.03 are the same
    (apart from the earthquake column) while their catalogs differ, so no function of the log
    can give both. rejoin(hold_vt > 0) refuses such a log; where no slip holds an earthquake
    (hold=False, slip_work=False, slips=False) hold_vt changes nothing and is accepted."""
    import mesolith.experiments as ex
    gap, dist = ex.SEISMIC["gap"], ex.SEISMIC["distance_r0"] * ex.PAPER["r0"]
    logs, cats = {}, {}
    for h in (0.0, 0.03):
        res = ex.seismicity_run(str(tmp_path), "h%g" % h, nx=15, ny=25, density=0.004, seed=3, hold_vt=h,
                                friction=dict(relock_steps=3))
        cats[h] = res["catalog"]
        logs[h] = ml.seismic.read_catalog(str(tmp_path / ("h%g_micro.csv" % h)))
    for k in logs[0.0]:
        if k != "earthquake":
            assert np.array_equal(logs[0.0][k], logs[0.03][k]), k
    assert (len(cats[0.0]["energy"]) != len(cats[0.03]["energy"]) or
            not np.array_equal(cats[0.0]["end_step"], cats[0.03]["end_step"]))
    m = logs[0.03]
    c0 = ml.seismic.rejoin(m, gap=gap, distance=dist)  # hold_vt = 0: the engine's hold 0 catalog
    assert np.allclose(np.sort(c0["energy"]), np.sort(cats[0.0]["energy"]), rtol=1e-12)
    with pytest.raises(ml.ParameterError, match="cannot be rebuilt"):
        ml.seismic.rejoin(m, gap=gap, distance=dist, hold_vt=0.03)
    for kw in (dict(hold=False), dict(slip_work=False), dict(slips=False)):
        a = ml.seismic.rejoin(m, gap=gap, distance=dist, hold_vt=0.03, **kw)
        b = ml.seismic.rejoin(m, gap=gap, distance=dist, **kw)
        assert all(np.array_equal(a[k], b[k]) for k in a)
    for bad in (-1.0, float("nan"), float("inf")):
        with pytest.raises(ml.ParameterError, match="hold_vt"):
            ml.seismic.rejoin(m, hold_vt=bad)


def test_rejoin_rebuilds_every_hold_vt_catalog_from_the_vt_log(tmp_path):
    """With the catalog's checks of the sliding contacts (record.Catalog vt_path: step, time,
    micro-event and Vt of every sliding episode at every call), rejoin rebuilds the catalog of any
    hold_vt from one run: on the 15 x 25 run of the test above (relock 3), the log of a run with
    hold_vt 0.03 gives the engine's own catalogs of hold_vt 0.003, 0.03 and 0.3 (each from its own
    run: the catalog does not change the simulation): the same earthquakes, start and end steps and
    times and counts exactly, energies, centroids and friction work to round-off (sums in another
    order). The three cuts give different catalogs, so the checks decide them."""
    import mesolith.experiments as ex
    gap, dist = ex.SEISMIC["gap"], ex.SEISMIC["distance_r0"] * ex.PAPER["r0"]
    kw = dict(nx=15, ny=25, density=0.004, seed=3, friction=dict(relock_steps=3))
    ex.seismicity_run(str(tmp_path), "log", hold_vt=0.03, vt_log=True, **kw)
    micro = ml.seismic.read_catalog(str(tmp_path / "log_micro.csv"))
    vt = ml.seismic.read_catalog(str(tmp_path / "log_vt.csv"))
    assert set(vt) == {"step", "time", "micro", "vt"} and len(vt["step"]) > 1000
    assert np.all(micro["mechanism"][vt["micro"]] == "slip")
    ends = set()
    for h in (0.003, 0.03, 0.3):
        cat = ex.seismicity_run(str(tmp_path), "h%g" % h, hold_vt=h, **kw)["catalog"]
        c = ml.seismic.rejoin(micro, gap=gap, distance=dist, hold_vt=h, vt_log=vt)
        assert len(c["energy"]) == len(cat["energy"]), h
        for k in c:
            if k in ("energy", "x", "y", "slip_work"):
                assert np.allclose(c[k], cat[k], rtol=1e-9, atol=1e-12), (h, k)
            else:
                assert np.array_equal(c[k], cat[k]), (h, k)
        ends.add((len(c["energy"]), tuple(c["end_step"])))
    assert len(ends) == 3
    # the log must belong to the micro-event log: a row that is not a slip is refused
    bad = dict(vt, micro=vt["micro"].copy())
    bad["micro"][0] = np.flatnonzero(micro["mechanism"] != "slip")[0]
    with pytest.raises(ml.ParameterError, match="not slips"):
        ml.seismic.rejoin(micro, gap=gap, distance=dist, hold_vt=0.03, vt_log=bad)
    with pytest.raises(ml.ParameterError, match="needs micro_path"):
        s = ml.Scene()
        s.engines = [ml.integrate.Verlet(), ml.record.Catalog(path=str(tmp_path / "c.csv"),
                                                               vt_path=str(tmp_path / "v.csv"))]
        s.run(steps=1, progress=False)


def test_read_catalog_numbers_words_and_a_header_alone(tmp_path):
    """read_catalog: an all-number file (the catalog, the slip checks) through NumPy's parser, a
    file with words (the micro-event log) through csv, the integer columns as int64 either way;
    the header alone gives empty columns; the values are those written (17 digits)."""
    p = tmp_path / "n.csv"
    p.write_text("step,time,micro,vt\n3,0.1,7,-0.30000000000000004\n4,nan,8,1e-300\n")
    r = ml.seismic.read_catalog(str(p))
    assert r["step"].dtype == np.int64 and list(r["step"]) == [3, 4] and list(r["micro"]) == [7, 8]
    assert r["vt"][0] == -0.30000000000000004 and r["vt"][1] == 1e-300 and np.isnan(r["time"][1])
    w = tmp_path / "w.csv"
    w.write_text("step,mechanism,energy\n3,slip,0.5\n5,tensile,2\n")
    r = ml.seismic.read_catalog(str(w))
    assert list(r["mechanism"]) == ["slip", "tensile"] and r["step"].dtype == np.int64 and r["energy"][1] == 2.0
    h = tmp_path / "h.csv"
    h.write_text("step,time,micro,vt\n")
    r = ml.seismic.read_catalog(str(h))
    assert set(r) == {"step", "time", "micro", "vt"} and all(v.size == 0 for v in r.values())
    assert r["step"].dtype == np.int64 and r["vt"].dtype == np.float64
    e = tmp_path / "e.csv"
    e.write_text("")
    with pytest.raises(ml.ParameterError, match="empty"):
        ml.seismic.read_catalog(str(e))


def test_seismicity_run_with_the_radiated_energy_closes_its_books_and_changes_nothing_else(tmp_path):
    """seismicity_run(radiation_r0=...): the radiated energy of the catalog and the background add up
    to the damped energy of the ledger; rejoin sums the micro-events' radiated energy into the
    catalog's; the simulation and the catalog's other columns are those of a run without it."""
    import mesolith.experiments as ex
    kw = dict(nx=15, ny=25, density=0.004, seed=3, weibull=2.0)
    csv = ml.record.CSV(path=str(tmp_path / "damped.csv"), every=1, columns=["step", "energy_dissipated_viscous"])
    rad = ex.seismicity_run(str(tmp_path), "rad", radiation_r0=5.0, extra_engines=[csv], **kw)
    plain = ex.seismicity_run(str(tmp_path), "plain", **kw)
    r = rad["run"]
    # extra_engines ran after the catalog, every step: its last row is the run's damped energy
    import mesolith.plot as mplot
    dam = mplot.read_csv(str(tmp_path / "damped.csv"))
    assert dam["step"][-1] == r["steps"] and dam["energy_dissipated_viscous"][-1] == r["damped"]
    # magnitudes of the radiated energy on the released energy's scale
    with np.errstate(divide="ignore"):
        assert np.array_equal(rad["catalog"]["M_radiated"], 2.0 / 3.0 * np.log10(rad["catalog"]["radiated"] / r["e_ref"]))
    assert r["radiated"] > 0 and 0 <= r["radiated_background"] < 0.2 * r["damped"]
    assert r["radiated"] + r["radiated_background"] == pytest.approx(r["damped"], rel=1e-12)
    cat = rad["catalog"]
    assert cat["radiated"].sum() == pytest.approx(r["radiated"], rel=1e-12)
    assert np.array_equal(rad["series"]["axial.stress"], plain["series"]["axial.stress"])
    assert "M_radiated" not in plain["catalog"]
    for k in plain["catalog"]:
        assert np.array_equal(np.asarray(cat[k]), np.asarray(plain["catalog"][k]), equal_nan=True), k
    micro = ml.seismic.read_catalog(str(tmp_path / "rad_micro.csv"))
    rj = ml.seismic.rejoin(micro, gap=ex.SEISMIC["gap"], distance=ex.SEISMIC["distance_r0"] * ex.PAPER["r0"])
    assert np.allclose(rj["radiated"], cat["radiated"], rtol=1e-12, atol=0)
    with pytest.raises(ml.ParameterError, match="radiation_r0"):
        ex.seismicity_run(str(tmp_path), "bad", radiation_r0=-1.0, **kw)


def test_a_run_without_earthquakes_writes_empty_catalogs(tmp_path):
    """A seismicity run stopped before its first micro-event (weak, intact faults and no slip
    yet) gives the catalog and micro-event files with their headers and no rows, and a run
    record without a magnitude scale (e_ref nan), not an error."""
    import math
    import mesolith.experiments as ex
    r = ex.seismicity_run(str(tmp_path), nx=12, ny=25, seed=3, t_max=0.5, vtk_every=0, fault_strength=0.5)
    assert r["run"]["earthquakes"] == 0 and math.isnan(r["run"]["e_ref"])
    head = (tmp_path / "seismicity_catalog.csv").read_text().splitlines()
    assert len(head) == 1 and head[0].startswith("id,start_time")
    assert len((tmp_path / "seismicity_micro.csv").read_text().splitlines()) == 1
