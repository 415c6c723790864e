"""The Python surface of ARCHITECTURE.md and bad input: every bad value raises a Python
exception (mesolith.ParameterError, a ValueError) whose message names the parameter; none
crashes the interpreter."""
import math
import os
import subprocess
import sys

import numpy as np
import pytest

import mesolith as ml

NAN = float("nan")


def small_scene(nx=4, ny=4):
    scene = ml.Scene(dt=0.01)
    sample = ml.lattice.triangular(scene, nx=nx, ny=ny, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2)
    return scene, sample


# ---- the surface -------------------------------------------------------------------

def test_surface_names_exist():
    k = ml.calibrate(E=1385.6406460551018, nu=0.2, r0=4.0)
    assert k.Kr == pytest.approx(1000.0, rel=1e-14)
    assert k.Ks == pytest.approx(1000.0 / 3.0, rel=1e-14)  # alpha = (1 - 0.6)/1.2
    assert k.Km == pytest.approx(2133.3333333333, rel=1e-10)  # SCENE.md's value
    E, nu = ml.moduli(Kr=1000.0, Ks=333.3)
    assert nu == pytest.approx(0.2, abs=1e-4) and E == pytest.approx(math.sqrt(3) * (1 - nu) * 1000.0)
    scene = ml.Scene(dt=0.01)
    sample = ml.lattice.triangular(scene, nx=25, ny=51, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2, eps_m=0.0075,
                                   C=0.5, D=1 / 6, mu_s=0.6, mu_d=0.5, angle=0.0)
    assert sample.n == 25 * 51
    # Bonds of a 25 x 51 triangular block: 24*51 along rows + 2*25*50 - 50 between rows.
    assert len(scene.interactions) == 24 * 51 + 2 * 25 * 50 - 50
    assert list(map(len, (sample.top, sample.bottom, sample.left, sample.right))) == [25, 25, 51, 51]
    i = scene.bodies.add(pos=(500.0, 0.0), mass=1.0, radius=2.0)
    j = scene.bodies.add(pos=(504.0, 0.0), mass=1.0, radius=2.0)
    b = scene.interactions.bond(i, j, Kr=1000.0, Ks=300.0, Km=10.0)
    assert b == len(scene.interactions) - 1
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear()]
    scene.compute_forces()
    scene.run(steps=3)
    scene.run(until=lambda s: s.step >= 5)
    assert scene.step == 5 and scene.time == pytest.approx(0.05, rel=1e-15) and scene.dt == 0.01
    for col, shape in (("pos", (scene_n := len(scene.bodies), 2)), ("vel", (scene_n, 2)), ("force", (scene_n, 2)),
                       ("theta", (scene_n,)), ("omega", (scene_n,)), ("torque", (scene_n,)), ("mass", (scene_n,)),
                       ("inertia", (scene_n,))):
        assert getattr(scene.bodies, col).shape == shape
    assert scene.interactions.ids.shape == (len(scene.interactions), 2)
    assert scene.interactions.state.shape == (len(scene.interactions),)
    assert scene.interactions.force.shape == (len(scene.interactions), 3)
    e = scene.energy()
    for key in ("kinetic", "strain", "strain_radial", "strain_shear", "strain_bending", "dissipated", "released",
                "boundary_work"):
        assert key in e
    assert {t["label"] for t in scene.timing()} == {"integrate.Verlet", "bond.Linear"}


def test_views_are_zero_copy():
    scene, sample = small_scene()
    pos = scene.bodies.pos
    pos[0, 0] += 1.0
    assert scene.bodies.pos[0, 0] == pos[0, 0]
    assert not pos.flags["OWNDATA"]


def test_default_inertia_is_uniform_disc():
    scene, sample = small_scene()
    assert np.allclose(scene.bodies.inertia, 1.0 * 4.0 ** 2 / 8.0)
    k = scene.bodies.add(pos=(100.0, 0.0), mass=2.0, radius=3.0)
    assert scene.bodies.inertia[k] == pytest.approx(0.5 * 2.0 * 9.0)


def test_engine_parameters_are_attributes_with_declared_defaults():
    s = ml.load.Stress(rate=0.2, hold_after=10.0)
    assert s.rate == 0.2 and s.hold_after == 10.0 and s.period == 1.0 and s.every == 1
    s.rate = 0.5
    assert s.params()["rate"] == 0.5
    assert "rate" in ml.load.Stress.__doc__ and "force/length/time" in ml.load.Stress.__doc__


def test_python_engine_runs_in_the_list_at_its_interval():
    scene, sample = small_scene()
    seen = []

    class Probe(ml.PyEngine):
        role = "output"

        def action(self, scene):
            seen.append(scene.step)

    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), Probe(every=3)]
    scene.run(steps=10)
    assert seen == [3, 6, 9]


def test_python_force_engine_is_called_in_every_force_evaluation():
    scene = ml.Scene(dt=0.1)
    k = scene.bodies.add(pos=(0.0, 0.0), mass=2.0, radius=1.0)

    class Gravity(ml.PyEngine):
        role = "force"

        def action(self, scene):
            scene.bodies.force[:, 1] -= 9.81 * scene.bodies.mass

    scene.engines = [ml.integrate.Verlet(), Gravity()]
    scene.run(steps=10)
    # Velocity Verlet integrates constant acceleration exactly: y = -g t^2 / 2.
    assert scene.bodies.pos[k, 1] == pytest.approx(-0.5 * 9.81 * 1.0 ** 2, rel=1e-12)


def test_stress_ramp_holds_after_hold_time():
    scene, sample = small_scene()
    load = ml.load.Stress(bodies=sample.top, rate=0.2, hold_after=0.05, label="conf")
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), load]
    scene.run(steps=10)
    assert scene.published()["conf.stress"] == pytest.approx(0.2 * 0.05, rel=1e-12)
    # Total force = sigma * n r0 for a row of n particles.
    assert scene.published()["conf.force"] == pytest.approx(0.2 * 0.05 * 4 * 4.0, rel=1e-12)


# ---- bad input ---------------------------------------------------------------------

@pytest.mark.parametrize("mass", [-1.0, 0.0, NAN, math.inf])
def test_bad_mass(mass):
    scene = ml.Scene()
    with pytest.raises(ml.ParameterError, match="mass"):
        scene.bodies.add(pos=(0, 0), mass=mass, radius=1.0)
    with pytest.raises(ml.ParameterError, match="mass"):
        ml.lattice.triangular(scene, nx=3, ny=3, mass=mass, Kr=1000.0, nu=0.2)


@pytest.mark.parametrize("name", ["Kr", "Ks", "Km"])
@pytest.mark.parametrize("value", [-1.0, NAN])
def test_bad_stiffness(name, value):
    scene = ml.Scene()
    i = scene.bodies.add(pos=(0, 0), mass=1.0, radius=2.0)
    j = scene.bodies.add(pos=(4, 0), mass=1.0, radius=2.0)
    kw = dict(Kr=1000.0, Ks=100.0, Km=10.0)
    kw[name] = value
    with pytest.raises(ml.ParameterError, match=name):
        scene.interactions.bond(i, j, **kw)
    with pytest.raises(ml.ParameterError, match=name):
        ml.lattice.triangular(ml.Scene(), nx=3, ny=3, **kw)


@pytest.mark.parametrize("dt", [-0.01, 0.0, NAN, math.inf, "x"])
def test_bad_dt(dt):
    with pytest.raises(ml.ParameterError, match="dt"):
        ml.Scene(dt=dt)
    scene = ml.Scene()
    with pytest.raises(ml.ParameterError, match="dt"):
        scene.dt = dt


@pytest.mark.parametrize("nu", [-1.0, -1.5, 0.34, 0.5, NAN])
def test_bad_nu(nu):
    with pytest.raises(ml.ParameterError, match=r"nu .*-1 < nu <= 1/3"):
        ml.calibrate(E=1000.0, nu=nu, r0=4.0)
    with pytest.raises(ml.ParameterError, match="nu"):
        ml.lattice.triangular(ml.Scene(), nx=3, ny=3, Kr=1000.0, nu=nu)


def test_nu_limits_are_accepted():
    assert ml.calibrate(E=1.0, nu=1 / 3, r0=1.0).Ks == 0.0
    assert ml.calibrate(E=1.0, nu=0.0, r0=1.0).Ks == pytest.approx(ml.calibrate(E=1.0, nu=0.0, r0=1.0).Kr)
    assert ml.calibrate(E=1.0, nu=-0.99, r0=1.0).Ks > 0


def test_unknown_engine_parameter():
    with pytest.raises(ml.ParameterError, match=r"load.Stress has no parameter 'rat'.*rate"):
        ml.load.Stress(rat=0.2)
    s = ml.load.Stress()
    with pytest.raises(ml.ParameterError, match="has no parameter 'sigma'"):
        s.sigma = 1.0


@pytest.mark.parametrize("engine,param,value,allowed", [
    (ml.damping.Cundall, "alpha", 1.5, "0 <= alpha < 1"),
    (ml.damping.Cundall, "alpha", NAN, "alpha"),
    (ml.load.Stress, "period", 0.0, "0 < period"),
    (ml.load.Stress, "hold_after", -1.0, "0 <= hold_after"),
    (ml.integrate.Verlet, "every", 0, "1 <= every"),
    (ml.record.CSV, "flush_every", -3, "1 <= flush_every"),
])
def test_engine_parameter_out_of_range(engine, param, value, allowed):
    with pytest.raises(ml.ParameterError, match=param) as err:
        engine(**{param: value})
    assert allowed in str(err.value)


@pytest.mark.parametrize("engine,param,value", [
    (ml.load.Stress, "rate", "fast"),
    (ml.load.Stress, "direction", (1.0,)),
    (ml.load.Stress, "bodies", [0.5, 1.0]),
    (ml.integrate.Verlet, "every", 1.5),
    (ml.record.VTK, "compress", 1),
    (ml.record.CSV, "columns", "time"),
])
def test_engine_parameter_wrong_type(engine, param, value):
    with pytest.raises(ml.ParameterError, match=param):
        engine(**{param: value})


def test_body_ids_out_of_range():
    scene, sample = small_scene()
    n = len(scene.bodies)
    with pytest.raises(ml.ParameterError, match="body id %d is out of range" % n):
        scene.interactions.bond(0, n, Kr=1.0)
    with pytest.raises(ml.ParameterError, match="body id -1 is out of range"):
        scene.interactions.bond(-1, 0, Kr=1.0)
    with pytest.raises(ml.ParameterError, match="different bodies"):
        scene.interactions.bond(2, 2, Kr=1.0)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), ml.load.Stress(bodies=[0, n + 5])]
    with pytest.raises(ml.ParameterError, match=r"load.Stress.bodies: body id %d" % (n + 5)):
        scene.run(steps=1)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), ml.load.Velocity(bodies=[n])]
    with pytest.raises(ml.ParameterError, match="load.Velocity.bodies"):
        scene.run(steps=1)
    with pytest.raises(ml.ParameterError, match="block"):
        scene.bodies.block([n], "x")


def test_bad_engine_lists():
    scene, sample = small_scene()
    with pytest.raises(ml.ParameterError, match="no integrator"):
        scene.engines = [ml.bond.Linear()]
        scene.run(steps=1)
    with pytest.raises(ml.ParameterError, match="not an engine"):
        scene.engines = [ml.integrate.Verlet(), "bond.Linear"]
    with pytest.raises(ml.ParameterError, match="more than one integrator"):
        scene.engines = [ml.integrate.Verlet(), ml.integrate.Verlet()]
        scene.run(steps=1)
    with pytest.raises(ml.ParameterError, match="steps"):
        scene.run(steps=-1)
    with pytest.raises(ml.ParameterError):
        scene.run(steps=1, until=lambda s: True)


def test_lattice_bad_sizes():
    for kw, name in ((dict(nx=1), "nx"), (dict(ny=0), "ny"), (dict(nx=2.5), "nx"), (dict(r0=-4.0), "r0"),
                     (dict(r0=NAN), "r0"), (dict(angle=NAN), "angle"), (dict(eps_m=-0.1), "eps_m")):
        args = dict(nx=3, ny=3, Kr=1000.0, nu=0.2)
        args.update(kw)
        with pytest.raises(ml.ParameterError, match=name):
            ml.lattice.triangular(ml.Scene(), **args)


def test_instability_is_reported_with_step_body_and_dt():
    scene, sample = small_scene()
    scene.dt = 5.0  # far above the critical step of Kr = 1000, m = 1
    scene.bodies.vel[3] = (1.0, 0.5)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear()]
    with pytest.raises(ml.InstabilityError, match=r"step \d+.*body \d+.*reduce dt"):
        scene.run(steps=1000)


def test_python_engine_error_propagates_without_crash():
    scene, sample = small_scene()

    class Broken(ml.PyEngine):
        def action(self, scene):
            raise KeyError("boom")

    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), Broken()]
    with pytest.raises(KeyError, match="boom"):
        scene.run(steps=2)
    assert scene.step == 1  # the error stopped the run in the first step


def test_unwritable_output_is_a_clear_error(tmp_path):
    scene, sample = small_scene()
    blocker = tmp_path / "file"
    blocker.write_text("x")
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), ml.record.VTK(directory=str(blocker / "sub"))]
    with pytest.raises(ml.StateError, match="cannot create folder"):
        scene.run(steps=1)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), ml.record.CSV(path=str(blocker / "a.csv"))]
    with pytest.raises(ml.StateError, match="cannot open"):
        scene.run(steps=1)
    # The scene is intact and can go on.
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear()]
    scene.run(steps=1)


def test_bad_input_never_kills_the_interpreter():
    """A batch of bad calls in a subprocess: it must end normally (exit 0), not by a signal."""
    code = r"""
import mesolith as ml, math
bad = [lambda: ml.Scene(dt=float('nan')), lambda: ml.calibrate(1, 2, 3), lambda: ml.moduli(-1, 0),
       lambda: ml.Scene().bodies.add(pos=(0, 0), mass=-1), lambda: ml.Scene().interactions.bond(0, 1, Kr=1),
       lambda: ml.load.Stress(bodies=[[1, 2]]), lambda: ml.Scene().bodies.pos[5],
       lambda: ml.lattice.triangular(ml.Scene(), nx=3, ny=3)]
n = 0
for f in bad:
    try:
        f()
    except Exception:
        n += 1
print(n)
"""
    env = dict(os.environ)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "8"


@pytest.mark.parametrize("make", [lambda: ml.bond.Linear(every=3), lambda: ml.integrate.Verlet(every=2),
                                  lambda: ml.damping.Pairwise(every=2)])
def test_every_is_refused_where_it_cannot_apply(make):
    """Force, integrator and viscous engines act at every step; every != 1 would be silently
    ignored (force engines) or give wrong motion (integrator), so it is refused."""
    scene, sample = small_scene()
    e = make()
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear()] + [e] if e._type != "integrate.Verlet" else \
        [e, ml.bond.Linear()]
    with pytest.raises(ml.ParameterError, match=r"every = \d is out of range.*allowed every = 1"):
        scene.run(steps=1)


def test_central_bond_equals_linear_bond_without_shear_and_bending():
    """bond.Central is bond.Linear with Ks = Km = 0 (same forces to round-off, no torques), at a
    fraction of the cost; it reads the radial stiffness only."""
    forces = []
    for law in ("central", "linear"):
        scene = ml.Scene(dt=0.01)
        kw = dict(Kr=1000.0, Ks=0.0, Km=0.0) if law == "linear" else dict(Kr=1000.0, nu=0.2)
        sample = ml.lattice.triangular(scene, nx=12, ny=12, r0=4.0, **kw)
        rng = np.random.default_rng(2)
        scene.bodies.pos[:] += rng.uniform(-0.05, 0.05, scene.bodies.pos.shape)
        scene.bodies.theta[:] = rng.uniform(-0.1, 0.1, len(scene.bodies))
        scene.engines = [ml.integrate.Verlet(), ml.bond.Central() if law == "central" else ml.bond.Linear()]
        scene.compute_forces()
        forces.append((scene.bodies.force.copy(), scene.bodies.torque.copy(), scene.energy()["strain"]))
    (fc, tc, ec), (fl, tl, el) = forces
    assert np.allclose(fc, fl, rtol=0, atol=1e-9 * np.abs(fl).max())
    assert np.all(tc == 0.0) and np.allclose(tl, 0.0, atol=1e-9)
    assert ec == pytest.approx(el, rel=1e-12)


def test_link_parameters_are_a_material_table():
    """Kr ... Kt per link come from a table of materials: read-only arrays, set() validates and
    changes only the links named; a lattice has one material, heterogeneous values their own."""
    scene = ml.Scene(dt=0.01)
    smp = ml.lattice.triangular(scene, nx=6, ny=6, r0=4.0, Kr=1000.0, nu=0.2, eps_m=0.005)
    L = scene.interactions
    assert scene._s.material_count() == 1
    Fr0 = L.Fr0
    assert Fr0.shape == (len(L),) and (Fr0 == smp.strengths["Fr0"]).all()
    with pytest.raises(ValueError):
        Fr0[0] = 1.0  # read-only: the setter is interactions.set
    L.set("Fr0", [7.0, 8.0], ids=[3, 5])
    assert L.Fr0[3] == 7.0 and L.Fr0[5] == 8.0 and L.Fr0[4] == smp.strengths["Fr0"]
    assert scene._s.material_count() == 3
    with pytest.raises(ml.ParameterError, match="Fs0"):
        L.set("Fs0", -1.0, ids=[0])
    with pytest.raises(ml.ParameterError, match="Kr"):
        L.Kr = np.full(len(L), np.nan)
    assert (L.Kr == smp.Kr).all()  # nothing changed on error
    with pytest.raises(ml.ParameterError, match="link id"):
        L.set("Km", 1.0, ids=[len(L)])
    L.Ks = 0.0
    assert (L.Ks == 0.0).all() and (L.Kt == smp.Ks).all()  # Kt was resolved at bonding
    L.set("Fr0", smp.strengths["Fr0"], ids=[3, 5])
    assert scene._s.material_count() == 1  # unused materials are dropped
