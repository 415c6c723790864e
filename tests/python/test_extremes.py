"""Stability at the extremes (issue 6): parameters just outside their range, fracture strains
far below and far above the paper's, a loading rate a hundred times the paper's, a viscosity far
beyond the fixed point's threshold, bodies flying far from the sample, one body of the lattice
given a huge velocity, and what a blow-up leaves behind. doc/accuracy.md, section "Stability at
the extremes", has the measured numbers.

Common sample: the paper's lattice (m = 1, r0 = 4, Kr = 1000, nu = 0.2, eps_m = 0.0075, C = 0.5,
D = 1/6, outset rows) at 10 x 21 particles (220 bodies, 599 bonds) with the paper's engine list
(experiments.compression_engines: rough platens, eta = 0.6, fracture, friction, collider), so that
every test takes about a second or less. One OpenMP thread (results do not depend on it)."""
import math
import re
import time

import numpy as np
import pytest

import mesolith as ml
from mesolith import experiments as ex
from conftest import omp_threads

NX, NY = 10, 21
C_WAVE = None  # P-wave speed of the sample, set by wave_speed()


@pytest.fixture(autouse=True)
def _one_thread():
    with omp_threads(1):
        yield


def sample(eps_m=0.0075, dt=0.01, nx=NX, ny=NY, **kw):
    scene = ml.Scene(dt=dt)
    smp = ml.lattice.triangular(scene, nx=nx, ny=ny, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2, eps_m=eps_m, C=0.5,
                                rows="outset", **kw)
    return scene, smp


def compression(eps_m=0.0075, dt=0.01, rate=0.2, **kw):
    scene, smp = sample(eps_m=eps_m, dt=dt)
    scene.engines = ex.compression_engines(smp, rate=rate, **kw)
    return scene, smp


def velocity_compression(strain_rate, dt=0.01):
    """The paper's engine list with the stress ramps replaced by platens moving at +-v (top and
    bottom rows blocked in x and y): axial strain rate strain_rate."""
    scene, smp = sample(dt=dt)
    e = [x for x in ex.compression_engines(smp, rate=0.0)
         if type(x).__name__ != "Stress" and getattr(x, "label", "") != "platens"]
    v = 0.5 * strain_rate * np.ptp(scene.bodies.pos[:, 1])
    e[1:1] = [ml.load.Velocity(bodies=smp.top, velocity=(0.0, -v), label="top"),
              ml.load.Velocity(bodies=smp.bottom, velocity=(0.0, v), label="bottom")]
    scene.engines = e
    return scene, smp


def wave_speed(smp):
    """P-wave speed sqrt(E / (rho (1 - nu^2))) of the lattice (theory.md; measured within 0.1 %)."""
    rho = smp.mass / (0.5 * math.sqrt(3.0) * smp.r0 ** 2)
    return math.sqrt(smp.E / (rho * (1.0 - smp.nu ** 2)))


def closure(scene):
    e = scene.energy()
    return abs(e["balance"]) / e["boundary_work"]


def all_finite(scene):
    b = scene.bodies
    return bool(np.isfinite(b.pos).all() and np.isfinite(b.vel).all() and np.isfinite(b.omega).all()
                and np.isfinite(b.theta).all())


# ---- 1. Poisson's ratio just outside -1 < nu <= 1/3 --------------------------------------------

NU_MSG = r"nu = .* is out of range: allowed -1 < nu <= 1/3"


@pytest.mark.parametrize("nu", [-1.0, -1.0 - 1e-9, 1.0 / 3.0 + 1e-9, 0.5, math.nan, math.inf, -math.inf])
def test_nu_outside_the_range_is_a_parameter_error(nu):
    with pytest.raises(ml.ParameterError, match=NU_MSG):
        ml.calibrate(1000.0, nu, 4.0)
    with pytest.raises(ml.ParameterError, match=NU_MSG):
        ml.lattice.triangular(ml.Scene(), 3, 3, Kr=1000.0, nu=nu)
    with pytest.raises(ml.ParameterError, match=NU_MSG):
        ml.lattice.triangular(ml.Scene(), 3, 3, E=1000.0, nu=nu)
    with pytest.raises(ml.ParameterError, match=r"nu must be a float"):
        ml.calibrate(1000.0, "0.2x", 4.0)


def test_nu_at_the_ends_of_the_range_is_accepted():
    """nu = 1/3 gives Ks = 0 (alpha = 0); nu = -1 + 1e-9 a finite, huge Ks; both build a scene
    that steps (the blocked ends -1 and 1/3 + 1e-9 are refused above)."""
    assert ml.calibrate(1000.0, 1.0 / 3.0, 4.0).Ks == 0.0
    k = ml.calibrate(1000.0, -1.0 + 1e-9, 4.0)
    assert math.isfinite(k.Ks) and k.Ks > 1e9 * k.Kr
    scene = ml.Scene(dt=0.01)
    ml.lattice.triangular(scene, 3, 3, Kr=1000.0, nu=1.0 / 3.0)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear()]
    scene.run(steps=10)
    assert all_finite(scene)


def test_moduli_and_stiffness_outside_their_range():
    """The inverse (moduli) refuses Ks < 0 and NaN, naming Ks; the lattice builder's own checks
    name the parameter and the range (the message used to read 'allowed 0 <= < inf')."""
    for ks in (-1.0, math.nan, math.inf):
        with pytest.raises(ml.ParameterError, match=r"Ks = .* out of range: allowed 0 <= Ks < inf"):
            ml.moduli(1000.0, ks)
    with pytest.raises(ml.ParameterError, match=r"^Ks = -1.0 is out of range: allowed 0 <= Ks < inf$"):
        ml.lattice.triangular(ml.Scene(), 3, 3, Kr=1000.0, Ks=-1.0)
    with pytest.raises(ml.ParameterError, match=r"^eps_m = 0.0 is out of range: allowed 0 < eps_m < inf$"):
        ml.lattice.triangular(ml.Scene(), 3, 3, Kr=1000.0, nu=0.2, eps_m=0.0)


# ---- 2. eps_m very small and very large -------------------------------------------------------

def test_tiny_fracture_strain_breaks_at_once_and_stays_sane():
    """eps_m = 1e-8 (Fr0 = 4e-5, a millionth of the paper's): the first bonds break at step 3-9
    (the first load increments), 95 % of the 599 within t = 5 (the rest are compressed bonds
    with little shear: compression raises the strength, eq. 7). Nothing becomes NaN, every
    break is an event, the events' energies are the ledger's released energy, and the books
    close as dt^2 would have them: |balance| / work = 1.0e-2, 1.2e-3, 2.9e-4 at dt = 0.01,
    0.005, 0.0025 (limits 2e-2, 3e-3 and a factor > 4 from 0.01 to 0.0025)."""
    errs = {}
    for dt in (0.01, 0.005, 0.0025):
        scene, smp = compression(eps_m=1e-8, dt=dt)
        scene.run(steps=int(round(5.0 / dt)))
        assert all_finite(scene)
        ev = scene.events()
        kind = np.asarray(ev["kind"])
        brk = np.isin(kind, (0, 1))
        p = scene.published()
        assert brk.sum() == p["fracture.broken_tension"] + p["fracture.broken_shear"]
        assert np.asarray(ev["step"])[brk].min() <= 10
        assert brk.sum() >= 0.9 * len(smp.bonds)
        released = np.asarray(ev["energy"])[np.isin(kind, (0, 1, 2))].sum()
        assert released == pytest.approx(scene.energy()["released"], rel=1e-9)
        errs[dt] = closure(scene)
    assert errs[0.01] < 2e-2 and errs[0.005] < 3e-3, errs
    assert errs[0.0025] < errs[0.01] / 4, errs


@pytest.mark.parametrize("eps_m", [1.0, 10.0])
def test_huge_fracture_strain_is_the_elastic_run(eps_m):
    """eps_m = 1 or 10: nothing breaks, and the run is the elastic one bit for bit (the fracture,
    friction and collider engines do nothing while every bond is intact); the apparent modulus,
    applied stress over axial strain at t = 20, is the calibrated E within 3 % (measured
    +0.1 %: the boundary deficit of nx = 10 and the lag of the viscous quasi-static response
    roughly cancel here)."""
    scene, smp = compression(eps_m=eps_m)
    elastic, _ = sample(eps_m=None)
    elastic.engines = ex.compression_engines(_, fracture=False)
    for s in (scene, elastic):
        s.run(steps=2000)
    p = scene.published()
    assert p["fracture.broken_tension"] + p["fracture.broken_shear"] == 0
    assert (scene.interactions.state == 0).all() and len(scene.interactions) == len(smp.bonds)
    assert np.array_equal(scene.bodies.pos, elastic.bodies.pos)
    assert np.array_equal(scene.bodies.vel, elastic.bodies.vel)
    e_app = p["axial.stress"] / -p["strain.axial"]
    assert e_app == pytest.approx(smp.E, rel=0.03), (e_app, smp.E)
    assert closure(scene) < 1e-6


# ---- 3. a loading rate 100 times the paper's ---------------------------------------------------

@pytest.mark.parametrize("mode", ["stress", "velocity"])
def test_hundred_times_the_loading_rate_stays_bounded(mode):
    """load.Stress at 20 t instead of 0.2 t, or platens (load.Velocity) at 100 x the paper's
    elastic strain rate (0.2 / E): the run to failure (half the peak, or 5 % strain) stays
    finite, breaks bonds, closes its books within 2 % of the work (measured 3e-4 stress, 4e-3
    velocity; the paper's rate 5e-4, 1e-2), and its peak is above the quasi-static one but
    within 30 % of it (measured 34.5 vs 32.2 and 30.3 vs 26.9: rate strengthening)."""
    peaks = {}
    for factor in (1.0, 100.0):
        if mode == "stress":
            scene, _ = compression(rate=0.2 * factor)
        else:
            scene, smp = sample()
            scene, _ = velocity_compression(factor * 0.2 / smp.E)
        r = ex.run_to_failure(scene, t_max=400.0 / factor)
        assert all_finite(scene)
        assert r["stop"] != "t_max", r["stop"]
        assert closure(scene) < 2e-2
        p = scene.published()
        assert p["fracture.broken_tension"] + p["fracture.broken_shear"] > 100
        peaks[factor] = r["peak_axial_stress"]
    assert 1.0 < peaks[100.0] / peaks[1.0] < 1.3, peaks


def test_hundred_times_the_stress_rate_long_after_failure():
    """Past failure the stress ramp (20 t) keeps driving the crushed sample to t = 30 (sigma =
    600, 18 x the strength): the books stay within 10 % of the work (measured 4.1e-2: contacts
    start with the overlap of one step) and no body runs away faster than 100 (measured 45).
    Before the re-anchoring of rolling contacts (friction.States) a locked contact between two
    counter-rotating bodies wrapped its angle at pi and its spring gained 0.5 Kt (2 pi a)^2 =
    2.6e4 from nothing: balance 1.3 x the work, platen bodies driven off at 3e4."""
    scene, _ = compression(rate=20.0)
    scene.run(steps=3000)
    assert all_finite(scene)
    assert closure(scene) < 0.1
    assert np.abs(scene.bodies.vel).max() < 100.0


def test_rolling_locked_contact_keeps_its_spring():
    """Two touching discs (radius 2, overlap 0.01) locked (rule h), turned in opposite senses at
    omega = +-1 for two turns: they roll on each other, ds = 0 throughout, so the static spring
    carries no force and nothing slips. Each psi passes pi twice; friction.States re-anchors
    the contact at |psi| > pi/2 (8 times here) keeping ds."""
    s = ml.Scene(dt=0.01)
    s.bodies.add((0.0, 0.0), mass=1.0, radius=2.0)
    s.bodies.add((3.99, 0.0), mass=1.0, radius=2.0)
    s.interactions.contact(0, 1, Kr=1000.0, Ks=1000.0 / 3, mu_s=0.6, mu_d=0.5)
    spring = []

    class Rec(ml.PyEngine):
        role = "output"

        def action(self, sc):
            spring.append(sc.energy()["strain_friction_spring"])

    s.engines = [ml.integrate.Verlet(), ml.load.Velocity(bodies=[0], omega=1.0, dofs="xyt"),
                 ml.load.Velocity(bodies=[1], omega=-1.0, dofs="xyt"), ml.friction.Coulomb(),
                 ml.friction.States(), Rec()]
    s.run(steps=int(4 * math.pi / 0.01))
    assert s.interactions.state[0] == 2  # still locked
    assert not np.isin(np.asarray(s.events()["kind"]), (2,)).any()  # no slip onset
    assert max(spring) < 1e-20
    assert s.published()["friction.reanchors"] >= 7


# ---- 4. eta dt / m far beyond the fixed point's threshold (2/9) ---------------------------------

@pytest.mark.parametrize("x", [1e3, 1e6])
def test_viscosity_far_beyond_the_fixed_point_threshold(x):
    """eta dt/m = 1e3 and 1e6 (4500 and 4.5e6 x the threshold 2/9; test_viscosity_energy covers
    1 and 10): 'auto' solves by CG (50 and 75 iterations at step 300), the sample stays finite
    and nearly frozen, the books close within 1e-5 of the work (measured 8e-6, 3e-7);
    'fixed_point' raises InstabilityError at step 1 naming the bound and the remedy."""
    scene, _ = compression(eta=x / 0.01)
    scene.run(steps=300)
    p = scene.published()
    assert p["damping.Pairwise.solver"] == 1.0 and p["damping.Pairwise.iterations"] < 200
    assert all_finite(scene) and np.abs(scene.bodies.vel).max() < 1e-3
    assert closure(scene) < 1e-5
    fp, _ = compression(eta=x / 0.01)
    fp.engine("damping.Pairwise").solver = "fixed_point"
    with pytest.raises(ml.InstabilityError, match=r"diverges at step 1 .*solver = 'auto' or 'cg'"):
        fp.run(steps=5)


# ---- 5. bodies flying far from the sample -----------------------------------------------------

@pytest.mark.parametrize("far", [1e3, 1e6, 1e12])
def test_body_flying_far_from_the_sample(far):
    """A side body with all its bonds broken is put `far` sample heights away and sent further
    at `far` heights per unit time. contact.Grid then keeps only the occupied cells: the grid
    stays within 4 nb + 1024 cells (before: the dense grid grew as sqrt(distance), 4e7 cells and
    1.2 GB at 1e12), the step costs what it costs without the flyer (checked loosely: 200 steps
    in under 2 s; measured 7 ms), the flyer moves ballistically and the sample is unaffected."""
    def flyer(dist):
        scene, smp = compression()
        side = np.setdiff1d(smp.left, np.concatenate([smp.top, smp.bottom]))
        c = int(side[len(side) // 2])
        for k in np.flatnonzero((scene.interactions.i == c) | (scene.interactions.j == c)):
            scene.interactions.set_state(int(k), 3)
        H = np.ptp(scene.bodies.pos[:, 1])
        scene.bodies.pos[c] += (dist * H, 0.0)
        scene.bodies.vel[c] = (dist * H, 0.0)
        return scene, c, scene.bodies.pos[c].copy(), dist * H

    scene, c, p0, v = flyer(far)
    ref, _, _, _ = flyer(20.0)  # the same flyer, out of reach of the sample but nearer
    t0 = time.perf_counter()
    scene.run(steps=200)
    wall = time.perf_counter() - t0
    ref.run(steps=200)
    assert all_finite(scene)
    assert wall < 2.0
    nb = len(scene.bodies)
    assert 0 < scene.published()["contact.grid_cells"] <= 4 * nb + 1024
    assert scene.bodies.pos[c, 0] == pytest.approx(p0[0] + v * 2.0, rel=1e-9)
    others = np.arange(nb) != c
    assert np.array_equal(scene.bodies.pos[others], ref.bodies.pos[others])


def test_non_finite_position_is_reported_not_crashed():
    """A position set to inf by hand: integrate.Verlet raises InstabilityError naming the body
    at the next step (the collider would otherwise index its grid with inf); a collider run
    alone (no integrator before it) reports the body itself."""
    scene, smp = compression(eps_m=1e-8)
    scene.run(steps=20)  # broken links: the collider searches
    scene.bodies.pos[7] = (math.inf, 0.0)
    with pytest.raises(ml.InstabilityError, match=r"step \d+ .*body 7 .*non-finite"):
        scene.run(steps=1)
    alone, _ = compression(eps_m=1e-8)
    alone.run(steps=20)
    alone.engines = [ml.contact.Grid()]
    alone.bodies.pos[5] = (0.0, math.nan)
    with pytest.raises(ml.InstabilityError, match=r"contact.Grid: at step \d+ body 5 is at \(0, nan\)"):
        alone.run(steps=1)


# ---- 6. one body of the lattice given a huge velocity ------------------------------------------

def test_huge_velocity_on_one_body_breaks_its_bonds():
    """One interior body of the 10 x 10 breakable lattice gets 1000 x the P-wave speed (1.4e5):
    in its first step it moves 350 r0 and its six bonds break; the neighbours it yanks (by
    F dt / 2m = 50 x the wave speed) break theirs, and the whole lattice shatters (all 275 bonds
    by step 500). Everything stays finite, and the energy books stay within 20 % of the kick
    energy (measured 10 %: the bonds act during the one step of 350 r0 before they are found
    broken, an O(v dt / r0) error of detecting breaks at step ends)."""
    scene, smp = sample(nx=10, ny=10)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), ml.friction.Coulomb(), ml.fracture.Combined(),
                     ml.contact.Grid(), ml.friction.States()]
    k = 44
    v = 1e3 * wave_speed(smp)
    scene.bodies.vel[k] = (v, 0.3 * v)
    e0 = scene.energy()["total"]
    scene.run(steps=500)
    assert all_finite(scene)
    L = scene.interactions
    mine = (L.i == k) | (L.j == k)
    assert (L.state[mine] != 0).all()
    assert abs(scene.energy()["balance"] - e0) < 0.2 * e0


@pytest.mark.parametrize("factor", [10.0, 1e3])
def test_huge_velocity_on_an_unbreakable_lattice(factor):
    """Without strengths (eps_m = None) the bonds must hold a body sent at 10 or 1000 x the wave
    speed: strains of order 1 and more, where the linear bond law wraps its angles. Either the
    run stays finite (1000 x: the body drags the lattice along, energy within 50 % of the kick;
    measured 17 %) or integrate.Verlet raises InstabilityError naming the step, the body and a
    dt to try (10 x: at step 200, the books grew by 1.5 x the kick energy); never NaN."""
    scene, smp = sample(nx=10, ny=10, eps_m=None)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear()]
    v = factor * wave_speed(smp)
    scene.bodies.vel[44] = (v, 0.3 * v)
    e0 = scene.energy()["total"]
    try:
        scene.run(steps=1000)
    except ml.InstabilityError as err:
        assert re.search(r"step \d+ .*body \d+ .*try dt = 0.005", str(err)), str(err)
    else:
        assert abs(scene.energy()["balance"] - e0) < 0.5 * e0
    assert np.isfinite(scene.bodies.pos).all()


# ---- 7. a blow-up: the error and the state it leaves ------------------------------------------

def perturbed(nx=10, ny=10, seed=0, amp=1e-3):
    scene = ml.Scene(dt=0.01)
    ml.lattice.triangular(scene, nx=nx, ny=ny, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2)
    rng = np.random.default_rng(seed)
    scene.bodies.pos[:] += rng.uniform(-amp, amp, scene.bodies.pos.shape)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear()]
    return scene


def test_blow_up_names_step_body_and_dt_and_leaves_a_usable_scene():
    """At 1.05 dt_crit the energy check of integrate.Verlet raises InstabilityError naming the
    step (= scene.step afterwards), the body with the largest kinetic energy and a dt to try
    (dt/2). The state it leaves is finite and readable (positions, energies, events), and the
    run can go on from it at a stable dt: the check then measures growth from the new state
    (it used to keep the old reference and raise again at once)."""
    scene = perturbed(amp=1e-8)
    # Perturbations of 1e-8 r0, checked every 10 steps: the unstable mode (x 1.9 per step) is
    # caught at step 20 while it is still small, so that a continued run is meaningful (from the
    # 1e-3 perturbation of test_stability it reaches amplitudes of order r0 by then).
    scene.engines = [ml.integrate.Verlet(energy_check_every=10), ml.bond.Linear()]
    dtc = ml.critical_dt(scene)
    scene.dt = 1.05 * dtc
    with pytest.raises(ml.InstabilityError) as err:
        scene.run(steps=20000)
    msg = str(err.value)
    m = re.search(r"energy blow-up at step (\d+) .*body (\d+) has the largest kinetic energy .*try dt = ([0-9.e+-]+)",
                  msg)
    assert m, msg
    assert int(m.group(1)) == scene.step
    body = int(m.group(2))
    ke = scene.bodies.mass * (scene.bodies.vel ** 2).sum(1) + scene.bodies.inertia * scene.bodies.omega ** 2
    assert body == int(np.argmax(ke))
    assert float(m.group(3)) == pytest.approx(0.5 * scene.dt, rel=1e-5)
    assert all_finite(scene)
    e = scene.energy()
    assert all(math.isfinite(v) for v in e.values())
    saved = scene.bodies.pos.copy()  # the last good state can be kept
    assert np.isfinite(saved).all()
    e_err = e["total"]
    scene.dt = 0.5 * dtc
    scene.run(steps=2000)  # no InstabilityError from the stale reference
    assert all_finite(scene)
    assert scene.energy()["total"] < 1.5 * e_err  # bounded at the stable step


def test_nan_velocity_names_the_body_and_dt():
    """A NaN velocity (a body the user corrupted, or an overflow) is caught at the next step:
    InstabilityError with the step, the body and 'try dt = dt/2'; the positions stay finite
    (the check runs before the NaN reaches them)."""
    scene = perturbed()
    scene.run(steps=10)
    scene.bodies.vel[17] = (math.nan, 0.0)
    with pytest.raises(ml.InstabilityError, match=r"at step 11 .*body 17 has a non-finite velocity.*try dt = 0.005"):
        scene.run(steps=5)
    assert scene.step == 11
    assert np.isfinite(np.delete(scene.bodies.pos, 17, axis=0)).all()
