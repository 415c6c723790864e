"""Measurements on a scene: fitted strain, bond-virial stress, elastic moduli."""
import numpy as np

from . import _mesolith


def link_force_vectors(scene, links=None):
    """Force on body i of each link (the force on j is its opposite), as (M, 2).

    From the recorded (Fr, Fs): f_j = -Fr n - Fs (a_i + a_j)/r t (see bond.Linear)."""
    L = scene.interactions
    pos = scene.bodies.pos
    sel = slice(None) if links is None else np.asarray(links)
    i, j = L.i[sel], L.j[sel]
    d = pos[j] - pos[i]
    r = np.hypot(d[:, 0], d[:, 1])
    n = d / r[:, None]
    t = np.stack([-n[:, 1], n[:, 0]], axis=1)
    F = L.force[sel]
    arms = L.arm_i[sel] + L.arm_j[sel]
    fj = -F[:, 0:1] * n - (F[:, 1] * arms / r)[:, None] * t
    return -fj, d


def virial_stress(scene, region, links=None):
    """Average Cauchy stress (2x2, tension positive) in a rectangle region = (x0, x1, y0, y1)
    from the links whose midpoints lie in it: sigma = (1/A) sum f_i (x) (x_j - x_i).

    The number of link midpoints in a rectangle fluctuates with where its edges fall on the
    lattice (a row more or less), so this estimate carries an error of order r0 / (region
    size): 2 to 4 % for the central 20 x 40 particle box of a 40 x 80 triangular lattice at 0
    or 30 degrees (doc/calibration.md). For calibration-grade stresses use body_virial_stress."""
    x0, x1, y0, y1 = region
    if not (x1 > x0 and y1 > y0):
        raise _mesolith.ParameterError("region must be (x0, x1, y0, y1) with x1 > x0 and y1 > y0")
    L = scene.interactions
    pos = scene.bodies.pos
    mid = 0.5 * (pos[L.i] + pos[L.j])
    sel = (mid[:, 0] >= x0) & (mid[:, 0] < x1) & (mid[:, 1] >= y0) & (mid[:, 1] < y1)
    if links is not None:
        mask = np.zeros(len(L), bool)
        mask[np.asarray(links)] = True
        sel &= mask
    idx = np.flatnonzero(sel)
    fi, d = link_force_vectors(scene, idx)
    return np.einsum("ka,kb->ab", fi, d) / ((x1 - x0) * (y1 - y0))


def body_virial_stress(scene, ids, cell_area):
    """Average Cauchy stress (2x2, tension positive) of the bodies `ids`: the per-body bond
    virial sigma = 1/(n cell_area) sum_i sum_(links of i) f_i (x) (x_j - x_i) / 2, each link
    counted once for each of its ends among `ids` (n = len(ids)).

    cell_area is the area per body: sqrt(3)/2 r0^2 for the triangular lattice (times det(I + G),
    G from fit_strain, for the current configuration). Unlike virial_stress it involves no
    counting of links in a box: for a homogeneous state of a regular lattice it is exact, if
    the bodies have all their neighbours, whatever the shape of the set and the orientation of
    the lattice."""
    ids = np.unique(scene.bodies.check_ids(ids, "body_virial_stress"))
    if len(ids) == 0:
        raise _mesolith.ParameterError("body_virial_stress needs at least one body")
    cell_area = float(cell_area)
    if not (cell_area > 0 and np.isfinite(cell_area)):
        raise _mesolith.ParameterError("cell_area = %r is out of range: allowed 0 < cell_area < inf" % cell_area)
    L = scene.interactions
    inside = np.zeros(len(scene.bodies))
    inside[ids] = 1.0
    w = 0.5 * (inside[L.i] + inside[L.j])
    idx = np.flatnonzero(w)
    fi, d = link_force_vectors(scene, idx)
    return np.einsum("k,ka,kb->ab", w[idx], fi, d) / (len(ids) * cell_area)


def fit_strain(ref_pos, pos, ids=None):
    """Least-squares affine fit u = G X + c of the displacements of bodies `ids`; returns the
    small-strain tensor (G + G^T)/2 (2x2) and the displacement gradient G."""
    ref_pos = np.asarray(ref_pos, float)
    pos = np.asarray(pos, float)
    if ids is not None:
        ref_pos, pos = ref_pos[ids], pos[ids]
    if len(ref_pos) < 3:
        raise _mesolith.ParameterError("fit_strain needs at least 3 bodies")
    X = np.hstack([ref_pos, np.ones((len(ref_pos), 1))])
    U = pos - ref_pos
    coef, *_ = np.linalg.lstsq(X, U, rcond=None)
    G = coef[:2].T  # G[a, b] = d u_a / d X_b
    return 0.5 * (G + G.T), G


def interior(pos, fraction=0.5):
    """Ids of the bodies in the central box covering `fraction` of the extent in each direction."""
    pos = np.asarray(pos)
    lo, hi = pos.min(axis=0), pos.max(axis=0)
    c, half = 0.5 * (lo + hi), 0.5 * fraction * (hi - lo)
    box = (c[0] - half[0], c[0] + half[0], c[1] - half[1], c[1] + half[1])
    ids = np.flatnonzero((pos[:, 0] >= box[0]) & (pos[:, 0] <= box[1]) & (pos[:, 1] >= box[2]) &
                         (pos[:, 1] <= box[3]))
    return ids, box
