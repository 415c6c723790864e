"""The paper's rock-failure experiments (Wang et al. 2000, Figs. 4-8) as reusable pieces: the
sample, the engine list of a compression test (eqs. 1, 7-11, rules a-h), a run with its
stopping rule and snapshots, the paper-style figures, the summary, and the measures the tests
and doc/experiments.md use to compare the failure patterns with the paper's descriptions.

Choices the paper leaves open (see doc/experiments.md for what they change):

* outline of the 25 x 51 lattice: rows="outset" (25 particles in the even rows, the loaded top
  and bottom rows among them, 26 in the odd rows, which stick out by r0/2 on both sides): the
  sample is mirror-symmetric left-right and top-bottom and its corners are not weaker than the
  rest of the edge. The plain "offset" outline (25 in every row, odd rows shifted right) has
  sharp left and blunt right corners, and fails from the left side only.
* loaded rows ("platens"): platens="rough" blocks the lateral motion of the top and bottom
  rows (the stress sigma = 0.2 t still acts on them, shared equally): no-slip platens, which
  also remove the rigid-body modes that pure traction boundaries leave free (a sample with an
  oblique crack otherwise turns as a whole) and keep loaded particles that lose their bonds
  from being driven across the sample by their share of the load. platens="free" is the
  frictionless reading.
* strengths: eps_m = 0.0075 and C = 0.5, the middle of the paper's ranges; D = 1/6.
* stop rule: the run ends when the measured axial stress (bond virial) has dropped below half
  its peak or the axial shortening exceeds 5 % (the applied stress keeps growing, 0.2 t, so
  the compacted debris can take load again later); the peak is the maximum before that.
"""
import json
import math
import os
import time

import numpy as np

from . import _mesolith

# The parameters of the paper's compression tests (section "Uniaxial Compressive Test").
PAPER = dict(nx=25, ny=51, mass=1.0, r0=4.0, Kr=1000.0, dt=0.01, nu=0.2, eta=0.6, rate=0.2, D=1.0 / 6.0)
# The choices within the paper's ranges (eps_m 0.005-0.010, C 0.3-0.7) and what it leaves open.
DEFAULTS = dict(eps_m=0.0075, C=0.5, rows="outset", platens="rough", mu_s=0.6, mu_d=0.5)

BREAK_KINDS = (0, 1)  # Scene.EVENT_KINDS: tensile_break, shear_break


def add_run_arguments(parser, vtk_every=500):
    """The command-line options the experiment scripts share: the sample's strengths and outline,
    the platens, the latest end time and the VTK interval."""
    parser.add_argument("--t-end", type=float, default=400.0, help="latest end time (sigma = 0.2 t)")
    parser.add_argument("--vtk-every", type=int, default=vtk_every, help="steps between VTK frames (0: none)")
    parser.add_argument("--eps-m", type=float, default=DEFAULTS["eps_m"], help="eps_m of criterion 7 (0.005-0.010)")
    parser.add_argument("--C", type=float, default=DEFAULTS["C"], help="C = Fs0 / Fr0 (0.3-0.7)")
    parser.add_argument("--rows", default=DEFAULTS["rows"], choices=("outset", "inset", "offset"),
                        help="lattice outline (see ml.lattice.triangular)")
    parser.add_argument("--platens", default=DEFAULTS["platens"], choices=("rough", "free"), help="loaded rows")
    return parser


def _ml():
    import mesolith
    return mesolith


def paper_sample(scene, eps_m=DEFAULTS["eps_m"], C=DEFAULTS["C"], rows=DEFAULTS["rows"], mu_s=DEFAULTS["mu_s"],
                 mu_d=DEFAULTS["mu_d"], elastic=False):
    """The paper's sample: 25 x 51 particles, m = 1, r0 = 4, Kr = 1000, nu = 0.2 (Ks, Km, E from
    eqs. 2-6), strengths Fr0 = Kr r0 eps_m, Fs0 = C Fr0, M0 = D r0 Fr0 with D = 1/6 (none if
    elastic). rows: the outline, see lattice.triangular."""
    ml = _ml()
    return ml.lattice.triangular(scene, nx=PAPER["nx"], ny=PAPER["ny"], r0=PAPER["r0"], mass=PAPER["mass"],
                                 Kr=PAPER["Kr"], nu=PAPER["nu"], eps_m=None if elastic else eps_m, C=C,
                                 D=PAPER["D"], mu_s=mu_s, mu_d=mu_d, rows=rows)


# The friction options of issue 5 (slip weakening, re-lock rule, anchor at re-lock) at the
# paper's rules: friction.Coulomb d_c = 0 (instant mu_s -> mu_d), friction.States relock_steps = 1
# and relock_vt = 0 (rule (c): re-lock at the first vanishing of Vt), anchor_on_lock = "zero",
# relock = "vt" (the quiet test of rule (c); "cone": the static-cone re-lock).
FRICTION_DEFAULTS = dict(d_c=0.0, relock_steps=1, relock_vt=0.0, anchor_on_lock="zero", relock="vt", rupture="contact")


def friction_options(friction=None):
    """FRICTION_DEFAULTS updated with `friction` (a dict, None: the defaults); ParameterError
    naming an unknown key."""
    fo = dict(FRICTION_DEFAULTS)
    for k, v in (friction or {}).items():
        if k not in fo:
            raise _mesolith.ParameterError("friction option %r is unknown: allowed %s" % (k, ", ".join(fo)))
        if v is not None:
            fo[k] = v
    fo["d_c"], fo["relock_vt"] = float(fo["d_c"]), float(fo["relock_vt"])
    fo["relock_steps"], fo["anchor_on_lock"] = int(fo["relock_steps"]), str(fo["anchor_on_lock"])
    fo["relock"], fo["rupture"] = str(fo["relock"]), str(fo["rupture"])
    if fo["rupture"] not in ("contact", "fault", "fault_each"):
        raise _mesolith.ParameterError("rupture = %r is out of range: allowed 'contact', 'fault', 'fault_each'"
                                       % (fo["rupture"],))
    return fo


def compression_engines(sample, out=None, name="run", rate=0.2, lam=0.0, hold_after=10.0, eta=0.6, fracture=True,
                        csv_every=10, vtk_every=0, platens=DEFAULTS["platens"], vtk_name=None, amplitude=0.0,
                        period=1.0, stress_every=None, platen_speed=None, friction=None):
    """Engines of the paper's compression test: sigma1 = rate t on top and bottom; with lam > 0
    a confining pressure sigma2 = lam sigma1 on the sides for t < hold_after, then constant
    (Figs. 7-8); pairwise viscosity eta (eq. 11); with fracture, criterion (7), the friction
    states and the collider. platens="rough" blocks the lateral motion of the loaded rows
    (load.Velocity on x), "free" leaves them free. Writes <out>/<name>.csv every csv_every
    steps and, with vtk_every, VTK frames <out>/vtk/<vtk_name or name>*.vtp and .pvd.
    amplitude, period: a sinusoidal perturbation amplitude sin(2 pi t / period) added to the
    axial stress (the loading and unloading of the LURR study, Figs. 15-16).
    stress_every: interval of record.VirialStress (an output: no effect on the run), by default
    gcd(csv_every, 10), the steps where the CSV and run_to_failure (check_every = 10) read it;
    every step it would cost about a seventh of a step of the paper's run.
    platen_speed: displacement control instead of the axial stress ramp: the top and bottom rows
    move towards each other, each at this speed (load.Velocity on y, and on x too with rough
    platens; a strain rate eps' is platen_speed = eps' h0 / 2, h0 the distance between the
    rows); rate then applies only to the confining pressure (sigma2 = lam rate t until
    hold_after) and the perturbation is not used.
    friction: options of the friction engines (FRICTION_DEFAULTS' keys; None or missing: the
    paper's rules): d_c (friction.Coulomb slip-weakening distance, a length), relock_steps,
    relock_vt, anchor_on_lock, relock, rupture (friction.States: 'contact', 'fault' = the connected
    sets of the links broken at the start, 'fault_each' = each fault of seismicity_run apart, the
    faults' links given to friction.States by seismicity_run))."""
    fo = friction_options(friction)
    if platens not in ("rough", "free"):
        raise _mesolith.ParameterError("platens = %r is out of range: allowed 'rough' or 'free'" % (platens,))
    ml = _ml()
    e = [ml.integrate.Verlet()]
    ends = np.concatenate([sample.top, sample.bottom])
    if platen_speed is not None:  # displacement control: the platens move at a fixed speed
        v = float(platen_speed)
        dofs = "xy" if platens == "rough" else "y"
        e += [ml.load.Velocity(bodies=sample.top, velocity=(0.0, -v), dofs=dofs, label="platen_top"),
              ml.load.Velocity(bodies=sample.bottom, velocity=(0.0, v), dofs=dofs, label="platen_bottom")]
    elif platens == "rough":
        e.append(ml.load.Velocity(bodies=ends, velocity=(0.0, 0.0), dofs="x", label="platens"))
    e.append(ml.bond.Linear())
    if fracture:
        e.append(ml.friction.Coulomb(d_c=fo["d_c"]))
    wave = dict(amplitude=amplitude, period=period) if amplitude else {}
    if platen_speed is None:
        e += [ml.load.Stress(bodies=sample.top, direction=(0.0, -1.0), rate=rate, label="axial", **wave),
              ml.load.Stress(bodies=sample.bottom, direction=(0.0, 1.0), rate=rate, label="axial_bottom", **wave)]
    if lam > 0:
        left, right = sample.left, sample.right
        if platens == "rough":  # the corner bodies cannot move sideways: load the others
            left, right = np.setdiff1d(left, ends), np.setdiff1d(right, ends)
        e += [ml.load.Stress(bodies=left, direction=(1.0, 0.0), rate=lam * rate, hold_after=hold_after,
                             label="confining"),
              ml.load.Stress(bodies=right, direction=(-1.0, 0.0), rate=lam * rate, hold_after=hold_after,
                             label="confining_right")]
    if eta > 0:
        e.append(ml.damping.Pairwise(eta=eta))
    if fracture:
        e += [ml.fracture.Combined(), ml.contact.Grid(),
              ml.friction.States(relock_steps=fo["relock_steps"], relock_vt=fo["relock_vt"],
                                 anchor_on_lock=fo["anchor_on_lock"], relock=fo["relock"],
                                 rupture="contact" if fo["rupture"] == "contact" else "fault")]
    e += [ml.record.SampleStrain(top=sample.top, bottom=sample.bottom, left=sample.left, right=sample.right),
          ml.record.VirialStress(every=int(stress_every or math.gcd(int(csv_every), 10)))]
    if out is not None:
        cols = ["time", "step"] + (["axial.stress"] if platen_speed is None else ["platen_top.fy"]) + ["stress.axial", "stress.xx", "strain.axial", "strain.lateral"]
        if lam > 0:
            cols.append("confining.stress")
        if fracture:
            cols += ["fracture.broken_tension", "fracture.broken_shear"]
        cols += ["energy_kinetic", "energy_strain", "energy_boundary_work", "energy_dissipated", "energy_released",
                 "energy_balance"]
        e.append(ml.record.CSV(path=os.path.join(out, name + ".csv"), every=csv_every, columns=cols))
        if vtk_every:
            os.makedirs(os.path.join(out, "vtk"), exist_ok=True)
            e.append(ml.record.VTK(directory=os.path.join(out, "vtk"), name=vtk_name or name, every=vtk_every))
    return e


def snapshot(scene, label=""):
    """A copy of what a lattice figure needs: positions, link ends and states, time, strain."""
    L = scene.interactions
    p = scene.published()
    return {"pos": scene.bodies.pos.copy(), "i": L.i.copy(), "j": L.j.copy(), "state": L.state.copy(),
            "time": scene.time, "step": scene.step, "strain": -p.get("strain.axial", 0.0),
            "stress": p.get("stress.axial", 0.0), "label": label}


def run_to_failure(scene, t_max=400.0, drop=0.5, max_strain=0.05, check_every=10, stages=(0.02, 0.05, 0.1, 0.2),
                   progress=None, min_peak=0.0):
    """Runs until the measured axial stress (record.VirialStress) has fallen below `drop` times
    its maximum after the peak, or the axial shortening exceeds max_strain, or t = t_max.
    Returns a dict: peak stress, strain at the peak, time and step at the peak, steps, wall
    seconds, the stop reason, and snapshots (key "snapshots", not JSON; see snapshot()) at the
    first break, at the peak, when the broken bonds first reach each fraction in `stages` of
    the links of the scene, and at the end. min_peak: the drop rule applies only once the peak
    exceeds it (a load with a sinusoidal perturbation drops by more than half early on)."""
    n_links = max(1, len(scene.interactions))
    state = {"peak": -np.inf, "peak_strain": 0.0, "peak_time": 0.0, "peak_step": 0, "reason": "t_max"}
    snaps = {}
    pending = sorted(stages)

    def done(s):
        p = s.published()
        sig = p.get("stress.axial", 0.0)
        eps = -p.get("strain.axial", 0.0)
        nb = p.get("fracture.broken_tension", 0) + p.get("fracture.broken_shear", 0)
        if "first_break" not in snaps and nb > 0:
            snaps["first_break"] = snapshot(s, "first break")
        while pending and nb >= pending[0] * n_links:
            f = pending.pop(0)
            snaps["broken_%g" % f] = snapshot(s, "%g %% broken" % (100 * f))
        if eps > max_strain:
            state["reason"] = "axial strain above %g" % max_strain
            return True
        if sig > state["peak"]:
            state.update(peak=sig, peak_strain=eps, peak_time=s.time, peak_step=s.step)
            snaps["peak"] = snapshot(s, "peak")
        if state["peak"] > max(0.0, min_peak) and sig < drop * state["peak"]:
            state["reason"] = "stress dropped below %.2f of the peak" % drop
            return True
        return s.time >= t_max - 0.5 * s.dt

    for e in scene.engines:  # the measured stress must be current at every check
        if getattr(e, "_type", "") == "record.VirialStress" and (check_every % e.every or scene.step % e.every):
            raise _mesolith.ParameterError(
                "run_to_failure: check_every = %d (from step %d) does not fall on the steps of record.VirialStress "
                "(every = %d): allowed check_every a multiple of it, starting at a multiple of it"
                % (check_every, scene.step, e.every))
    t0 = time.time()
    step0 = scene.step
    scene.run(until=done, check_every=check_every, progress=progress)
    snaps["end"] = snapshot(scene, "end")
    return {"peak_axial_stress": float(state["peak"]), "axial_strain_at_peak": float(state["peak_strain"]),
            "time_at_peak": float(state["peak_time"]), "step_at_peak": int(state["peak_step"]),
            "steps": int(scene.step - step0), "wall_seconds": time.time() - t0, "stop": state["reason"],
            "snapshots": snaps}


def ordered_snapshots(snaps):
    """The snapshots of run_to_failure in time order (ties: first break, peak, stages, end)."""
    rank = {"first_break": 0, "peak": 1, "end": 9}
    return sorted(snaps.values(), key=lambda sn: (sn["step"], rank.get(sn["label"].replace(" ", "_"), 5)))


def draw_lattice(ax, sn, bounds=None, linewidth=0.45):
    """One paper-style panel: black lines for intact links, grey for broken but in contact
    (sliding, locked), nothing for departed links; fixed axis limits `bounds` (x0, x1, y0, y1)
    so that debris flying off does not shrink the picture."""
    from matplotlib.collections import LineCollection
    seg = np.stack([sn["pos"][sn["i"]], sn["pos"][sn["j"]]], axis=1)
    st = sn["state"]
    ax.add_collection(LineCollection(seg[(st == 1) | (st == 2)], colors="0.62", linewidths=linewidth))
    ax.add_collection(LineCollection(seg[st == 0], colors="k", linewidths=linewidth))
    if bounds is None:
        lo, hi = sn["pos"].min(axis=0), sn["pos"].max(axis=0)
        bounds = (lo[0], hi[0], lo[1], hi[1])
    ax.set_xlim(bounds[0], bounds[1])
    ax.set_ylim(bounds[2], bounds[3])
    ax.set_aspect("equal")
    ax.axis("off")


def sample_bounds(pos, margin=0.12):
    """Axis limits around the initial sample, with a margin (fraction of the width)."""
    lo, hi = pos.min(axis=0), pos.max(axis=0)
    m = margin * (hi[0] - lo[0])
    return (lo[0] - m, hi[0] + m, lo[1] - m, hi[1] + m)


PANELS = ("first_break", "peak", "broken_0.02", "broken_0.05", "broken_0.1", "broken_0.2", "end")


def lattice_panels(snaps, path, title=None, bounds=None, keys=PANELS, max_panels=6, dpi=100):
    """The paper-style figure of a failure sequence: one panel per snapshot of `keys` that
    exists (default: first break, peak, 2, 5, 10, 20 % of the bonds broken, end), in time order,
    at most max_panels (evenly picked, the last one kept), titled with the time and the axial
    strain."""
    from .plot import _plt
    plt = _plt()
    if isinstance(snaps, dict):
        snaps = {k: v for k, v in snaps.items() if keys is None or k in keys}
        order = ordered_snapshots(snaps)
    else:
        order = list(snaps)
    if len(order) > max_panels:
        keep = np.unique(np.round(np.linspace(0, len(order) - 1, max_panels)).astype(int))
        order = [order[k] for k in keep]
    if bounds is None:
        bounds = sample_bounds(order[0]["pos"])
    w = bounds[1] - bounds[0]
    h = bounds[3] - bounds[2]
    fig, axes = plt.subplots(1, len(order), figsize=(1.55 * len(order) * w / h * 1.75 + 0.2, 3.6))
    axes = np.atleast_1d(axes)
    for ax, sn in zip(axes, order):
        draw_lattice(ax, sn, bounds)
        ax.set_title("%s\nt = %.1f, strain %.2f %%" % (sn["label"], sn["time"], 100 * sn["strain"]), fontsize=6.5)
    if title:
        fig.suptitle(title, fontsize=8)
    fig.tight_layout(pad=0.3)
    save_small(fig, path, dpi=dpi)
    plt.close(fig)


def save_small(fig, path, dpi=110, colors=16):
    """Saves a figure as a PNG with a small palette (line drawings in a few greys and
    colours): several times smaller than matplotlib's RGBA output. colors=None: as saved."""
    fig.savefig(path, dpi=dpi)
    if colors is None:
        return
    try:
        from PIL import Image
    except ImportError:  # pragma: no cover - keep the RGBA file
        return
    with Image.open(path) as im:
        method = getattr(Image, "Quantize", Image).MEDIANCUT  # Pillow < 9.1: Image.MEDIANCUT
        q = im.convert("RGB").quantize(colors=colors, method=method)
    q.save(path, optimize=True)


def stress_strain_figure(curves, path, title=None, xlabel="axial strain (%, compression positive)",
                         ylabel="axial stress", marks=None):
    """Stress-strain curves in one figure: curves = [(label, strain, stress)]; marks: optional
    [(strain, stress)] per curve, drawn as a dot (the peak)."""
    from .plot import _plt
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.2, 3.6))
    for k, (label, e, sgm) in enumerate(curves):
        line, = ax.plot(100 * np.asarray(e), sgm, label=label, lw=1.1)
        if marks is not None and marks[k] is not None:
            ax.plot([100 * marks[k][0]], [marks[k][1]], "o", ms=3.5, color=line.get_color())
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save_small(fig, path, dpi=120, colors=None)
    plt.close(fig)


def broken_counts(scene):
    p = scene.published()
    return {"bonds_broken_tension": int(p.get("fracture.broken_tension", 0)),
            "bonds_broken_shear": int(p.get("fracture.broken_shear", 0))}


def write_breaks(path, br):
    """The bond breaks (see breaks()) as CSV: step, time, link, kind (tension/shear), x, y."""
    with open(path + ".tmp", "w") as f:
        f.write("step,time,link,kind,x,y\n")
        for r in zip(br["step"], br["time"], br["link"], br["kind"], br["x"], br["y"]):
            f.write("%d,%.4f,%d,%s,%.4f,%.4f\n" % (r[0], r[1], r[2], ("tension", "shear")[int(r[3])], r[4], r[5]))
    os.replace(path + ".tmp", path)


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


# ---- measures of the failure patterns -------------------------------------------------------

def breaks(scene, until_step=None):
    """The bond breaks logged so far (scene.events(), kinds tensile_break and shear_break) as
    a dict of arrays: step, time, link, i, j, kind (0 tension, 1 shear), x, y (where)."""
    ev = scene.events()
    m = np.isin(ev["kind"], BREAK_KINDS)
    if until_step is not None:
        m &= ev["step"] <= until_step
    return {k: np.asarray(ev[k])[m] for k in ("step", "time", "link", "i", "j", "kind", "x", "y")}


def principal_axis(x, y):
    """Orientation (degrees in [0, 180), from the x axis) of the major axis of a point cloud,
    and its aspect ratio sqrt(lambda1 / lambda2) (1 for an isotropic cloud)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    if len(x) < 3:
        return float("nan"), float("nan")
    X = np.stack([x - x.mean(), y - y.mean()])
    w, v = np.linalg.eigh(X @ X.T / len(x))
    a = v[:, 1]
    return float(np.degrees(np.arctan2(a[1], a[0])) % 180.0), float(np.sqrt(w[1] / max(w[0], 1e-12)))


def triangle_damage(sample, pos0, sn, exclude=None):
    """Fraction of broken links (state not intact) among the bonds of each of the four
    triangles the two diagonals cut the sample into (by bond midpoint, initial positions
    pos0), in the snapshot sn: {"top", "bottom", "left", "right"}. `exclude`: bond ids left
    out (pre-broken ones)."""
    P = pos0[np.asarray(sample.ids)]
    lo, hi = P.min(axis=0), P.max(axis=0)
    c = 0.5 * (lo + hi)
    bonds = np.asarray(sample.bonds)
    if exclude is not None:
        bonds = np.setdiff1d(bonds, exclude)
    i, j = sn["i"][bonds], sn["j"][bonds]
    mid = 0.5 * (pos0[i] + pos0[j])
    u = (mid[:, 0] - c[0]) / (hi[0] - lo[0])  # normalised so that the diagonals are |u| = |v|
    v = (mid[:, 1] - c[1]) / (hi[1] - lo[1])
    broken = sn["state"][bonds] != 0
    part = np.where(np.abs(v) >= np.abs(u), np.where(v > 0, 0, 1), np.where(u < 0, 2, 3))
    names = ("top", "bottom", "left", "right")
    return {n: float(broken[part == k].mean()) for k, n in enumerate(names)}


ARMS = ("top_left", "top_right", "bottom_left", "bottom_right")


def _corners(sample, pos0):
    P = pos0[np.asarray(sample.ids)]
    lo, hi = P.min(axis=0), P.max(axis=0)
    return {"top_left": (lo[0], hi[1]), "top_right": (hi[0], hi[1]), "bottom_left": (lo[0], lo[1]),
            "bottom_right": (hi[0], lo[1])}, 0.5 * (lo + hi)


def arm_cover(sample, pos0, bx, by, radius, lo_frac=0.15, hi_frac=0.95, n=12):
    """For each half-diagonal of the sample (an "arm" of the X, from a corner to the centre),
    the fraction of n points evenly spaced along it (between lo_frac and hi_frac of the way
    from the corner) that have a break (bx, by) within `radius`: 1 when a band of breaks runs
    along that arm. Returns {arm: fraction} for ARMS."""
    corners, c = _corners(sample, pos0)
    bx = np.asarray(bx, float)
    by = np.asarray(by, float)
    s = np.linspace(lo_frac, hi_frac, n)
    out = {}
    for name in ARMS:
        a = np.asarray(corners[name], float)
        pts = a + s[:, None] * (c - a)
        if len(bx) == 0:
            out[name] = 0.0
            continue
        d2 = (pts[:, 0, None] - bx[None, :]) ** 2 + (pts[:, 1, None] - by[None, :]) ** 2
        out[name] = float(np.mean(d2.min(axis=1) <= radius * radius))
    return out


def corner_distance(sample, pos0, x, y):
    """Distance of each point (x, y) to the nearest corner of the sample, and that corner's
    index in ARMS."""
    corners, _ = _corners(sample, pos0)
    C = np.array([corners[k] for k in ARMS], float)
    d = np.hypot(np.asarray(x, float)[:, None] - C[None, :, 0], np.asarray(y, float)[:, None] - C[None, :, 1])
    return d.min(axis=1), d.argmin(axis=1)


def x_measures(sample, pos0, br, end, first_fraction=0.01, exclude=None):
    """Measures of the conjugate X-shaped failure of Fig. 4: the damage of the four triangles
    cut by the diagonals in the end snapshot (pyramid_ratio = least damaged side triangle over
    most damaged end triangle), the cover of the four arms of the X by shear breaks (within
    2 r0), and where the first breaks (the first first_fraction of the bonds) are: their
    largest distance to a corner (in r0), how many corners they touch, the kind of the first."""
    tri = triangle_damage(sample, pos0, end, exclude=exclude)
    sh = br["kind"] == 1
    arms = arm_cover(sample, pos0, br["x"][sh], br["y"][sh], radius=2 * sample.r0)
    n = max(1, int(round(first_fraction * len(sample.bonds))))
    d, which = corner_distance(sample, pos0, br["x"][:n], br["y"][:n])
    return {"triangle_damage": tri,
            "pyramid_ratio": min(tri["left"], tri["right"]) / max(tri["top"], tri["bottom"], 1e-12),
            "arm_cover_shear": arms,
            "first_breaks": {"n": int(len(d)), "max_corner_distance_r0": float(d.max() / sample.r0) if len(d) else None,
                             "corners": int(len(np.unique(which))),
                             "first_kind": ("tension", "shear")[int(br["kind"][0])] if len(d) else None}}


def clusters(x, y, link):
    """Labels of the connected clusters of points (single linkage: points within `link` of each
    other belong together), numbered by decreasing size (0 = the largest)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    n = len(x)
    parent = np.arange(n)

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a
    d2 = (x[:, None] - x[None, :]) ** 2 + (y[:, None] - y[None, :]) ** 2
    for a, b in zip(*np.nonzero(np.triu(d2 <= link * link, k=1))):
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[ra] = rb
    roots = np.array([find(a) for a in range(n)], dtype=np.int64)
    _, inv, counts = np.unique(roots, return_inverse=True, return_counts=True)
    rank = np.empty(len(counts), np.int64)
    rank[np.argsort(-counts, kind="stable")] = np.arange(len(counts))
    return rank[inv]


def split_measures(sample, br, fraction=0.05):
    """Measures of a vertical cleavage (Fig. 5) from the first breaks (the first `fraction` of
    the bonds): orientation of the principal axis of their cloud (degrees from the x axis; 90 =
    vertical), its aspect ratio, its width (standard deviation of x, in r0), the same axis for
    the tensile breaks among them, and for the largest connected cluster of them ("main", see
    clusters()): its share of the breaks, axis, aspect ratio and height (in r0). See
    is_vertical_split()."""
    n = max(3, int(round(fraction * len(sample.bonds))))
    x, y, k = br["x"][:n], br["y"][:n], br["kind"][:n]
    ang, asp = principal_axis(x, y)
    angt, aspt = principal_axis(x[k == 0], y[k == 0])
    out = {"n": int(len(x)), "axis_deg": ang, "aspect": asp,
           "width_r0": float(np.std(x) / sample.r0) if len(x) else None,
           "tensile_axis_deg": angt, "tensile_aspect": aspt,
           "tensile_fraction": float(np.mean(k == 0)) if len(x) else None}
    if len(x) >= 3:
        # The largest connected cluster (breaks within 1.5 r0): the main crack, without the
        # scattered breaks elsewhere (corners) that tilt or round the cloud of all of them.
        main = clusters(x, y, 1.5 * sample.r0) == 0
        a, r = principal_axis(x[main], y[main])
        out.update(main_fraction=float(main.mean()), main_axis_deg=a, main_aspect=r,
                   main_height_r0=float(np.ptp(y[main]) / sample.r0))
    return out


def band_angles(br, r0, kind=1, n=None, step_deg=1.0, half_width_r0=0.75):
    """Directions of the two groups of bands of breaks (of `kind`, 1 shear; the first n of
    them): for each direction theta, the largest number of breaks within half_width_r0 r0 of
    one line of that direction (a Radon transform of the cloud); the best theta in 10-85
    degrees from the x axis ("rising" bands) and in 95-170 ("falling"), their counts, and the
    angle between the two groups across the axial (vertical) direction, falling - rising: 60
    for bands at +-60 degrees from the x axis (+-30 from the axis of sigma1), wider for flatter
    bands. Lines of the lattice's own directions (60, 120) are favoured where the breaks line
    up along lattice lines, as they do in this model."""
    m = np.flatnonzero(br["kind"] == kind)
    if n is not None:
        m = m[:n]
    x = br["x"][m]
    y = br["y"][m]
    out = {"n": int(len(m))}
    if len(m) < 3:
        return out
    w = half_width_r0 * r0
    thetas = np.arange(0.0, 180.0, step_deg)
    score = np.zeros(len(thetas))
    for k, th in enumerate(np.radians(thetas)):
        p = -x * np.sin(th) + y * np.cos(th)
        p = np.sort(p)
        # largest number of projections in a window of width 2 w
        hi = np.searchsorted(p, p + 2 * w, side="right")
        score[k] = (hi - np.arange(len(p))).max()
    rise = (thetas >= 10) & (thetas <= 85)
    fall = (thetas >= 95) & (thetas <= 170)
    r = thetas[rise][np.argmax(score[rise])]
    f = thetas[fall][np.argmax(score[fall])]
    out.update(rising_deg=float(r), falling_deg=float(f), rising_count=int(score[rise].max()),
               falling_count=int(score[fall].max()), angle_between_deg=float(f - r))
    return out


def end_states_figure(items, path, title=None, bounds=None, dpi=100):
    """Paper-style lattices side by side: items = [(title, snapshot)]."""
    from .plot import _plt
    plt = _plt()
    if bounds is None:
        bounds = sample_bounds(items[0][1]["pos"])
    w = bounds[1] - bounds[0]
    h = bounds[3] - bounds[2]
    fig, axes = plt.subplots(1, len(items), figsize=(1.55 * len(items) * w / h * 1.75 + 0.2, 3.5))
    for ax, (t, sn) in zip(np.atleast_1d(axes), items):
        draw_lattice(ax, sn, bounds)
        ax.set_title("%s\nt = %.1f" % (t, sn["time"]), fontsize=7)
    if title:
        fig.suptitle(title, fontsize=8)
    fig.tight_layout(pad=0.3)
    save_small(fig, path, dpi=dpi)
    plt.close(fig)


SPLIT = dict(within_deg=15.0, min_aspect=3.0, min_height_r0=20.0, min_main=0.8)


def is_vertical_split(m, within_deg=SPLIT["within_deg"], min_aspect=SPLIT["min_aspect"],
                      min_height_r0=SPLIT["min_height_r0"], min_main=SPLIT["min_main"]):
    """Whether split_measures m describe a vertical cleavage: one connected crack holds at
    least min_main of the first breaks, its principal axis is within within_deg of the load
    (vertical), it is a band (aspect ratio >= min_aspect) and spans at least min_height_r0 r0
    (about half the 43 r0 height of the paper's sample)."""
    if m is None or "main_axis_deg" not in m:
        return False
    return bool(m["main_fraction"] >= min_main and abs(m["main_axis_deg"] - 90.0) <= within_deg
                and m["main_aspect"] >= min_aspect and m["main_height_r0"] >= min_height_r0)


def tip_breaks(br, tips, radius, until_step=None, kind=0):
    """Number of breaks of `kind` (0 tension) within `radius` of each tip (up to until_step)."""
    m = br["kind"] == kind
    if until_step is not None:
        m &= br["step"] <= until_step
    xy = np.stack([br["x"][m], br["y"][m]], axis=1)
    return [int(np.sum(np.hypot(*(xy - np.asarray(t, float)).T) <= radius)) for t in tips]


def wing_measures(br, tips, r0, until_step, radius_r0=3.0, reach_r0=10.0):
    """Measures of the wing cracks of Fig. 6 for a crack with end points `tips`: per tip, the
    number of tensile breaks within radius_r0 r0 of it up to until_step (the peak), and for
    the tensile breaks up to until_step within reach_r0 r0 of that tip (and nearer to it than
    to the other tip), the orientation of their principal axis (degrees; 90 = parallel to the
    load) and their mean height above the tip in r0 (the wing of the upper tip grows up, the
    lower one down)."""
    tips = [np.asarray(t, float) for t in tips]
    m = (br["kind"] == 0) & (br["step"] <= until_step)
    xy = np.stack([br["x"][m], br["y"][m]], axis=1)
    d = np.stack([np.hypot(*(xy - t).T) for t in tips], axis=1) if len(xy) else np.zeros((0, len(tips)))
    out = []
    for k, t in enumerate(tips):
        near = d[:, k] <= radius_r0 * r0
        mine = (d[:, k] <= reach_r0 * r0) & (d[:, k] <= d.min(axis=1))
        ang, asp = principal_axis(xy[mine, 0], xy[mine, 1])
        out.append({"tip": t.tolist(), "tensile_within_radius": int(near.sum()), "wing_breaks": int(mine.sum()),
                    "wing_axis_deg": ang, "wing_aspect": asp,
                    "wing_mean_dy_r0": float(np.mean(xy[mine, 1] - t[1]) / r0) if mine.any() else None})
    return out


# ---- the seismicity model (Fig. 9) ------------------------------------------------------------

# The seismicity model's choices (the paper gives none of these numbers; doc/seismicity.md):
# fault population P(l) ~ c l^-gamma, c = faults per unit area (0.002: 35 faults in the 25 x 51
# sample), lengths 2 r0 to 10 r0; bond strengths with Weibull heterogeneity of modulus 2 (None:
# uniform strengths, the paper's compression tests); earthquakes joined over gap = 3 steps (a
# crack front crosses one particle in about 3 steps) and within distance_r0 = 1.5 r0 (the
# neighbouring links, not only those sharing a particle).
SEISMIC = dict(density=0.002, gamma=2.0, lmin_r0=2.0, lmax_r0=10.0, lam=0.2, hold_after=10.0, weibull=2.0, gap=3,
               distance_r0=1.5, slip_energy="episode")
WEIBULL_SEED_OFFSET = 1000003  # the strengths' random stream: seed + this (the faults use seed)
# The energy unit of magnitudes shared by runs: M = 2/3 log10(E / E_UNIT), E_UNIT = Kr (r0 eps_m)^2 / 2,
# the strain energy of a mean bond at its tensile limit (doc/seismicity.md, "Magnitudes").
E_UNIT = 0.5 * PAPER["Kr"] * (PAPER["r0"] * DEFAULTS["eps_m"]) ** 2


def add_seismic_arguments(parser, nx=PAPER["nx"], ny=PAPER["ny"]):
    """The command-line options of the seismicity scripts: the fault population, the strength
    heterogeneity, the catalog rule, the sample size and the latest end time (defaults: SEISMIC)."""
    parser.add_argument("--density", type=float, default=SEISMIC["density"], help="faults per unit area (c)")
    parser.add_argument("--gamma", type=float, default=SEISMIC["gamma"], help="length exponent of P(l) ~ l^-gamma")
    parser.add_argument("--weibull", type=float, default=SEISMIC["weibull"] or 0.0,
                        help="Weibull modulus of the bond strengths (0: uniform strengths)")
    parser.add_argument("--gap", type=int, default=SEISMIC["gap"], help="largest step gap within one earthquake")
    parser.add_argument("--distance", type=float, default=SEISMIC["distance_r0"],
                        help="joining distance of micro-events, in r0 (0: they must share a particle)")
    parser.add_argument("--nx", type=int, default=nx)
    parser.add_argument("--ny", type=int, default=ny)
    parser.add_argument("--t-end", type=float, default=400.0)
    parser.add_argument("--strain-rate", type=float, default=None,
                        help="displacement control at this axial strain rate (default: the paper's sigma1 = 0.2 t)")
    parser.add_argument("--eta", type=float, default=PAPER["eta"], help="pairwise viscosity (the paper's 0.6)")
    parser.add_argument("--fault-mu-s", type=float, default=None, help="static friction of the faults (default 0.6)")
    parser.add_argument("--fault-mu-d", type=float, default=None, help="sliding friction of the faults (default 0.5)")
    parser.add_argument("--fault-angles", type=float, nargs="+", default=None,
                        help="fault sets at these angles from the x axis, degrees (default: uniform orientations)")
    parser.add_argument("--fault-spread", type=float, default=0.0, help="+- scatter of --fault-angles, degrees")
    parser.add_argument("--fault-strength", type=float, default=None,
                        help="weak faults: the fault bonds stay intact with their strengths times this (0-1); "
                             "default: cut (locked contacts)")
    parser.add_argument("--fault-uniform", action="store_true",
                        help="with --fault-strength: the weak faults' bonds without the Weibull factors")
    parser.add_argument("--lam", type=float, default=SEISMIC["lam"], help="confinement sigma2 / sigma1 up to t = 10")
    parser.add_argument("--slip-energy", choices=("episode", "onset"), default=SEISMIC["slip_energy"],
                        help="a slip's seismic energy: 'episode' (onset spring energy + friction work until it re-locks "
                             "or departs, record.Catalog slip_work) or 'onset' (the spring energy only, before issue 5)")
    parser.add_argument("--d-c", type=float, default=0.0,
                        help="slip-weakening distance of friction.Coulomb, in r0 (0: the paper's instant switch "
                             "mu_s -> mu_d)")
    parser.add_argument("--relock-steps", type=int, default=1,
                        help="friction.States: re-lock a sliding contact after this many consecutive quiet checks "
                             "(1: the paper's rule (c), at the first vanishing of Vt)")
    parser.add_argument("--relock-vt", type=float, default=0.0,
                        help="friction.States relock_vt: |Vt| at or below which a check counts as quiet")
    parser.add_argument("--relock", choices=("vt", "cone"), default="vt",
                        help="friction.States relock: a check of a sliding contact is quiet when Vt vanished or "
                             "|Vt| <= relock_vt ('vt', the paper's rule (c)) or when the force needed to stick this "
                             "step lies inside the static cone ('cone')")
    parser.add_argument("--hold-vt", type=float, default=0.0,
                        help="record.Catalog hold_vt: a slip episode holds its earthquake open only while its contact "
                             "slides faster than this (0: while it slides)")
    parser.add_argument("--vt-log", action="store_true",
                        help="also write record.Catalog's checks of the sliding contacts (<name>_vt.csv, vt_path), "
                             "with which a catalog of any --hold-vt is rebuilt from the run (ml.seismic.rejoin; "
                             "b_value_study.py --reuse)")
    parser.add_argument("--radiation", type=float, default=0.0,
                        help="record.Catalog radiation_radius, in r0: also book each micro-event's radiated energy "
                             "(its share of the energy the damping removes, from the bodies within this distance; "
                             "a column 'radiated' in the catalog and the micro-event log; 0: none)")
    parser.add_argument("--radiation-coda", type=int, default=30,
                        help="record.Catalog radiation_coda: steps after its end that a micro-event still takes "
                             "radiated energy")
    parser.add_argument("--rupture", choices=("contact", "fault", "fault_each"), default="contact",
                        help="friction.States rupture: 'fault' makes a slip onset on a fault slip all of its locked "
                             "contacts (whole-fault rupture; not the paper's rule; faults = connected sets of cut "
                             "links), 'fault_each': the same with each fault apart")
    parser.add_argument("--anchor-on-lock", choices=("zero", "sliding_force"), default="zero",
                        help="friction.States: anchor the static spring at zero force (the paper) or at the sliding "
                             "force when a contact re-locks")
    return parser


def add_energy_argument(parser):
    """--energy: which energy of a catalog the magnitudes (and LURR's sqrt(E)) are of."""
    parser.add_argument("--energy", choices=("released", "radiated"), default="released",
                        help="the energy of the earthquakes: 'released' (the catalog's energy, eq. 12's E) or "
                             "'radiated' (the energy the damping removes, booked to each earthquake by record.Catalog "
                             "radiation_radius; needs runs made with --radiation R > 0)")
    return parser


def check_energy_argument(parser, args):
    """Refuses --energy radiated without --radiation R > 0 (before any run)."""
    if args.energy == "radiated" and not args.radiation > 0:
        parser.error("--energy radiated needs --radiation R > 0 (the radius in r0 the radiated energy is booked with)")


def catalog_energy(cat, energy, name="the run"):
    """The energies of a catalog (read_catalog's dict) by --energy: 'released' (its 'energy') or
    'radiated' (its 'radiated' column, which runs with radiation_r0 > 0 have)."""
    if energy == "released":
        return cat["energy"]
    if energy != "radiated":
        raise _ml().ParameterError("energy = %r is out of range: allowed 'released', 'radiated'" % (energy,))
    if "radiated" not in cat:
        raise _ml().ParameterError("%s: the energy 'radiated' needs the radiated energy of the earthquakes: runs made "
                                   "with --radiation R > 0 (seismicity_run radiation_r0)" % name)
    return cat["radiated"]


def seismic_options(args):
    """seismicity_run keyword arguments from add_seismic_arguments' options."""
    return dict(nx=args.nx, ny=args.ny, weibull=args.weibull or None, gap=args.gap,
                distance=args.distance * PAPER["r0"], t_max=args.t_end, strain_rate=args.strain_rate, eta=args.eta,
                fault_mu_s=args.fault_mu_s, fault_mu_d=args.fault_mu_d, fault_angles=args.fault_angles,
                fault_spread=args.fault_spread, fault_strength=getattr(args, "fault_strength", None),
                fault_weibull=not getattr(args, "fault_uniform", False), lam=args.lam, slip_energy=args.slip_energy, hold_vt=args.hold_vt,
                vt_log=getattr(args, "vt_log", False), radiation_r0=getattr(args, "radiation", 0.0),
                radiation_coda=getattr(args, "radiation_coda", 30),
                friction=dict(d_c=args.d_c * PAPER["r0"], relock_steps=args.relock_steps, relock_vt=args.relock_vt,
                              anchor_on_lock=args.anchor_on_lock, relock=args.relock,
                              rupture=getattr(args, "rupture", "contact")))


def friction_record(run):
    """The friction options a run record (seismicity_run's "run") was made with: FRICTION_DEFAULTS
    for records from before these options."""
    return friction_options({k: run[k] for k in FRICTION_DEFAULTS if k in run})


def seismicity_run(out, name="seismicity", nx=PAPER["nx"], ny=PAPER["ny"], density=SEISMIC["density"],
                   gamma=SEISMIC["gamma"], lmin_r0=SEISMIC["lmin_r0"], lmax_r0=SEISMIC["lmax_r0"], seed=0,
                   lam=SEISMIC["lam"], hold_after=SEISMIC["hold_after"], amplitude=0.0, period=1.0, t_max=400.0,
                   vtk_every=0, csv_every=10, eps_m=DEFAULTS["eps_m"], C=DEFAULTS["C"], max_strain=0.05,
                   gap=SEISMIC["gap"], distance=SEISMIC["distance_r0"] * PAPER["r0"], weibull=SEISMIC["weibull"],
                   rate=PAPER["rate"], strain_rate=None, eta=PAPER["eta"], fault_mu_s=None, fault_mu_d=None,
                   fault_strength=None, fault_weibull=True,
                   fault_angles=None, fault_spread=0.0, slip_energy=SEISMIC["slip_energy"], friction=None,
                   hold_vt=0.0, vt_log=False, radiation_r0=0.0, radiation_coda=30, extra_engines=(),
                   local_cell_r0=0.0):
    """One run of the seismicity model of Fig. 9: an nx x ny sample (the paper's lattice and
    strengths) with random faults (defects.random_faults: `density` faults per unit area,
    P(l) ~ l^-gamma between lmin_r0 r0 and lmax_r0 r0, uniform positions and directions;
    `seed`), bond strengths Fr0, Fs0, M0 times Weibull factors of modulus `weibull` and unit
    mean (defects.weibull, seed + WEIBULL_SEED_OFFSET; None: uniform strengths),
    sigma1 = rate t (+ amplitude sin(2 pi t / period)), sigma2 = lam sigma1 for
    t < hold_after then constant, record.Catalog (micro-events: breaks and slips; joined
    when sharing a particle or within `distance`, at most `gap` steps apart; a slip's energy
    by `slip_energy`: "episode", the energy the slip dissipates, its onset spring energy plus
    the friction work until the contact re-locks or departs, its earthquake open while it
    slides; "onset": the spring energy only, as before issue 5),
    run to failure (run_to_failure, with max_strain; with a perturbation, the stress-drop rule
    only once the peak exceeds 10 amplitude). Writes <out>/<name>.csv (time series),
    <out>/<name>_catalog.csv, <out>/<name>_micro.csv (and VTK frames with vtk_every).
    Returns a dict: "run" (run_to_failure's, with the fault counts), "catalog" (read_catalog
    of the catalog, plus "M": magnitudes of eq. 12 with c2 = 2/3 and c1 putting the smallest
    earthquake that breaks a bond at M = 0, see below), "series" (the time series), "scene",
    "sample", "faults", "snapshots".

    Why c1 is not the catalog's own (smallest earthquake at M = 0): the slip onsets of locked
    fault contacts under almost no shear release down to 1e-23 of the energy of a bond break,
    which would put ordinary single-bond breaks at M ~ 15. The break energies have a floor
    (a bond stretched to eps_m), so M = 0 at the smallest earthquake with a break keeps the
    paper's scale; slip-only earthquakes below it get M < 0 (they are below any mc).

    Variants (not the paper's): strain_rate: displacement control, the platens approach at a
    fixed axial strain rate (compression_engines(platen_speed=...)), the confinement as above;
    eta: the pairwise viscosity (the paper's 0.6); fault_mu_s, fault_mu_d: the static and
    sliding friction of the fault contacts (None: the lattice's 0.6, 0.5); fault_angles,
    fault_spread: fault sets at these angles from the x axis +- spread degrees
    (defects.random_faults; None: uniform orientations); fault_strength: weak faults instead of
    cut ones, the fault bonds intact with strengths times this factor (0-1; None: cut, locked
    contacts); fault_weibull: whether the Weibull factors multiply the weak faults' strengths too
    (False: every bond of a weak fault has fault_strength times the mean strength); friction: the friction options of
    compression_engines (slip weakening d_c, a length; relock_steps, relock_vt, anchor_on_lock, relock, rupture;
    None: the paper's rules), recorded in "run"; hold_vt: record.Catalog's hold_vt (a slip episode
    holds its earthquake only while its contact slides faster; 0: while it slides); vt_log: also write
    the catalog's checks of the sliding contacts, <name>_vt.csv (record.Catalog vt_path), with which
    ml.seismic.rejoin rebuilds the catalog for any hold_vt. radiation_r0 > 0: record.Catalog's
    radiation_radius (in r0) and radiation_coda (steps): the catalog and the micro-event log get
    the radiated energy of each earthquake and micro-event ("radiated": its share of the energy
    the damping removes; "catalog" then has "M_radiated", its magnitudes with the same c1), and
    "run" the totals (radiated, radiated_background, damped). extra_engines: engines appended
    after the catalog (for example a record.CSV of other columns).
    local_cell_r0: a side (in r0) or a list of sides: for each, the local stresses, a
    record.VirialStress labelled "local_<side>" over a grid of cells of about that side over the
    sample's initial bounding box widened by r0 (every 10 steps), written with the sample's stress to
    <out>/<name>_local_<side>.csv (time, step, stress.axial, and each cell's s1, the most
    compressive principal stress) and the grid to <out>/<name>_local_<side>.json (read both
    back with read_local_stress); the result then has "local": a list of {"label", "side_r0",
    "series", "x_edges", "y_edges", "cells_x", "cells_y"}, one per side (ml.seismic.
    local_stress_drops reads one). Outputs only: the run and its catalog are the same with or
    without them."""
    fo = friction_options(friction)
    sides = [float(v) for v in np.atleast_1d(np.asarray(local_cell_r0, dtype=float))]
    if any(not (v >= 0 and math.isfinite(v)) for v in sides) or len(set(sides)) != len(sides):
        raise _ml().ParameterError("local_cell_r0 = %r is out of range: allowed finite sides >= 0 (0: off), each "
                                   "at most once" % (local_cell_r0,))
    sides = [v for v in sides if v > 0]
    if not (radiation_r0 >= 0 and math.isfinite(radiation_r0)):
        raise _ml().ParameterError("radiation_r0 = %r is out of range: allowed a finite radiation_r0 >= 0"
                                   % (radiation_r0,))
    if slip_energy not in ("episode", "onset"):
        raise _ml().ParameterError("slip_energy = %r is out of range: allowed 'episode', 'onset'" % (slip_energy,))
    import mesolith.plot as mplot
    ml = _ml()
    os.makedirs(out, exist_ok=True)
    scene = ml.Scene(dt=PAPER["dt"])
    sample = ml.lattice.triangular(scene, nx=nx, ny=ny, r0=PAPER["r0"], mass=PAPER["mass"], Kr=PAPER["Kr"],
                                   nu=PAPER["nu"], eps_m=eps_m, C=C, D=PAPER["D"], mu_s=DEFAULTS["mu_s"],
                                   mu_d=DEFAULTS["mu_d"], rows=DEFAULTS["rows"])
    r0 = PAPER["r0"]
    faults = ml.defects.random_faults(scene, sample, density, gamma, lmin_r0 * r0, lmax_r0 * r0, seed=seed,
                                      angles=fault_angles, spread=fault_spread, strength=fault_strength)
    if weibull:  # heterogeneous strengths, an independent stream of the same seed
        w = ml.defects.weibull(scene, sample.bonds, weibull, seed=WEIBULL_SEED_OFFSET + seed)
        if fault_strength is not None and not fault_weibull:  # weak faults of one strength: undo their factors
            k = np.searchsorted(np.asarray(sample.bonds), faults.bonds)
            for col in ("Fr0", "Fs0", "M0"):
                scene.interactions.set(col, scene.interactions.get(col, faults.bonds) / w[k], faults.bonds)
    fl = scene.interactions
    if fault_mu_s is not None:
        fl.set("mu_s", float(fault_mu_s), faults.bonds)
    if fault_mu_d is not None:
        fl.set("mu_d", float(fault_mu_d), faults.bonds)
    speed = None
    if strain_rate is not None:
        p0 = scene.bodies.pos
        speed = 0.5 * float(strain_rate) * float(p0[sample.top, 1].mean() - p0[sample.bottom, 1].mean())
    eng = compression_engines(sample, out=out, name=name, rate=rate, lam=lam, hold_after=hold_after, eta=eta,
                              csv_every=csv_every, vtk_every=vtk_every, amplitude=amplitude, period=period,
                              platen_speed=speed, friction=fo)
    cpath = os.path.join(out, name + "_catalog.csv")
    eng.append(ml.record.Catalog(path=cpath, micro_path=os.path.join(out, name + "_micro.csv"), gap=gap,
                                 distance=distance, slip_work=slip_energy == "episode", hold_vt=float(hold_vt),
                                 vt_path=os.path.join(out, name + "_vt.csv") if vt_log else "",
                                 radiation_radius=float(radiation_r0) * r0, radiation_coda=int(radiation_coda)))
    local = []
    for side in sides:
        g = local_stress_grid(scene.bodies.pos, side * r0, pad=r0)  # one r0 of room for the bulging sides
        g.update(label="local_%g" % side, side_r0=side)
        vs = ml.record.VirialStress(label=g["label"], x_range=tuple(g["x_edges"][[0, -1]]),
                                    y_range=tuple(g["y_edges"][[0, -1]]), cells_x=g["cells_x"],
                                    cells_y=g["cells_y"], every=10)
        cols = ["time", "step", "stress.axial"] + ["%s.cell_%d_%d.s1" % (g["label"], ix, iy)
                                                   for iy in range(g["cells_y"]) for ix in range(g["cells_x"])]
        g["path"] = os.path.join(out, "%s_%s.csv" % (name, g["label"]))
        with open(os.path.join(out, "%s_%s.json" % (name, g["label"])), "w") as f:  # the grid beside its series
            json.dump({k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in g.items() if k != "path"}, f)
        eng += [vs, ml.record.CSV(path=g["path"], every=10, columns=cols)]
        local.append(g)
    if fo["rupture"] == "fault_each":  # each fault its own unit: its links (stable ids) and index
        st = [e for e in eng if getattr(e, "_type", "") == "friction.States"][0]
        st.fault_links = scene.interactions.id[faults.bonds]
        st.fault_of = faults.owner
    scene.engines = eng + list(extra_engines)
    run = run_to_failure(scene, t_max=t_max, max_strain=max_strain, min_peak=10.0 * abs(amplitude))
    snaps = run.pop("snapshots")
    cat = ml.seismic.read_catalog(cpath)
    E = cat["energy"]
    brk = (cat["tensile"] + cat["shear"]) > 0
    # (no earthquake with a positive energy, e.g. a run stopped before any: no scale, e_ref = nan)
    e_ref = float(E[brk].min()) if brk.any() else (float(E[E > 0].min()) if (E > 0).any() else float("nan"))
    with np.errstate(divide="ignore", invalid="ignore"):  # E <= 0 (a slip whose friction work is < 0): no M
        cat["M"] = 2.0 / 3.0 * np.log10(E / e_ref)
        if "radiated" in cat:  # (radiation_r0 > 0) the radiated energy's magnitudes, on the same scale
            cat["M_radiated"] = 2.0 / 3.0 * np.log10(cat["radiated"] / e_ref)
    run.update(faults=int(len(faults.length)), fault_bonds=int(len(faults.bonds)), bonds=int(len(sample.bonds)),
               earthquakes=int(len(E)), earthquakes_with_breaks=int(brk.sum()), e_ref=e_ref, seed=seed,
               density=density, gamma=gamma, nx=nx, ny=ny, weibull=weibull, strain_rate=strain_rate, eta=eta,
               fault_mu_s=fault_mu_s, fault_mu_d=fault_mu_d, fault_angles=fault_angles, fault_spread=fault_spread,
               fault_strength=fault_strength, fault_weibull=bool(fault_weibull),
               slip_energy=slip_energy, hold_vt=float(hold_vt), vt_log=bool(vt_log), radiation_r0=float(radiation_r0),
               radiation_coda=int(radiation_coda), **fo)
    pub = scene.published()
    ended = pub.get("friction.episodes_ended", 0.0)
    if radiation_r0 > 0:
        en = scene.energy()
        run.update(radiated=float(pub.get("record.Catalog.radiated", float("nan"))),
                   radiated_background=float(pub.get("record.Catalog.radiated_background", float("nan"))),
                   damped=float(en.get("dissipated_viscous", 0.0) + en.get("dissipated_damping", 0.0)))
    run.update(slip_episodes_ended=int(ended), mean_episode_slip=float(pub.get("friction.ended_slip", 0.0) / ended)
               if ended else None, lock_energy=float(pub.get("friction.lock_energy", 0.0)))
    res = {"run": run, "catalog": cat, "series": mplot.read_csv(os.path.join(out, name + ".csv")), "scene": scene,
           "sample": sample, "faults": faults, "snapshots": snaps}
    if local:
        for g in local:
            g["series"] = mplot.read_csv(g.pop("path"))
        res["local"] = local
    return res


def read_local_stress(out, name, side_r0):
    """The local-stress grid of side side_r0 (in r0) of seismicity_run(out, name,
    local_cell_r0=...), read back from its files: the dict of the run's "local" entries."""
    base = os.path.join(out, "%s_local_%g" % (name, side_r0))
    if not (os.path.exists(base + ".json") and os.path.exists(base + ".csv")):
        raise _ml().ParameterError("read_local_stress: no local stresses of side %g r0 in %s (%s.json, .csv)"
                                   % (side_r0, out, base))
    import mesolith.plot as mplot
    with open(base + ".json") as f:
        g = json.load(f)
    g["x_edges"], g["y_edges"] = np.asarray(g["x_edges"]), np.asarray(g["y_edges"])
    g["series"] = mplot.read_csv(base + ".csv")
    return g


def local_stress_grid(pos, side, pad=0.0):
    """The cells of the local stresses: the bounding box of the bodies' centres (pos, the initial
    positions), widened by `pad` (a length) on every side so that bodies that move out a little
    (the sides bulge under compression) stay in the edge cells, cut into cells_x x cells_y equal
    rectangles of sides close to `side` (a length; at least one cell each way). Returns
    {"x_edges", "y_edges", "cells_x", "cells_y"}."""
    if not (side > 0 and math.isfinite(side)):
        raise _ml().ParameterError("side = %r is out of range: allowed a finite side > 0" % (side,))
    if not (pad >= 0 and math.isfinite(pad)):
        raise _ml().ParameterError("pad = %r is out of range: allowed a finite pad >= 0" % (pad,))
    p = np.asarray(pos, dtype=float)
    x0, x1 = float(p[:, 0].min()), float(p[:, 0].max())
    y0, y1 = float(p[:, 1].min()), float(p[:, 1].max())
    # the edges just outside the outermost centres: every link midpoint of the sample lies inside
    pad = float(pad) + 1e-9 * max(x1 - x0, y1 - y0)
    x0, x1, y0, y1 = x0 - pad, x1 + pad, y0 - pad, y1 + pad
    nx_, ny_ = max(1, int(round((x1 - x0) / side))), max(1, int(round((y1 - y0) / side)))
    return {"x_edges": np.linspace(x0, x1, nx_ + 1), "y_edges": np.linspace(y0, y1, ny_ + 1), "cells_x": nx_,
            "cells_y": ny_}
