"""The paper's rock-failure experiments as reusable pieces: the engine list of a compression
test (eqs. 1, 7-11, rules a-h), a run with its stopping rule, outputs and summary."""
import json
import os
import time

import numpy as np

from . import _mesolith
from .engines import engine_class


def _ml():
    import mesolith
    return mesolith


def compression_engines(sample, out=None, name="run", rate=0.2, lam=0.0, hold_after=10.0, eta=0.6, fracture=True,
                        csv_every=10, vtk_every=0):
    """Engines of the paper's compression test: sigma1 = rate t on top and bottom; with lam > 0
    a confining pressure sigma2 = lam sigma1 on the sides for t < hold_after, then constant
    (Figs. 7-8); pairwise viscosity eta (eq. 11); with fracture, criterion (7), the friction
    states and the collider."""
    ml = _ml()
    e = [ml.integrate.Verlet(), ml.bond.Linear()]
    if fracture:
        e.append(ml.friction.Coulomb())
    e += [ml.load.Stress(bodies=sample.top, direction=(0.0, -1.0), rate=rate, label="axial"),
          ml.load.Stress(bodies=sample.bottom, direction=(0.0, 1.0), rate=rate, label="axial_bottom")]
    if lam > 0:
        e += [ml.load.Stress(bodies=sample.left, direction=(1.0, 0.0), rate=lam * rate, hold_after=hold_after,
                             label="confining"),
              ml.load.Stress(bodies=sample.right, direction=(-1.0, 0.0), rate=lam * rate, hold_after=hold_after,
                             label="confining_right")]
    if eta > 0:
        e.append(ml.damping.Pairwise(eta=eta))
    if fracture:
        e += [ml.fracture.Combined(), ml.contact.Grid(), ml.friction.States()]
    e += [ml.record.SampleStrain(top=sample.top, bottom=sample.bottom, left=sample.left, right=sample.right),
          ml.record.VirialStress()]
    if out is not None:
        cols = ["time", "step", "axial.stress", "stress.axial", "stress.xx", "strain.axial", "strain.lateral"]
        if lam > 0:
            cols.append("confining.stress")
        if fracture:
            cols += ["fracture.broken_tension", "fracture.broken_shear"]
        cols += ["energy_kinetic", "energy_strain", "energy_boundary_work", "energy_dissipated", "energy_released",
                 "energy_balance"]
        e.append(ml.record.CSV(path=os.path.join(out, name + ".csv"), every=csv_every, columns=cols))
        if vtk_every:
            os.makedirs(os.path.join(out, "vtk"), exist_ok=True)
            e.append(ml.record.VTK(directory=os.path.join(out, "vtk"), name=name, every=vtk_every))
    return e


def snapshot(scene):
    """A copy of what a lattice figure needs: positions, link ends and states, time."""
    L = scene.interactions
    return {"pos": scene.bodies.pos.copy(), "i": L.i.copy(), "j": L.j.copy(), "state": L.state.copy(),
            "time": scene.time}


def run_to_failure(scene, t_max=200.0, drop=0.5, max_strain=0.05, check_every=50, progress=None):
    """Runs until the measured axial stress (record.VirialStress) has fallen below `drop` times
    its maximum after the peak, or the axial shortening exceeds max_strain, or t = t_max.
    Returns a dict: peak stress, strain at the peak, time at the peak, steps, wall seconds,
    the stop reason, and snapshots (see snapshot()) at the first break, at the peak and at
    the end (key "snapshots", not JSON)."""
    state = {"peak": -np.inf, "peak_strain": 0.0, "peak_time": 0.0, "peak_step": 0, "reason": "t_max"}
    snaps = {}

    def done(s):
        p = s.published()
        sig = p.get("stress.axial", 0.0)
        eps = -p.get("strain.axial", 0.0)
        if "first_break" not in snaps and p.get("fracture.broken_tension", 0) + p.get("fracture.broken_shear", 0) > 0:
            snaps["first_break"] = snapshot(s)
        if sig > state["peak"]:
            state.update(peak=sig, peak_strain=eps, peak_time=s.time, peak_step=s.step)
            snaps["peak"] = snapshot(s)
        if state["peak"] > 0 and sig < drop * state["peak"]:
            state["reason"] = "stress dropped below %.2f of the peak" % drop
            return True
        if eps > max_strain:
            state["reason"] = "axial strain above %g" % max_strain
            return True
        return s.time >= t_max

    t0 = time.time()
    step0 = scene.step
    scene.run(until=done, check_every=check_every, progress=progress)
    snaps["end"] = snapshot(scene)
    return {"peak_axial_stress": float(state["peak"]), "axial_strain_at_peak": float(state["peak_strain"]),
            "time_at_peak": float(state["peak_time"]), "steps": int(scene.step - step0),
            "wall_seconds": time.time() - t0, "stop": state["reason"], "snapshots": snaps}


def lattice_panels(snaps, path, title=None):
    """The paper-style figure of a failure sequence: one panel per snapshot (black intact,
    grey broken but in contact, nothing for departed links)."""
    from matplotlib.collections import LineCollection
    from .plot import _plt
    plt = _plt()
    order = [k for k in ("first_break", "peak", "end") if k in snaps]
    fig, axes = plt.subplots(1, len(order), figsize=(2.6 * len(order), 4.2))
    axes = np.atleast_1d(axes)
    for ax, k in zip(axes, order):
        sn = snaps[k]
        seg = np.stack([sn["pos"][sn["i"]], sn["pos"][sn["j"]]], axis=1)
        st = sn["state"]
        ax.add_collection(LineCollection(seg[(st == 1) | (st == 2)], colors="0.6", linewidths=0.5))
        ax.add_collection(LineCollection(seg[st == 0], colors="k", linewidths=0.5))
        ax.set_aspect("equal")
        ax.autoscale()
        ax.axis("off")
        ax.set_title("%s, t = %.1f" % (k.replace("_", " "), sn["time"]), fontsize=8)
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def broken_counts(scene):
    p = scene.published()
    return {"bonds_broken_tension": int(p.get("fracture.broken_tension", 0)),
            "bonds_broken_shear": int(p.get("fracture.broken_shear", 0))}


def write_summary(out, runs, extra=None):
    """summary.json: {"runs": [...]} plus extra keys; written atomically."""
    data = {"runs": runs}
    if extra:
        data.update(extra)
    path = os.path.join(out, "summary.json")
    with open(path + ".tmp", "w") as f:
        json.dump(data, f, indent=2)
    os.replace(path + ".tmp", path)
    return data
