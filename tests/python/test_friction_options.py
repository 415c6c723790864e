"""The friction options of issue 5 (doc/seismicity.md, "Slip weakening, re-lock rule and
anchor at the sliding force"): friction.Coulomb d_c (slip weakening), friction.States
relock_steps / relock_vt (re-lock after n quiet checks) and anchor_on_lock (the static spring
anchored at the sliding force on re-lock), on one contact with a known normal force, and a
bitwise checkpoint restart of a fracture run with all of them on.

The contact: body 0 fixed at the origin, body 1 (radius 1, contact distance L0 = 2, arms
a_i = a_j = 1) held at x = x0 = 1.99 (overlap 0.01: N = Kr (L0 - x0) = 10 exactly to round-off,
Kr = 1000, Kt = Ks = Kr / 3, mu_s = 0.6, mu_d = 0.4), first pushed in radially at rest so it
locks (rule h), then spun at a prescribed omega: the bond direction does not turn, so the shear
coordinate is s = a_j psi_j = -a_j (theta_j - theta_j0), a slip of a_j |omega| dt = 1e-4 per step
(omega = 0.01, dt = 0.01) under a constant normal force, and Vt = 0 exactly when omega = 0.
"""
import math

import numpy as np
import pytest

import mesolith as ml
import mesolith.experiments as ex
from conftest import omp_threads
from test_checkpoint import assert_same_bits, redirect_recorders, small_scene

KR, KS, MU_S, MU_D = 1000.0, 1000.0 / 3.0, 0.6, 0.4
X0, DT, W = 1.99, 0.01, 0.01
N = KR * (2.0 - X0)          # 10
STEP = 1.0 * W * DT          # slip per step, a_j omega dt = 1e-4
B, C = 1, 2


@pytest.fixture(autouse=True)
def _one_thread():
    with omp_threads(1):
        yield


def spun_contact(d_c=0.0, relock_steps=1, relock_vt=0.0, anchor_on_lock="zero", relock="vt"):
    """The contact above, locked at rest (rule h); returns the scene with body 1 not yet spinning."""
    s = ml.Scene(dt=DT)
    s.bodies.add((0.0, 0.0), mass=1.0, radius=1.0)
    s.bodies.add((2.0, 0.0), mass=1.0, radius=1.0)
    s.interactions.contact(0, 1, Kr=KR, Ks=KS, mu_s=MU_S, mu_d=MU_D)
    s.bodies.pos[1] = (X0 + 0.001, 0.0)
    s.bodies.fix([0])
    s.bodies.block([1], "xyt", velocity=(-0.1, 0.0), omega=0.0)
    s.engines = [ml.integrate.Verlet(), ml.friction.Coulomb(d_c=d_c),
                 ml.friction.States(relock_steps=relock_steps, relock_vt=relock_vt, anchor_on_lock=anchor_on_lock,
                                    relock=relock)]
    s.run(steps=1)
    assert int(s.interactions.state[0]) == C
    s.bodies.vel[1] = (0.0, 0.0)
    s.run(steps=1)
    assert int(s.interactions.state[0]) == C and s.bodies.pos[1, 0] == pytest.approx(X0, abs=1e-15)
    return s


def spin_to_onset(s, omega=W, max_steps=2000):
    """Spins body 1 at omega until the slip onset; returns the step count to it."""
    s.bodies.omega[1] = omega
    for n in range(1, max_steps + 1):
        s.run(steps=1)
        if int(s.interactions.state[0]) == B:
            return n
    raise AssertionError("no slip onset")


def forces(s):
    Fr, Fs, _ = s.interactions.force[0]
    return float(Fr), float(Fs)


def event_kinds(s):
    return [ml.Scene.EVENT_KINDS[k] for k in s.events()["kind"]]


# ---- slip weakening (friction.Coulomb d_c) ----------------------------------------------------

@pytest.mark.parametrize("d_c", [0.0, 0.005])
def test_slip_weakening_force_and_work(d_c):
    """Sliding at constant speed under a constant normal force N: with d_c > 0 the friction force
    falls linearly from mu_s N at the onset to mu_d N at a slip of d_c and stays there; with
    d_c = 0 it is mu_d N from the onset (the paper's instant switch). The episode's friction
    work (the slip_end event, the ledger's slip_work and dissipated_friction) is the integral
    (mu_s + mu_d)/2 N d_c + mu_d N (d - d_c) over a total slip d = 2.5 d_c.

    Tolerances: slip_d is the sum of |increments| of s = -a_j (theta - theta0), theta advanced
    by omega dt per step in floating point: each increment is 1e-4 to ~1e-16 absolute, so
    slip_d = n 1e-4 to 1e-12 relative after 125 steps (asserted 1e-9). The force equals
    mu(slip_d) N to round-off (1e-12 relative). The trapezoidal rule of the work is exact on
    the linear pieces; the kink at d_c falls on a step point up to the round-off of slip_d, so
    the work equals the closed form to 1e-9 relative. The ledger balance closes to 1e-9 of the
    work, compared at rest (after the re-lock): while body 1 spins, the support's work lags the
    friction work by a constant part of a step (measured 2.5e-5 while sliding, 2e-16 at rest)."""
    s = spun_contact(d_c=d_c)
    b0 = s.energy()["balance"]
    n_on = spin_to_onset(s)
    assert n_on > 100
    th_on = float(s.bodies.theta[1])
    Fr, Fs = forces(s)
    assert Fr == pytest.approx(-N, rel=1e-12)
    mu0 = MU_S if d_c > 0 else MU_D
    assert abs(Fs) == pytest.approx(mu0 * N, rel=1e-12)  # the first sliding evaluation: no slip yet
    d_total = 2.5 * 0.005
    n_slide = int(round(d_total / STEP))
    Fs_seen, D_seen = [], []
    for n in range(1, n_slide + 1):
        s.run(steps=1)
        assert int(s.interactions.state[0]) == B
        Fs_seen.append(abs(forces(s)[1]))
        D_seen.append(float(s.interactions.slip_d[0]))
    D_seen, Fs_seen = np.array(D_seen), np.array(Fs_seen)
    np.testing.assert_allclose(D_seen, STEP * np.arange(1, n_slide + 1), rtol=1e-9)
    if d_c > 0:
        mu = MU_S - (MU_S - MU_D) * np.minimum(D_seen / d_c, 1.0)
    else:
        mu = np.full_like(D_seen, MU_D)
    np.testing.assert_allclose(Fs_seen, mu * N, rtol=1e-12)
    if d_c > 0:  # a real fall: halfway through d_c the force is between the two levels
        k = int(round(0.5 * d_c / STEP)) - 1
        assert Fs_seen[k] == pytest.approx(0.5 * (MU_S + MU_D) * N, rel=1e-9)
    d = abs(float(s.bodies.theta[1]) - th_on) * 1.0
    assert d == pytest.approx(d_total, rel=1e-9)
    s.bodies.omega[1] = 0.0
    s.run(steps=1)
    assert int(s.interactions.state[0]) == C  # Vt = 0: rule (c)
    W_expect = 0.5 * (MU_S + MU_D) * N * d_c + MU_D * N * (d - d_c)
    ev = s.events()
    assert event_kinds(s) == ["slip_onset", "slip_end"]
    work = float(ev["energy"][1])
    assert work == pytest.approx(W_expect, rel=1e-9)
    e = s.energy()
    assert e["slip_work"] == pytest.approx(work, rel=1e-12)
    assert e["dissipated_friction"] == pytest.approx(work, rel=1e-12)
    assert abs(e["balance"] - b0) <= 1e-9 * work
    p = s.published()
    assert p["friction.episodes_ended"] == 1 and p["friction.ended_slip"] == pytest.approx(d, rel=1e-9)
    assert float(s.interactions.slip_d[0]) == 0.0  # reset at the end of the episode


def test_slip_weakening_restarts_at_each_onset_and_not_outside_episodes():
    """The slip coordinate of d_c restarts at every slip onset: a second episode starts again
    at mu_s N. Sliding that starts from a touch (rule g, not an episode) uses mu_d (asserted
    exactly, rel 1e-12)."""
    d_c = 0.005
    s = spun_contact(d_c=d_c)
    spin_to_onset(s)
    s.run(steps=80)  # past d_c: mu_d
    assert abs(forces(s)[1]) == pytest.approx(MU_D * N, rel=1e-12)
    s.bodies.omega[1] = 0.0
    s.run(steps=1)
    assert int(s.interactions.state[0]) == C
    spin_to_onset(s)
    assert abs(forces(s)[1]) == pytest.approx(MU_S * N, rel=1e-12)
    # a touch while sliding (rule g): D -> B, no episode, mu_d from the first evaluation
    t = ml.Scene(dt=DT)
    t.bodies.add((0.0, 0.0), mass=1.0, radius=1.0)
    t.bodies.add((X0, 0.0), mass=1.0, radius=1.0)
    t.interactions.contact(0, 1, Kr=KR, Ks=KS, mu_s=MU_S, mu_d=MU_D)
    t.bodies.fix([0])
    t.bodies.block([1], "xyt", velocity=(0.0, 0.0), omega=W)
    t.engines = [ml.integrate.Verlet(), ml.friction.Coulomb(d_c=d_c), ml.friction.States()]
    t.run(steps=2)
    assert int(t.interactions.state[0]) == B and t.published()["friction.episodes"] == 0
    assert abs(forces(t)[1]) == pytest.approx(MU_D * N, rel=1e-12)


# ---- the re-lock rule (friction.States relock_steps, relock_vt) -------------------------------

def test_relock_after_n_quiet_checks():
    """relock_steps = 3: a sliding contact keeps sliding through a single reversal of Vt (one
    step at -omega, then +omega again: two checks with a sign change, then a check that is not
    quiet restarts the count), while with the default (rule (c)) the same reversal locks it at
    once. Stopped (Vt = 0 at every check), it re-locks at exactly the third check; relock_vt: a
    slow slide (|Vt| = 5e-5 <= relock_vt = 1e-4) counts as quiet too, a faster one (2e-4) does
    not. States asserted exactly, step by step."""
    for n_req, want in ((1, [C]), (3, [B, B, B, B])):
        s = spun_contact(relock_steps=n_req)
        spin_to_onset(s)
        s.run(steps=5)
        seq = []
        for om in (-W, W, W, W)[:len(want)]:
            s.bodies.omega[1] = om
            s.run(steps=1)
            seq.append(int(s.interactions.state[0]))
        assert seq == want, (n_req, seq)
        if n_req == 3:
            assert int(s.interactions.quiet[0]) == 0  # the slide after the reversal restarted the count
            s.bodies.omega[1] = 0.0
            seq = []
            for _ in range(3):
                s.run(steps=1)
                seq.append(int(s.interactions.state[0]))
            assert seq == [B, B, C]
            assert int(s.interactions.quiet[0]) == 0  # reset at the transition
            assert event_kinds(s) == ["slip_onset", "slip_end"]
    s = spun_contact(relock_steps=2, relock_vt=1e-4)
    spin_to_onset(s)
    s.bodies.omega[1] = 2e-4
    s.run(steps=3)
    assert int(s.interactions.state[0]) == B
    s.bodies.omega[1] = 5e-5
    s.run(steps=1)
    assert int(s.interactions.state[0]) == B and abs(int(s.interactions.quiet[0])) == 1
    s.run(steps=1)
    assert int(s.interactions.state[0]) == C


# ---- the anchor at the sliding force (friction.States anchor_on_lock) -------------------------

@pytest.mark.parametrize("d_c", [0.0, 0.02])
def test_anchor_at_the_sliding_force_keeps_the_shear_force_and_closes_the_books(d_c):
    """anchor_on_lock = 'sliding_force': right after the re-lock the static force is the last
    sliding force, Fs = mu N sign (mu = mu_d, or mu(D) while still weakening with d_c = 0.02 >
    the slip 0.01), rel 1e-12 (us0 = Fs / Kt, the positions do not move at the lock); the spring
    holds E0 = Fs^2 / (2 Kt), taken from the friction work: dissipated_friction, the episode's
    work (slip_end) and slip_work are W - E0 (W the episode's sliding work, as with the zero
    anchor on the same motion), published lock_energy = E0, and the ledger balance at rest is
    unchanged (1e-9 of W; see test_slip_weakening_force_and_work for why at rest). Spun on in the same sense, the pre-loaded contact slips again after the slip
    (mu_s - mu) N / Kt (to one step) instead of mu_s N / Kt from zero; the second onset releases
    the whole spring energy (mu_s N)^2 / (2 Kt) (rel 2 %: the overshoot of the step crossing the
    threshold) and the books still close (stopped again: it re-locks, and the balance at rest
    is unchanged, 1e-9 of W)."""
    res = {}
    for anchor in ("zero", "sliding_force"):
        s = spun_contact(d_c=d_c, anchor_on_lock=anchor)
        b0 = s.energy()["balance"]
        n1 = spin_to_onset(s)
        s.run(steps=100)
        D = float(s.interactions.slip_d[0])
        Fs_slide = forces(s)[1]
        s.bodies.omega[1] = 0.0
        s.run(steps=1)
        assert int(s.interactions.state[0]) == C
        e = s.energy()
        res[anchor] = dict(n1=n1, D=D, Fs_slide=Fs_slide, Fs_lock=forces(s)[1], e=e, b0=b0,
                           work=float(s.events()["energy"][-1]), lock=s.published()["friction.lock_energy"],
                           us0=float(s.interactions.us0[0]), s=s)
    z, a = res["zero"], res["sliding_force"]
    assert z["Fs_slide"] == a["Fs_slide"] and z["D"] == a["D"]  # the same motion up to the lock
    mu = MU_D if d_c == 0 else MU_S - (MU_S - MU_D) * z["D"] / d_c
    assert abs(z["Fs_slide"]) == pytest.approx(mu * N, rel=1e-12)
    assert z["Fs_lock"] == 0.0 and z["us0"] == 0.0 and z["lock"] == 0.0
    assert a["Fs_lock"] == pytest.approx(a["Fs_slide"], rel=1e-12)
    E0 = a["Fs_slide"] ** 2 / (2 * KS)
    assert a["lock"] == pytest.approx(E0, rel=1e-12)
    W_zero = z["work"]
    assert W_zero > 1.4 * E0  # the episode holds all of E0 (it is taken from its work in full)
    assert a["work"] == pytest.approx(W_zero - E0, rel=1e-12)
    assert a["e"]["slip_work"] == pytest.approx(W_zero - E0, rel=1e-12)
    assert a["e"]["dissipated_friction"] == pytest.approx(W_zero - E0, rel=1e-12)
    assert a["e"]["strain_friction_spring"] == pytest.approx(E0, rel=1e-12)
    for r in (z, a):
        assert abs(r["e"]["balance"] - r["b0"]) <= 1e-9 * W_zero
    # spun on in the same sense: the second onset
    for anchor, r in res.items():
        s = r["s"]
        released0 = s.energy()["released"]
        n2 = spin_to_onset(s)
        r["n2"] = n2
        r["released2"] = s.energy()["released"] - released0
        s.bodies.omega[1] = 0.0  # at rest again (it re-locks): the balance is compared at rest
        s.run(steps=1)
        assert int(s.interactions.state[0]) == C
        assert abs(s.energy()["balance"] - r["b0"]) <= 1e-9 * W_zero
    assert abs(z["n2"] - z["n1"]) <= 1  # from a zero anchor both times (to the step the threshold falls in)
    n_pred = (MU_S * N - abs(a["Fs_slide"])) / KS / STEP
    assert abs(a["n2"] - n_pred) <= 1.0, (a["n2"], n_pred)
    for r in (z, a):
        assert r["released2"] == pytest.approx((MU_S * N) ** 2 / (2 * KS), rel=0.02)


def test_bad_values_raise_naming_the_parameter():
    with pytest.raises(ml.ParameterError, match=r"friction\.Coulomb\.d_c = -0\.1 is out of range: allowed 0 <= d_c"):
        ml.friction.Coulomb(d_c=-0.1)
    with pytest.raises(ml.ParameterError, match=r"d_c.*out of range"):
        ml.friction.Coulomb(d_c=float("nan"))
    with pytest.raises(ml.ParameterError, match=r"friction\.States\.relock_steps = 0 is out of range: allowed 1 <="):
        ml.friction.States(relock_steps=0)
    with pytest.raises(ml.ParameterError, match=r"friction\.States\.relock_vt = -1 is out of range"):
        ml.friction.States(relock_vt=-1.0)
    with pytest.raises(ml.ParameterError, match=r"anchor_on_lock = 'force' is out of range: allowed one of 'zero', "
                                                r"'sliding_force'"):
        ml.friction.States(anchor_on_lock="force")
    f = ml.friction.States()
    with pytest.raises(ml.ParameterError, match="anchor_on_lock"):
        f.anchor_on_lock = "Zero"
    assert f.anchor_on_lock == "zero"
    with pytest.raises(ml.ParameterError, match="friction option 'dc' is unknown"):
        ex.friction_options({"dc": 1.0})
    with pytest.raises(ml.ParameterError, match=r"relock = 'static' is out of range: allowed one of 'vt', 'cone'"):
        ml.friction.States(relock="static")
    with pytest.raises(ml.ParameterError, match="relock"):
        f.relock = "Cone"
    assert f.relock == "vt"
    s = spun_contact()
    for e in s.engines:
        if e._type == "friction.States":
            e.relock, e.relock_vt = "cone", 1e-3
    with pytest.raises(ml.ParameterError, match=r"relock_vt = 0\.001.* with relock = 'cone': allowed 0"):
        s.run(steps=1)


# ---- the static-cone re-lock (friction.States relock = 'cone') --------------------------------

# The force needed to stick this step, |F0 + Kt Vt dt| <= mu_s N, on the spun contact: with
# |Vt| = a_j |omega| = |omega|, Kt dt = 10/3, N = 10. anchor 'sliding_force' (F0 = mu_d N dir):
# the contact re-locks while sliding on in the same sense iff |omega| <= (mu_s - mu_d) N / (Kt dt)
# = 0.6, after a reversal iff |omega| <= (mu_s + mu_d) N / (Kt dt) = 3; anchor 'zero' (F0 = 0):
# iff |omega| <= mu_s N / (Kt dt) = 1.8, either sense.
KTDT = KS * DT


@pytest.mark.parametrize("anchor, limit_same, limit_reversed", [
    ("sliding_force", (MU_S - MU_D) * N / KTDT, (MU_S + MU_D) * N / KTDT),
    ("zero", MU_S * N / KTDT, MU_S * N / KTDT)])
def test_cone_relocks_where_the_sticking_force_is_inside_the_static_cone(anchor, limit_same, limit_reversed):
    """relock = 'cone' on one contact: after the slip onset (spun at omega = 0.01), the next
    check with body 1 spun at f times the limit of the formula above (1 +- 2 %, in the same
    sense and reversed) re-locks it for f < 1 and leaves it sliding for f > 1 (states asserted
    exactly; it goes on sliding at f > 1 for 20 checks). With the default relock = 'vt' none of
    the same-sense cases re-locks (Vt never vanishes), the reversed ones all do."""
    assert limit_same == pytest.approx(0.6 if anchor == "sliding_force" else 1.8, rel=1e-12)
    for sense, limit in ((1.0, limit_same), (-1.0, limit_reversed)):
        for f, want in ((0.98, C), (1.02, B)):
            for relock in ("cone", "vt"):
                s = spun_contact(anchor_on_lock=anchor, relock=relock)
                spin_to_onset(s)
                s.bodies.omega[1] = sense * f * limit
                s.run(steps=1)
                got = int(s.interactions.state[0])
                if relock == "vt":
                    assert got == (B if sense > 0 else C), (anchor, sense, f)
                    continue
                assert got == want, (anchor, sense, f, got)
                if want == B and sense > 0:
                    for _ in range(20):
                        s.run(steps=1)
                        assert int(s.interactions.state[0]) == B
    # the slow drive of the onset itself (|omega| = 0.01, far inside the cone) re-locks at the first check
    s = spun_contact(anchor_on_lock=anchor, relock="cone")
    spin_to_onset(s)
    s.run(steps=1)
    assert int(s.interactions.state[0]) == C and event_kinds(s) == ["slip_onset", "slip_end"]


@pytest.mark.parametrize("anchor", ["zero", "sliding_force"])
def test_cone_relock_closes_the_energy_books(anchor):
    """relock = 'cone', relock_steps = 2: slid 30 steps outside the cone (omega = 1.05 x the
    same-sense limit), then inside it (0.9 x): it re-locks at the second quiet check exactly;
    stopped, the ledger balance at rest is the one before the spin (1e-9 of the episode's work,
    as test_slip_weakening_force_and_work), and the episode's work is that of the sliding
    (mu_d N times the slip) less the anchor energy E0 = (mu_d N)^2 / (2 Kt) with 'sliding_force'
    (rel 1e-9; d the slip of body 1 from the onset to the lock)."""
    limit = ((MU_S - MU_D) if anchor == "sliding_force" else MU_S) * N / KTDT
    s = spun_contact(anchor_on_lock=anchor, relock="cone", relock_steps=2)
    b0 = s.energy()["balance"]
    spin_to_onset(s)
    th0 = float(s.bodies.theta[1])
    s.bodies.omega[1] = 1.05 * limit
    s.run(steps=30)
    assert int(s.interactions.state[0]) == B
    s.bodies.omega[1] = 0.9 * limit
    s.run(steps=1)
    assert int(s.interactions.state[0]) == B and abs(int(s.interactions.quiet[0])) == 1
    s.run(steps=1)
    assert int(s.interactions.state[0]) == C
    d = abs(float(s.bodies.theta[1]) - th0)
    s.bodies.omega[1] = 0.0
    s.run(steps=3)
    assert int(s.interactions.state[0]) == C
    work = float(s.events()["energy"][-1])
    E0 = (MU_D * N) ** 2 / (2 * KS) if anchor == "sliding_force" else 0.0
    assert event_kinds(s) == ["slip_onset", "slip_end"]
    assert work == pytest.approx(MU_D * N * d - E0, rel=1e-9)  # every step of the slip worked at mu_d N
    e = s.energy()
    assert e["slip_work"] == pytest.approx(work, rel=1e-12)
    assert abs(e["balance"] - b0) <= 1e-9 * work


# ---- checkpoint restart with the options on ---------------------------------------------------

OPTIONS = dict(d_c=0.2, relock_steps=3, relock_vt=1e-3, anchor_on_lock="sliding_force", relock="vt")
CONE = dict(d_c=0.2, relock_steps=3, relock_vt=0.0, anchor_on_lock="sliding_force", relock="cone")


def _with_options(scene, options=OPTIONS):
    for e in scene.engines:
        if e._type == "friction.Coulomb":
            e.d_c = options["d_c"]
        if e._type == "friction.States":
            e.relock_steps, e.relock_vt = options["relock_steps"], options["relock_vt"]
            e.anchor_on_lock, e.relock = options["anchor_on_lock"], options["relock"]
    return scene


@pytest.mark.parametrize("options", [OPTIONS, CONE], ids=["vt", "cone"])
def test_restart_is_bitwise_with_the_friction_options(tmp_path, options):
    """The fracture run of test_checkpoint with d_c = 0.2 (r0 = 4), relock_steps = 3,
    relock_vt = 1e-3 and anchor_on_lock = 'sliding_force': a checkpoint taken while slip
    episodes are open (some links with slip_d > 0 and quiet > 0, asserted, so the new columns
    are exercised) restarts to the same bits (every column incl. slip_d and quiet, the ledger,
    published counts, events, catalog files) as the run never stopped; and the options change
    the run (negative control: it differs from the default run)."""
    with omp_threads(1):
        a = _with_options(small_scene(str(tmp_path / "a")), options)
        steps = 0
        for _ in range(40):  # to a step where episodes are open and some link is counting quiet checks
            a.run(steps=25)
            steps += 25
            if steps >= 400 and (a.interactions.slip_d > 0).any() and (a.interactions.quiet > 0).any():
                break
        assert (a.interactions.slip_d > 0).any() and (a.interactions.quiet > 0).any()
        a.save(str(tmp_path / "a.npz"))
        a.run(steps=300)
        assert a.published()["friction.lock_energy"] > 0
        b = ml.Scene.load(str(tmp_path / "a.npz"))
        assert [repr(e) for e in b.engines] == [repr(e) for e in a.engines]
        redirect_recorders(b, tmp_path, "a", "b")
        b.run(steps=300)
        assert_same_bits(a, b)
        for col in ("slip_d", "quiet"):
            assert getattr(a.interactions, col).tobytes() == getattr(b.interactions, col).tobytes(), col
        assert (tmp_path / "a" / "cat.csv").read_bytes() == (tmp_path / "b" / "cat.csv").read_bytes()
        c = small_scene(str(tmp_path / "c"))
        c.run(steps=a.step)
        assert c.interactions.state.tobytes() != a.interactions.state.tobytes()


def test_experiments_record_the_friction_options(tmp_path):
    """seismicity_run passes the options to the engines and records them in its run record
    (which b_value_study --reuse compares); friction_record reads records from before the
    options as the defaults."""
    eng = ex.compression_engines(_tiny_sample(), friction=dict(d_c=0.5, relock_steps=4, anchor_on_lock="sliding_force"))
    co = [e for e in eng if e._type == "friction.Coulomb"][0]
    st = [e for e in eng if e._type == "friction.States"][0]
    assert co.d_c == 0.5 and st.relock_steps == 4 and st.anchor_on_lock == "sliding_force" and st.relock_vt == 0.0
    assert ex.friction_record({"slip_energy": "episode"}) == ex.FRICTION_DEFAULTS
    rec = dict(ex.FRICTION_DEFAULTS, d_c=0.5)
    assert ex.friction_record(rec) != ex.FRICTION_DEFAULTS


def _tiny_sample():
    s = ml.Scene(dt=0.01)
    return ml.lattice.triangular(s, nx=4, ny=5, r0=4.0, Kr=1000.0, nu=0.2, eps_m=0.0075)


# ---- the catalog's hold (record.Catalog hold_vt) ----------------------------------------------

def _fast_slip(tmp_path, hold_vt, far_bond=False):
    """The catalog-hold scene: the contact of spun_contact (link 0, bodies 0-1) and a bond 1-2
    (link 1, fixed body 2), with far_bond also a fixed bond 3-4 far away (link 2, no particle
    shared); record.Catalog (gap 3, hold_vt) and an _Events engine for hand-made events. Locked,
    spun to its slip onset and slid 20 steps at |Vt| = 0.01. Returns the scene, the _Events
    engine, the catalog and micro-event paths, the onset step and the last fast step."""
    from test_seismic import _Events
    s = ml.Scene(dt=DT)
    s.bodies.add((0.0, 0.0), mass=1.0, radius=1.0)
    s.bodies.add((2.0, 0.0), mass=1.0, radius=1.0)
    s.bodies.add((X0 + 2.0, 0.0), mass=1.0, radius=1.0)
    s.interactions.contact(0, 1, Kr=KR, Ks=KS, mu_s=MU_S, mu_d=MU_D)
    s.interactions.bond(1, 2, KR, KS, 100.0, 10.0, 5.0, 3.0, L0=X0 + 0.001)
    fixed = [0, 2]
    if far_bond:
        s.bodies.add((100.0, 0.0), mass=1.0, radius=1.0)
        s.bodies.add((102.0, 0.0), mass=1.0, radius=1.0)
        s.interactions.bond(3, 4, KR, KS, 100.0, 10.0, 5.0, 3.0, L0=2.0)
        fixed += [3, 4]
    s.bodies.pos[1] = (X0 + 0.001, 0.0)
    s.bodies.fix(fixed)
    s.bodies.block([1], "xyt", velocity=(-0.1, 0.0), omega=0.0)
    ev = _Events({})
    cpath, mpath = str(tmp_path / "c.csv"), str(tmp_path / "m.csv")
    s.engines = [ml.integrate.Verlet(), ml.friction.Coulomb(), ml.friction.States(), ev,
                 ml.record.Catalog(path=cpath, micro_path=mpath, gap=3, hold_vt=hold_vt)]
    s.run(steps=1)
    s.bodies.vel[1] = (0.0, 0.0)
    s.run(steps=1)
    assert int(s.interactions.state[0]) == C
    spin_to_onset(s)
    on = s.step
    s.run(steps=20)
    return s, ev, cpath, mpath, on, s.step


@pytest.mark.parametrize("hold_vt", [0.0, 0.005])
def test_catalog_hold_ends_when_the_slip_slows(tmp_path, hold_vt):
    """record.Catalog(hold_vt): a slip episode holds its earthquake open only while its contact
    slides faster than hold_vt. The contact of spun_contact (link 0, bodies 0-1) slips, slides
    20 steps at |Vt| = a_j omega = 0.01, then 20 steps at 0.001 (still sliding: Vt keeps its sign),
    and a hand-made break of link 1 (bodies 1-2, sharing body 1) is logged at the end of the slow
    part; then the contact stops and re-locks. gap = 3.

    Asserted: hold_vt = 0 (the default): the break joins the slip's earthquake (one earthquake,
    ending at the re-lock); hold_vt = 0.005: the earthquake closed 3 steps after the last fast
    check, so the break is an earthquake of its own, and the slip's earthquake ends at the last
    fast step; in both, the slip's micro-event ends at the re-lock and carries the whole
    episode's work, and the catalog's energies add up to released + slip_work (rel 1e-12) plus
    the break's 1.0."""
    s, ev, cpath, mpath, on, fast_end = _fast_slip(tmp_path, hold_vt)
    s.bodies.omega[1] = W / 10
    s.run(steps=19)
    ev.plan = {s.step + 1: [(1, "tensile_break", 1.0)]}
    s.run(steps=1)
    assert int(s.interactions.state[0]) == B and abs(float(s.interactions.vt[0])) == pytest.approx(1e-3, rel=1e-6)
    s.bodies.omega[1] = 0.0
    s.run(steps=1)
    lock = s.step
    assert int(s.interactions.state[0]) == C
    s.run(steps=5)
    cat, micro = ml.seismic.read_catalog(cpath), ml.seismic.read_catalog(mpath)
    e = s.energy()
    assert cat["energy"].sum() == pytest.approx(e["released"] + e["slip_work"] + 1.0, rel=1e-12)
    assert list(micro["mechanism"]) == ["slip", "tensile"]
    assert micro["step"][0] == on and micro["end_step"][0] == lock
    assert micro["slip_work"][0] == pytest.approx(e["slip_work"], rel=1e-12) and e["slip_work"] > 0
    if hold_vt == 0.0:
        assert len(cat["energy"]) == 1 and cat["links"][0] == 2
        assert cat["start_step"][0] == on and cat["end_step"][0] == lock
    else:
        assert len(cat["energy"]) == 2 and list(cat["links"]) == [1, 1]
        assert cat["start_step"][0] == on and cat["end_step"][0] == fast_end
        assert cat["energy"][1] == 1.0


@pytest.mark.parametrize("elsewhere", [False, True])
def test_catalog_hold_vt_does_not_depend_on_activity_elsewhere(tmp_path, elsewhere):
    """record.Catalog(hold_vt = 0.005, gap = 3): the contact of test_catalog_hold_ends_when_the_
    slip_slows slides 20 steps fast (|Vt| 0.01), 10 slow (0.001), 10 fast again, then re-locks.
    elsewhere: a hand-made break of a far bond (bodies 3-4, no particle shared, distance 0) is
    logged in the middle of the slow part.

    Asserted, in both: the slip's earthquake ends at the last fast step before the slow part (it
    was more than gap steps quiet when the contact sped up again, so it stays closed), and the far
    break, where logged, is an earthquake of its own. (Before, an earthquake was closed only when
    a later micro-event arrived: without the far break the second fast part extended it to its
    end, with it not.)"""
    s, ev, cpath, _, on, fast_end = _fast_slip(tmp_path, 0.005, far_bond=True)
    s.bodies.omega[1] = W / 10
    if elsewhere:
        ev.plan = {s.step + 5: [(2, "tensile_break", 1.0)]}
    s.run(steps=10)
    assert int(s.interactions.state[0]) == B
    s.bodies.omega[1] = W
    s.run(steps=10)
    assert int(s.interactions.state[0]) == B and abs(float(s.interactions.vt[0])) == pytest.approx(1e-2, rel=1e-6)
    s.bodies.omega[1] = 0.0
    s.run(steps=6)
    assert int(s.interactions.state[0]) == C
    cat = ml.seismic.read_catalog(cpath)
    assert cat["start_step"][0] == on and cat["end_step"][0] == fast_end
    assert len(cat["energy"]) == (2 if elsewhere else 1)
    if elsewhere:
        assert cat["energy"][1] == 1.0 and cat["links"][1] == 1


def test_catalog_hold_vt_is_validated():
    with pytest.raises(ml.ParameterError, match=r"record\.Catalog\.hold_vt = -1 is out of range"):
        ml.record.Catalog(path="x.csv", hold_vt=-1.0)


# ---- rupture = 'fault': a fault slips as a whole ------------------------------------------------

def _two_faults(rupture, faults=None):
    """Two faults of locked contacts pressed together (spacing 3.9 for L0 = 4): A = the chain
    0-1-2-3 (its links share bodies), B = the chain 4-5-6, apart. Body 0 is moved sideways so
    that contact 0-1 alone passes its static limit."""
    s = ml.Scene(dt=1e-4)
    for k in range(4):
        s.bodies.add(pos=(4.0 * k, 0.0), mass=1.0, radius=2.0)
    for k in range(3):
        s.bodies.add(pos=(100.0 + 4.0 * k, 0.0), mass=1.0, radius=2.0)
    links = [s.interactions.bond(a, a + 1, Kr=1000.0, Ks=300.0, Km=10.0, mu_s=0.6, mu_d=0.5)
             for a in (0, 1, 2, 4, 5)]
    ml.defects.cut(s, links)
    pos = s.bodies.pos
    pos[:4, 0] = 3.9 * np.arange(4)
    pos[4:, 0] = 100.0 + 3.9 * np.arange(3)
    st = ml.friction.States(rupture=rupture)
    if faults is not None:  # (link index -> fault) given, as seismicity_run's 'fault_each'
        st.fault_links = s.interactions.id[[links[k] for k in faults]]
        st.fault_of = list(faults.values())
    s.engines = [ml.integrate.Verlet(), ml.bond.Linear(), ml.friction.Coulomb(), st]
    s.run(steps=1)  # the groups are made at the first step, all locked and touching
    pos[0, 1] += 0.5
    s.run(steps=1)
    return s, links


def test_rupture_fault_slips_the_whole_fault_and_only_it():
    """With rupture = 'fault' the onset of contact 0-1 makes the other contacts of fault A
    (1-2, 2-3: locked, touching, under no shear) slip in the same check, each a slip onset of its
    own (spring energy ~0); fault B stays locked. With 'contact' (the paper) only 0-1 slips."""
    C, B = int(ml.LinkState.LOCKED), int(ml.LinkState.SLIDING)
    s, links = _two_faults("contact")
    st = s.interactions.state[links].tolist()
    assert st == [B, C, C, C, C]
    f, _ = _two_faults("fault")
    st = f.interactions.state[links].tolist()
    assert st == [B, B, B, C, C]
    ev = f.events()
    onsets = [int(k) for k, kind in zip(ev["link"], ev["kind"]) if ml.Scene.EVENT_KINDS[int(kind)] == "slip_onset"]
    assert sorted(onsets) == sorted(int(f.interactions.id[k]) for k in links[:3])
    assert f.published()["friction.slips"] == 3


def test_rupture_fault_with_the_faults_given_keeps_crossing_faults_apart():
    """fault_links / fault_of: chain A split into fault 0 (link 0-1) and fault 1 (1-2, 2-3), which
    share body 1: the onset of 0-1 slips fault 0 only. Lists of unequal length, or a negative
    fault, raise ParameterError."""
    C, B = int(ml.LinkState.LOCKED), int(ml.LinkState.SLIDING)
    f, links = _two_faults("fault", faults={0: 0, 1: 1, 2: 1, 3: 2, 4: 2})
    assert f.interactions.state[links].tolist() == [B, C, C, C, C]
    g, _ = _two_faults("fault", faults={0: 0, 1: 0, 2: 1, 3: 2, 4: 2})
    assert g.interactions.state[links].tolist() == [B, B, C, C, C]
    for kw in (dict(fault_links=[0, 1], fault_of=[0]), dict(fault_links=[0], fault_of=[-1])):
        s = ml.Scene(dt=1e-4)
        s.bodies.add(pos=(0.0, 0.0), mass=1.0, radius=2.0)
        s.engines = [ml.integrate.Verlet(), ml.friction.States(rupture="fault", **kw)]
        with pytest.raises(ml.ParameterError, match="fault_of"):
            s.run(steps=1)


def test_rupture_fault_groups_survive_a_restart(tmp_path):
    """The faults are the links broken at the first step. A link cut later (2-3, at the end of
    the fault 0-1-2) belongs to no fault, and a restarted run keeps it so: when contact 0-1
    slips, 1-2 slips with it and 2-3 stays locked, in the run that never stopped and in the
    restarted one, to the same bits (a restart that made the faults again from the links broken
    then would put 2-3 in the fault and slip it)."""
    C, B = int(ml.LinkState.LOCKED), int(ml.LinkState.SLIDING)

    def scene():
        s = ml.Scene(dt=1e-4)
        for k in range(4):
            s.bodies.add(pos=(4.0 * k, 0.0), mass=1.0, radius=2.0)
        links = [s.interactions.bond(a, a + 1, Kr=1000.0, Ks=300.0, Km=10.0, mu_s=0.6, mu_d=0.5) for a in range(3)]
        ml.defects.cut(s, links[:2])  # the fault: 0-1, 1-2; 2-3 still intact
        s.bodies.pos[:, 0] = 3.9 * np.arange(4)  # pressed together (L0 = 4)
        s.engines = [ml.integrate.Verlet(), ml.bond.Linear(), ml.friction.Coulomb(),
                     ml.friction.States(rupture="fault")]
        s.run(steps=1)  # the faults are made here
        ml.defects.cut(s, [links[2]])
        return s, links

    s, links = scene()
    s.save(str(tmp_path / "s.npz"))
    r = ml.Scene.load(str(tmp_path / "s.npz"))
    for sc in (s, r):
        sc.bodies.pos[0, 1] += 0.5
        sc.run(steps=1)
    assert s.interactions.state[links].tolist() == [B, B, C]
    assert s.interactions.state.tobytes() == r.interactions.state.tobytes()
    assert s.bodies.pos.tobytes() == r.bodies.pos.tobytes()
    with pytest.raises(ml.ParameterError, match="rupture"):
        ml.friction.States(rupture="whole")
