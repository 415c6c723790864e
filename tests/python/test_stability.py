"""The critical time step from the scene against the measured stability limit."""
import math

import numpy as np
import pytest

import mesolith as ml


def perturbed(nx=10, ny=10, nu=0.2, seed=0):
    scene = ml.Scene(dt=0.01)
    sample = ml.lattice.triangular(scene, nx=nx, ny=ny, r0=4.0, mass=1.0, Kr=1000.0, nu=nu)
    rng = np.random.default_rng(seed)
    scene.bodies.pos[:] += rng.uniform(-1e-3, 1e-3, scene.bodies.pos.shape)
    scene.bodies.omega[:] = rng.uniform(-1e-3, 1e-3, len(scene.bodies))
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear()]
    return scene


def test_two_body_critical_dt_is_exact():
    """A bonded pair of unit masses with Kr only: omega = sqrt(2 Kr / m), dt_crit = 2/omega."""
    scene = ml.Scene()
    a = scene.bodies.add(pos=(0, 0), mass=1.0, radius=2.0)
    b = scene.bodies.add(pos=(4, 0), mass=1.0, radius=2.0)
    scene.interactions.bond(a, b, Kr=1000.0)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear()]
    assert ml.critical_dt(scene) == pytest.approx(2.0 / math.sqrt(2000.0), rel=1e-8)


@pytest.mark.parametrize("nu", [0.0, 0.2, 1 / 3])
def test_stable_below_and_caught_above_the_critical_step(nu):
    """At 0.95 dt_crit the total energy of a perturbed free lattice stays within its initial
    band over 4000 steps; at 1.05 dt_crit the unstable mode grows (by about 1.9 per step for the
    top mode) until the integrator raises InstabilityError naming the step and dt."""
    scene = perturbed(nu=nu)
    dtc = ml.critical_dt(scene)
    scene.dt = 0.95 * dtc
    scene.compute_forces()
    e0 = scene.energy()["total"]
    energies = []

    class Rec(ml.PyEngine):
        role = "output"

        def action(self, s):
            energies.append(s.energy()["total"])

    scene.engines = scene.engines + [Rec(every=20)]
    scene.run(steps=4000)
    assert max(energies) < 2.0 * e0  # Verlet's bounded oscillation (well below a blow-up)

    unstable = perturbed(nu=nu)
    unstable.dt = 1.05 * dtc
    with pytest.raises(ml.InstabilityError, match=r"step \d+.*dt"):
        unstable.run(steps=20000)


def test_paper_step_is_about_half_the_critical_one():
    """theory.md section 6.4: for nu = 0.2, dt_crit = 0.587 sqrt(m/Kr) = 0.01857, so the paper's
    dt = 0.01 is 0.54 of it."""
    scene = perturbed(nx=25, ny=51)
    assert 0.01 / ml.critical_dt(scene) == pytest.approx(0.54, abs=0.01)
