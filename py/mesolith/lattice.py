"""Sample builders: the triangular lattice of the paper (Fig. 1)."""
import math
from dataclasses import dataclass, field

import numpy as np

from . import _mesolith
from .calibration import calibrate, moduli, SQRT3


@dataclass
class Sample:
    """What a builder made: body and bond ids, boundary groups and the material constants."""
    ids: np.ndarray            # body ids of the sample
    bonds: np.ndarray          # interaction ids of its bonds
    top: np.ndarray            # boundary groups (body ids), sorted along the boundary
    bottom: np.ndarray
    left: np.ndarray
    right: np.ndarray
    r0: float                  # spacing (particle diameter)
    width: float               # extent of the particle centres
    height: float
    E: float                   # 2-D Young's modulus the stiffnesses correspond to
    nu: float
    Kr: float
    Ks: float
    Km: float
    mass: float
    angle: float               # lattice orientation, degrees
    strengths: dict = field(default_factory=dict)  # Fr0, Fs0, M0 (inf = unbreakable)
    friction: dict = field(default_factory=dict)   # mu_s, mu_d, for the friction engines

    @property
    def n(self):
        return len(self.ids)


def _check_int(name, v, lo):
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
        raise _mesolith.ParameterError("%s = %r is out of range: allowed an int >= %d" % (name, v, lo))
    return int(v)


def _check_pos(name, v, allow_zero=False):
    try:
        v = float(v)
    except (TypeError, ValueError):
        raise _mesolith.ParameterError("%s must be a float (got %r)" % (name, v)) from None
    ok = (v >= 0.0) if allow_zero else (v > 0.0)
    if not ok or not math.isfinite(v):
        raise _mesolith.ParameterError("%s = %r is out of range: allowed %s < inf"
                                       % (name, v, ("0 <= " if allow_zero else "0 < ") + name))
    return v


def triangular(scene, nx, ny, r0=4.0, mass=1.0, Kr=None, nu=0.2, E=None, Ks=None, Km=None,
               eps_m=None, C=0.5, D=1.0 / 6.0, mu_s=0.6, mu_d=0.5, angle=0.0, origin=(0.0, 0.0),
               inertia=None, rows="offset", order=None):
    """Builds a rectangular sample of the triangular lattice and bonds nearest neighbours.

    nx particles per row, ny rows, spacing r0 (= particle diameter; radius r0/2), alternate rows
    offset by r0/2 (angle = 0). The stiffnesses come from Kr and nu (Ks = alpha Kr, eq. 3;
    E = sqrt(3) (1 - nu) Kr, eq. 2; Km from eq. 4), or from E and nu, or are given directly
    (Kr, Ks, Km). Strengths of criterion (7): Fr0 = Kr r0 eps_m, Fs0 = C Fr0, M0 = D r0 Fr0
    (eps_m=None: unbreakable). angle (degrees) rotates the lattice inside the same rectangular
    outline (isotropy tests); the boundary groups are then the bodies within one row spacing
    of each edge. inertia=None: uniform disc, m r0^2 / 8.

    rows (angle = 0 only) chooses the outline of the unrotated lattice: "offset" (default) puts
    nx particles in every row and shifts the odd rows by r0/2 to the right, so the left
    corners are sharp (a corner body with 2 bonds) and the right corners blunt (3 bonds): the
    sample is symmetric top-bottom but not left-right. "inset" puts nx particles in the even
    rows and nx - 1 in the odd ones, centred between them (nx ny - ny // 2 bodies); "outset"
    puts nx + 1 in the odd rows, sticking out by r0/2 on both sides (nx ny + ny // 2 bodies).
    Both are symmetric under both mirrors (for odd ny); the corners of "inset" are sharp (2
    bonds), those of "outset" blunt (3 bonds).

    order: None (default: bodies row by row, bonds in increasing (i, j)), or "hilbert",
    "morton", "rows": the sample's bodies are added in the order of that curve through the
    sites (the curve of scene.reorder) and its bonds sorted by (min, max) body, so that the
    returned ids, bonds and boundary groups are rows in that order, ready for the engines.
    Bodies already in the scene do not move. The ids (scene.bodies.id) are the creation order,
    i.e. that curve order.
    """
    if order is not None and order not in ("hilbert", "morton", "rows"):
        raise _mesolith.ParameterError("order = %r is out of range: allowed None, 'hilbert', 'morton' or 'rows'"
                                       % (order,))
    nx = _check_int("nx", nx, 2)
    ny = _check_int("ny", ny, 2)
    r0 = _check_pos("r0", r0)
    mass = _check_pos("mass", mass)
    try:
        angle = float(angle)
    except (TypeError, ValueError):
        raise _mesolith.ParameterError("angle must be a float in degrees (got %r)" % (angle,)) from None
    if not math.isfinite(angle):
        raise _mesolith.ParameterError("angle = %r is out of range: allowed a finite angle in degrees" % angle)

    # Stiffnesses.
    if Kr is not None and Ks is not None:
        Kr = _check_pos("Kr", Kr)
        Ks = _check_pos("Ks", Ks, allow_zero=True)
        E, nu = moduli(Kr, Ks)
        Km = calibrate(E, nu, r0).Km if Km is None else _check_pos("Km", Km, allow_zero=True)
    elif Kr is not None:
        Kr = _check_pos("Kr", Kr)
        calibrate(1.0, nu, r0)  # validates nu
        E = SQRT3 * (1.0 - float(nu)) * Kr  # eq. 2 solved for E
        k = calibrate(E, nu, r0)
        Ks = k.Ks
        Km = k.Km if Km is None else _check_pos("Km", Km, allow_zero=True)
    elif E is not None:
        k = calibrate(E, nu, r0)
        Kr, Ks = k.Kr, k.Ks
        Km = k.Km if Km is None else _check_pos("Km", Km, allow_zero=True)
        E = float(E)
    else:
        raise _mesolith.ParameterError("triangular: give Kr (with nu or Ks) or E (with nu)")
    nu = moduli(Kr, Ks).nu

    # Strengths.
    if eps_m is None:
        Fr0 = Fs0 = M0 = math.inf
    else:
        eps_m = _check_pos("eps_m", eps_m)
        C = _check_pos("C", C)
        D = _check_pos("D", D)
        Fr0 = Kr * r0 * eps_m
        Fs0 = C * Fr0
        M0 = D * r0 * Fr0
    for name, v in (("mu_s", mu_s), ("mu_d", mu_d)):
        _check_pos(name, v, allow_zero=True)

    if rows not in ("offset", "inset", "outset"):
        raise _mesolith.ParameterError("rows = %r is out of range: allowed 'offset', 'inset' or 'outset'" % (rows,))
    if rows != "offset" and angle != 0.0:
        raise _mesolith.ParameterError("rows = %r needs angle = 0" % (rows,))
    h = r0 * SQRT3 / 2.0
    W = (nx - 1) * r0 + 0.5 * r0
    H = (ny - 1) * h
    if angle == 0.0 and rows != "offset":
        pts, pairs = _mirror_rows(nx, ny, r0, h, outset=rows == "outset")
    elif angle == 0.0:
        pts, pairs = _rows(nx, ny, r0, h)
    else:
        pts, pairs = _rotated(W, H, r0, h, math.radians(angle))
    n = len(pts)
    if order is not None:
        # Built directly in the order of a space-filling curve through the sites (the curve of
        # scene.reorder, on the sites before the origin shift): sites permuted, pairs renumbered and sorted by
        # (min, max), their i/j roles kept. Bodies already in the scene do not move.
        perm = _mesolith.curve_order_of(np.ascontiguousarray(pts, dtype=np.float64), order)
        pts = pts[perm]
        new_of_old = np.empty_like(perm)
        new_of_old[perm] = np.arange(n, dtype=perm.dtype)
        pairs = new_of_old[pairs].astype(pairs.dtype)
        del new_of_old, perm
        pairs = np.ascontiguousarray(pairs[np.lexsort((pairs.max(axis=1), pairs.min(axis=1)))])
    pts += np.asarray(origin, dtype=float)  # in place: the sites are ours
    I = mass * r0 * r0 / 8.0 if inertia is None else _check_pos("inertia", inertia)
    ids = scene.bodies.add_many(pts, mass=mass, radius=0.5 * r0, inertia=I)
    if pairs.dtype == np.int32 and int(ids[0]) + n > np.iinfo(np.int32).max:
        pairs = pairs.astype(np.int64)
    pairs += pairs.dtype.type(ids[0])  # in place: the pair list is ours (a copy would be more at the peak)

    # Boundary groups (from the sites relative to the origin, computed in place: pts is ours),
    # before the bonds: the sites are not alive while the link store is built.
    rel = pts
    rel -= np.asarray(origin, dtype=float)
    ymax, ymin = rel[:, 1].max(), rel[:, 1].min()
    xmax, xmin = rel[:, 0].max(), rel[:, 0].min()
    band_y = 0.999 * h
    band_x = 0.75 * r0
    top = np.flatnonzero(rel[:, 1] >= ymax - band_y)
    bottom = np.flatnonzero(rel[:, 1] <= ymin + band_y)
    left = np.flatnonzero(rel[:, 0] <= xmin + band_x)
    right = np.flatnonzero(rel[:, 0] >= xmax - band_x)
    top = top[np.argsort(rel[top, 0], kind="stable")] + ids[0]
    bottom = bottom[np.argsort(rel[bottom, 0], kind="stable")] + ids[0]
    left = left[np.argsort(rel[left, 1], kind="stable")] + ids[0]
    right = right[np.argsort(rel[right, 1], kind="stable")] + ids[0]
    del pts, rel

    # The pairs go before the array of link ids is made (both alive: 16 B per link more at the peak).
    first, m = scene.interactions._bond_many(pairs, Kr, Ks, Km, Fr0, Fs0, M0, mu_s, mu_d)
    del pairs
    bonds = np.arange(first, first + m)

    return Sample(ids=ids, bonds=bonds, top=top, bottom=bottom, left=left, right=right, r0=r0,
                  width=xmax - xmin, height=ymax - ymin, E=float(E), nu=float(nu), Kr=float(Kr), Ks=float(Ks),
                  Km=float(Km), mass=mass, angle=angle, strengths=dict(Fr0=Fr0, Fs0=Fs0, M0=M0),
                  friction=dict(mu_s=float(mu_s), mu_d=float(mu_d)))


def _row_pairs(lengths, offsets):
    """Nearest-neighbour pairs (i, j), i < j, of a lattice given row by row: row k has
    lengths[k] sites at x = (2 i + offsets[k]) r0 / 2 (offsets alternate 0, 1), numbered row
    after row. Generated in sorted (i, j) order, row by row into one preallocated array: int32
    where the ids fit (the store's body ids are int32), else int64. For each site: its right
    neighbour, then its two neighbours in the row above (the lower one first)."""
    lengths = [int(m) for m in lengths]
    offsets = [int(o) for o in offsets]
    ny = len(lengths)
    starts = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
    n = int(starts[-1])

    def ups(k):  # the candidates i' = i - 1 + o and i + o in row k + 1, for i in 0..m-1
        m, o, m1 = lengths[k], offsets[k], lengths[k + 1]
        return sum(max(0, min(m, m1 - d) - max(0, -d)) for d in (o - 1, o))

    total = sum(max(0, m - 1) for m in lengths) + sum(ups(k) for k in range(ny - 1))
    out = np.empty((total, 2), dtype=np.int32 if n <= np.iinfo(np.int32).max else np.int64)
    p = 0
    for k in range(ny):
        m, o, s = lengths[k], offsets[k], int(starts[k])
        i = np.arange(m, dtype=out.dtype)
        cand = np.empty((m, 3), dtype=out.dtype)
        valid = np.zeros((m, 3), dtype=bool)
        cand[:, 0] = s + 1 + i
        valid[:, 0] = i < m - 1
        if k + 1 < ny:
            s1, m1 = int(starts[k + 1]), lengths[k + 1]
            for c, d in ((1, o - 1), (2, o)):
                up = i + d
                cand[:, c] = s1 + up
                valid[:, c] = (up >= 0) & (up < m1)
        q = int(valid.sum())
        out[p:p + q, 0] = np.repeat(s + i, valid.sum(axis=1))
        out[p:p + q, 1] = cand[valid]
        p += q
    assert p == total
    return out


def _rows(nx, ny, r0, h):
    """Sites and nearest-neighbour pairs of the unrotated lattice, row by row; pairs sorted."""
    k, i = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    x = i * r0 + (k % 2) * 0.5 * r0
    pts = np.stack([x.ravel(), (k * h).ravel()], axis=1).astype(float)
    del k, i, x
    return pts, _row_pairs([nx] * ny, [k % 2 for k in range(ny)])


def _mirror_rows(nx, ny, r0, h, outset=False):
    """Sites and nearest-neighbour pairs of a mirror-symmetric outline: nx sites in the even
    rows, nx - 1 (inset) or nx + 1 (outset) in the odd rows, row by row; pairs sorted."""
    pts = []
    for k in range(ny):
        odd = k % 2 == 1
        m = nx + (1 if outset else -1) * odd
        x = np.arange(m) * r0 + odd * (-0.5 if outset else 0.5) * r0 + (0.5 * r0 if outset else 0.0)
        pts.append(np.stack([x, np.full(m, k * h)], axis=1))
    pts = np.concatenate(pts).astype(float)
    lengths = [nx + (1 if outset else -1) * (k % 2) for k in range(ny)]
    offsets = [(1 - k % 2) if outset else k % 2 for k in range(ny)]
    return pts, _row_pairs(lengths, offsets)


def _rotated(W, H, r0, h, th):
    """Sites of the lattice rotated by th about the outline's centre, clipped to the outline."""
    e1 = r0 * np.array([math.cos(th), math.sin(th)])
    e2 = r0 * np.array([math.cos(th + math.pi / 3), math.sin(th + math.pi / 3)])
    centre = np.array([W / 2.0, H / 2.0])
    R = int(math.hypot(W, H) / h) + 3
    span = np.arange(-R, R + 1)
    a, b = np.meshgrid(span, span, indexing="ij")
    a = a.ravel()
    b = b.ravel()
    pts = centre + np.outer(a, e1) + np.outer(b, e2)
    tol = 1e-9 * r0
    inside = (pts[:, 0] >= -tol) & (pts[:, 0] <= W + tol) & (pts[:, 1] >= -tol) & (pts[:, 1] <= H + tol)
    a, b, pts = a[inside], b[inside], pts[inside]
    order = np.lexsort((pts[:, 0], np.round(pts[:, 1] / h * 1e6)))
    a, b, pts = a[order], b[order], pts[order]
    index = {(int(x), int(y)): k for k, (x, y) in enumerate(zip(a, b))}
    pairs = []
    for k in range(len(pts)):
        ka, kb = int(a[k]), int(b[k])
        for da, db in ((1, 0), (0, 1), (-1, 1)):
            other = index.get((ka + da, kb + db))
            if other is not None:
                pairs.append((min(k, other), max(k, other)))
    pairs = np.asarray(sorted(pairs), dtype=np.int64).reshape(-1, 2)
    return pts, pairs
