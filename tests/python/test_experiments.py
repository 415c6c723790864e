"""The paper's rock-failure experiments (Wang et al. 2000, Figs. 4-8) against measurable
versions of its descriptions, on the paper's sample and loading as the scripts build them
(mesolith.experiments: 25 x 51 "outset" outline, rough platens, sigma1 = 0.2 t, eps_m =
0.0075, C = 0.5, D = 1/6, eta = 0.6, dt = 0.01). One full run per scenario (module fixtures,
one thread); the determinism checks use the 2 % sample loaded ten times faster (sigma = 2 t)
in subprocesses, which only shortens the run: it still breaks ~2000 bonds in tension and
shear and makes contacts. doc/experiments.md explains the measures and the choices."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import mesolith as ml
import mesolith.experiments as ex
from conftest import omp_threads

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LAMBDAS = (0.0, 0.1, 0.2, 0.4, 0.6)


def _run(lam=0.0, fraction=0.0, seed=0, crack=None):
    with omp_threads(1):
        scene = ml.Scene(dt=ex.PAPER["dt"])
        sample = ex.paper_sample(scene)
        pos0 = scene.bodies.pos.copy()
        pre = np.zeros(0, np.int64)
        tips = None
        if fraction:
            pre = ml.defects.prebroken(scene, sample, fraction, seed=seed)
        if crack is not None:
            pre, tips = ml.defects.oblique_crack(scene, sample, length=crack[0], angle=crack[1])
        scene.engines = ex.compression_engines(sample, lam=lam)
        run = ex.run_to_failure(scene)
    return dict(scene=scene, sample=sample, pos0=pos0, prebroken=pre, tips=tips, run=run,
                snaps=run["snapshots"], br=ex.breaks(scene))


@pytest.fixture(scope="module")
def homogeneous():
    return _run()


@pytest.fixture(scope="module")
def two_percent():
    return _run(fraction=0.02, seed=4)


@pytest.fixture(scope="module")
def oblique():
    return _run(crack=(40.0, 45.0))


@pytest.fixture(scope="module")
def confined(homogeneous):
    # lambda = 0 is the homogeneous run itself (the same engines: no confining load).
    return [homogeneous] + [_run(lam=lam) for lam in LAMBDAS[1:]]


def _degrees(scene):
    L = scene.interactions
    return np.bincount(np.concatenate([L.i, L.j]), minlength=len(scene.bodies))


@pytest.mark.parametrize("rows, n, corner_bonds", [("outset", 26 * 25 + 25 * 26, 3), ("inset", 26 * 25 + 25 * 24, 2),
                                                    ("offset", 25 * 51, None)])
def test_lattice_outlines(rows, n, corner_bonds):
    # The outlines of the 25 x 51 sample: "outset" and "inset" are symmetric under both mirrors
    # (same sites, same bonds), "offset" (25 per row, odd rows shifted right) only top-bottom:
    # its left corners have 2 bonds, its right ones 3.
    scene = ml.Scene()
    s = ml.lattice.triangular(scene, 25, 51, r0=4.0, Kr=1000.0, rows=rows)
    pos = scene.bodies.pos
    assert s.n == n and len(s.top) == len(s.bottom) == 25 and len(s.left) == len(s.right) == 51
    deg = _degrees(scene)
    corners = [deg[s.top[0]], deg[s.top[-1]], deg[s.bottom[0]], deg[s.bottom[-1]]]
    L = scene.interactions
    assert np.allclose(np.hypot(*(pos[L.j] - pos[L.i]).T), 4.0)  # nearest neighbours only

    def key(p):
        return set(map(tuple, np.round(p, 6)))

    W, H = pos[:, 0].max() + pos[:, 0].min(), pos[:, 1].max() + pos[:, 1].min()
    updown = key(np.stack([pos[:, 0], H - pos[:, 1]], axis=1)) == key(pos)
    leftright = key(np.stack([W - pos[:, 0], pos[:, 1]], axis=1)) == key(pos)
    assert updown
    if corner_bonds is None:
        assert not leftright and corners == [2, 3, 2, 3]
    else:
        assert leftright and corners == [corner_bonds] * 4
        mids = np.round(0.5 * (pos[L.i] + pos[L.j]), 6)
        assert key(np.stack([W - mids[:, 0], mids[:, 1]], axis=1)) == key(mids)
    with pytest.raises(ml.ParameterError):
        ml.lattice.triangular(ml.Scene(), 5, 5, Kr=1.0, rows="diagonal")
    with pytest.raises(ml.ParameterError):
        ml.lattice.triangular(ml.Scene(), 5, 5, Kr=1.0, rows="outset", angle=30.0)


def test_peak_axial_stress_increases_with_confinement(confined):
    # Figs. 7-8: "with an increase of the confining pressure ... the strength becomes larger".
    peaks = [c["run"]["peak_axial_stress"] for c in confined]
    assert all(b > a for a, b in zip(peaks, peaks[1:])), peaks
    for c in confined:  # every run went past its peak: the sample failed
        assert c["run"]["stop"] == "axial strain above 0.05"
        assert c["run"]["axial_strain_at_peak"] < 0.04


def test_homogeneous_sample_breaks_first_at_the_corners_in_tension(homogeneous):
    # Fig. 4: "First, extensive cracks (r >= r0 when broken) appear on the corners, then spread
    # inside": the first break is tensile, and the first 1 % of the bonds to break all lie within
    # 6 r0 of a corner, at all four corners.
    m = ex.x_measures(homogeneous["sample"], homogeneous["pos0"], homogeneous["br"], homogeneous["snaps"]["end"])
    fb = m["first_breaks"]
    assert fb["first_kind"] == "tension"
    assert fb["corners"] == 4
    assert fb["max_corner_distance_r0"] <= 6.0, fb


def test_homogeneous_sample_fails_along_both_diagonals(homogeneous):
    # Fig. 4: "shear cracks (r < r0 when broken) spread along the diagonals, forming macroscopic
    # conjugate X-shaped failure patterns with two relative intact pyramidal parts and two
    # relative fractured parts". Measured (a) shear breaks along all four arms of the X (each
    # half-diagonal, corner to centre: at least 3/4 of 12 points along it have a shear break
    # within 2 r0), (b) in the end state the side triangles the diagonals cut out have lost at
    # least 1.5 times the fraction of bonds of the top and bottom ones (the pyramids), which
    # keep most of theirs. A one-sided failure (the "offset" outline fails from its sharp left
    # corners only: right triangle 4 % broken) or corner spalling without bands (free platens:
    # arm cover ~0) fail these.
    m = ex.x_measures(homogeneous["sample"], homogeneous["pos0"], homogeneous["br"], homogeneous["snaps"]["end"])
    assert min(m["arm_cover_shear"].values()) >= 0.75, m["arm_cover_shear"]
    tri = m["triangle_damage"]
    assert m["pyramid_ratio"] >= 1.5, tri
    assert max(tri["top"], tri["bottom"]) <= 0.5, tri
    # The two families of bands: the strongest lines of shear breaks (first 5 % of the bonds)
    # rise and fall at 45-65 degrees from the horizontal, symmetric about the axis.
    b = ex.band_angles(homogeneous["br"], homogeneous["sample"].r0, n=int(0.05 * len(homogeneous["sample"].bonds)))
    assert 45.0 <= b["rising_deg"] <= 65.0 and 115.0 <= b["falling_deg"] <= 135.0, b
    assert abs((180.0 - b["falling_deg"]) - b["rising_deg"]) <= 3.0, b


def test_two_percent_defects_fail_by_a_vertical_split(two_percent, homogeneous):
    # Fig. 5: with 2 % pre-broken bonds "vertical cleavage appears abruptly, then follows
    # collapse". Measured on the first 5 % of the bonds to break (ex.is_vertical_split): one
    # connected crack holds at least 80 % of them, its principal axis is within 15 degrees of
    # vertical, it is a band (aspect ratio >= 3; the cloud of all of them is one too) and at least
    # 20 r0 tall (about half the sample); abruptly: at most 1 % of the bonds break before the
    # peak and the crack forms within 2 time units after it; then collapse: the shortening
    # passes 5 %. The homogeneous sample's first breaks (at the four corners) are no such crack.
    # Seed 4 is one of the 7 of seeds 1-10 that split this way (doc/experiments.md: the others
    # give an inclined band, or start at the corners as the homogeneous sample).
    s = two_percent["sample"]
    assert len(two_percent["prebroken"]) == round(0.02 * len(s.bonds))
    m = ex.split_measures(s, two_percent["br"])
    assert ex.is_vertical_split(m), m
    assert abs(m["axis_deg"] - 90.0) <= 15.0 and m["aspect"] >= 3.0, m
    run = two_percent["run"]
    br = two_percent["br"]
    assert np.sum(br["step"] <= run["step_at_peak"]) <= 0.01 * len(s.bonds)
    assert br["time"][m["n"] - 1] - run["time_at_peak"] <= 2.0
    assert run["stop"] == "axial strain above 0.05"
    h = ex.split_measures(homogeneous["sample"], homogeneous["br"])
    assert not ex.is_vertical_split(h) and h["main_fraction"] < 0.5, h


def test_wing_cracks_start_at_both_tips_of_the_oblique_crack(oblique):
    # Fig. 6: "tensile cracks (r >= r0 when broken) expand from the tips of the oblique crack".
    # Before the peak: every break is tensile and within 10 r0 of a tip; at least 3 within 3 r0 of
    # each tip; the wing of the upper tip grows upwards and that of the lower tip downwards,
    # both steeper than 60 degrees (towards the load axis, not along the 45 degree crack).
    run = oblique["run"]
    br = oblique["br"]
    r0 = oblique["sample"].r0
    pre = br["step"] <= run["step_at_peak"]
    assert pre.sum() >= 10
    assert np.all(br["kind"][pre] == 0)
    xy = np.stack([br["x"][pre], br["y"][pre]], axis=1)
    d = np.min([np.hypot(*(xy - t).T) for t in oblique["tips"]], axis=0)
    assert d.max() <= 10 * r0
    lower, upper = sorted(ex.wing_measures(br, oblique["tips"], r0, until_step=run["step_at_peak"]),
                          key=lambda w: w["tip"][1])
    for w in (lower, upper):
        assert w["tensile_within_radius"] >= 3, w
        assert 60.0 <= w["wing_axis_deg"] <= 120.0, w
    assert upper["wing_mean_dy_r0"] > 1.0 and lower["wing_mean_dy_r0"] < -1.0
    # The crack weakens the sample: it fails below the homogeneous strength.
    assert run["peak_axial_stress"] < 0.95 * 33.0


_DETERMINISM = r"""
import json, sys
import numpy as np
import mesolith as ml
import mesolith.experiments as ex
scene = ml.Scene(dt=0.01)
sample = ex.paper_sample(scene)
ml.defects.prebroken(scene, sample, 0.02, seed=4)
scene.engines = ex.compression_engines(sample, rate=2.0)
ex.run_to_failure(scene)
ev = scene.events()
json.dump({k: np.asarray(ev[k]).tolist() for k in ("link", "step", "kind", "i", "j")}, sys.stdout)
"""


def _events_subprocess(threads):
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    env["PYTHONPATH"] = os.pathsep.join(p for p in (os.path.join(ROOT, "py"), env.get("PYTHONPATH")) if p)
    r = subprocess.run([sys.executable, "-c", _DETERMINISM], capture_output=True, text=True, env=env, timeout=240)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_same_seed_same_broken_bonds_with_one_and_two_threads():
    a = _events_subprocess(1)
    b = _events_subprocess(1)
    c = _events_subprocess(2)
    br = np.isin(a["kind"], ex.BREAK_KINDS)
    assert br.sum() > 1000 and set(np.asarray(a["kind"])[br]) == {0, 1}
    assert a == b
    assert a == c
