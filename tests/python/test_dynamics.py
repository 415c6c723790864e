"""Dynamics of the lattice (Wang et al. 2000, eqs. 1-10): conservation laws of the integrator,
its order of accuracy, the long-wavelength P-wave speed against the continuum of eq. 2, and
bitwise determinism. doc/verification.md lists these tests with their measured numbers.

All scenes use the paper's parameters (m = 1, r0 = 4, Kr = 1000, nu = 0.2, hence Ks = Kr/3,
Km = sqrt(3) r0^2 E / 18, I = m r0^2 / 8) and, unless a test varies it, dt = 0.01. The long
single-scene runs use one OpenMP thread (fixture single_thread, conftest.py) only to keep the
wall time low on a small shared machine; the last test shows that the bits do not depend on
the thread count.
"""
import hashlib
import math
import os
import subprocess
import sys

import numpy as np
import pytest

import mesolith as ml

SQRT3 = math.sqrt(3.0)
EPS = np.finfo(float).eps
HERE = os.path.dirname(os.path.abspath(__file__))


def paper_scene(nx, ny, dt=0.01):
    """A scene with an unbreakable nx x ny block of the paper's lattice, no engines yet."""
    scene = ml.Scene(dt=dt)
    sample = ml.lattice.triangular(scene, nx=nx, ny=ny, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2)
    return scene, sample


def perturb(scene, sample, seed, displacement=1e-2, velocity=0.0, spin=0.0):
    """Seeded random perturbation: displacements uniform in +-displacement*r0 per component,
    velocities and spins normal with standard deviations `velocity` and `spin`."""
    rng = np.random.default_rng(seed)
    b = scene.bodies
    n = len(b)
    b.pos[:] += rng.uniform(-displacement * sample.r0, displacement * sample.r0, size=(n, 2))
    if velocity:
        b.vel[:] = rng.normal(scale=velocity, size=(n, 2))
    if spin:
        b.omega[:] = rng.normal(scale=spin, size=n)


class EnergyRecorder(ml.PyEngine):
    """Records scene.energy()['total'] (kinetic + strain) after every step."""
    role = "output"

    def __init__(self):
        super().__init__()
        self.total = []

    def action(self, scene):
        self.total.append(scene.energy()["total"])


# ---- momentum -----------------------------------------------------------------------------

def momenta(b):
    """Total linear momentum P = sum m v, angular momentum about the origin
    L = sum (m x cross v + I omega), and their scales sum |m v| (per component) and
    sum (m |x vy| + m |y vx| + I |omega|): the size of the terms whose round-off the sums carry."""
    m, x, v, I, w = b.mass, b.pos, b.vel, b.inertia, b.omega
    P = (m[:, None] * v).sum(axis=0)
    L = (m * (x[:, 0] * v[:, 1] - x[:, 1] * v[:, 0]) + I * w).sum()
    P_scale = (m[:, None] * np.abs(v)).sum(axis=0)
    L_scale = (m * (np.abs(x[:, 0] * v[:, 1]) + np.abs(x[:, 1] * v[:, 0])) + I * np.abs(w)).sum()
    return P, L, P_scale, L_scale


def test_momentum_is_conserved_to_round_off(single_thread):
    """Free 20 x 20 lattice (no load, no support), random displacements (+-1e-2 r0), velocities and
    spins: 10^4 steps at dt = 0.01 keep P and L constant to round-off.

    Why exactly: every bond applies f_i = -f_j and moments with M_i + M_j + (x_j - x_i) x f_j = 0
    (engines/bond/LinearBond.hpp), so the sum of x cross F + M over the bodies vanishes at every configuration, and the
    velocity-Verlet kicks and drift (eqs. 8, 10) then change P and L by exactly zero in real arithmetic
    (the drift x += dt v adds dt v cross m v = 0 to L)."""
    scene, sample = paper_scene(20, 20)
    perturb(scene, sample, seed=101, displacement=1e-2, velocity=0.5, spin=0.25)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear()]
    b = scene.bodies
    P0, L0, P_scale, L_scale = momenta(b)
    x0 = b.pos.copy()
    dP = dL = 0.0
    for _ in range(10):
        scene.run(steps=1000)
        P, L, _, _ = momenta(b)
        dP = max(dP, float(np.max(np.abs(P - P0) / P_scale)))
        dL = max(dL, abs(L - L0) / L_scale)
    assert scene.step == 10000
    # The lattice really moved and deformed (not a trivially conserved state).
    assert np.abs(b.pos - x0).max() > 0.5 * sample.r0
    assert scene.energy()["strain"] > 0.1 * scene.energy()["total"]
    # Tolerance 1e-12 of the scales: round-off of the force gather and kicks walks randomly, about
    # eps sqrt(steps / N) ~ 1e-15 relative; measured 1.9e-15 (P) and 1.0e-15 (L), ~1e-14 with other
    # seeds. 1e-12 leaves a factor 100 for other compilers and flags, while a real imbalance (a bond
    # force or moment law that is not equal and opposite, a kick with the wrong weight) shows up as
    # O(dt |F|) per step, many orders above it.
    assert dP < 1e-12, "linear momentum drifted by %.3g of sum|m v|" % dP
    assert dL < 1e-12, "angular momentum drifted by %.3g of its scale" % dL


# ---- energy -------------------------------------------------------------------------------

def test_energy_oscillates_without_drift(single_thread):
    """No damping, no load: a 20 x 20 lattice with random displacements (uniform, +-1e-2 r0 per
    component, seeded) released from rest, 10^4 steps at the paper's dt = 0.01, the total energy
    (kinetic + strain, scene.energy()['total']) recorded after every step by a PyEngine ("output").

    Velocity Verlet is symplectic: it conserves a modified energy that differs from the true one by
    O(dt^2) terms oscillating with the modes, so E(t) oscillates (here by several per cent: the highest
    modes have omega dt ~ 1) but its running mean does not drift."""
    scene, sample = paper_scene(20, 20)
    perturb(scene, sample, seed=2000, displacement=1e-2)
    rec = EnergyRecorder()
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), rec]
    scene.run(steps=10000)
    E = np.asarray(rec.total)
    assert E.size == 10000
    first, last = E[:1000].mean(), E[-1000:].mean()
    drift = (last - first) / first
    # It does oscillate (the recorder sees the dynamics): peak to peak ~9 % of the mean.
    assert (E.max() - E.min()) / E.mean() > 1e-2
    # Required: |drift| < 1e-4 relative. Measured: +3.7e-5 (seeds 0-5: |drift| <= 2e-5 on 20 x 20,
    # <= 5e-5 on 30 x 30, of both signs). What is left is the sampling fluctuation of 1000-step means of
    # an oscillating E and the slow nonlinear exchange of energy between modes whose modified-energy
    # offsets O((omega dt)^2) differ, not a secular drift (doc/verification.md).
    assert abs(drift) < 1e-4, "energy drift %.3g (first mean %.12g, last mean %.12g)" % (drift, first, last)


# ---- order of accuracy ----------------------------------------------------------------------

ORDER_T = 1.0
ORDER_DTS = (0.005, 0.0025, 0.00125)
ORDER_REF_DT = 0.00125 / 16


def _smooth_trajectory(dt, T=ORDER_T):
    """State at time T (exactly T/dt steps) of a 12 x 12 lattice started stress free with a smooth
    velocity field (one half wave across the sample) and the matching spin omega = curl(v)/2, so that
    practically only the low modes move: positions and spins (as arc length r0/2 theta)."""
    scene, sample = paper_scene(12, 12, dt=dt)
    b = scene.bodies
    X = b.pos[:, 0] / sample.width
    Y = b.pos[:, 1] / sample.height
    V = 0.5
    b.vel[:, 0] = V * np.cos(np.pi * Y)
    b.vel[:, 1] = V * np.cos(np.pi * X)
    b.omega[:] = 0.5 * (-V * np.pi / sample.width * np.sin(np.pi * X) + V * np.pi / sample.height * np.sin(np.pi * Y))
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear()]
    steps = int(round(T / dt))
    assert abs(steps * dt - T) < 1e-12
    scene.run(steps=steps)
    return np.concatenate([b.pos.ravel(), 0.5 * sample.r0 * b.theta])


def test_trajectory_error_is_second_order_in_dt(single_thread):
    """Error of the state at t = 1 for dt = 0.005, 0.0025, 0.00125 (smooth problem: small, unbreakable,
    stress-free start with a smooth velocity field; displacements ~0.02 r0).

    The error is measured against a reference run with dt = 0.00125/16 (its own error is ~1/256 of
    the finest run's, which moves the measured order by < 0.01), as the RMS over all positions and
    spins. The order is log2 of the ratio of successive errors. Richardson differences (no reference:
    log2(|x(dt) - x(dt/2)| / |x(dt/2) - x(dt/4)|)) must give the same order."""
    ref = _smooth_trajectory(ORDER_REF_DT)
    runs = [_smooth_trajectory(dt) for dt in ORDER_DTS]
    rms = lambda a: float(np.sqrt(np.mean(a * a)))  # noqa: E731
    err = [rms(x - ref) for x in runs]
    orders = [math.log2(err[0] / err[1]), math.log2(err[1] / err[2])]
    richardson = math.log2(rms(runs[0] - runs[1]) / rms(runs[1] - runs[2]))
    # The errors must be far above round-off for the ratios to mean anything (measured 1.7e-5 ... 1.1e-6
    # length units; round-off ~1e-12).
    assert err[-1] > 1e-9
    # Required window 1.8 ... 2.2 around the theoretical 2 of velocity Verlet; measured 1.995, 2.003
    # (Richardson 1.993).
    for p in orders + [richardson]:
        assert 1.8 < p < 2.2, "measured orders %s, Richardson %.3f, errors %s" % (orders, richardson, err)


# ---- P-wave speed -------------------------------------------------------------------------

def p_wave_speed(nx=21, ny=120, rows=(30, 70), Tp=0.5, V=0.01, dt=0.01, lateral="mirror"):
    """Measured and continuum P-wave speeds of a sin^2 velocity pulse sent up an nx x ny sample
    from its bottom row (the method: test_long_wavelength_p_wave_speed), and the largest spread
    of v_y across a probed row. lateral: "mirror" (x and spin of the edge columns blocked, half mass
    on the mirror lines), "x" (x of the edge columns blocked, nothing else) or "free"."""
    scene, sample = paper_scene(nx, ny, dt=dt)
    b = scene.bodies
    r0, nu = sample.r0, sample.nu
    h = 0.5 * SQRT3 * r0
    rho = sample.mass / (0.5 * SQRT3 * r0 * r0)
    E = SQRT3 * (1.0 - nu) * sample.Kr
    assert E == pytest.approx(sample.E, rel=1e-14)
    c = math.sqrt(E / (rho * (1.0 - nu * nu)))

    pos0 = b.pos.copy()
    row = np.rint(pos0[:, 1] / h).astype(int)
    edges = np.concatenate([sample.left, sample.right])
    if lateral == "mirror":
        on_left_line = sample.left[row[sample.left] % 2 == 0]     # x = 0
        on_right_line = sample.right[row[sample.right] % 2 == 1]  # x = x_max
        assert np.all(pos0[on_left_line, 0] == 0.0) and np.all(pos0[on_right_line, 0] == pos0[:, 0].max())
        b.block(edges, "xt")
        b.mass[np.concatenate([on_left_line, on_right_line])] = 0.5 * sample.mass
    elif lateral == "x":
        b.block(edges, "x")
    else:
        assert lateral == "free"
    bottom = sample.bottom
    b.block(bottom, "xyt", velocity=(0.0, 0.0), omega=0.0)

    class Source(ml.PyEngine):
        role = "generic"  # before the integrator: sets the velocity the bottom row moves with this step

        def action(self, scene):
            t = scene.time - 0.5 * scene.dt  # scene.time is already the end of the step
            scene.bodies.vel[bottom, 1] = V * math.sin(math.pi * t / Tp) ** 2 if 0.0 <= t <= Tp else 0.0

    W = pos0[:, 0].max()
    central = np.abs(pos0[:, 0] - 0.5 * W) <= W / 6 + 1e-9  # middle third (all the same with "mirror")
    groups = [np.flatnonzero((row == r) & central) for r in rows]

    class Probe(ml.PyEngine):
        role = "output"

        def __init__(self):
            super().__init__()
            self.t, self.v, self.spread = [], [], 0.0

        def action(self, scene):
            vy = scene.bodies.vel[:, 1]
            self.t.append(scene.time)
            self.v.append([vy[g].mean() for g in groups])
            self.spread = max(self.spread, max(float(np.ptp(vy[row == r])) for r in rows))

    probe = Probe()
    scene.engines = [Source(), ml.integrate.Verlet(), ml.bond.Linear(), probe]
    H = sample.height
    ys = np.array([r * h for r in rows])
    t_end = (2.0 * H - ys) / c - 0.1
    scene.run(steps=int(math.ceil(t_end.max() / dt)))

    t = np.asarray(probe.t)
    v = np.asarray(probe.v)
    tc = []
    for k in range(len(rows)):
        m = t <= t_end[k]
        tc.append(float((t[m] * v[m, k]).sum() / v[m, k].sum()))
        # The window holds the whole direct pulse: its peak lies well inside it.
        assert t[m][np.argmax(v[m, k])] < t_end[k] - 2 * Tp
    c_measured = (ys[1] - ys[0]) / (tc[1] - tc[0])
    return c_measured, c, probe.spread


def test_long_wavelength_p_wave_speed(single_thread):
    """Speed of a long P pulse travelling up a 21 x 120 sample with laterally periodic
    (uniaxial-strain) boundaries, against the continuum P-wave speed of eq. 2 in plane stress,
    c = sqrt(E / (rho (1 - nu^2))), E = sqrt(3) (1 - nu) Kr, rho = m / ((sqrt(3)/2) r0^2)
    (c = 100 sqrt(2) = 141.42 for the paper's parameters).

    Lateral boundaries: the lattice is mirror-symmetric about the vertical lines through the centres
    of its outermost particles (x = 0 holds the even rows' first particles, x = x_max the odd rows' last).
    Mirror symmetry there is the laterally periodic condition (period 2 W). On a mirror line the
    displacement across it and the spin vanish: both edge columns have x and rotation blocked; and a
    particle that lies on the line belongs half to the sample and half to its mirror image, so it keeps
    half of its diagonal bonds and gets half the mass. With this, rows that move uniformly
    (u_x = 0, u_y = u_y(row), no spin) are an exact solution of the lattice equations: the test checks
    that the rows do stay uniform. (Blocking x alone leaves the on-line particles with half the
    vertical stiffness and full mass, and lets the edges rotate; the edges then launch their own
    waves, which shift the measured speed by up to 2 %: doc/verification.md.)

    Pulse: the bottom row (blocked in x, y, spin) gets the prescribed velocity
    v(t) = V sin^2(pi t / Tp) for 0 <= t <= Tp (set at each mid step by a PyEngine), Tp = 0.5: a
    unipolar pulse c Tp = 71 = 18 r0 long, V = 0.01 (strain V/c ~ 7e-5). Arrival: the
    velocity-weighted centroid time t_c(y) = sum t v_y / sum v_y of the mean v_y of the row at height
    y, over every step until 0.1 before the earliest possible arrival of the reflection from the free
    top, (2 H - y) / c. For a linear medium, t_c(y) - t_c(0) = y (dk/domega at omega = 0) = y / c
    exactly, whatever the dispersion of the shorter wavelengths, as long as the window holds the whole
    pulse with its dispersive tail. Speed: (y2 - y1) / (t_c(y2) - t_c(y1)) with rows 30 and 70
    (y = 104 and 242), 30 rows above the source and 50 below the top."""
    V = 0.01
    c_measured, c, spread = p_wave_speed(nx=21, ny=120, rows=(30, 70), Tp=0.5, V=V, lateral="mirror")
    assert c == pytest.approx(100.0 * math.sqrt(2.0), rel=1e-12)
    # Every row moved as one (the lateral boundaries are exact): largest spread of v_y across a row
    # measured 6e-9 V, the round-off floor (positions near y = 400 carry ulp ~ 6e-14, i.e. bond force
    # noise ~ Kr ulp ~ 6e-11, independent of V). Tolerance 1e-6 V: 170x that floor, while the edge
    # effects this boundary removes are of order 1e-2 V and more (x blocked alone: spread 0.23 V).
    assert spread < 1e-6 * V, "rows not uniform: spread %.3g V" % (spread / V)
    # Required: within 1 % of the continuum value. Measured: +0.10 %.
    rel = (c_measured - c) / c
    assert abs(rel) < 0.01, "P-wave speed %.5g vs continuum %.5g: %+.3f %%" % (c_measured, c, 100 * rel)


# ---- determinism --------------------------------------------------------------------------

def determinism_fingerprint(seed=7, steps=60):
    """SHA-256 of the state (positions, velocities, spins, forces, torques, the energy ledger) of
    a 100 x 100 lattice (10 000 bodies, 29 701 links: above the size where the loops go parallel,
    and many chunks of the deterministic sums) perturbed with `seed`, fixed at the bottom, loaded
    by a stress ramp on top, with Cundall damping, after `steps` steps."""
    scene, sample = paper_scene(100, 100)
    perturb(scene, sample, seed=seed, displacement=1e-2, velocity=0.1, spin=0.05)
    scene.engines = [
        ml.load.Velocity(bodies=sample.bottom, dofs="xyt"),
        ml.integrate.Verlet(),
        ml.bond.Linear(),
        ml.load.Stress(bodies=sample.top, direction=(0.0, -1.0), rate=0.2, label="axial"),
        ml.damping.Cundall(alpha=0.1),
    ]
    scene.run(steps=steps)
    b = scene.bodies
    hsh = hashlib.sha256()
    for col in (b.pos, b.vel, b.theta, b.omega, b.force, b.torque):
        hsh.update(np.ascontiguousarray(col).tobytes())
    hsh.update(repr(sorted(scene.energy().items())).encode())
    return hsh.hexdigest()


def _fingerprint_in_subprocess(threads):
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), OPENBLAS_NUM_THREADS="1")
    code = ("import os, sys; sys.path.insert(0, %r)\n"
            "from test_dynamics import determinism_fingerprint\n"
            "fp = determinism_fingerprint()\n"
            "print(fp, len(os.listdir('/proc/self/task')))\n" % HERE)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    fp, ntasks = out.stdout.split()[-2:]
    return fp, int(ntasks)


def test_same_scene_and_seed_give_identical_bits():
    a = determinism_fingerprint(seed=7)
    b = determinism_fingerprint(seed=7)
    assert a == b
    # ... and the fingerprint does see the state: another seed differs.
    assert determinism_fingerprint(seed=8) != a


def test_bits_do_not_depend_on_thread_count():
    """The same run with OMP_NUM_THREADS=1 and =2, each in a fresh interpreter: identical bits (link
    forces are computed per link and gathered per body in a fixed order; sums over bodies and links
    use fixed chunks)."""
    fp1, tasks1 = _fingerprint_in_subprocess(1)
    fp2, tasks2 = _fingerprint_in_subprocess(2)
    # The 2-thread run did start an OpenMP worker (threads of the process after the run).
    assert tasks2 > tasks1
    assert fp1 == fp2
    assert fp1 == determinism_fingerprint()  # and both equal this process's run
