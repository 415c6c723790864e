#!/usr/bin/env python3
"""Calibration report: quasi-static uniaxial-stress tests of the triangular lattice.

Checks the stiffnesses of Wang et al. (2000), eqs. 2-6, against the elastic constants they are
meant to give, and writes doc/calibration.md and doc/figures/calibration_width.png:

    MESOLITH_BUILD_DIR=build PYTHONPATH=py /usr/bin/python3 scripts/calibration_report.py

(a) for every nu in NUS and lattice angle in ANGLES, a 40 x 80 lattice under uniaxial
    compressive stress, relaxed to static equilibrium: E and nu from the strain fitted over the
    interior bodies and the bond-virial stress of the same bodies (plane stress relations);
(b) the "boundary" modulus, applied stress over the axial strain of the loaded rows, and its
    deficit against the interior modulus as a function of the sample width.

The measurement, uniaxial_test(), is shared with tests/python/test_calibration.py, which
checks the tolerances of (a). One OpenMP thread unless OMP_NUM_THREADS says otherwise (the
machine is shared; about two minutes on one core).
"""
import argparse
import math
import os
import sys
import time
from dataclasses import dataclass, field

import numpy as np

if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")  # read when the module's OpenMP runtime loads

import mesolith as ml  # noqa: E402

SQRT3 = math.sqrt(3.0)
NUS = (0.0, 0.1, 0.2, 0.3, 1.0 / 3.0)
ANGLES = (0.0, 15.0, 30.0)

# Settings of the quasi-static relaxation (see doc/calibration.md, "Method").
E0 = 1000.0           # 2-D Young's modulus (force/length); the results are relative
R0 = 4.0              # spacing = particle diameter
MASS = 1.0
STRAIN = 1e-4         # axial strain magnitude: applied stress = -STRAIN * E0 (compression)
INERTIA_FACTOR = 4.0  # rotational inertia 4 x that of a disc (m r0^2 / 2): no effect on statics
DT = 0.018            # 0.79 x the damped stability limit 2 / (omega_max sqrt(1 + alpha)) at nu = 0
ALPHA = 0.5           # Cundall damping coefficient
CHECK_EVERY = 250     # steps between convergence checks
TOL = 1e-6            # residual and strain-change tolerance
CONFIRM_STEPS = 1000  # steps run past convergence to measure the drift of E and nu
MAX_STEPS = 60000
INTERIOR = 0.5        # the interior: central box covering this fraction of each extent


@dataclass
class UniaxialResult:
    nx: int
    ny: int
    angle: float
    E_input: float
    nu_input: float
    n_bodies: int
    width: float          # loaded length L (force = |stress| L at each end); n r0 for a lattice row
    width_centres: float  # sample.width: extent of the particle centres, (nx - 1/2) r0 at 0 degrees
    height: float         # distance between the mean y of the top and bottom groups
    stress: float         # applied sigma_yy (tension positive)
    E: float              # interior estimates
    nu: float
    sigma: np.ndarray     # interior stress (body virial), 2x2
    eps: np.ndarray       # interior fitted strain, 2x2
    E_box: float          # the same with ml.analysis.virial_stress over the interior box
    nu_box: float
    strain_axial: float   # (h - h0) / h0 from the mean y of the top and bottom groups
    E_boundary: float     # stress / strain_axial
    converged: bool
    steps: int            # steps to convergence
    residual: float       # max |F| / (F per loaded body) and |M| / (F per body r0), free dofs
    strain_change: float  # max change of the fitted strain over the last check / |eps_yy|
    drift_E: float        # |E after CONFIRM_STEPS more steps / E - 1|
    drift_nu: float
    reaction: float       # max |x reaction| of the two supports / total end force
    wall: float           # seconds
    scene: object = field(default=None, repr=False)
    sample: object = field(default=None, repr=False)
    ref: np.ndarray = field(default=None, repr=False)
    interior_ids: np.ndarray = field(default=None, repr=False)

    @property
    def E_error(self):
        return self.E / self.E_input - 1.0

    @property
    def nu_error(self):
        return self.nu - self.nu_input

    @property
    def boundary_deficit(self):
        """E_boundary / E (interior) - 1."""
        return self.E_boundary / self.E - 1.0

    @property
    def boundary_deficit_centres(self):
        """The same with the stress over the extent of the particle centres instead of L."""
        return self.E_boundary * self.width / self.width_centres / self.E - 1.0


def plane_stress_moduli(sigma, eps):
    """E and nu from eps_xx = (s_xx - nu s_yy)/E, eps_yy = (s_yy - nu s_xx)/E (both equations,
    so that a small s_xx does not bias the estimate)."""
    A = np.array([[sigma[0, 0], -sigma[1, 1]], [sigma[1, 1], -sigma[0, 0]]])
    a, b = np.linalg.solve(A, [eps[0, 0], eps[1, 1]])  # a = 1/E, b = nu/E
    return 1.0 / a, b / a


def _end_loads(scene, ids, direction, sigma0, length, xc):
    """Two load.Stress engines on the two halves (by x) of a boundary group: total force
    sigma0 * length along `direction`, equal shares within each half, the halves' totals chosen
    so that the resultant passes through x = xc. With xc the centre line at both ends the end
    loads form no couple: a row whose centroid is off the centre line (the top row of a lattice
    with an even number of rows is shifted by r0/2; rotated lattices) would otherwise turn the
    free sample. Where the centroid is on the centre line this is one uniform load."""
    ids = np.asarray(ids)
    x = scene.bodies.pos[ids, 0]
    order = np.argsort(x, kind="stable")
    ids, x = ids[order], x[order]
    h = len(ids) // 2
    xl, xr = x[:h].mean(), x[h:].mean()
    right = (xc - xl) / (xr - xl)  # share of the right half
    if not 0.0 < right < 1.0:
        raise ValueError("the boundary group does not straddle the centre line")
    return [ml.load.Stress(bodies=ids[:h], direction=direction, sigma0=sigma0, length=(1.0 - right) * length),
            ml.load.Stress(bodies=ids[h:], direction=direction, sigma0=sigma0, length=right * length)]


def _estimate(scene, ref, ids, cell_area, box):
    eps, G = ml.analysis.fit_strain(ref, scene.bodies.pos, ids)
    sigma = ml.analysis.body_virial_stress(scene, ids, cell_area * np.linalg.det(np.eye(2) + G))
    E, nu = plane_stress_moduli(sigma, eps)
    E_box, nu_box = plane_stress_moduli(ml.analysis.virial_stress(scene, box), eps)
    return eps, sigma, E, nu, E_box, nu_box


def uniaxial_test(nx=40, ny=80, nu=0.2, angle=0.0, E=E0, r0=R0, mass=MASS, strain=STRAIN, dt=DT, alpha=ALPHA,
                  inertia_factor=INERTIA_FACTOR, check_every=CHECK_EVERY, tol=TOL, max_steps=MAX_STEPS,
                  confirm_steps=CONFIRM_STEPS, interior=INTERIOR, keep_scene=False):
    """Quasi-static uniaxial compressive stress test of a triangular lattice.

    Loads: stress -strain * E on the top and bottom groups (load.Stress, direction (0, -1) on
    top, (0, 1) at the bottom, balanced so the end loads form no couple, see _end_loads); the
    sides are free. Rigid-body modes: the x of the top and the bottom body nearest the centre
    line is blocked (this removes the rotation, which compressive dead loads make unstable, and
    the x translation; these supports carry a negligible force, see `reaction`). Relaxation: Verlet
    with Cundall damping (last force engine) until the residual (max |F| over free dofs / force
    per loaded body, and max |M| / (force per body r0), without the damping term) and the
    change of the fitted interior strain over the last check_every steps (/ |eps_yy|) are both
    below tol; then confirm_steps more steps give the drift of E and nu.
    """
    t0 = time.time()
    scene = ml.Scene(dt=dt)
    sample = ml.lattice.triangular(scene, nx=nx, ny=ny, r0=r0, mass=mass, E=E, nu=nu, angle=angle,
                                   inertia=inertia_factor * mass * r0 * r0 / 8.0)
    pos = scene.bodies.pos
    ref = pos.copy()
    xc = 0.5 * (pos[:, 0].min() + pos[:, 0].max())
    top, bottom = np.asarray(sample.top), np.asarray(sample.bottom)
    # Loaded length: load.Stress's default (extent of the group + one diameter), the same at both
    # ends so that the end forces balance exactly.
    L = 0.5 * (np.ptp(pos[top, 0]) + np.ptp(pos[bottom, 0])) + r0
    stress = -abs(strain) * E
    s = -stress  # load.Stress magnitude along its direction (pushes inward)
    loads = _end_loads(scene, top, (0.0, -1.0), s, L, xc) + _end_loads(scene, bottom, (0.0, 1.0), s, L, xc)
    supports = np.array([top[np.argmin(np.abs(pos[top, 0] - xc))], bottom[np.argmin(np.abs(pos[bottom, 0] - xc))]])
    scene.bodies.block(supports, "x")
    damping = ml.damping.Cundall(alpha=alpha)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear()] + loads + [damping]

    F = s * L
    f_body = F / (0.5 * (len(top) + len(bottom)))
    ids, box = ml.analysis.interior(ref, interior)
    cell_area = SQRT3 / 2.0 * r0 * r0

    def residual():
        damping.alpha = 0.0  # the unbalanced force of the elastic problem, without the damping term
        scene.compute_forces()
        damping.alpha = alpha
        f = scene.bodies.force.copy()
        reaction = np.abs(f[supports, 0]).max() / F
        f[supports, 0] = 0.0  # blocked dofs
        return max(np.abs(f).max() / f_body, np.abs(scene.bodies.torque).max() / (f_body * r0)), reaction

    steps, prev, converged = 0, None, False
    while steps < max_steps:
        scene.run(steps=check_every)
        steps += check_every
        res, reaction = residual()
        eps, _ = ml.analysis.fit_strain(ref, scene.bodies.pos, ids)
        change = math.inf if prev is None else np.abs(eps - prev).max() / abs(eps[1, 1])
        prev = eps
        if res < tol and change < tol:
            converged = True
            break
    eps, sigma, E_int, nu_int, E_box, nu_box = _estimate(scene, ref, ids, cell_area, box)
    drift_E = drift_nu = math.nan
    if converged and confirm_steps:
        scene.run(steps=confirm_steps)
        residual()  # forces at the final positions for the virial
        eps2, sigma2, E2, nu2, E_box, nu_box = _estimate(scene, ref, ids, cell_area, box)
        drift_E, drift_nu = abs(E2 / E_int - 1.0), abs(nu2 - nu_int)
        eps, sigma, E_int, nu_int = eps2, sigma2, E2, nu2

    p = scene.bodies.pos
    h0 = ref[top, 1].mean() - ref[bottom, 1].mean()
    h = p[top, 1].mean() - p[bottom, 1].mean()
    strain_axial = (h - h0) / h0
    return UniaxialResult(
        nx=nx, ny=ny, angle=float(angle), E_input=float(E), nu_input=float(nu), n_bodies=len(p), width=L,
        width_centres=sample.width,
        height=h0, stress=stress, E=E_int, nu=nu_int, sigma=sigma, eps=eps, E_box=E_box, nu_box=nu_box,
        strain_axial=strain_axial, E_boundary=stress / strain_axial, converged=converged, steps=steps,
        residual=res, strain_change=change, drift_E=drift_E, drift_nu=drift_nu, reaction=reaction,
        wall=time.time() - t0, scene=scene if keep_scene else None, sample=sample if keep_scene else None,
        ref=ref if keep_scene else None, interior_ids=ids if keep_scene else None)


def body_stress_yy(scene):
    """sigma_yy of every body: its bond virial over one cell (sqrt(3)/2 r0^2, r0 = diameter);
    for the profiles across the sample."""
    L = scene.interactions
    fi, d = ml.analysis.link_force_vectors(scene)
    w = 0.5 * fi[:, 1] * d[:, 1]
    out = np.zeros(len(scene.bodies))
    np.add.at(out, L.i, w)
    np.add.at(out, L.j, w)
    r0 = 2.0 * scene.bodies.radius
    return out / (SQRT3 / 2.0 * r0 * r0)


# ---- the report -----------------------------------------------------------------------------

WIDTH_RUNS = {  # (nx, ny), nu = 0.2, angle 0
    "fixed aspect ny = 2 nx": [(10, 20), (20, 40), (40, 80), (80, 160)],
    "fixed height ny = 80": [(10, 80), (20, 80), (40, 80), (80, 80)],
    "fixed width nx = 40": [(40, 40), (40, 80), (40, 160)],
}


def _pct(x, digits=3):
    return ("%+." + str(digits) + "f") % (100.0 * x)


PROFILE_NUS = (0.0, 0.2, 1.0 / 3.0)  # stress profiles across the width (40 x 80, 0 degrees)


def run_report(out_dir, quiet=False):
    t_start = time.time()
    log = (lambda *a: None) if quiet else (lambda *a: print(*a, flush=True))

    # (a) interior E and nu, all nu x angles
    table = []
    for nu in NUS:
        for angle in ANGLES:
            r = uniaxial_test(nx=40, ny=80, nu=nu, angle=angle, keep_scene=(nu in PROFILE_NUS and angle == 0.0))
            table.append(r)
            log("nu %.4f angle %4.1f: E %+.4f %%, nu %+.5f, E_b/E %+.3f %%, steps %d, %.1f s"
                % (nu, angle, 100 * r.E_error, r.nu_error, 100 * r.boundary_deficit, r.steps, r.wall))
    t_a = time.time() - t_start
    profiles = {}
    for r in table:
        if r.scene is not None:
            profiles[r.nu_input] = _profile(r.scene, r.ref, r.stress)
            r.scene = r.sample = None  # free the memory
    affine = _affine_profile(0.2)

    # (b) boundary modulus against width (nu = 0.2, angle 0)
    done = {(r.nx, r.ny): r for r in table if r.nu_input == 0.2 and r.angle == 0.0}  # the requested values
    for runs in WIDTH_RUNS.values():
        for nx, ny in runs:
            if (nx, ny) not in done:
                r = uniaxial_test(nx=nx, ny=ny, nu=0.2, angle=0.0)
                done[(nx, ny)] = r
                log("nx %d ny %d: E_b/E %+.3f %%, steps %d, %.1f s"
                    % (nx, ny, 100 * r.boundary_deficit, r.steps, r.wall))
    # 1 - E_b/E = a r0/W + b r0/H: least squares over all width runs
    keys = sorted(done)
    X = np.array([[R0 / done[k].width, R0 / done[k].height] for k in keys])
    y = np.array([-done[k].boundary_deficit for k in keys])
    (a, b), *_ = np.linalg.lstsq(X, y, rcond=None)
    fit_rms = float(np.sqrt(np.mean((X @ [a, b] - y) ** 2)))
    t_total = time.time() - t_start

    fig_rel = "figures/calibration_width.png"
    _plot(os.path.join(out_dir, fig_rel), done, a, b, profiles, affine)
    md = _markdown(table, done, a, b, fit_rms, profiles, affine, t_a, t_total, fig_rel)
    path = os.path.join(out_dir, "calibration.md")
    with open(path, "w") as f:
        f.write(md)
    log("wrote %s and %s (%.0f s)" % (path, os.path.join(out_dir, fig_rel), t_total))
    return table, done, (a, b)


def _profile(scene, ref, stress):
    """Column means of the per-body sigma_yy / stress over the central half of the height; the
    columns are r0/2 apart (alternate rows are offset by r0/2). Returns x and the means."""
    syy = body_stress_yy(scene) / stress
    y = ref[:, 1]
    mid = (y > y.min() + 0.25 * np.ptp(y)) & (y < y.max() - 0.25 * np.ptp(y))
    col = np.round(ref[:, 0] / (0.5 * R0)).astype(int)
    cols = np.unique(col[mid])
    return cols * 0.5 * R0, np.array([syy[mid & (col == c)].mean() for c in cols])


def _affine_profile(nu, nx=40, ny=80):
    """The profile of the uniform uniaxial-stress state imposed on the lattice (no relaxation)."""
    scene = ml.Scene()
    ml.lattice.triangular(scene, nx=nx, ny=ny, r0=R0, mass=MASS, E=E0, nu=nu)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear()]
    ref = scene.bodies.pos.copy()
    stress = -STRAIN * E0
    eps = np.array([[-nu * stress / E0, 0.0], [0.0, stress / E0]])
    scene.bodies.pos[:] = ref + (ref - ref.mean(axis=0)) @ eps.T
    scene.compute_forces()
    return _profile(scene, ref, stress)


def _plot(path, done, a, b, profiles, affine):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(os.path.dirname(path), exist_ok=True)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11.5, 4.4))
    markers = {"fixed aspect ny = 2 nx": "o", "fixed height ny = 80": "s", "fixed width nx = 40": "^"}
    for name, runs in WIDTH_RUNS.items():
        rs = sorted((done[k] for k in runs), key=lambda r: (r.width, r.height))
        W = np.array([r.width for r in rs])
        H = np.array([r.height for r in rs])
        d = np.array([-100 * r.boundary_deficit for r in rs])
        line, = ax1.plot(W / R0, d, markers[name], label=name, ms=7, mfc="none")
        if len(set(W)) > 1:
            ax1.plot(W / R0, 100 * (a * R0 / W + b * R0 / H), "-", lw=0.8, color=line.get_color())
    Ws = np.geomspace(8, 100, 50)
    ax1.plot(Ws, 100 * 0.5 / Ws, "k--", lw=1, label="r0 / (2W): zigzag sides, nx - 1/2 load paths")
    ax1.set_xscale("log")
    ax1.set_yscale("log")
    ax1.set_xlabel("sample width W / r0 (= nx)")
    ax1.set_ylabel("deficit 1 - E_boundary / E_interior  [%]")
    ax1.set_title("boundary modulus deficit (nu = 0.2, 0 deg; lines: fit a/W + b/H)", fontsize=10)
    ax1.grid(True, which="both", alpha=0.3)
    ax1.legend(fontsize=8)
    for nu, (x, m) in sorted(profiles.items()):
        sel = x <= 12 * R0 / 2
        ax2.plot(x[sel] / R0, m[sel], "o-", ms=4, label="relaxed, nu = %.3g" % nu)
    x, m = affine
    sel = x <= 12 * R0 / 2
    ax2.plot(x[sel] / R0, m[sel], "kx", ms=8, label="uniform state imposed (nu = 0.2)")
    ax2.axhline(1.0, color="k", lw=0.8, ls="--")
    ax2.set_xlabel("x / r0 (columns of bodies from the left side)")
    ax2.set_ylabel("sigma_yy / applied stress (column mean)")
    ax2.set_title("axial stress near the free side, mid-height (40 x 80)", fontsize=10)
    ax2.grid(True, alpha=0.3)
    ax2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _find(table, nu, angle):
    return next(r for r in table if r.nu_input == nu and r.angle == angle)


def _centroid_offset(angle, nx=40, ny=80):
    """Distance between the x centroids of sample.top and sample.bottom, in r0."""
    scene = ml.Scene()
    s = ml.lattice.triangular(scene, nx=nx, ny=ny, r0=R0, mass=MASS, E=E0, nu=0.2, angle=angle)
    x = scene.bodies.pos[:, 0]
    return abs(x[s.top].mean() - x[s.bottom].mean()) / R0


def _markdown(table, done, a, b, fit_rms, profiles, affine, t_a, t_total, fig_rel):
    worst_E = max(abs(r.E_error) for r in table)
    worst_nu = max(abs(r.nu_error) for r in table)
    worst_box = max(abs(r.E_box / r.E_input - 1) for r in table)
    d0 = [-100 * r.boundary_deficit for r in table if r.angle == 0.0]
    r02 = _find(table, 0.2, 0.0)
    lines = []
    w = lines.append
    w("# Calibration of the lattice: uniaxial-stress tests")
    w("")
    w("Generated by `scripts/calibration_report.py`; do not edit by hand. Regenerate with")
    w("")
    w("    MESOLITH_BUILD_DIR=build PYTHONPATH=py /usr/bin/python3 scripts/calibration_report.py")
    w("")
    w("(%.0f s on one core for this version; the %d runs of table 1 took %.0f s). The test"
      % (t_total, len(table), t_a))
    w("`tests/python/test_calibration.py` runs the same measurement (`uniaxial_test`) and checks")
    w("table 1 against the tolerances of the calibration issue: E within 0.5 % and nu within")
    w("0.002 of the input, at lattice angles 0, 15 and 30 degrees.")
    w("")
    w("## Result")
    w("")
    w("The stiffnesses of Wang et al. (2000), eqs. 2-6 (`ml.calibrate`), give the intended elastic")
    w("constants: over all %d cases the interior modulus is within %.2f %% of the input E and the"
      % (len(table), 100 * worst_E))
    w("interior Poisson ratio within %.4f of the input nu, with no systematic dependence on the" % worst_nu)
    w("lattice orientation (isotropy, as the paper's appendix states). The modulus taken from the")
    w("boundary (applied stress over the strain of the loaded rows) is lower, by %.1f-%.1f %% for a"
      % (min(d0), max(d0)))
    w("40-particle-wide sample at 0 degrees. The deficit falls as 1/width (section (b)): it is the")
    w("free sides, mostly through their geometry (the zigzag sides give nx - 1/2 load paths for a")
    w("row of nx particles) and a little through their relaxation.")
    w("")
    w("## Method")
    w("")
    w("* Sample: `ml.lattice.triangular(scene, nx=40, ny=80, r0=4, mass=1, E=1000, nu=..., angle=...)`")
    w("  (angle rotates the lattice inside the same rectangle; %s bodies at 0, 15, 30 degrees)."
      % ", ".join(str(_find(table, 0.2, ang).n_bodies) for ang in ANGLES))
    w("* Load: uniaxial compression, stress %g (axial strain %g), `ml.load.Stress` on" % (-STRAIN * E0, -STRAIN))
    w("  `sample.top` (direction (0, -1)) and `sample.bottom` (direction (0, 1)), free sides. Each end")
    w("  load is split into two `load.Stress` engines on the left and right halves of the group,")
    w("  with totals chosen so that the resultant passes through the centre line. With equal shares")
    w("  per body the resultants of the two ends would be offset: the top row of a lattice with an")
    w("  even number of rows is shifted by r0/2 against the bottom row, and at 15 degrees the top and")
    w("  bottom groups' centroids are %.2f r0 apart. The couple turns the free sample: without the"
      % _centroid_offset(15.0))
    w("  split the 40 x 80 sample at 0 degrees kept rotating and never converged. The loaded length")
    w("  is load.Stress's default, extent of the group plus one diameter (= nx r0 at 0 degrees).")
    w("* Rigid-body modes: the x degree of freedom of the top and the bottom body nearest the centre")
    w("  line is blocked. Compressive dead loads make the rigid rotation unstable, and Cundall")
    w("  damping, which is not rotation invariant, gives the rotated lattices a small spin during")
    w("  the transient that it then barely damps (seen at 15 degrees in tension, where the rotation")
    w("  is stable: 4e-6 rad, creeping back at 2e-9 rad per unit time and holding the residual at")
    w("  1.3e-6 for 30000 steps). The two supports carry a negligible force: their reaction is at")
    w("  most %.1e of the end force (column `R/F`)." % max(r.reaction for r in table))
    w("* Relaxation: `ml.integrate.Verlet`, `ml.bond.Linear`, the loads, then `ml.damping.Cundall`")
    w("  (alpha = %g) last; dt = %g. The rotational inertia is %g x that of a disc (m r0^2/2):"
      % (ALPHA, DT, INERTIA_FACTOR))
    w("  the static solution does not depend on it, and it lifts the stability limit of the spin")
    w("  above that of the translations. dt is 0.79 of the damped limit 2/(omega_max sqrt(1+alpha))")
    w("  at nu = 0 (omega_max = 71.2 from the stiffness matrix; dt = 0.024 diverges there).")
    w("* Convergence criterion, checked every %d steps: the residual, max over free degrees of" % CHECK_EVERY)
    w("  freedom of |F| / (end force per loaded body) and |M| / (force per body r0), computed")
    w("  without the damping term, below %g, and the change of the fitted interior strain over" % TOL)
    w("  the last %d steps below %g |eps_yy|. Then %d more steps: the drift of E and nu over"
      % (CHECK_EVERY, TOL, CONFIRM_STEPS))
    w("  them is reported (columns `dE`, `dnu`).")
    w("* Measurement: interior = the bodies in the central box covering half of each extent")
    w("  (`ml.analysis.interior(ref, 0.5)`, about 800 bodies). Strain: `ml.analysis.fit_strain` over")
    w("  them (reference = initial positions). Stress: the bond virial of the same bodies,")
    w("  `ml.analysis.body_virial_stress(scene, ids, sqrt(3)/2 r0^2 det(I + G))` (each body's links,")
    w("  half each, over its cell area). E and nu from both plane-stress relations,")
    w("  eps_xx = (s_xx - nu s_yy)/E, eps_yy = (s_yy - nu s_xx)/E.")
    w("")
    w("## (a) Interior E and nu (40 x 80)")
    w("")
    w("Table 1. `E/E0-1` and `nu-nu0`: the errors of the interior estimates; `E_b/E-1`: the boundary")
    w("modulus against the interior one (section (b)); `box E/E0-1`: E with the stress from")
    w("`ml.analysis.virial_stress` over the interior box instead (see below); `steps`: to convergence;")
    w("`residual` at convergence; `dE`, `dnu`: drift over %d more steps; `R/F`: support reaction;" % CONFIRM_STEPS)
    w("`s`: wall time.")
    w("")
    w("| nu0 | angle | bodies | E/E0-1 [%] | nu-nu0 | E_b/E-1 [%] "
      "| box E/E0-1 [%] | steps | residual | dE | dnu | R/F | s |")
    w("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in table:
        w("| %.4f | %g | %d | %s | %+.5f | %s | %s | %d | %.1e | %.0e | %.0e | %.0e | %.1f |" % (
            r.nu_input, r.angle, r.n_bodies, _pct(r.E_error), r.nu_error, _pct(r.boundary_deficit, 2),
            _pct(r.E_box / r.E_input - 1, 2), r.steps, r.residual, r.drift_E, r.drift_nu, r.reaction, r.wall))
    w("")
    w("Tolerances: |E/E0-1| < 0.5 %% (worst %.3f %%), |nu-nu0| < 0.002 (worst %.5f)." % (100 * worst_E, worst_nu))
    w("")
    w("The remaining errors, up to 0.1 % in E and 0.0008 in nu, are not a failure of eqs. 2-6:")
    w("for a homogeneous strain (the paper's patch test) the interior bond virial reproduces the")
    w("plane-stress state to 1e-5 (test `test_affine_patch`). They come from the small")
    w("non-uniformity of the interior field near the loaded ends, where the load spreads from the")
    w("full loaded length onto the narrower load-bearing strip (section (b)); it leaves a lateral")
    w("stress of %.2f %% of the axial one in the interior box of the 40 x 80 sample (nu = 0.2, 0"
      % (100 * r02.sigma[0, 0] / r02.sigma[1, 1]))
    w("degrees). The errors shrink with a taller sample (40 x 160: %s %% in E, table 2)."
      % _pct(done[(40, 160)].E_error))
    w("")
    w("**The box virial.** `ml.analysis.virial_stress` counts the links whose midpoints fall in a")
    w("rectangle and divides by its area. How many rows of midpoints a box holds depends on where")
    w("its edges fall on the lattice (one row more or less in a box about 40 rows high is 2.5 %),")
    w("and which links fall in or out can flip with round-off where the box edges run along lattice")
    w("rows (0 and 30 degrees): the E errors in the `box` column reach %.1f %%; at 15 degrees the" % (100 * worst_box))
    w("counts happen to average out. That alone would fail the 0.5 % tolerance, so the")
    w("calibration uses the per-body form, `ml.analysis.body_virial_stress` (added for this report),")
    w("which is exact for a homogeneous state whatever the shape of the set and the orientation of")
    w("the lattice. The C++ recorder `record.VirialStress` with a region counts links the same way.")
    w("")
    w("## (b) The boundary modulus and its deficit against width")
    w("")
    w("E_boundary = (total end force / loaded length L) / axial strain, the axial strain being the")
    w("change of the distance between the mean y of `sample.top` and of `sample.bottom` over its")
    w("initial value: what a test with platens and a load cell would report. L = nx r0 at 0 degrees;")
    w("it is also the width that gives a rectangle of the lattice's area (N sqrt(3)/2 r0^2 = nx r0 x")
    w("ny sqrt(3)/2 r0). The study is at 0 degrees and nu = 0.2, in three series: fixed aspect")
    w("(width and height together), fixed height (width alone) and fixed width (height alone, to")
    w("isolate the loaded ends). At 15 and 30 degrees the loaded band is shorter than the sample")
    w("(corner sites missing), so E_b there depends on how the width is taken (table 1).")
    w("")
    w("Table 2. `E/E0-1`: interior; `E_b/E0-1`, `E_b/E-1`: boundary against input and interior E;")
    w("`E_b'/E-1`: the same with the stress taken over the extent of the particle centres")
    w("(`sample.width` = (nx - 1/2) r0) instead of L; `s_yy/s-1`: interior axial stress over the")
    w("applied stress.")
    w("")
    w("| series | nx | ny | W / r0 | E/E0-1 [%] | E_b/E0-1 [%] "
      "| E_b/E-1 [%] | E_b'/E-1 [%] | s_yy/s-1 [%] | steps | s |")
    w("|---|---|---|---|---|---|---|---|---|---|---|")
    for name, runs in WIDTH_RUNS.items():
        for nx, ny in runs:
            r = done[(nx, ny)]
            w("| %s | %d | %d | %g | %s | %s | %s | %s | %s | %d | %.1f |" % (
                name, nx, ny, r.width / R0, _pct(r.E_error), _pct(r.E_boundary / r.E_input - 1, 2),
                _pct(r.boundary_deficit, 2), _pct(r.boundary_deficit_centres, 2),
                _pct(r.sigma[1, 1] / r.stress - 1, 2), r.steps, r.wall))
    w("")
    w("A least-squares fit over these runs, 1 - E_b/E = a r0/W + b r0/H (W = L, H the distance")
    w("between the loaded rows), gives **a = %.3f**, **b = %.3f** (rms misfit %.3f %%). For the"
      % (a, b, 100 * fit_rms))
    w("40 x 80 sample the sides give %.2f %% and the loaded ends %.2f %%."
      % (100 * a / 40, 100 * b * R0 / done[(40, 80)].height))
    w("")
    w("![deficit against width](%s)" % fig_rel)
    w("")
    w("Figure: left, the deficit against the width (lines: the fit; dashed: the geometric term")
    w("r0/(2W); the fixed-width points, all at W = 40 r0, nearly coincide: the height matters")
    w("little); right, the column means of the per-body sigma_yy (its bond virial over one cell)")
    w("over the central half of the height, near the left side of the 40 x 80 sample.")
    w("")
    xa, ma = affine
    x0 = {nu: m for nu, (x, m) in profiles.items()}
    w("**Where the deficit comes from: the free sides.**")
    w("")
    w("1. *Geometry of the side (a = 1/2).* Alternate rows are offset by r0/2, so each side is a")
    w("   zigzag, and every other row ends in a body that has only one of its two inclined bonds")
    w("   towards each neighbouring row (3 bonds instead of 6). Between two rows there are 2 nx - 1")
    w("   inclined bonds, not 2 nx: the axial load has nx - 1/2 load paths, as if the strip were")
    w("   (nx - 1/2) r0 wide (exactly the extent of the particle centres), not nx r0. In the uniform")
    w("   state imposed on the lattice these end bodies carry %.3f of the stress of an interior" % ma[0])
    w("   body (crosses in the right panel). Spread over L, the applied force therefore loads the")
    w("   interior at nx/(nx - 1/2) times the applied stress, and E_b/E = 1 - r0/(2W): %.2f %% at" % (100 * 0.5 / 40))
    w("   W = 40 r0. The interior stress excess in table 2 (`s_yy/s-1`, %s %% for 40 x 160) is this"
      % _pct(done[(40, 160)].sigma[1, 1] / done[(40, 160)].stress - 1, 2))
    w("   redistribution; it builds up over about one width from the loaded ends, where the end")
    w("   traction is spread uniformly over all nx bodies (Saint-Venant), so it is still small in")
    w("   the central box of the square 40 x 40 sample.")
    w("2. *Relaxation of the side (a - 1/2 = %.3f at nu = 0.2).* In a uniform uniaxial stress state" % (a - 0.5))
    w("   the bonds crossing a vertical line carry forces (the horizontal bonds Kr r0 eps_xx, the")
    w("   inclined ones Kr r0 (eps_xx/4 + 3 eps_yy/4) plus shear forces); only their sum vanishes.")
    w("   The bonds missing at a free side leave its bodies out of balance, and the side relaxes in")
    w("   a boundary layer of a few particles (right panel: the alternating column means next to")
    w("   the side). It grows with the lateral strain and as Ks/Kr falls: at nu = 0 (eps_xx = 0) the")
    w("   relaxed profile is the uniform one scaled (edge column %.3f, next %.3f), at nu = 1/3"
      % (x0[0.0][0], x0[0.0][1]))
    w("   (Ks = 0) the second column drops to %.3f. Hence the nu dependence in table 1 (0 degrees:" % x0[1.0 / 3.0][1])
    w("   %s %% at nu = 0, %s %% at nu = 1/3) and `E_b'/E-1` in table 2: with the stress taken over" % (
        _pct(_find(table, 0.0, 0.0).boundary_deficit, 2), _pct(_find(table, 1.0 / 3.0, 0.0).boundary_deficit, 2)))
    w("   the centres' extent, which removes term 1, what is left is this boundary layer and the ends.")
    w("3. *Loaded ends (b r0/H, small).* For the 0-degree lattice equal forces on the end row are")
    w("   exactly the tractions of the uniform state (each end body has both inclined bonds towards")
    w("   the next row), so the ends add compliance only at the corners where they meet the free")
    w("   sides. For the rotated lattices the loaded band is ragged (bodies at different depths with")
    w("   equal forces) and has its own boundary layer.")
    w("")
    w("Interior E and nu, measured away from these layers, are free of all three (table 2, `E/E0-1`).")
    w("")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--out", default=os.path.join(here, "..", "doc"), help="output folder (default: doc/)")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)
    run_report(os.path.abspath(args.out), quiet=args.quiet)


if __name__ == "__main__":
    sys.exit(main())
