"""The rules of the lattice model of Wang et al. (2000) on two and three particles: the fracture
criterion (eq. 7) under pure and combined loads, every link-state transition (a)-(h) with its
negative case, Table 1 in every state, static and sliding friction, the collider, and the
energy a break releases.

Common setting: equal particles of radius 1 (r0 = L0 = 2), mass 1 (I = 1/2), the paper's
stiffnesses Kr = 1000, nu = 0.2 (Ks = Kr/3, eq. 3; Km = sqrt(3) r0^2 E / 18, eq. 4, with
E = sqrt(3) (1 - nu) Kr), eps_m = 0.005, C = 0.5, D = 1/6 (Fr0 = Kr r0 eps_m = 10, Fs0 = 5,
M0 = r0 Fr0 / 6 = 10/3) and mu_s = 0.6, mu_d = 0.4; dt = 0.01 throughout.

Two kinds of drive:
- quasi-static ramps (criterion tests): a force engine applies a load that grows linearly in time
  in the frame of the bond (along n = (x1 - x0)/r, along t = n turned by +90 degrees, or as
  opposite torques), and the bodies start with the velocity of the quasi-static solution
  (displacement = load / stiffness), so there is no transient: the motion is linear in t, which
  velocity Verlet integrates exactly (shear moves body 1 on a slow orbit instead, whose
  curvature leaves a centripetal tension ~1e-6). The bond forces then follow the load and a
  break must come at the load increment that crosses the line of eq. 7;
- prescribed motion (transition tests): body 0 fixed at the origin, body 1 with all its degrees of
  freedom blocked at a given velocity, so r and Vt are known in closed form at every step and the
  step of each transition can be predicted.
"""
import math

import numpy as np
import pytest

import mesolith as ml
from conftest import omp_threads

R = 1.0
L0 = 2.0 * R
KR = 1000.0
NU = 0.2
KS = KR * (1 - 3 * NU) / (1 + NU)              # eq. 3 and 5: alpha = 1/3
E_MOD = math.sqrt(3.0) * (1 - NU) * KR          # eq. 2 solved for E
KM = math.sqrt(3.0) * L0 ** 2 * E_MOD / 18.0    # eq. 4
EPS_M, C_S, D_M = 0.005, 0.5, 1.0 / 6.0
FR0 = KR * L0 * EPS_M                           # 10
FS0 = C_S * FR0                                 # 5
M0 = D_M * L0 * FR0                             # 10/3
MU_S, MU_D = 0.6, 0.4
DT = 0.01
A, B, C, D = (int(s) for s in ml.LinkState)     # 0 intact, 1 sliding, 2 locked, 3 departing
KIND = {k: n for n, k in enumerate(ml.Scene.EVENT_KINDS)}


@pytest.fixture(autouse=True)
def _one_thread():
    # Two or three bodies: OpenMP regions only cost time here (results do not depend on it).
    with omp_threads(1):
        yield


# ---- helpers -------------------------------------------------------------------------------

def engines(*extra_before_fracture, vt_tol=1e-9, recorders=(), collider=None):
    """The usual engine list: integrator, bond, friction forces, loads, fracture, collider
    (default ml.contact.Grid()), friction states, recorders. Recorders in extra_before_fracture
    see the forces of the step before the state engines change them."""
    lst = [ml.integrate.Verlet(), ml.bond.Linear(), ml.friction.Coulomb()]
    lst += list(extra_before_fracture)
    lst += [ml.fracture.Combined(vt_tol=vt_tol)]
    lst += [collider if collider is not None else ml.contact.Grid()]
    lst += [ml.friction.States(vt_tol=vt_tol, log_all=True)]
    lst += list(recorders)
    return lst


def frame(scene, i=0, j=1):
    p = scene.bodies.pos
    d = p[j] - p[i]
    r = math.hypot(d[0], d[1])
    n = d / r
    return r, n, np.array([-n[1], n[0]])


class FrameLoad(ml.PyEngine):
    """Force on body 1 in the frame of the bond 0-1: (a lam - P) n + b lam t, and the torques
    +c lam on body 1 and -c lam on body 0, with lam = rate * time."""
    role = "force"

    def __init__(self, rate, a=0.0, b=0.0, c=0.0, P=0.0):
        super().__init__()
        self.rate, self.a, self.b, self.c, self.P = rate, a, b, c, P

    def lam(self, t):
        return self.rate * t

    def action(self, scene):
        r, n, t = frame(scene)
        lam = self.lam(scene.time)
        scene.bodies.force[1] += (self.a * lam - self.P) * n + self.b * lam * t
        scene.bodies.torque[1] += self.c * lam
        scene.bodies.torque[0] -= self.c * lam


class LinkRecorder(ml.PyEngine):
    """Per step: step, load lam, link 0's (Fr, Fs, M), state and length r, as the forces of the
    step left them (placed before the fracture engine)."""
    role = "output"

    def __init__(self, load=None):
        super().__init__()
        self.load = load
        self.rows = []

    def action(self, s):
        f = s.interactions.force[0]
        lam = self.load.lam(s.time) if self.load is not None else 0.0
        r = frame(s)[0]
        self.rows.append((s.step, lam, f[0], f[1], f[2], s.interactions.state[0], r))


def ramp_pair(rate, a=0.0, b=0.0, c=0.0, P=0.0):
    """Two bonded particles loaded by FrameLoad, started on the quasi-static solution.

    a, b (tension, shear): body 0 fixed, body 1 free in x, y with its spin blocked, so that the
    shear force comes with no bending (ds = L0 phi, dtheta = 0 for an orbit angle phi). Body 1
    starts at r = L0 - P/Kr with the velocity rate (a/Kr n + b r^2/(Ks L0^2) t) of the static
    solution (Fr = a lam - P, Fs = b lam r/L0). c (bending): both positions blocked, spins free,
    omega = +-rate/(2 Km), so that dtheta = 2 phi, ds = 0 and M = lam."""
    s = ml.Scene(dt=DT)
    r = L0 - P / KR
    s.bodies.add((0.0, 0.0), mass=1.0, radius=R)
    s.bodies.add((r, 0.0), mass=1.0, radius=R)
    s.interactions.bond(0, 1, KR, KS, KM, FR0, FS0, M0, L0=L0, mu_s=MU_S, mu_d=MU_D)
    if c:
        s.bodies.block([0, 1], "xy", velocity=(0.0, 0.0))
        s.bodies.omega[0] = -rate * c / (2 * KM)
        s.bodies.omega[1] = rate * c / (2 * KM)
    else:
        s.bodies.fix([0])
        s.bodies.block([1], "t", omega=0.0)
        s.bodies.vel[1] = (rate * a / KR, rate * b * r ** 2 / (KS * L0 ** 2))
    load = FrameLoad(rate, a, b, c, P)
    rec = LinkRecorder(load)
    s.engines = engines(load, rec)
    return s, load, rec


def run_to_break(s, max_steps):
    s.run(until=lambda s: s.interactions.state[0] != A, max_steps=max_steps)
    assert s.interactions.state[0] != A, "no break within %d steps" % max_steps


def predicted_break(a, b, c, P, dlam):
    """The load lam* on the line of eq. 7 for the quasi-static forces Fr = a lam - P,
    Fs = b lam r/L0 (r = L0 + Fr/Kr), M = c lam (bisection), and the first ramp step reaching it."""
    def crit(lam):
        Fr = a * lam - P
        r = L0 + Fr / KR
        return Fr / FR0 + abs(b * lam * r / L0) / FS0 + abs(c * lam) / M0
    lo, hi = 0.0, 1e3
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if crit(mid) < 1.0 else (lo, mid)
    return hi, math.ceil(hi / dlam - 1e-9)


# ---- fracture criterion (eq. 7) --------------------------------------------------------------

@pytest.mark.parametrize("mode, a, b, c, strength, col", [
    ("tension", 1.0, 0.0, 0.0, FR0, 2),
    ("shear", 0.0, 1.0, 0.0, FS0, 3),
    ("bending", 0.0, 0.0, 1.0, M0, 4),
])
def test_pure_load_breaks_at_its_strength(mode, a, b, c, strength, col):
    """A slow ramp (the strength is reached after 1000 increments) of pure tension, pure shear or
    pure bending breaks the bond at the increment where the load reaches Fr0, Fs0 or M0.

    Asserted: (1) the load at the break step lam_b satisfies 0 <= lam_b - strength < dlam (one
    load increment; the quasi-static start leaves no transient, so the bond force equals the load
    to ~1e-12 and the only slack is the discreteness of the ramp); (2) the link force of that
    component at the break step equals lam_b within 1e-9 relative, and the other two vanish
    (|other| < 1e-5 strength: exactly 0 for tension and bending; pure shear carries the centripetal
    tension of the slow orbit, of order m v^2 / r ~ 1e-6, 2e-7 of Fr0, which moves the break by
    2e-4 of an increment); (3) the force one step earlier was below the strength."""
    dlam = strength / 1000.5  # the strength falls mid-increment: no tie with round-off
    s, load, rec = ramp_pair(dlam / DT, a, b, c)
    run_to_break(s, 1200)
    rows = np.array(rec.rows)
    brk, prev = rows[-1], rows[-2]
    lam_b = brk[1]
    assert 0.0 <= lam_b - strength < dlam, (mode, lam_b, strength)
    assert brk[col] == pytest.approx(lam_b, rel=1e-9)
    for other in {2, 3, 4} - {col}:
        assert abs(brk[other]) < 1e-5 * strength, (mode, brk)
    assert prev[col] < strength <= brk[col]
    # Rules (a)/(b): r >= r0 at the break (tension; bending at fixed positions; shear with its
    # centripetal tension) => D, a tensile break.
    ev = s.events()
    assert brk[6] >= L0
    assert s.interactions.state[0] == D
    assert list(ev["kind"]) == [KIND["tensile_break"]] and ev["step"][0] == int(brk[0])


def test_tension_plus_shear_breaks_on_the_line_of_eq7():
    """Tension and shear growing together (Fr = lam, Fs = lam r/L0): the bond breaks at the
    increment where Fr/Fr0 + |Fs|/Fs0 crosses 1, i.e. near lam = 10/3, far below either
    strength alone (10 and 5).

    Asserted: the break step equals the first ramp step past the predicted lam* (bisection on
    the quasi-static forces) - one increment of tolerance, the discreteness of the ramp; the
    criterion value from the link forces at the break step lies in [1, 1 + dc), dc its increment
    per step; the link forces match the load (Fr = lam, Fs = lam r/L0, rel 1e-6); tension at the
    break (r > L0) makes it a tensile break to D (rule b)."""
    lam_star, n_star = predicted_break(1.0, 1.0, 0.0, 0.0, 0.003)
    s, load, rec = ramp_pair(0.003 / DT, a=1.0, b=1.0)
    run_to_break(s, 1500)
    rows = np.array(rec.rows)
    brk, prev = rows[-1], rows[-2]
    assert abs(int(brk[0]) - n_star) <= 1, (brk[0], n_star)
    c_b = brk[2] / FR0 + abs(brk[3]) / FS0 + abs(brk[4]) / M0
    c_p = prev[2] / FR0 + abs(prev[3]) / FS0 + abs(prev[4]) / M0
    assert 1.0 <= c_b < 1.0 + 1.01 * (c_b - c_p) and c_p < 1.0
    assert abs(brk[1] - lam_star) <= 0.003 * (1 + 1e-9)
    r_b = L0 + brk[2] / KR
    # The slow orbit adds a centripetal tension ~ m v^2 / r ~ 1e-7: 1e-6 relative covers it.
    assert brk[2] == pytest.approx(brk[1], rel=1e-6) and brk[3] == pytest.approx(brk[1] * r_b / L0, rel=1e-6)
    assert s.interactions.state[0] == D
    assert s.events()["kind"][0] == KIND["tensile_break"]


def test_compression_raises_the_shear_strength():
    """Shear ramp on a bond held in compression by P = Fr0/2 (Fr = -P): eq. 7 gives the shear
    strength Fs0 (1 - Fr/Fr0) = 1.5 Fs0. Compared with the same ramp at P = 0.

    Asserted: the bond shear force at the break lies within one increment above 1.5 Fs0 (and
    above Fs0 for P = 0), so their ratio is 1.5 within 2 increments relative (2/1000); under
    compression the break is a shear break into sliding (rule a: r < r0, Vt != 0), while the
    zero-pressure bond departs (rule b: the centripetal tension leaves r a hair above r0)."""
    dlam = FS0 / 1000.5  # Fs0 falls mid-increment: no tie with round-off
    out = {}
    for P in (0.0, 0.5 * FR0):
        s, load, rec = ramp_pair(dlam / DT, b=1.0, P=P)
        run_to_break(s, 2000)
        brk = np.array(rec.rows)[-1]
        expected = FS0 * (1 - (-P) / FR0)
        # Fs = lam r/L0 grows by dlam r/L0 per step, less than dlam.
        assert 0.0 <= brk[3] - expected < dlam, (P, brk[3], expected)
        assert brk[2] == pytest.approx(-P, abs=1e-5)  # + the orbit's centripetal ~ 2e-6
        out[P] = (brk[3], s)
    ratio = out[0.5 * FR0][0] / out[0.0][0]
    assert ratio == pytest.approx(1.5, rel=2e-3)
    s_p = out[0.5 * FR0][1]
    assert s_p.interactions.state[0] == B
    assert s_p.events()["kind"][0] == KIND["shear_break"]
    assert out[0.0][1].interactions.state[0] == D


# ---- state transitions (rules a-h) ------------------------------------------------------------

def prescribed_pair(pos1, vel1=(0.0, 0.0), link="bond", vt_tol=1e-9, theta1=0.0):
    """Body 0 fixed at the origin, body 1 at pos1 with spin theta1, x, y and spin blocked at
    velocity vel1. link='bond': a bond made with body 1 at (L0, 0), spins 0 (so L0 = r0 and the
    reference directions are along +x); link='contact': a contact as the collider makes it
    (scene.interactions.contact: state D, contact distance 2R)."""
    s = ml.Scene(dt=DT)
    s.bodies.add((0.0, 0.0), mass=1.0, radius=R)
    s.bodies.add((L0, 0.0), mass=1.0, radius=R)
    if link == "bond":
        s.interactions.bond(0, 1, KR, KS, KM, FR0, FS0, M0, L0=L0, mu_s=MU_S, mu_d=MU_D)
    else:
        s.interactions.contact(0, 1, Kr=KR, Ks=KS, mu_s=MU_S, mu_d=MU_D)
    s.bodies.pos[1] = pos1
    s.bodies.theta[1] = theta1
    s.bodies.fix([0])
    s.bodies.block([1], "xyt", velocity=vel1, omega=0.0)
    s.engines = engines(vt_tol=vt_tol)
    return s


def states_over(s, steps):
    out = []
    for _ in range(steps):
        s.run(steps=1)
        out.append(int(s.interactions.state[0]))
    return out


def first_step(xs, pred):
    for k, x in enumerate(xs):
        if pred(x):
            return k + 1  # steps are counted from 1
    return None


def test_a_intact_to_sliding_on_shear_break_in_compression():
    """(a) A -> B: a compressed bond (r = L0 - 0.005, Fr = -5) sheared by a prescribed tangential
    velocity (Vt != 0) breaks when Fr/Fr0 + |Fs|/Fs0 >= 1, i.e. Fs >= 7.5, and then slides.

    Asserted: the break step is the first step where the criterion from the closed-form
    geometry (ds = L0 atan(y/x), Kr dr) reaches 1 (exact step; the link forces are these to
    round-off); until then the link stays A (negative case); after it the state is B and the
    event is a shear break from A to B."""
    x0, w = L0 - 0.005, 0.05
    s = prescribed_pair((x0, 0.0), (0.0, w))
    states = states_over(s, 60)
    n = np.arange(1, 61)
    y = n * w * DT
    r = np.hypot(x0, y)
    crit = KR * (r - L0) / FR0 + KS * L0 * np.arctan2(y, x0) / FS0
    n_pred = first_step(crit, lambda c: c >= 1.0)
    assert n_pred is not None and 10 < n_pred < 60
    assert states[:n_pred - 1] == [A] * (n_pred - 1)
    assert states[n_pred - 1] == B
    ev = s.events()
    k = list(ev["kind"]).index(KIND["shear_break"])
    assert (ev["step"][k], ev["from_state"][k], ev["to_state"][k]) == (n_pred, A, B)


def test_b_intact_to_departing_when_r_at_least_r0():
    """(b) A -> D: a bond in tension broken (here by tension plus shear, Vt != 0, which would
    give B under compression) departs because r >= r0; the same shear under compression slides
    (negative case: r < r0 => not D).

    Asserted: the break step is the predicted one (closed-form criterion) and the state after it
    is D with a tensile-break event; the compressed twin goes to B, not D."""
    w = 0.05
    for x0, expect in ((L0 + 0.002, D), (L0 - 0.002, B)):
        s = prescribed_pair((x0, 0.0), (0.0, w))
        states = states_over(s, 60)
        n = np.arange(1, 61)
        y = n * w * DT
        r = np.hypot(x0, y)
        crit = KR * (r - L0) / FR0 + KS * L0 * np.arctan2(y, x0) / FS0
        n_pred = first_step(crit, lambda c: c >= 1.0)
        assert states[:n_pred - 1] == [A] * (n_pred - 1)
        assert states[n_pred - 1] == expect, (x0, states)
        ev = s.events()
        kind = KIND["tensile_break"] if expect == D else KIND["shear_break"]
        assert ev["kind"][0] == kind and ev["step"][0] == n_pred


def test_a_prime_intact_to_locked_when_vt_is_zero():
    """A -> C (the code's documented choice for a break with r < r0 and Vt = 0): a compressed
    bond (Fr = -5) with both bodies at rest and a bending moment beyond the criterion (M = 1.5 M0,
    Fr/Fr0 = -0.5, small shear Fs = 1 < mu_s |Fr| = 3: criterion 1.2) breaks into the locked
    state, the friction spring carrying the bond's shear force (us0 = Fs/Kt). Negative case: the
    same with Vt != 0 slides (B).

    Asserted: state C after the first step, static force = the bond's Fs (rel 1e-9), still C
    after 20 more steps at rest (rule d does not fire below mu_s |Fr|); the moving twin is in B."""
    x0 = L0 - 0.005
    # Body 1 at orbit angle phi and spin th (the bond was made at angle 0, spins 0): psi_i = phi,
    # psi_j = phi - th, so dtheta = th and ds = L0 phi - R th.
    th = 1.5 * M0 / KM                 # M = 1.5 M0: criterion -0.5 + 1.5 + 0.2 = 1.2
    phi = (R * th + 1.0 / KS) / L0     # Fs = Ks ds = 1
    pos = (x0 * math.cos(phi), x0 * math.sin(phi))
    for vel, expect in (((0.0, 0.0), C), ((-1e-3 * math.sin(phi), 1e-3 * math.cos(phi)), B)):
        s = prescribed_pair(pos, vel, theta1=th)
        s.compute_forces()
        Fr, Fs, M = s.interactions.force[0]
        assert Fr == pytest.approx(-5.0, rel=1e-9) and M == pytest.approx(1.5 * M0, rel=1e-9)
        assert Fs == pytest.approx(1.0, rel=1e-6)
        assert Fr / FR0 + abs(Fs) / FS0 + abs(M) / M0 >= 1.0 and abs(Fs) < MU_S * abs(Fr)
        s.run(steps=1)
        assert s.interactions.state[0] == expect
        if expect == C:
            s.compute_forces()
            assert s.interactions.force[0, 1] == pytest.approx(Fs, rel=1e-9)
            assert s.interactions.us0[0] == pytest.approx(Fs / KS, rel=1e-12)
            assert states_over(s, 20) == [C] * 20


def contact_sliding(x0, w, vt_tol=1e-9):
    """A collider-style contact (state D) with body 1 overlapping at (x0, 0) (x0 < 2R) and moving
    tangentially at w: the first step is rule (g), D -> B. Returns the scene after that step."""
    s = prescribed_pair((x0, 0.0), (0.0, w), link="contact", vt_tol=vt_tol)
    assert states_over(s, 1) == [B]
    return s


def test_c_sliding_locks_when_vt_vanishes():
    """(c) B -> C when Vt vanishes: the sliding contact (Vt = w L0/r) keeps sliding while the
    tangential velocity stays nonzero and of one sign (negative case: 10 steps at w, then 10 at
    w/100, both B), and locks at the first check where (i) the velocity is zero, (ii) it changed
    sign since the last check (w -> -w, never zero at a check), (iii) |Vt| <= vt_tol (here
    vt_tol = 1e-4: Vt = 0.5e-4 locks, Vt = 2e-4 of the same sign does not).

    Asserted: the state sequences exactly; after locking, the static spring is anchored at zero
    at the stick point (us0 = 0; the static force right after the lock is 0 to 1e-9 of
    mu_s |Fr|)."""
    x0, w = L0 - 0.01, 0.05
    for case in ("zero", "sign", "tol"):
        s = contact_sliding(x0, w, vt_tol=1e-4 if case == "tol" else 1e-9)
        assert states_over(s, 10) == [B] * 10
        if case == "tol":
            s.bodies.vel[1] = (0.0, 2e-4 * x0 / L0)   # Vt = 2e-4 > vt_tol
            assert states_over(s, 5) == [B] * 5
            s.bodies.vel[1] = (0.0, 0.5e-4 * x0 / L0)  # Vt = 0.5e-4 <= vt_tol
        else:
            s.bodies.vel[1] = (0.0, w / 100)
            assert states_over(s, 10) == [B] * 10
            s.bodies.vel[1] = (0.0, 0.0) if case == "zero" else (0.0, -w)
        assert states_over(s, 1) == [C], case
        ev = s.events()
        assert ev["kind"][-1] == KIND["lock"] and (ev["from_state"][-1], ev["to_state"][-1]) == (B, C)
        assert s.interactions.us0[0] == 0.0
        s.compute_forces()
        Fr, Fs, _ = s.interactions.force[0]
        # Anchored at the positions of the lock step, where the forces are re-evaluated: the static
        # force is zero up to the round-off of the anchor angle (measured <= 3e-16).
        assert abs(Fs) <= 1e-9 * MU_S * abs(Fr)


def test_d_locked_slips_when_static_force_reaches_mu_s_Fr():
    """(d) C -> B when the static force reaches mu_s |Fr|: a locked contact (rule h: body 1
    pushed in radially, Vt = 0, overlap 0.01, Fr = -10) then moved tangentially at w = 0.01
    (1e-4 per step) loads the static spring (Kt = Ks): Fs = Kt L0 atan(y/x) with y the
    tangential offset since the lock. It slips at the first step where Kt ds >= mu_s Kr (L0 - r).

    Asserted: the slip step equals the one predicted from the closed-form geometry (exact step);
    every step before it is C with |Fs| < mu_s |Fr| (Table 1, C) (negative case); at the slip the
    state is B, a slip_onset event carries the spring energy Fs^2/(2 Kt) (rel 1e-6), and then
    |Fs| = mu_d |Fr| (rel 1e-12)."""
    x0, w = L0 - 0.01, 1e-2
    s = prescribed_pair((x0 + 0.001, 0.0), (-0.1, 0.0), link="contact")
    assert states_over(s, 1) == [C]  # x = x0 + 0.001 - 0.001: r = x0 < 2R, Vt = 0 exactly: rule (h)
    assert s.bodies.pos[1, 0] == pytest.approx(x0, abs=1e-15)
    s.bodies.vel[1] = (0.0, w)
    n_max = 400
    states, fs, fr = [], [], []
    for _ in range(n_max):
        s.run(steps=1)
        states.append(int(s.interactions.state[0]))
        fr.append(s.interactions.force[0, 0])
        fs.append(s.interactions.force[0, 1])
        if states[-1] == B:
            break
    n = np.arange(1, n_max + 1)
    y = n * w * DT
    x = s.bodies.pos[1, 0]
    r = np.hypot(x, y)
    n_pred = first_step(KS * L0 * np.arctan2(y, x) - MU_S * KR * (L0 - r), lambda v: v >= 0.0)
    assert n_pred is not None and n_pred > 50
    assert len(states) == n_pred and states[-1] == B, (len(states), n_pred)
    assert states[:-1] == [C] * (n_pred - 1)
    fs, fr = np.array(fs), np.array(fr)
    assert np.all(np.abs(fs[:-1]) < MU_S * np.abs(fr[:-1]))
    assert abs(fs[-1]) == pytest.approx(MU_D * abs(fr[-1]), rel=1e-12)
    ev = s.events()
    k = list(ev["kind"]).index(KIND["slip_onset"])
    assert ev["step"][k] == s.step and (ev["from_state"][k], ev["to_state"][k]) == (C, B)
    ds = L0 * math.atan2(y[n_pred - 1], x)
    assert ev["energy"][k] == pytest.approx(0.5 * KS * ds ** 2, rel=1e-6)


@pytest.mark.parametrize("fs", [3.5, 5.0, 7.0])
def test_break_at_rest_beyond_static_friction_does_not_lock_at_the_threshold(fs):
    """A shear break at rest (Vt = 0, r < r0) whose bond shear force Fs exceeds the static
    friction mu_s |Fr| = 3 (Fr = -5, M = 1.5 M0 as in the A -> C test): the static friction
    cannot hold Fs (rule d: C -> B when f_s >= mu_s |Fr|), so the contact must not end up locked
    with its static force at the slip threshold, and the outcome must not depend on which side
    of mu_s |Fr| the round-off of the spring anchor falls.

    Asserted: for Fs = 3.5, 5 and 7 alike, after the break step and at each of 5 more at rest the
    link is C, with |Fs| < mu_s |Fr| (1 - 1e-6) (Table 1, C: static friction below the threshold), the same
    static force for all three (0 to 1e-12: locked afresh at the stick point, rule c), and it
    stays C (at rest nothing loads it); the ledger balance is unchanged (rel 1e-12)."""
    x0 = L0 - 0.005
    th = 1.5 * M0 / KM
    phi = (R * th + fs / KS) / L0
    s = prescribed_pair((x0 * math.cos(phi), x0 * math.sin(phi)), (0.0, 0.0), theta1=th)
    s.compute_forces()
    assert s.interactions.force[0, 1] == pytest.approx(fs, rel=1e-6)
    balance0 = s.energy()["balance"]  # the bond's strain energy: nothing moves, no work
    states = states_over(s, 6)
    s.compute_forces()
    Fr, Fs, _ = s.interactions.force[0]
    assert states == [C] * 6, states
    assert abs(Fs) < MU_S * abs(Fr) * (1 - 1e-6), (fs, Fs, MU_S * abs(Fr))
    assert abs(Fs) < 1e-12
    assert s.energy()["balance"] == pytest.approx(balance0, rel=1e-12)  # released + dissipated


def test_sliding_friction_work_is_booked_as_dissipation():
    """A contact sliding for 100 steps (body 1 prescribed at tangential speed 0.05, overlap 0.01,
    sliding friction mu_d |Fr| ~ 4): the work the support does against the friction goes to
    dissipated['friction'] and the ledger balance stays constant to 1e-3 of the dissipated energy
    (measured 3.3e-4: the friction power is booked from the end-of-step geometry, a first-order
    quadrature while the normal force changes along the straight path)."""
    s = contact_sliding(L0 - 0.01, 0.05)
    b0 = s.energy()["balance"]
    assert states_over(s, 100) == [B] * 100
    e = s.energy()
    assert e["dissipated_friction"] > 0.15 and e["boundary_work_supports"] > 0.15
    assert abs(e["balance"] - b0) < 1e-3 * e["dissipated_friction"]


@pytest.mark.parametrize("start", ["B", "C"])
def test_e_f_sliding_or_locked_departs_when_r_reaches_r0(start):
    """(e) B -> D and (f) C -> D when r >= r0: a contact in B (tangential velocity) or C (at rest,
    then pulled radially) with overlap 0.01 is pulled out radially at u = 0.1 (0.001 per step).

    Asserted: the link keeps its state while r < r0 (negative case) and is D at the first step
    with r >= 2R, predicted in closed form (r_n = |(x0 + n u dt, y_n)|), exactly."""
    x0, u = L0 - 0.0105, 0.1
    if start == "B":
        s = contact_sliding(x0, 0.05)
        w = 0.05
    else:
        s = prescribed_pair((x0 + 0.001, 0.0), (-0.1, 0.0), link="contact")
        assert states_over(s, 1) == [C]
        w = 0.0
    p = s.bodies.pos[1].copy()
    s.bodies.vel[1] = (u, w)
    st = states_over(s, 30)
    n = np.arange(1, 31)
    r = np.hypot(p[0] + n * u * DT, p[1] + n * w * DT)
    n_pred = first_step(r, lambda v: v >= L0)
    assert n_pred is not None and 5 < n_pred < 30
    want = B if start == "B" else C
    assert st[:n_pred - 1] == [want] * (n_pred - 1)
    assert st[n_pred - 1:] == [D] * (30 - n_pred + 1)
    ev = s.events()
    assert (ev["kind"][-1], ev["from_state"][-1], ev["to_state"][-1]) == (KIND["depart"], want, D)


@pytest.mark.parametrize("w, want", [(0.02, B), (0.0, C)])
def test_g_h_departing_touches_sliding_or_locked(w, want):
    """(g) D -> B on re-contact with Vt != 0, (h) D -> C with Vt = 0: a contact (state D) whose
    body 1 approaches from r = 2.0105 at u = -0.1 per unit time, with tangential velocity w.

    Asserted: the link stays D while r >= r0, even with Vt != 0 (negative case), and is B (w != 0)
    or C (w = 0, Vt exactly 0) from the first step with r < 2R (predicted in closed form, exact
    step) on; the touch event goes from D to the predicted state."""
    x0, u = L0 + 0.0105, -0.1
    s = prescribed_pair((x0, 0.0), (u, w), link="contact")
    st = states_over(s, 25)
    n = np.arange(1, 26)
    r = np.hypot(x0 + n * u * DT, n * w * DT)
    n_pred = first_step(r, lambda v: v < L0)
    assert n_pred is not None and 5 < n_pred < 25
    assert st[:n_pred - 1] == [D] * (n_pred - 1)
    assert st[n_pred - 1:] == [want] * (25 - n_pred + 1)
    ev = s.events()
    assert (ev["kind"][0], ev["from_state"][0], ev["to_state"][0], ev["step"][0]) == (KIND["touch"], D, want, n_pred)


# ---- Table 1: what each state transmits ------------------------------------------------------

def table1_scene(pos1, theta1, vel1, state):
    """A bond made at body 1 = (L0, 0), spins 0; then body 1 moved to pos1 with spin theta1 and
    velocity vel1, body 0 at the origin with spin -0.001, and the link set to `state`; forces
    evaluated statically (no step)."""
    s = ml.Scene(dt=DT)
    s.bodies.add((0.0, 0.0), mass=1.0, radius=R)
    s.bodies.add((L0, 0.0), mass=1.0, radius=R)
    s.interactions.bond(0, 1, KR, KS, KM, FR0, FS0, M0, L0=L0, mu_s=MU_S, mu_d=MU_D)
    s.engines = engines()
    s.bodies.pos[1] = pos1
    s.bodies.theta[0] = -0.001
    s.bodies.theta[1] = theta1
    s.bodies.vel[1] = vel1
    s.interactions.set_state(0, state)
    s.compute_forces()
    return s


def closed_form(s):
    """Kinematics of the link from the positions and spins (the bond was made along +x)."""
    d = s.bodies.pos[1] - s.bodies.pos[0]
    r = math.hypot(*d)
    alpha = math.atan2(d[1], d[0])
    psi_i, psi_j = alpha - s.bodies.theta[0], alpha - s.bodies.theta[1]
    n = d / r
    t = np.array([-n[1], n[0]])
    return r, n, t, R * psi_i + R * psi_j, psi_i - psi_j


@pytest.mark.parametrize("state", [A, B, C, D])
@pytest.mark.parametrize("sign", [-1, 1], ids=["compression", "tension"])
def test_table1_forces_transmitted_by_each_state(state, sign):
    """Table 1 of the paper on one deformed pair: |dr| = 0.004, a tangential offset 0.001 and
    spins -0.001 and 0.004 (ds ~ -0.002, dtheta = 0.005: Fr, Fs and M would all be nonzero for
    an intact bond), body 1 moving tangentially (Vt > 0); compression (r < r0) and tension
    (r > r0).

    Asserted, against closed-form kinematics, on bodies.force, bodies.torque and
    interactions.force (rel 1e-9, zero meaning exactly 0.0):
      A: Fr = Kr dr, Fs = Ks ds, M = Km dtheta, all nonzero; f1 = -Fr n - Fs (L0/r) t = -f0,
         torques Fs a + M and Fs a - M;
      B: r < r0: Fr = Kr dr < 0, |Fs| = mu_d |Fr| against Vt, M = 0 (torques both Fs a: no
         moment); r > r0: nothing;
      C: r < r0: Fr = Kr dr, Fs = Kt ds (the static spring, Kt = Ks, anchored at the bond's
         reference), |Fs| < mu_s |Fr|, M = 0; r > r0: nothing;
      D: nothing, even overlapping."""
    pos1 = (L0 + sign * 0.004, 0.001)
    s = table1_scene(pos1, 0.004, (0.0, 0.1), state)
    r, n, t, ds, dth = closed_form(s)
    dr = r - L0
    f0, f1 = s.bodies.force[0].copy(), s.bodies.force[1].copy()
    tq = s.bodies.torque.copy()
    Fr, Fs, M = s.interactions.force[0]
    zero = (state == D) or (state in (B, C) and dr > 0)
    if zero:
        assert np.all(f0 == 0.0) and np.all(f1 == 0.0) and np.all(tq == 0.0)
        assert Fr == 0.0 and Fs == 0.0 and M == 0.0
        return
    assert Fr == pytest.approx(KR * dr, rel=1e-9)
    if state == A:
        assert Fs == pytest.approx(KS * ds, rel=1e-9) and M == pytest.approx(KM * dth, rel=1e-9)
        assert min(abs(Fr), abs(Fs), abs(M)) > 0.1
    else:
        assert Fr < 0 and M == 0.0
        if state == B:
            assert Fs == pytest.approx(MU_D * abs(Fr), rel=1e-12) and Fs > 0  # Vt > 0
        else:
            assert Fs == pytest.approx(KS * ds, rel=1e-9) and 0 < abs(Fs) < MU_S * abs(Fr)
    expect_f1 = -Fr * n - Fs * L0 / r * t
    assert f1 == pytest.approx(expect_f1, rel=1e-9, abs=1e-12) and np.all(f0 == -f1)
    assert tq[0] == pytest.approx(Fs * R + M, rel=1e-9) and tq[1] == pytest.approx(Fs * R - M, rel=1e-9)
    if state != A:
        assert tq[0] == tq[1]  # the shear force's moment only: no bending moment


# ---- friction on a bonded row ----------------------------------------------------------------

class PushLoad(ml.PyEngine):
    """Pressing force N(t) = N0 sin^2(pi t / (2 T1)) (t < T1, then N0) downward and tangential
    force T(t) = rate (t - t2) (t > t2) along +x on one body."""
    role = "force"

    def __init__(self, body, N0, T1, rate, t2):
        super().__init__()
        self.body, self.N0, self.T1, self.rate, self.t2 = body, N0, T1, rate, t2

    def N(self, t):
        return self.N0 * math.sin(0.5 * math.pi * min(t, self.T1) / self.T1) ** 2

    def T(self, t):
        return max(0.0, self.rate * (t - self.t2))

    def action(self, s):
        s.bodies.force[self.body] += (self.T(s.time), -self.N(s.time))


class SliderRecorder(ml.PyEngine):
    """Per step: step, T, resistance T - fx (fx: total force on the slider, so T - fx is the
    horizontal force of the contact against the push), contact Fr, Fs and state."""
    role = "output"

    def __init__(self, load):
        super().__init__()
        self.load = load
        self.rows = []

    def action(self, s):
        L = s.interactions
        T = self.load.T(s.time)
        k = len(L) - 1
        Fr, Fs = (L.force[k, 0], L.force[k, 1]) if L.kind[k] == 1 else (0.0, 0.0)
        self.rows.append((s.step, T, T - s.bodies.force[self.load.body, 0], Fr, Fs, L.state[k] if L.kind[k] else -1))


@pytest.mark.parametrize("made_by", ["collider", "contact"])
def test_friction_static_then_sliding_on_a_bonded_row(made_by):
    """A particle pressed (N0 = 1) onto the middle particle of a fixed, bonded row of five and
    pushed sideways by a tangential force T ramping at 0.06 per unit time (1000 increments up to
    mu_s N0) starts to slide when T reaches mu_s N0 and then slides against mu_d N0.

    The contact is found by ml.contact.Grid (the slider has no link) or made beforehand with
    scene.interactions.contact (the collider must then not add a second one). Phase 1 (t < 3):
    N ramps smoothly (sin^2 over 2 time units) with the slider's x and spin blocked, so that it
    touches with Vt = 0 exactly: D -> C (rule h). Phase 2: x is freed and T ramps, the slider
    started at the quasi-static creep velocity rate / (Kt (L0/r)^2) of the static spring (no
    transient); its spin stays blocked (a sliding block, not a rolling disc).

    Asserted (1% each, the brief's tolerance; what eats into it: the normal force's residual
    oscillation after the ramp, 0.25% measured, the tilt of the contact normal over the static
    creep and the first slide, N sin(phi) ~ 0.2% of mu_s N0, and one load increment, 0.1%):
    the slip onset (C -> B) comes at T = mu_s N0 within 1%; during the 10 steps after it the
    resistance T - fx is mu_d N0 within 1% at every step; all through the static phase the
    locked contact carries |Fs| < mu_s |Fr| and while sliding |Fs| = mu_d |Fr| (rel 1e-12);
    exactly one contact link exists."""
    N0, T1, t2, rate = 1.0, 2.0, 3.0, 0.06
    s = ml.Scene(dt=DT)
    row = [s.bodies.add((2.0 * k, 0.0), mass=1.0, radius=R) for k in range(5)]
    for k in range(4):
        s.interactions.bond(row[k], row[k + 1], KR, KS, KM, FR0, FS0, M0, mu_s=MU_S, mu_d=MU_D)
    s.bodies.fix(row)
    sl = s.bodies.add((4.0, L0), mass=1.0, radius=R)  # just touching the middle particle
    if made_by == "contact":
        s.interactions.contact(row[2], sl, Kr=KR, Ks=KS, mu_s=MU_S, mu_d=MU_D)
    s.bodies.block([sl], "xt", velocity=(0.0, 0.0), omega=0.0)
    load = PushLoad(sl, N0, T1, rate, t2)
    rec = SliderRecorder(load)
    s.engines = engines(load, recorders=[rec])
    s.run(steps=int(round(t2 / DT)))
    assert len(s.interactions) == 5 and s.interactions.kind[4] == 1 and s.interactions.state[4] == C
    ev = s.events()
    assert list(ev["kind"]) == [KIND["touch"]] and ev["to_state"][0] == C  # D -> C, rule (h)
    fr_hold = np.array(rec.rows)[-100:, 3]
    assert np.all(np.abs(-fr_hold / N0 - 1) < 3e-3)  # settled normal force (measured 0.25%)
    s.bodies.flags[sl] &= ~np.uint32(1)  # free x
    r = frame(s, row[2], sl)[0]
    s.bodies.vel[sl, 0] = rate / (KS * (L0 / r) ** 2)
    s.run(until=lambda s: s.interactions.state[4] == B, max_steps=1500)
    s.run(steps=10)
    assert len(s.interactions) == 5
    rows = np.array(rec.rows)
    ev = s.events()
    k = list(ev["kind"]).index(KIND["slip_onset"])
    n_slip = ev["step"][k]
    i = int(np.where(rows[:, 0] == n_slip)[0][0])
    T_slip = rows[i, 1]
    assert abs(T_slip / (MU_S * N0) - 1) < 0.01, T_slip
    resist = rows[i + 1:i + 11, 2]
    assert np.all(np.abs(resist / (MU_D * N0) - 1) < 0.01), resist
    static = rows[(rows[:, 5] == C)]
    assert np.all(np.abs(static[:, 4]) < MU_S * np.abs(static[:, 3]))
    sliding = rows[(rows[:, 5] == B)]
    assert len(sliding) == 11
    np.testing.assert_allclose(np.abs(sliding[:, 4]), MU_D * np.abs(sliding[:, 3]), rtol=1e-12)


# ---- collider --------------------------------------------------------------------------------

class PairRecorder(ml.PyEngine):
    """Per step: distance of bodies 0 and 1, number of links, state of link 0 (-1: none)."""
    role = "output"

    def __init__(self):
        super().__init__()
        self.rows = []

    def action(self, s):
        L = s.interactions
        self.rows.append((s.step, frame(s)[0], len(L), int(L.state[0]) if len(L) else -1))


def test_collider_finds_and_removes_a_contact_between_unbonded_particles():
    """Two unbonded particles approach head-on (relative speed 1, from 3.005 apart), collide
    elastically (Kr = 1000 contact) and fly apart. ml.contact.Grid (margin 0.1: reach 2.2).

    Asserted: the contact exists at exactly the steps from the first one with distance <= 2.2
    (step 81 in closed form, 3.005 - 0.01 n) to the last one before the separating pair passes
    2.2 again (at each step: link present <=> found and not yet past the reach on the way out);
    it goes D -> C at the touch (head-on: Vt = 0, rule h) and C -> D when r >= 2R again (rule
    f); published contact.found == contact.removed == 1; the pair rebounds at a relative speed
    in [1, 1.06) (an elastic contact; see the comment for the excess)."""
    s = ml.Scene(dt=DT)
    s.bodies.add((0.0, 0.0), mass=1.0, radius=R)
    s.bodies.add((3.005, 0.0), mass=1.0, radius=R)
    s.bodies.vel[0] = (0.5, 0.0)
    s.bodies.vel[1] = (-0.5, 0.0)
    rec = PairRecorder()
    s.engines = engines(recorders=[rec], collider=ml.contact.Grid(Kr=KR, Ks=KS, mu_s=MU_S, mu_d=MU_D))
    s.run(steps=200)
    rows = np.array(rec.rows)
    d, nl, st = rows[:, 1], rows[:, 2].astype(int), rows[:, 3].astype(int)
    found = first_step(d, lambda v: v <= 2.2)
    assert found == 81
    turn = int(np.argmin(d))
    out = turn + first_step(d[turn:], lambda v: v > 2.2)  # first step past the reach, leaving
    present = np.zeros(len(d), dtype=int)
    present[found - 1:out - 1] = 1
    np.testing.assert_array_equal(nl, present)
    touching = st[nl == 1]
    assert set(touching) == {C, D} and st[d < L0].tolist() == [C] * int((d < L0).sum())
    assert d.min() < L0 - 0.01
    pub = s.published()
    assert (pub["contact.found"], pub["contact.removed"]) == (1.0, 1.0)
    # The contact pushed the pair apart: the rebound speed is the approach speed, up to the
    # energy of the first touching step's overlap delta0 = 0.005, which no force paid for (a
    # contact force switches on at t+ of the step it is found touching, rules g, h): measured
    # 1.050 at dt = 0.01 (kinetic gain 0.0257 ~ Kr delta0^2); bound 1.06.
    assert 1.0 <= s.bodies.vel[1, 0] - s.bodies.vel[0, 0] < 1.06


def test_collider_idle_while_every_link_is_intact():
    """Three particles in a triangle of side 2 with two bonds (0-1, 1-2): bodies 0 and 2 touch
    but are not linked. While both bonds are intact the collider adds nothing (10 steps); with
    always=True it finds the pair 0-2 at once (positive control); once bond 0-1 is broken (state
    D) the default collider searches around bodies 0 and 1 and finds 0-2, and only that pair
    (0-1 is already linked)."""
    def triangle(**grid):
        s = ml.Scene(dt=DT)
        s.bodies.add((0.0, 0.0), mass=1.0, radius=R)
        s.bodies.add((L0, 0.0), mass=1.0, radius=R)
        s.bodies.add((0.5 * L0, 0.5 * math.sqrt(3.0) * L0), mass=1.0, radius=R)
        for i, j in ((0, 1), (1, 2)):
            s.interactions.bond(i, j, KR, KS, KM, FR0, FS0, M0, mu_s=MU_S, mu_d=MU_D)
        s.bodies.fix([0, 1, 2])
        s.engines = engines(collider=ml.contact.Grid(**grid))
        return s

    s = triangle()
    s.run(steps=10)
    assert len(s.interactions) == 2 and s.published()["contact.found"] == 0.0
    s_all = triangle(always=True)
    s_all.run(steps=1)
    assert len(s_all.interactions) == 3 and sorted(s_all.interactions.ids[2]) == [0, 2]
    s.interactions.set_state(0, D)
    s.run(steps=1)
    assert len(s.interactions) == 3 and sorted(s.interactions.ids[2]) == [0, 2]
    assert s.interactions.kind.tolist() == [0, 0, 1]
    s.run(steps=5)
    assert len(s.interactions) == 3 and s.published()["contact.found"] == 1.0


# ---- energy released by a break ----------------------------------------------------------------

class StrainProbe(ml.PyEngine):
    """Records the energy ledger as the forces of the step left it (placed before the fracture
    engine: the state at t- + dt)."""
    role = "output"

    def __init__(self):
        super().__init__()
        self.rows = []

    def action(self, s):
        self.rows.append(s.energy())


@pytest.mark.parametrize("case", ["tension_D", "shear_B", "bending_C"])
def test_break_releases_the_strain_energy_minus_what_the_contact_keeps(case):
    """A two-particle break at the first step, body 1 prescribed (blocked) so that the geometry
    at the break is known in closed form, with all three deformations present:
      tension_D: dr = +0.0102 (Fr/Fr0 = 1.02) -> D (rule b); the contact keeps nothing;
      shear_B:   dr = -0.005, Fs = 9 (criterion 1.3), moving tangentially -> B (rule a); the
                 contact keeps its radial compression Kr dr^2 / 2;
      bending_C: dr = -0.005, M = 1.5 M0, Fs = 1 < mu_s |Fr| = 3, at rest -> C; the contact
                 keeps Kr dr^2 / 2 and the static spring Fs^2 / (2 Kt).

    Asserted (rel 1e-9, round-off of sums of a few terms): scene.energy()['released'] equals the
    bond's strain energy Kr dr^2/2 + Ks ds^2/2 + Km dtheta^2/2 from the closed-form kinematics
    minus what the contact keeps; equals the drop of the ledger's strain energy across the break
    (t- to t+, the contact's energy being booked as strain_contact and strain_friction_spring);
    scene.events() holds one break at step 1 with that energy, from A to the expected state."""
    x0 = L0 - 0.005
    if case == "tension_D":
        th = 0.002
        phi = (R * th + 0.5 / KS) / L0
        pos, rr, vel, want, kind = None, L0 + 0.0102, (0.0, 0.0), D, "tensile_break"
    elif case == "shear_B":
        th = 0.001
        phi = (R * th + 9.0 / KS) / L0
        rr, vel, want, kind = x0, None, B, "shear_break"
    else:
        th = 1.5 * M0 / KM
        phi = (R * th + 1.0 / KS) / L0
        rr, vel, want, kind = x0, (0.0, 0.0), C, "shear_break"
    if vel is None:  # tangential, 1e-3: Vt != 0
        vel = (-1e-3 * math.sin(phi), 1e-3 * math.cos(phi))
    # Positions at step 1 (the break) are pos + vel dt: start one step back.
    pos = np.array([rr * math.cos(phi), rr * math.sin(phi)]) - np.array(vel) * DT
    s = prescribed_pair(tuple(pos), vel, theta1=th)
    probe = StrainProbe()
    lst = s.engines
    k_frac = [type(e).__name__ for e in lst].index("Combined")
    s.engines = lst[:k_frac] + [probe] + lst[k_frac:]
    s.run(steps=1)
    assert s.interactions.state[0] == want
    r, n, t, ds, dth = closed_form(s)
    dr = r - L0
    stored = 0.5 * (KR * dr ** 2 + KS * ds ** 2 + KM * dth ** 2)
    kept = 0.0 if want == D else 0.5 * KR * dr ** 2
    if want == C:
        kept += 0.5 * (KS * ds) ** 2 / KS  # the spring takes the bond's shear force, Kt = Ks
    e_before, e_after = probe.rows[0], s.energy()
    released = e_after["released"]
    assert e_before["released"] == 0.0
    assert released == pytest.approx(stored - kept, rel=1e-9)
    assert released == pytest.approx(e_before["strain"] - e_after["strain"], rel=1e-9)
    assert e_after["strain"] == pytest.approx(kept, rel=1e-9, abs=1e-15)
    terms = (KR * dr ** 2, KS * ds ** 2, KM * dth ** 2)
    assert min(terms) > 1e-3 * max(terms)  # all three deformations present
    ev = s.events()
    assert list(ev["kind"]) == [KIND[kind]] and ev["step"][0] == 1
    assert (ev["from_state"][0], ev["to_state"][0]) == (A, want)
    assert ev["energy"][0] == released


def test_ramped_tensile_break_books_fr0_squared_over_2kr():
    """The slow tension ramp of test_pure_load_breaks_at_its_strength (Fr = Fr0 within one
    increment at the break, no shear, no bending): released energy = Fr_b^2 / (2 Kr), Fr_b the
    bond force at the break step (rel 1e-9), in [Fr0^2, (Fr0 + dlam)^2] / (2 Kr) (0.05 and one
    load increment above); the event has the same energy and the ledger balance is unchanged by the
    break (what the bond held is now booked as released: |change| < 1e-9 of it)."""
    dlam = FR0 / 1000.5
    s, load, rec = ramp_pair(dlam / DT, a=1.0)
    probe = StrainProbe()
    lst = s.engines
    k_frac = [type(e).__name__ for e in lst].index("Combined")
    s.engines = lst[:k_frac] + [probe] + lst[k_frac:]
    run_to_break(s, 1200)
    Fr_b = np.array(rec.rows)[-1, 2]
    e = s.energy()
    assert e["released"] == pytest.approx(Fr_b ** 2 / (2 * KR), rel=1e-9)
    assert FR0 ** 2 / (2 * KR) <= e["released"] < (FR0 + dlam) ** 2 / (2 * KR)
    assert s.events()["energy"][0] == e["released"]
    assert abs(e["balance"] - probe.rows[-1]["balance"]) < 1e-9 * e["released"]
