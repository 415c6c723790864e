"""Lattice stiffnesses from the elastic moduli and back (Wang et al. 2000, eqs. 2-6).

For a triangular lattice of spacing r0 (the particle diameter) in plane stress, 2-D Young's
modulus E (force per length: the 3-D modulus times the thickness) and Poisson's ratio nu:

    Kr = sqrt(3) E / (3 (1 - nu))        (2)
    Ks = alpha Kr,  alpha = (1 - 3 nu) / (1 + nu)     (3), (5)
    Km = sqrt(3) r0^2 E / 18             (4)
    nu = (1 - alpha) / (3 + alpha)       (6)

The derivation (doc/theory.md) is the paper's patch test: equal lattice and continuum strain
energies under uniaxial stress and under shear. Ks >= 0 limits nu to -1 < nu <= 1/3.
"""
import math
from collections import namedtuple

from . import _mesolith

Stiffness = namedtuple("Stiffness", "Kr Ks Km")
Moduli = namedtuple("Moduli", "E nu")

SQRT3 = math.sqrt(3.0)


def _finite_positive(name, x):
    try:
        x = float(x)
    except (TypeError, ValueError):
        raise _mesolith.ParameterError("%s must be a float (got %r)" % (name, x)) from None
    if not (x > 0.0) or math.isinf(x):
        raise _mesolith.ParameterError("%s = %r is out of range: allowed 0 < %s < inf" % (name, x, name))
    return x


def _check_nu(nu):
    try:
        nu = float(nu)
    except (TypeError, ValueError):
        raise _mesolith.ParameterError("nu must be a float (got %r)" % (nu,)) from None
    if not (-1.0 < nu <= 1.0 / 3.0 + 1e-15):
        raise _mesolith.ParameterError(
            "nu = %r is out of range: allowed -1 < nu <= 1/3 (Ks = (1 - 3 nu)/(1 + nu) Kr must be >= 0)" % (nu,))
    return min(nu, 1.0 / 3.0)


def calibrate(E, nu, r0):
    """Kr, Ks, Km for Young's modulus E [force/length], Poisson's ratio nu and spacing r0 [length]."""
    E = _finite_positive("E", E)
    nu = _check_nu(nu)
    r0 = _finite_positive("r0", r0)
    Kr = SQRT3 * E / (3.0 * (1.0 - nu))
    alpha = (1.0 - 3.0 * nu) / (1.0 + nu)
    Ks = max(alpha, 0.0) * Kr
    Km = SQRT3 * r0 * r0 * E / 18.0
    return Stiffness(Kr, Ks, Km)


def moduli(Kr, Ks):
    """E and nu of the lattice with stiffnesses Kr, Ks (the inverse of calibrate)."""
    Kr = _finite_positive("Kr", Kr)
    try:
        Ks = float(Ks)
    except (TypeError, ValueError):
        raise _mesolith.ParameterError("Ks must be a float (got %r)" % (Ks,)) from None
    if not (0.0 <= Ks < math.inf):
        raise _mesolith.ParameterError("Ks = %r is out of range: allowed 0 <= Ks < inf" % (Ks,))
    alpha = Ks / Kr
    nu = (1.0 - alpha) / (3.0 + alpha)
    E = 3.0 * (1.0 - nu) * Kr / SQRT3
    return Moduli(E, nu)


def bending_stiffness(E, r0):
    """Km of eq. 4 for modulus E and spacing r0."""
    return SQRT3 * _finite_positive("r0", r0) ** 2 * _finite_positive("E", E) / 18.0
