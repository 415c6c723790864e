"""The contact-point arms are kept only where some link's are not 0.5 * L0 (the same bits either
way), and the lattice builders generate their bond pairs in sorted order (the order of the
links, hence the summation order, is that of the lexsort the builders used before)."""
import io
import math
import zipfile

import numpy as np
import pytest

import mesolith as ml
from mesolith import lattice
import mesolith.experiments as ex
from mesolith.calibration import SQRT3


# ---- the pair lists of the builders before this change (lexsort of the pairs) ----------------

def _old_rows(nx, ny, r0, h):
    k, i = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    x = i * r0 + (k % 2) * 0.5 * r0
    pts = np.stack([x.ravel(), (k * h).ravel()], axis=1).astype(float)
    idx = (k * nx + i)
    pairs = [np.stack([idx[:, :-1].ravel(), idx[:, 1:].ravel()], axis=1)]
    lower, upper = idx[:-1], idx[1:]
    even = (np.arange(ny - 1) % 2 == 0)[:, None]
    same = np.stack([lower.ravel(), upper.ravel()], axis=1)
    left_pairs = np.stack([lower[:, 1:].ravel(), upper[:, :-1].ravel()], axis=1)
    right_pairs = np.stack([lower[:, :-1].ravel(), upper[:, 1:].ravel()], axis=1)
    ev_rows = np.repeat(even[:, 0], nx - 1)
    pairs += [same, left_pairs[ev_rows], right_pairs[~ev_rows]]
    pairs = np.concatenate(pairs).astype(np.int64, copy=False)
    return pts, pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]


def _old_mirror_rows(nx, ny, r0, h, outset=False):
    pts = []
    for k in range(ny):
        odd = k % 2 == 1
        m = nx + (1 if outset else -1) * odd
        x = np.arange(m) * r0 + odd * (-0.5 if outset else 0.5) * r0 + (0.5 * r0 if outset else 0.0)
        pts.append(np.stack([x, np.full(m, k * h)], axis=1))
    pts = np.concatenate(pts).astype(float)
    d = np.hypot(pts[:, None, 0] - pts[None, :, 0], pts[:, None, 1] - pts[None, :, 1])
    i, j = np.nonzero(np.triu(np.abs(d - r0) < 1e-6 * r0, k=1))
    pairs = np.stack([i, j], axis=1).astype(np.int64)
    return pts, pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]


@pytest.mark.parametrize("nx", [2, 3, 4, 7, 12])
@pytest.mark.parametrize("ny", [2, 3, 5, 8, 11])
def test_pairs_equal_the_sorted_pairs_of_before(nx, ny):
    r0 = 4.0
    h = r0 * SQRT3 / 2.0
    for old, new in ((lambda: _old_rows(nx, ny, r0, h), lambda: lattice._rows(nx, ny, r0, h)),
                     (lambda: _old_mirror_rows(nx, ny, r0, h), lambda: lattice._mirror_rows(nx, ny, r0, h)),
                     (lambda: _old_mirror_rows(nx, ny, r0, h, True), lambda: lattice._mirror_rows(nx, ny, r0, h, True))):
        p0, q0 = old()
        p1, q1 = new()
        assert p0.tobytes() == p1.tobytes()
        assert q1.dtype == np.int32 and q1.flags.c_contiguous
        assert q0.shape == q1.shape and np.array_equal(q0, q1)


def test_bond_many_takes_int32_and_int64_and_checks_ids():
    def build(dtype):
        s = ml.Scene(dt=0.01)
        s.bodies.add_many(np.array([[0.0, 0.0], [4.0, 0.0], [2.0, 3.0]]), mass=1.0, radius=2.0, inertia=1.0)
        s.interactions.bond_many(np.array([[0, 1], [0, 2], [1, 2]], dtype=dtype), 1000.0, 100.0, 10.0)
        return s
    a, b = build(np.int32), build(np.int64)
    for n in ("i", "j", "L0", "arm_i", "arm_j"):
        assert getattr(a.interactions, n).tobytes() == getattr(b.interactions, n).tobytes()
    for dtype in (np.int32, np.int64):
        s = build(dtype)
        with pytest.raises(ml.ParameterError):
            s.interactions.bond_many(np.array([[0, 3]], dtype=dtype), 1000.0, 100.0, 10.0)
        with pytest.raises(ml.ParameterError):
            s.interactions.bond_many(np.array([[-1, 0]], dtype=dtype), 1000.0, 100.0, 10.0)


# ---- optional arms ------------------------------------------------------------------------

def _scene(r0=4.0, nx=10, ny=21, viscosity="pairwise"):
    """A small fracture run of the compression experiments (fracture, friction, collider,
    stress recorder): bonds break, contacts come and go, friction slides and locks."""
    scene = ml.Scene(dt=0.01)
    sample = ml.lattice.triangular(scene, nx=nx, ny=ny, r0=r0, Kr=1000.0, nu=0.2, eps_m=0.0075, rows="outset")
    ml.defects.weibull(scene, sample.bonds, 2.0, seed=3)
    eng = ex.compression_engines(sample, out=None, rate=4.0, csv_every=5, eta=0.6 if viscosity == "pairwise" else 0.0)
    if viscosity == "contact":
        eng.insert(3, ml.damping.ContactPoint())
    scene.engines = eng
    return scene, sample


def _state(scene):
    b = scene.bodies
    return b"".join(getattr(b, n).tobytes() for n in ("pos", "vel", "theta", "omega", "force", "torque"))


def test_lattice_of_power_of_two_radius_keeps_no_arms():
    scene, _ = _scene()
    assert not scene._s.link_arms_stored()
    L = scene.interactions
    ai = L.arm_i
    assert not ai.flags.writeable
    with pytest.raises(ValueError):
        ai[0] = 1.0
    r0 = 4.0
    # bond(): len * r / (r + r), the values stored before.
    i, j = L.i, L.j
    pos = scene.bodies.pos
    d = np.hypot(*(pos[j] - pos[i]).T)
    assert (L.arm_i == d * (0.5 * r0) / r0).all() and (L.arm_j == d - d * (0.5 * r0) / r0).all()
    assert not scene._s.link_arms_stored()


@pytest.mark.parametrize("viscosity", ["pairwise", "contact"])
def test_stored_arms_give_the_same_bits(viscosity):
    a, _ = _scene(viscosity=viscosity)
    b, _ = _scene(viscosity=viscosity)
    b.interactions.set("arm_i", b.interactions.arm_i)  # materializes both columns, same values
    assert b._s.link_arms_stored() and not a._s.link_arms_stored()
    a.run(steps=600, progress=False)
    b.run(steps=600, progress=False)
    assert (a.interactions.state != 0).sum() > 0  # broken bonds, friction, contacts
    assert _state(a) == _state(b)
    assert a.energy() == b.energy()


def test_other_radii_materialize_arms_with_the_halves_before():
    s = ml.Scene(dt=0.01)
    s.bodies.add_many(np.array([[0.0, 0.0], [4.0, 0.0], [2.0, 3.0], [6.0, 3.0]]), mass=1.0,
                      radius=np.array([2.0, 2.0, 2.0, 2.5]), inertia=1.0)
    s.interactions.bond_many(np.array([[0, 1], [0, 2]]), 1000.0, 100.0, 10.0)
    assert not s._s.link_arms_stored()
    before = s.interactions.arm_i.copy()
    s.interactions.bond(1, 3, 1000.0, 100.0, 10.0)
    assert s._s.link_arms_stored()
    L = s.interactions
    assert L.arm_i[:2].tobytes() == before.tobytes()
    d = math.hypot(2.0, 3.0)
    assert L.arm_i[2] == d * 2.0 / 4.5 and L.arm_j[2] == d - d * 2.0 / 4.5


def test_setting_arms_validates():
    scene, _ = _scene(nx=4, ny=4)
    L = scene.interactions
    n = len(L)
    with pytest.raises(ml.ParameterError):
        L.set("arm_i", math.nan)
    with pytest.raises(ml.ParameterError):
        L.set("arm_j", 1.0, ids=[n])
    with pytest.raises(ml.ParameterError):
        L.set("arm_j", [1.0, 2.0], ids=[0])
    assert not scene._s.link_arms_stored()  # nothing changed on error
    L.set("arm_j", 1.5, ids=[1])
    assert scene._s.link_arms_stored() and L.arm_j[1] == 1.5 and L.arm_j[0] == 0.5 * L.L0[0]
    L.arm_i = np.full(n, 1.25)
    assert (L.arm_i == 1.25).all()
    assert L.get("arm_j", ids=[1])[0] == 1.5


def test_reading_L0_keeps_the_arms_when_L0_changes():
    scene, _ = _scene(nx=4, ny=4)
    L = scene.interactions
    ai = L.arm_i.copy()
    L0 = L.L0
    assert scene._s.link_arms_stored()
    L0 *= 1.01
    assert L.arm_i.tobytes() == ai.tobytes()


def _members(path):
    with zipfile.ZipFile(path) as z:
        return {n: z.read(n) for n in z.namelist()}


def test_checkpoint_saves_no_arms_and_restarts_bit_for_bit(tmp_path):
    a, _ = _scene()
    a.run(steps=300, progress=False)
    assert not a._s.link_arms_stored()
    a.save(str(tmp_path / "a.npz"))
    m = _members(str(tmp_path / "a.npz"))
    for n in ("links/arm_i.npy", "links/arm_j.npy"):
        arr = np.load(io.BytesIO(m[n]))
        assert arr.shape == (0,)
    b = ml.Scene.load(str(tmp_path / "a.npz"))
    assert not b._s.link_arms_stored()
    # A file with every arm (as older versions wrote them) loads to the same scene, no arms kept.
    c, _ = _scene()
    c.run(steps=300, progress=False)
    c.interactions.set("arm_i", c.interactions.arm_i)
    c.save(str(tmp_path / "c.npz"))
    assert np.load(io.BytesIO(_members(str(tmp_path / "c.npz"))["links/arm_i.npy"])).shape == (len(c.interactions),)
    d = ml.Scene.load(str(tmp_path / "c.npz"))
    assert not d._s.link_arms_stored()
    for s in (a, b, d):
        s.run(steps=300, progress=False)
    assert _state(a) == _state(b) == _state(d)
    assert a.energy() == b.energy() == d.energy()


def test_checkpoint_keeps_other_arms(tmp_path):
    s = ml.Scene(dt=0.01)
    ml.lattice.triangular(s, nx=6, ny=6, r0=0.1, Kr=1000.0)
    assert s._s.link_arms_stored()  # r = 0.05: some len * r / (2 r) are a rounding away from len / 2
    assert (s.interactions.arm_i != 0.5 * s.interactions.L0).any()
    a, _ = _scene()
    a.interactions.set("arm_i", 0.4 * a.interactions.L0[:7], ids=np.arange(7))
    assert a._s.link_arms_stored()
    ai = a.interactions.arm_i.copy()
    a.save(str(tmp_path / "a.npz"))
    b = ml.Scene.load(str(tmp_path / "a.npz"))
    assert b._s.link_arms_stored() and b.interactions.arm_i.tobytes() == ai.tobytes()
    a.run(steps=200, progress=False)
    b.run(steps=200, progress=False)
    assert _state(a) == _state(b)
