"""Energy books of the paper's uniaxial fracture run against the time step (doc/model-verification.md).

The sample and loading of Wang et al. (2000), Fig. 4: 25 x 51 particles, m = 1, r0 = 4, Kr = 1000,
nu = 0.2, eta = 0.6, sigma = 0.2 t on the top and bottom rows, strengths eps_m = 0.0075, C = 0.5,
D = 1/6, with the full engine list of a fracture run (bond, friction, loads, viscosity, fracture,
collider, friction states). Under the rising stress the sample fails when its bonds begin to
break; the run goes on from the first break until the axial strain reaches --factor (1.5) times
the strain at the first break. The closure error is scene.energy()['balance'] (kinetic + strain +
dissipated + released - boundary work) over the boundary work.

With --decompose, Python engines also book the exact work that each force does in the
velocity-Verlet kicks (h F . (v_a + v_b)/2 over every half kick), which splits the closure error
into what each engine's own booking misses: the load work, the viscous and friction dissipation,
and the conservative part (strain energy and released energy against the work of the bond,
contact and static-friction forces; the spring energy released at slip onsets moves from the
latter to the friction account). The sum of the four is the closure error.

    ./dev run scripts/energy_balance.py --out out/energy_balance [--dt 0.01 0.005 0.0025] [--decompose]
"""
import argparse
import json
import os
import time

import numpy as np

import mesolith as ml

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--dt", type=float, nargs="+", default=[0.01, 0.005, 0.0025], help="time steps")
p.add_argument("--nx", type=int, default=25)
p.add_argument("--ny", type=int, default=51)
p.add_argument("--factor", type=float, default=1.5, help="stop at this multiple of the strain at the first break")
p.add_argument("--t-after", type=float, default=5.0, help="stop at the latest this long after the first break")
p.add_argument("--decompose", action="store_true", help="split the closure error by engine (slower)")
args = p.parse_args()
out = ml.output_dir("out/energy_balance")

PAPER = dict(r0=4.0, mass=1.0, Kr=1000.0, nu=0.2, eps_m=0.0075, C=0.5, D=1.0 / 6.0)


def broken(scene):
    q = scene.published()
    return int(q.get("fracture.broken_tension", 0) + q.get("fracture.broken_shear", 0))


# ---- exact work of the kicks, per force (only with --decompose) ------------------------------

def generalized(b, what):
    if what == "v":
        return np.concatenate([np.array(b.vel), np.array(b.omega)[:, None]], axis=1)
    return np.concatenate([np.array(b.force), np.array(b.torque)[:, None]], axis=1)


def sliding_friction_forces(scene):
    """Body forces and torques of the sliding friction of the links in state B (friction.Coulomb:
    f_j = -Fs (a_i + a_j)/r t, f_i = -f_j, moments a_i Fs and a_j Fs)."""
    L, b = scene.interactions, scene.bodies
    out = np.zeros((len(b), 3))
    k = np.flatnonzero(np.asarray(L.state) == ml.LinkState.SLIDING)
    if len(k) == 0:
        return out
    i, j, Fs = L.i[k], L.j[k], L.force[k, 1]
    d = b.pos[j] - b.pos[i]
    r = np.hypot(d[:, 0], d[:, 1])
    t = np.stack([-d[:, 1] / r, d[:, 0] / r], axis=1)
    fj = -((L.arm_i[k] + L.arm_j[k]) / r * Fs)[:, None] * t
    for c in (0, 1):
        np.add.at(out[:, c], j, fj[:, c])
        np.add.at(out[:, c], i, -fj[:, c])
    np.add.at(out[:, 2], i, Fs * L.arm_i[k])
    np.add.at(out[:, 2], j, Fs * L.arm_j[k])
    return out


class KickWork:
    """Shared state of the snapshot engines: the force components of the current half kicks and
    the work they have done."""

    def __init__(self, scene):
        self.h = 0.5 * scene.dt
        b = scene.bodies
        self.M = np.concatenate([np.stack([b.mass, b.mass], axis=1), np.array(b.inertia)[:, None]], axis=1)
        self.work = dict(conservative=0.0, friction=0.0, load=0.0, viscous=0.0)
        self.snap, self.evals, self.comp, self.v_prev = {}, [], None, None

    def kick(self, comp, va, vb):
        vbar = 0.5 * (va + vb)
        for c, f in comp.items():
            self.work[c] += self.h * float((f * vbar).sum())


class Snapshot(ml.PyEngine):
    """Force engine that records the cumulated body forces where it stands in the list."""
    role = "force"

    def __init__(self, acc, name):
        super().__init__()
        self.acc, self.name = acc, name

    def action(self, scene):
        a = self.acc
        a.snap[self.name] = generalized(scene.bodies, "f")
        if self.name == "loads":  # the last one: split this evaluation into its components
            fr = sliding_friction_forces(scene)
            a.evals.append(dict(step=scene.step, v=generalized(scene.bodies, "v"),
                                conservative=a.snap["contacts"] - fr, friction=fr,
                                load=a.snap["loads"] - a.snap["contacts"]))


class KickBooks(ml.PyEngine):
    """Output engine at the end of the step: books the half kicks of the step. The viscous force
    is what the kicks did beyond the force engines (it is solved inside the integrator)."""
    role = "output"

    def __init__(self, acc):
        super().__init__()
        self.acc = acc

    def action(self, scene):
        a = self.acc
        evals, a.evals = [e for e in a.evals if e["step"] == scene.step], []
        v = generalized(scene.bodies, "v")
        if a.v_prev is None:
            a.v_prev, a.e0, a.t0 = v, scene.energy(), scene.time
            return
        first = evals[0]  # the integrator's evaluation, at the half-step velocities
        v_half = first["v"]
        if a.comp is not None:
            a.kick(a.comp, a.v_prev, v_half)
        comp = {c: first[c] for c in ("conservative", "friction", "load")}
        comp["viscous"] = a.M * (v - v_half) / a.h - sum(comp.values())
        a.kick(comp, v_half, v)
        if len(evals) > 1:  # re-evaluated after link changes: the next half kick uses these forces
            last = evals[-1]
            comp = {c: last[c] for c in ("conservative", "friction", "load")}
            comp["viscous"] = generalized(scene.bodies, "f") - sum(comp.values())
        a.comp, a.v_prev = comp, v


# ---- the runs ----------------------------------------------------------------------------------

def run(dt):
    scene = ml.Scene(dt=dt)
    s = ml.lattice.triangular(scene, nx=args.nx, ny=args.ny, **PAPER)
    acc = KickWork(scene) if args.decompose else None
    snap = (lambda name: [Snapshot(acc, name)]) if args.decompose else (lambda name: [])
    scene.engines = ([ml.integrate.Verlet(), ml.bond.Linear(), ml.friction.Coulomb()] + snap("contacts")
                     + [ml.load.Stress(bodies=s.top, direction=(0, -1), rate=0.2, label="axial"),
                        ml.load.Stress(bodies=s.bottom, direction=(0, 1), rate=0.2)] + snap("loads")
                     + [ml.damping.Pairwise(eta=0.6), ml.fracture.Combined(), ml.contact.Grid(),
                        ml.friction.States(log_all=args.decompose),
                        ml.record.SampleStrain(top=s.top, bottom=s.bottom)]
                     + ([KickBooks(acc)] if args.decompose else []))
    t0 = time.time()
    scene.run(until=lambda sc: broken(sc) > 0, check_every=1, max_steps=int(round(100 / dt)))
    e = scene.energy()
    first = dict(time=scene.time, strain=scene.published()["strain.axial"],
                 stress=scene.published()["axial.stress"], closure=e["balance"] / e["boundary_work"])
    scene.run(until=lambda sc: (sc.published()["strain.axial"] < args.factor * first["strain"]
                                or sc.time > first["time"] + args.t_after), check_every=1)
    wall = time.time() - t0
    e, q = scene.energy(), scene.published()
    r = dict(dt=dt, steps=scene.step, wall_seconds=wall, first_break=first, stop_time=scene.time,
             stop_strain=q["strain.axial"], broken_tension=int(q["fracture.broken_tension"]),
             broken_shear=int(q["fracture.broken_shear"]), slips=int(q["friction.slips"]),
             touches=int(q["friction.touches"]), energy=e, closure=e["balance"] / e["boundary_work"])
    if args.decompose:
        d = lambda k: e.get(k, 0.0) - acc.e0.get(k, 0.0)  # noqa: E731
        ev = scene.events()
        kind, energy, when = (np.asarray(ev[c]) for c in ("kind", "energy", "time"))
        names = ml.Scene.EVENT_KINDS
        released_springs = float(energy[(when > acc.t0) & ((kind == names.index("slip_onset"))
                                                           | (kind == names.index("depart")))].sum())
        w = acc.work
        r["decomposition"] = dict(
            load=w["load"] - d("boundary_work"),
            viscous=d("dissipated_viscous") + w["viscous"],
            friction=d("dissipated_friction") + w["friction"] - released_springs,
            conservative=d("strain") + d("released") + w["conservative"] + released_springs,
            kinetic_identity=d("kinetic") - sum(w.values()),
            released_springs=released_springs)
    return r


results = []
for dt in args.dt:
    r = run(dt)
    results.append(r)
    print("dt = %g: %d steps, first break t = %.4f, stop t = %.4f, closure %.3e (%.1f s)"
          % (dt, r["steps"], r["first_break"]["time"], r["stop_time"], r["closure"], r["wall_seconds"]), flush=True)

lines = ["| dt | steps | first break t (strain) | stop t | broken A->D / A->B,C | boundary work | kinetic | strain "
         "| viscous | friction | released | balance | balance / work | wall s |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
for r in results:
    e = r["energy"]
    lines.append("| %g | %d | %.4f (%.5f) | %.4f | %d / %d | %.2f | %.2f | %.2f | %.3f | %.3f | %.3f | %.4f | %.2e | %.1f |"
                 % (r["dt"], r["steps"], r["first_break"]["time"], r["first_break"]["strain"], r["stop_time"],
                    r["broken_tension"], r["broken_shear"], e["boundary_work"], e["kinetic"], e["strain"],
                    e.get("dissipated_viscous", 0.0), e.get("dissipated_friction", 0.0), e["released"],
                    e["balance"], r["closure"], r["wall_seconds"]))
if len(results) > 1:
    lines.append("")
    for a, b in zip(results, results[1:]):
        ratio = abs(a["closure"] / b["closure"]) if b["closure"] else float("inf")
        lines.append("closure ratio dt = %g / dt = %g: %.2f (apparent order %.2f)"
                     % (a["dt"], b["dt"], ratio, np.log(ratio) / np.log(a["dt"] / b["dt"])))
if args.decompose:
    lines += ["", "| dt | load work | viscous | friction booking | conservative | (kick identity) | sum = balance |",
              "|---|---|---|---|---|---|---|"]
    for r in results:
        c = r["decomposition"]
        lines.append("| %g | %.4f | %.4f | %.4f | %.4f | %.1e | %.4f |"
                     % (r["dt"], c["load"], c["viscous"], c["friction"], c["conservative"], c["kinetic_identity"],
                        c["load"] + c["viscous"] + c["friction"] + c["conservative"]))
text = "\n".join(lines)
print(text)
with open(os.path.join(out, "energy_balance.md"), "w") as f:
    f.write(text + "\n")
with open(os.path.join(out, "summary.json"), "w") as f:
    json.dump(dict(nx=args.nx, ny=args.ny, factor=args.factor, runs=results), f, indent=2)
