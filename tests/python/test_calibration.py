"""Calibration of the lattice (Wang et al. 2000, eqs. 2-6) by quasi-static uniaxial-stress tests.

The issue: for nu in {0, 0.1, 0.2, 0.3, 1/3}, a quasi-static uniaxial-stress test on a lattice
of at least 40 x 80 particles, strains fitted over interior particles and stress from the
interior bonds (bond virial), gives E within 0.5 % and nu within 0.002 of the input; the same
at lattice rotation angles 0, 15 and 30 degrees (isotropy).

The measurement is scripts/calibration_report.py's uniaxial_test (the report doc/calibration.md
comes from the same code): compression on sample.top / sample.bottom, free sides, Cundall
damping to static equilibrium, stopped when the residual (max unbalanced force / applied force
per body, max moment / (force per body r0)) and the change of the fitted interior strain are
below 1e-6. 15 runs, about 2 s each on one core.
"""
import importlib.util
import math
import pathlib

import numpy as np
import pytest

import mesolith as ml

_ROOT = pathlib.Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("calibration_report", _ROOT / "scripts" / "calibration_report.py")
cal = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(cal)

NUS = [0.0, 0.1, 0.2, 0.3, 1.0 / 3.0]
ANGLES = [0.0, 15.0, 30.0]
E_TOL = 0.005    # the tolerances: never loosen them
NU_TOL = 0.002


@pytest.mark.parametrize("angle", ANGLES, ids=lambda a: "angle=%g" % a)
@pytest.mark.parametrize("nu", NUS, ids=lambda n: "nu=%.3g" % n)
def test_uniaxial_stress_gives_input_E_and_nu(nu, angle, single_thread):
    r = cal.uniaxial_test(nx=40, ny=80, nu=nu, angle=angle)
    # Convergence is real: the criterion was met, and the estimates stay put afterwards.
    assert r.converged, "no static equilibrium in %d steps (residual %.2e)" % (r.steps, r.residual)
    assert r.residual < 1e-6 and r.strain_change < 1e-6
    assert r.drift_E < 1e-5 and r.drift_nu < 1e-5, (r.drift_E, r.drift_nu)
    # The two x supports that remove the rigid rotation carry (next to) nothing.
    assert r.reaction < 1e-4
    assert r.n_bodies >= 3000
    assert abs(r.stress) == pytest.approx(cal.STRAIN * cal.E0)
    assert abs(r.E / r.E_input - 1.0) < E_TOL, "E = %.3f for input %.3f (%+.3f %%)" % (r.E, r.E_input, 100 * r.E_error)
    assert abs(r.nu - nu) < NU_TOL, "nu = %.5f for input %.5f" % (r.nu, nu)


@pytest.mark.parametrize("angle", ANGLES, ids=lambda a: "angle=%g" % a)
@pytest.mark.parametrize("nu", [0.0, 0.2, 1.0 / 3.0], ids=lambda n: "nu=%.3g" % n)
def test_affine_patch(nu, angle):
    """The paper's patch test: the uniform uniaxial-stress strain imposed on the lattice gives,
    in the bond virial of the interior bodies, exactly that stress (no relaxation involved)."""
    E, s, r0 = 1000.0, 1e-3, 4.0  # strain 1e-6: geometric nonlinearity below 1e-6
    scene = ml.Scene()
    sample = ml.lattice.triangular(scene, nx=40, ny=80, r0=r0, mass=1.0, E=E, nu=nu, angle=angle)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear()]
    ref = scene.bodies.pos.copy()
    eps = np.array([[nu * s / E, 0.0], [0.0, -s / E]])  # sigma_yy = -s, sigma_xx = 0
    scene.bodies.pos[:] = ref + (ref - ref.mean(axis=0)) @ eps.T
    scene.compute_forces()
    ids, _ = ml.analysis.interior(ref, 0.5)
    strain, G = ml.analysis.fit_strain(ref, scene.bodies.pos, ids)
    np.testing.assert_allclose(strain, eps, atol=1e-12)
    sigma = ml.analysis.body_virial_stress(scene, ids, math.sqrt(3) / 2 * r0 ** 2 * np.linalg.det(np.eye(2) + G))
    np.testing.assert_allclose(sigma, [[0.0, 0.0], [0.0, -s]], atol=1e-5 * s)
    E_fit, nu_fit = cal.plane_stress_moduli(sigma, strain)
    assert E_fit == pytest.approx(E, rel=1e-5)
    assert nu_fit == pytest.approx(nu, abs=1e-5)


def test_body_virial_stress_rejects_bad_input():
    scene = ml.Scene()
    ml.lattice.triangular(scene, nx=4, ny=4, E=1000.0, nu=0.2)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear()]
    scene.compute_forces()
    with pytest.raises(ml.ParameterError):
        ml.analysis.body_virial_stress(scene, [0, 1], 0.0)
    with pytest.raises(ml.ParameterError):
        ml.analysis.body_virial_stress(scene, [99], 1.0)
    with pytest.raises(ml.ParameterError):
        ml.analysis.body_virial_stress(scene, [], 1.0)


def test_boundary_modulus_deficit_falls_as_one_over_width(single_thread):
    """The modulus from the applied stress and the loaded rows' displacement falls short of the
    interior one by about a r0 / W (doc/calibration.md, section (b)): halving the width at fixed
    aspect doubles the deficit."""
    small = cal.uniaxial_test(nx=10, ny=20, nu=0.2)
    large = cal.uniaxial_test(nx=20, ny=40, nu=0.2)
    assert small.converged and large.converged
    assert small.boundary_deficit < 0 and large.boundary_deficit < 0
    assert small.boundary_deficit / large.boundary_deficit == pytest.approx(2.0, rel=0.15)
