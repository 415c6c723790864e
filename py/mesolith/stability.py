"""The critical time step of velocity-Verlet for a scene: 2 / omega_max, with omega_max the
largest eigenfrequency of the linearised scene (masses, rotational inertias, the stiffness of
every link at the current state, blocked degrees of freedom held)."""
import math

import numpy as np

from . import _mesolith


def _stiffness_engines(scene):
    """The conservative force engines of the scene's list (bond and contact laws)."""
    keep = ("bond.", "friction.Coulomb")
    return [e for e in scene.engines if any(e._type.startswith(k) for k in keep)]


def max_frequency(scene, tol=1e-8, eps=None):
    """omega_max = sqrt(largest eigenvalue of M^-1/2 K M^-1/2), K the stiffness matrix of the
    links at the current state, by Lanczos (scipy.sparse.linalg.eigsh) on a matrix-free
    operator whose products are central differences of the link forces (step eps, default
    1e-6 times the mean radius: the bond law is smooth, so the difference error is ~eps^2)."""
    from scipy.sparse.linalg import LinearOperator, eigsh
    b = scene.bodies
    n = len(b)
    if n == 0:
        raise _mesolith.ParameterError("critical_dt: the scene has no bodies")
    flags = b.flags.copy()
    free = np.ones((n, 3), bool)
    free[:, 0] = (flags & 1) == 0
    free[:, 1] = (flags & 2) == 0
    free[:, 2] = (flags & 4) == 0
    if not free.any():
        raise _mesolith.ParameterError("critical_dt: every degree of freedom is blocked")
    mass = np.stack([b.mass, b.mass, b.inertia], axis=1)
    inv_sqrt_m = 1.0 / np.sqrt(mass)
    if eps is None:
        eps = 1e-6 * float(np.mean(b.radius))
    saved_engines = scene.engines
    pos0, th0 = b.pos.copy(), b.theta.copy()
    laws = _stiffness_engines(scene)
    if not laws:
        raise _mesolith.ParameterError("critical_dt: the engine list has no bond or contact law")
    # Evaluate forces with the link laws only (loads are constant in position, damping is not
    # a stiffness), without the scene's time changing.
    integ = [e for e in saved_engines if e._type.startswith("integrate.")]
    scene.engines = integ + laws

    def forces(q):
        b.pos[:] = pos0 + q[:, :2]
        b.theta[:] = th0 + q[:, 2]
        scene.compute_forces()
        return np.concatenate([b.force, b.torque[:, None]], axis=1)

    def matvec(x):
        y = np.zeros((n, 3))
        y[free] = np.asarray(x).ravel()
        q = y * inv_sqrt_m * eps
        Kq = -(forces(q) - forces(-q)) / (2.0 * eps)
        out = Kq * inv_sqrt_m
        return out[free]

    try:
        m = int(free.sum())
        op = LinearOperator((m, m), matvec=matvec, dtype=float)
        if m <= 3:
            dense = np.column_stack([matvec(e) for e in np.eye(m)])
            lam = float(np.max(np.linalg.eigvalsh(0.5 * (dense + dense.T))))
        else:
            rng = np.random.default_rng(0)
            lam = float(eigsh(op, k=1, which="LA", tol=tol, v0=rng.standard_normal(m),
                              maxiter=max(1000, 20 * m), return_eigenvectors=False)[0])
    finally:
        b.pos[:] = pos0
        b.theta[:] = th0
        scene.engines = saved_engines
        scene.compute_forces()
    if not lam > 0:
        raise _mesolith.ParameterError("critical_dt: the scene has no stiffness (largest eigenvalue %g)" % lam)
    return math.sqrt(lam)


def critical_dt(scene, tol=1e-8):
    """The stability limit of velocity-Verlet, 2 / omega_max, for the scene at its current state
    (without damping). Use as scene.dt = ml.critical_dt(scene) * safety, safety < 1."""
    return 2.0 / max_frequency(scene, tol=tol)
