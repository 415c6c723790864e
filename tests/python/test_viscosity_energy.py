"""Viscosity (Wang et al. 2000, eq. 11 and the iteration scheme that follows it) and the energy
books of a whole fracture run. doc/model-verification.md lists these tests with their measured
numbers; scripts/energy_balance.py measures the closure error against dt.

The samples use the paper's uniaxial test: 25 x 51 particles, m = 1, r0 = 4, Kr = 1000,
nu = 0.2, dt = 0.01, eta = 0.6, sigma = 0.2 t on the top and bottom rows, and the strengths
eps_m = 0.0075, C = 0.5, D = 1/6 of criterion (7).

Implicit update. With h = dt/2, the second half kick of eq. 10 with the viscous force of eq. 11
at t + dt is the linear system (M + h C) v = M v_half + h F, C the damping matrix (for eq. 11:
eta times the graph Laplacian L of the linked pairs, on the translations). The paper's
fixed-point iteration v <- v_half + h M^-1 (F - C v) has the iteration matrix h M^-1 C, of
spectral radius (dt/2)(eta/m) lambda_max(L); lambda_max = 9 on the infinite triangular lattice,
so it converges while eta dt/m < 2/9.
"""
import math

import numpy as np
import pytest

import mesolith as ml

PAPER = dict(r0=4.0, mass=1.0, Kr=1000.0, nu=0.2, eps_m=0.0075, C=0.5, D=1.0 / 6.0)


def fracture_scene(nx=25, ny=51, dt=0.01, damping=None, recorders=()):
    """The paper's uniaxial compression test with the full engine list of a fracture run."""
    scene = ml.Scene(dt=dt)
    s = ml.lattice.triangular(scene, nx=nx, ny=ny, **PAPER)
    damping = ml.damping.Pairwise(eta=0.6) if damping is None else damping
    scene.engines = [
        ml.integrate.Verlet(), ml.bond.Linear(), ml.friction.Coulomb(),
        ml.load.Stress(bodies=s.top, direction=(0, -1), rate=0.2, label="axial"),
        ml.load.Stress(bodies=s.bottom, direction=(0, 1), rate=0.2),
        damping, ml.fracture.Combined(), ml.contact.Grid(), ml.friction.States(),
        ml.record.SampleStrain(top=s.top, bottom=s.bottom),
    ] + list(recorders)
    return scene, s


class SolverLog(ml.PyEngine):
    """Records, after every step, the iterations and the solver (0 fixed point, 1 CG) that the
    viscous engine published, and the largest kinetic energy seen."""
    role = "output"

    def __init__(self, label="damping.Pairwise"):
        super().__init__()
        self.name = label
        self.iterations, self.solver = [], []
        self.max_kinetic = 0.0

    def action(self, scene):
        p = scene.published()
        self.iterations.append(int(p[self.name + ".iterations"]))
        self.solver.append(int(p[self.name + ".solver"]))
        self.max_kinetic = max(self.max_kinetic, scene.energy()["kinetic"])


def broken(scene):
    p = scene.published()
    return int(p.get("fracture.broken_tension", 0) + p.get("fracture.broken_shear", 0))


# ---- 1. viscosity: the paper's fixed-point iteration ---------------------------------------

def test_paper_parameters_converge_in_three_to_four_iterations(single_thread):
    # eta dt/m = 0.006: contraction factor 4.5 eta dt/m = 0.027 per iteration at worst.
    log = SolverLog()
    scene, _ = fracture_scene(recorders=[log])
    scene.run(steps=1500)  # the elastic part of the loading (the first bond breaks at t = 45.1)
    assert broken(scene) == 0
    assert set(log.solver) == {0}, "eta dt/m = 0.006 is far below the threshold: the fixed point must be used"
    counts = {k: log.iterations.count(k) for k in set(log.iterations)}
    assert set(counts) <= {3, 4}, counts  # the paper: "three to four iterations were adequate"
    assert np.median(log.iterations) == 3, counts


def test_iterations_grow_by_one_per_factor_100_in_tolerance(single_thread):
    # Each iteration shrinks the change of the velocities by about 100 here, so the count at
    # tolerance tol is about log10(1/tol)/2 (2, 3, 4, 5 for 1e-4 ... 1e-10; 3 at the default).
    medians = []
    for tol in (1e-4, 1e-6, 1e-8, 1e-10):
        log = SolverLog()
        scene, _ = fracture_scene(damping=ml.damping.Pairwise(eta=0.6, tolerance=tol), recorders=[log])
        scene.run(steps=500)
        assert set(log.solver) == {0}
        medians.append(np.median(log.iterations))
    assert medians == [2, 3, 4, 5], medians
    assert ml.damping.Pairwise().tolerance == 1e-6  # the default the paper count refers to


def laplacian_lambda_max(scene):
    """Largest eigenvalue of the graph Laplacian of the scene's links."""
    n = len(scene.bodies)
    i, j = np.asarray(scene.interactions.i), np.asarray(scene.interactions.j)
    L = np.zeros((n, n))
    np.add.at(L, (i, i), 1.0)
    np.add.at(L, (j, j), 1.0)
    np.add.at(L, (i, j), -1.0)
    np.add.at(L, (j, i), -1.0)
    return float(np.linalg.eigvalsh(L)[-1])


def fixed_point_converges(x, nx=25, ny=51, dt=0.01):
    """One implicit step of a lattice with random velocities at eta dt/m = x, with the paper's
    iteration only and no practical iteration limit: True if it converges, False if it diverges."""
    scene = ml.Scene(dt=dt)
    ml.lattice.triangular(scene, nx=nx, ny=ny, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2)
    scene.bodies.vel[:] = np.random.default_rng(7).normal(size=(len(scene.bodies), 2))
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(),
                     ml.damping.Pairwise(eta=x / dt, solver="fixed_point", max_iter=10 ** 6)]
    try:
        scene.run(steps=1)
    except ml.InstabilityError as e:
        assert "diverges" in str(e), str(e)  # not the iteration limit
        return False
    return True


def test_fixed_point_diverges_above_two_over_lambda_max():
    scene = ml.Scene()
    ml.lattice.triangular(scene, nx=25, ny=51, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2)
    lam = laplacian_lambda_max(scene)
    assert 8.95 < lam < 9.0  # 8.984 on 25 x 51: just below the infinite lattice's 9
    theory = 2.0 / lam  # 0.2226; 2/9 = 0.2222
    # Bisection for the threshold in eta dt/m (m = 1).
    lo, hi = 0.15, 0.30
    assert fixed_point_converges(lo) and not fixed_point_converges(hi)
    while hi - lo > 2e-4:
        mid = 0.5 * (lo + hi)
        if fixed_point_converges(mid):
            lo = mid
        else:
            hi = mid
    measured = 0.5 * (lo + hi)
    assert abs(measured - theory) < 1e-3 * theory, (measured, theory)
    assert abs(measured - 2.0 / 9.0) < 5e-3 * (2.0 / 9.0), measured


@pytest.mark.parametrize("x", [1.0, 10.0])
def test_auto_switches_to_cg_beyond_the_threshold_and_stays_bounded(x, single_thread):
    log = SolverLog()
    scene, _ = fracture_scene(damping=ml.damping.Pairwise(eta=x * PAPER["mass"] / 0.01), recorders=[log])
    ref_log = SolverLog()
    ref, _ = fracture_scene(recorders=[ref_log])
    for sc in (scene, ref):
        sc.run(steps=1000)
    assert set(log.solver) == {1}, "auto must switch to conjugate gradients at eta dt/m = %g" % x
    assert max(log.iterations) < 100  # converged, below max_iter (13-16 at x = 1, 41-45 at x = 10)
    assert np.isfinite(scene.bodies.pos).all() and np.isfinite(scene.bodies.vel).all()
    # Bounded: a stronger viscosity only slows the quasi-static response down (at t = 10 the
    # axial strain lags the eta = 0.6 run's by 2 % at x = 1 and by 15 % at x = 10).
    assert log.max_kinetic <= ref_log.max_kinetic
    strain, strain_ref = scene.published()["strain.axial"], ref.published()["strain.axial"]
    assert 0.75 < strain / strain_ref < 1.0, (strain, strain_ref)
    e = scene.energy()
    assert abs(e["balance"]) < 1e-5 * e["boundary_work"], e


@pytest.mark.parametrize("x", [1.0, 10.0])
def test_fixed_point_beyond_the_threshold_raises(x):
    scene, _ = fracture_scene(damping=ml.damping.Pairwise(eta=x / 0.01, solver="fixed_point"))
    with pytest.raises(ml.InstabilityError) as err:
        scene.run(steps=5)
    msg = str(err.value)
    assert msg.startswith("damping.Pairwise: the fixed-point iteration")
    assert "diverges at step 1" in msg
    assert "2/9" in msg and "solver = 'auto' or 'cg'" in msg
    assert "Gershgorin bound is %g here" % (6 * x) in msg  # (dt/2) 2 eta deg / m, deg = 6


# ---- 1. viscosity: the implicit solution and what the damping matrix acts on ---------------

def three_bodies(dt, viscous):
    """A bonded triangle of the paper's lattice, perturbed, with random velocities and spins."""
    scene = ml.Scene(dt=dt)
    r0 = 4.0
    b = scene.bodies
    pts = [(0.0, 0.0), (r0, 0.0), (0.5 * r0, 0.5 * math.sqrt(3) * r0)]
    ids = [b.add(p, mass=m, radius=0.5 * r0, inertia=m * r0 * r0 / 8) for p, m in zip(pts, (1.0, 1.5, 0.7))]
    Ks, Km = 1000.0 / 3, 2133.3
    for i, j in ((0, 1), (1, 2), (2, 0)):
        scene.interactions.bond(ids[i], ids[j], Kr=1000.0, Ks=Ks, Km=Km)
    rng = np.random.default_rng(3)
    b.pos[:] += rng.uniform(-0.05, 0.05, size=(3, 2))
    b.vel[:] = rng.normal(size=(3, 2))
    b.omega[:] = rng.normal(size=3)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), viscous]
    return scene


def generalized(scene, what):
    """(N*3,) vector per body (x, y, spin) of velocities ('v'), forces ('f') or masses ('m')."""
    b = scene.bodies
    if what == "v":
        cols = (b.vel[:, 0], b.vel[:, 1], b.omega)
    elif what == "f":
        cols = (b.force[:, 0], b.force[:, 1], b.torque)
    else:
        cols = (b.mass, b.mass, b.inertia)
    return np.stack([np.array(c, dtype=float) for c in cols], axis=1).ravel()


def damping_matrix(scene, kind, eta, eta_n=None, eta_t=None):
    """C written by hand from the current positions: eq. 11 (kind 'pairwise': eta on the
    relative translational velocity of each linked pair) or the contact-point viscosity (kind
    'contact': eta_n Vn^2/2 + eta_t Vt^2/2 with Vn = (v_j - v_i).n and
    Vt = (a_i + a_j)/r (v_j - v_i).t - a_i omega_i - a_j omega_j)."""
    b, L = scene.bodies, scene.interactions
    n = len(b)
    C = np.zeros((3 * n, 3 * n))
    for k in range(len(L)):
        i, j = int(L.i[k]), int(L.j[k])
        if kind == "pairwise":
            for c in (0, 1):
                a = np.zeros(3 * n)
                a[3 * i + c], a[3 * j + c] = 1.0, -1.0
                C += eta * np.outer(a, a)
            continue
        d = b.pos[j] - b.pos[i]
        r = math.hypot(*d)
        nv = d / r
        t = np.array([-nv[1], nv[0]])
        ai, aj = float(L.arm_i[k]), float(L.arm_j[k])
        g = (ai + aj) / r
        an, at = np.zeros(3 * n), np.zeros(3 * n)
        an[3 * i:3 * i + 2], an[3 * j:3 * j + 2] = -nv, nv
        at[3 * i:3 * i + 2], at[3 * j:3 * j + 2] = -g * t, g * t
        at[3 * i + 2], at[3 * j + 2] = -ai, -aj
        C += eta_n * np.outer(an, an) + eta_t * np.outer(at, at)
    return C


@pytest.mark.parametrize("solver", ["fixed_point", "cg"])
@pytest.mark.parametrize("kind", ["pairwise", "contact"])
def test_implicit_velocities_solve_M_plus_hC(kind, solver):
    dt, eta = 0.01, 5.0  # eta dt/m = 0.05 (0.07 for the lightest body): the fixed point converges
    h = 0.5 * dt
    if kind == "pairwise":
        visc = ml.damping.Pairwise(eta=eta, solver=solver, tolerance=1e-14, max_iter=1000)
        kw = {}
    else:
        visc = ml.damping.ContactPoint(eta_n=eta, eta_t=0.6 * eta, solver=solver, tolerance=1e-14, max_iter=1000)
        kw = dict(eta_n=eta, eta_t=0.6 * eta)
    scene = three_bodies(dt, visc)
    scene.run(steps=20)
    M = generalized(scene, "m")
    v0, G0 = generalized(scene, "v"), generalized(scene, "f")  # G0: all forces of the step, viscous included
    scene.run(steps=1)
    v1, G1 = generalized(scene, "v"), generalized(scene, "f")
    # F: the forces without viscosity at the new positions, from the elastic engine alone.
    engines = scene.engines
    scene.engines = [engines[0], engines[1]]
    scene.compute_forces()
    F = generalized(scene, "f")
    scene.engines = engines
    C = damping_matrix(scene, kind, eta, **kw)
    v_half = v0 + h * G0 / M
    lhs = M * v1 + h * C @ v1
    rhs = M * v_half + h * F
    scale = np.abs(M * v_half).max() + h * np.abs(F).max()
    assert np.abs(lhs - rhs).max() < 1e-11 * scale, np.abs(lhs - rhs).max() / scale
    # The engine leaves F - C v in the body forces: the viscous force of the velocities it solved.
    assert np.abs(G1 - (F - C @ v1)).max() < 1e-10 * np.abs(F).max()
    # The published solver is the one asked for.
    assert scene.published()[("damping.Pairwise" if kind == "pairwise" else "damping.ContactPoint") + ".solver"] \
        == (0 if solver == "fixed_point" else 1)


def bonded_pair(viscous, Kr=1000.0):
    """Two particles of the paper's lattice bonded at rest length (Kr = 0: a link that carries no
    elastic force)."""
    scene = ml.Scene(dt=0.01)
    r0 = 4.0
    a = scene.bodies.add((0.0, 0.0), mass=1.0, radius=0.5 * r0, inertia=r0 * r0 / 8)
    b = scene.bodies.add((r0, 0.0), mass=1.0, radius=0.5 * r0, inertia=r0 * r0 / 8)
    scene.interactions.bond(a, b, Kr=Kr, Ks=Kr / 3, Km=2133.3 * Kr / 1000.0)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), viscous]
    return scene


def rigid_rotation(scene, w):
    """Velocities and spins of a rigid rotation of the pair at angular velocity w."""
    b = scene.bodies
    c = b.pos.mean(axis=0)
    rel = b.pos - c
    b.vel[:] = w * np.stack([-rel[:, 1], rel[:, 0]], axis=1)
    b.omega[:] = w


@pytest.mark.parametrize("name", ["pairwise", "contact"])
def test_eq11_damps_a_rigid_rotation_and_contact_point_does_not(name):
    visc = ml.damping.Pairwise(eta=0.6) if name == "pairwise" else ml.damping.ContactPoint(eta_n=0.6, eta_t=0.6)
    scene = bonded_pair(visc)
    w = 0.5
    rigid_rotation(scene, w)
    scene.compute_forces()  # at rest length: the bond carries nothing, so this is the viscous force
    f, tq = np.array(scene.bodies.force), np.array(scene.bodies.torque)
    rel_v = 4.0 * w  # |V_i - V_j|
    if name == "pairwise":
        v = np.array(scene.bodies.vel)
        assert np.allclose(f[0], -0.6 * (v[0] - v[1]), rtol=1e-14, atol=1e-14)  # eq. 11
        assert np.abs(f[0]).max() == pytest.approx(0.6 * rel_v)
        assert np.all(tq == 0.0)
    else:
        assert np.abs(f).max() < 1e-13 * 0.6 * rel_v and np.abs(tq).max() < 1e-13 * 0.6 * rel_v * 4
    # Dynamics: 20 time units of rotation (the bond keeps the pair rigid up to its stretch).
    ke0 = scene.energy()["kinetic"]
    scene.run(steps=2000)
    e = scene.energy()
    if name == "pairwise":
        assert e["dissipated_viscous"] > 0.5 * ke0  # the rotation decays: a rigid motion is damped
        assert e["kinetic"] < 0.5 * ke0
    else:
        # Only the small centrifugal stretch of the bond is damped.
        assert e["dissipated_viscous"] < 1e-3 * ke0
        assert e["kinetic"] > 0.99 * ke0
    # The books close up to the O((w dt)^2) = 2.5e-5 energy error of velocity Verlet on the
    # rotating bond (the balance starts at ke0: nothing else is booked at t = 0).
    assert abs(e["balance"] - ke0) < 1e-4 * ke0, (e["balance"], ke0)


@pytest.mark.parametrize("name", ["pairwise", "contact"])
def test_contact_point_damps_relative_spin_and_eq11_does_not(name):
    # Centres at rest, both particles spinning in the same sense: a spin that no rotation of the
    # pair matches, so the contact points slide on each other at Vt = -(a_i + a_j) omega.
    visc = ml.damping.Pairwise(eta=0.6) if name == "pairwise" else ml.damping.ContactPoint(eta_n=0.6, eta_t=0.6)
    scene = bonded_pair(visc, Kr=0.0)  # the link carries no elastic force: only viscosity acts
    b = scene.bodies
    I = b.inertia[0]
    # Counter-rotation (rolling, omega_i = -omega_j with equal arms) has Vn = Vt = 0: neither
    # engine acts on it (no viscous counterpart of the bending moment).
    b.omega[:] = (1.0, -1.0)
    scene.compute_forces()
    assert np.abs(b.force).max() < 1e-14 and np.abs(b.torque).max() < 1e-14
    b.omega[:] = (1.0, 1.0)
    scene.compute_forces()
    ke0 = scene.energy()["kinetic"]
    assert ke0 == pytest.approx(I)
    if name == "contact":
        # Torques -eta_t Vt a on both spins, Vt = -(a_i + a_j) omega = -4.
        assert np.allclose(b.torque, -0.6 * 4.0 * 2.0, rtol=1e-14)
    scene.run(steps=200)  # 2 time units
    e = scene.energy()
    if name == "pairwise":
        assert list(b.omega) == [1.0, 1.0]  # eq. 11 acts on translations only: the spins are untouched
        assert np.all(b.vel == 0.0) and e["dissipated"] == 0.0
    else:
        assert e["dissipated_viscous"] > 0.6 * ke0  # measured 0.69
        assert np.abs(b.omega).max() < 0.4
    # Either way, the viscous forces are internal: momentum and angular momentum are conserved.
    m = np.array(b.mass)
    P = (m[:, None] * b.vel).sum(axis=0)
    Lz = (m * (b.pos[:, 0] * b.vel[:, 1] - b.pos[:, 1] * b.vel[:, 0])).sum() + (b.inertia * b.omega).sum()
    assert np.abs(P).max() < 1e-13 and abs(Lz - 2.0 * I) < 1e-13 * I


# ---- 2. energy books over a fracture run ----------------------------------------------------

def run_past_peak(scene, factor=1.5, t_max_after=5.0):
    """Runs the uniaxial test to the first break (the failure stress of the sample under the
    rising stress), then on until the axial strain reaches `factor` times the strain at the
    first break (or t_max_after later). Returns (strain, time) at the first break."""
    scene.run(until=lambda sc: broken(sc) > 0, check_every=1, max_steps=int(60 / scene.dt))
    assert broken(scene) > 0
    e_peak, t_peak = scene.published()["strain.axial"], scene.time
    scene.run(until=lambda sc: sc.published()["strain.axial"] < factor * e_peak or sc.time > t_peak + t_max_after,
              check_every=1)
    return e_peak, t_peak


def test_energy_books_close_over_a_fracture_run(single_thread):
    # dt/4 on the paper's full sample (about 18,500 steps).
    scene, _ = fracture_scene(dt=0.0025)
    scene.run(until=lambda sc: broken(sc) > 0, check_every=1, max_steps=int(60 / scene.dt))
    e = scene.energy()
    # Elastic and viscous part: the books close to round-off (trapezoidal work, exact for the
    # linear bond law, velocity-Verlet's telescoping kick terms).
    assert abs(e["balance"]) < 1e-7 * e["boundary_work"], e
    e_peak = scene.published()["strain.axial"]
    t_peak = scene.time
    assert 44 < t_peak < 46 and -0.0075 < e_peak < -0.006  # t = 45.14, strain -0.00666
    scene.run(until=lambda sc: sc.published()["strain.axial"] < 1.5 * e_peak or sc.time > t_peak + 5, check_every=1)
    assert scene.published()["strain.axial"] < 1.5 * e_peak, "the sample did not fail within 5 time units"
    e = scene.energy()
    p = scene.published()
    # It did break, in both modes, with friction at work.
    assert p["fracture.broken_tension"] >= 10 and p["fracture.broken_shear"] >= 5, p
    assert e["released"] > 1 and e["dissipated_friction"] > 1 and e["dissipated_viscous"] > 10, e
    assert p["friction.slips"] > 0 and p["friction.touches"] > 0
    # work of the boundaries = kinetic + strain + dissipated + released, to 1 %.
    closure = abs(e["balance"]) / e["boundary_work"]
    assert closure < 1e-2, (closure, e)
    assert e["kinetic"] > 0.2 * e["boundary_work"]  # the sample is collapsing: a dynamic check
