"""contact.Grid's neighbour lists (skin > 0, the default) find the contacts of the grid search
at every call (skin = 0), in the same order: a crushed benchmark-like sample gives the same bits
either way, also when a Python engine in the list changes link states (the lists and the list of
links not intact are rebuilt after it) and across a checkpoint."""
import hashlib

import numpy as np
import pytest

import mesolith as ml


def crushed(skin, with_python=False):
    scene = ml.Scene(dt=0.01)
    s = ml.lattice.triangular(scene, nx=14, ny=14, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2, eps_m=0.0075, C=0.5,
                              D=1 / 6, mu_s=0.6, mu_d=0.5)
    engines = [ml.integrate.Verlet(), ml.bond.Linear(), ml.friction.Coulomb(),
               ml.load.Velocity(bodies=s.bottom, velocity=(0.0, 0.2), dofs="xyt"),
               ml.load.Velocity(bodies=s.top, velocity=(0.0, -0.2), dofs="xyt", label="top"),
               ml.fracture.Combined(), ml.contact.Grid(skin=skin), ml.friction.States()]
    if with_python:
        class Breaker(ml.PyEngine):
            """Every 50 steps, makes the lowest-numbered intact link depart (a state change no
            C++ engine announces)."""

            role = "state"

            def __init__(self):
                super().__init__(every=50)

            def action(self, sc):
                st = sc.interactions.state
                k = int(np.flatnonzero(st == 0)[0])
                sc.interactions.set_state(k, ml.LinkState.DEPARTING)

        engines.insert(6, Breaker())
    scene.engines = engines
    return scene


def digest(scene):
    h = hashlib.sha256()
    for c in ("pos", "vel", "theta", "omega", "force", "torque"):
        h.update(np.ascontiguousarray(getattr(scene.bodies, c)).tobytes())
    for c in ("i", "j", "state", "kind", "us0", "vt", "force", "geom"):
        h.update(np.ascontiguousarray(getattr(scene.interactions, c)).tobytes())
    h.update(repr(sorted(scene.energy().items())).encode())
    h.update(repr(sorted(scene.published().items())).encode())
    ev = scene.events()
    for k in sorted(ev):
        h.update(np.ascontiguousarray(ev[k]).tobytes())
    return h.hexdigest()


@pytest.mark.parametrize("with_python", [False, True])
def test_skin_gives_the_contacts_of_the_grid_search(with_python):
    ref = crushed(0.0, with_python)
    ref.run(steps=1500, progress=False)
    found = ref.published()["contact.found"]
    assert found > 50 and ref.published()["contact.removed"] > 10
    for skin in (0.1, 0.5):
        s = crushed(skin, with_python)
        s.run(steps=1500, progress=False)
        assert digest(s) == digest(ref), skin


def test_skin_survives_a_checkpoint(tmp_path):
    ref = crushed(0.1)
    ref.run(steps=1200, progress=False)
    a = crushed(0.1)
    a.run(steps=700, progress=False)
    a.save(str(tmp_path / "c.npz"))
    b = ml.Scene.load(str(tmp_path / "c.npz"))
    assert b.engine("contact.Grid").skin == 0.1
    b.run(steps=500, progress=False)
    assert digest(b) == digest(ref)


def test_skin_range():
    with pytest.raises(ml.ParameterError, match=r"skin.*10"):
        ml.contact.Grid(skin=-1.0)
    with pytest.raises(ml.ParameterError, match=r"skin.*10"):
        ml.contact.Grid(skin=11.0)
    assert ml.contact.Grid().skin == 0.1
