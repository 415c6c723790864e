"""The SIMD switch (core/Simd.hpp): ml.simd(), ml.simd_supported(), ml.set_simd(level) and the
environment variable MESOLITH_SIMD; every level gives the same bits."""
import os
import subprocess
import sys

import numpy as np
import pytest

import mesolith as ml

LEVELS = ("scalar", "avx2", "avx512")


@pytest.fixture
def restore_level():
    before = ml.simd()
    yield
    ml.set_simd(before)


def supported_levels():
    return LEVELS[: LEVELS.index(ml.simd_supported()) + 1]


def test_level_names_and_switch(restore_level):
    assert ml.simd() in LEVELS
    assert LEVELS.index(ml.simd()) <= LEVELS.index(ml.simd_supported())
    for level in supported_levels():
        ml.set_simd(level)
        assert ml.simd() == level


@pytest.mark.parametrize("bad", ["sse9", "AVX2", "", "avx512 ", 2, None])
def test_bad_level_names_the_parameter_and_the_allowed_values(restore_level, bad):
    ml.set_simd("scalar")
    with pytest.raises(ml.ParameterError) as e:
        ml.set_simd(bad)
    assert "simd" in str(e.value)
    assert "'scalar'" in str(e.value)
    assert ml.simd() == "scalar"  # unchanged


def test_level_above_the_cpu_is_refused(restore_level):
    for level in LEVELS[LEVELS.index(ml.simd_supported()) + 1:]:
        with pytest.raises(ml.ParameterError, match="not supported by this CPU"):
            ml.set_simd(level)


def _level_in_child(env_value):
    env = dict(os.environ, MESOLITH_SIMD=env_value)
    out = subprocess.run([sys.executable, "-c", "import mesolith as ml; print(ml.simd())"], env=env,
                         capture_output=True, text=True, check=True)
    return out.stdout.strip().splitlines()[-1], out.stderr


def test_environment_caps_the_level():
    assert _level_in_child("scalar")[0] == "scalar"
    want = LEVELS[min(LEVELS.index("avx2"), LEVELS.index(ml.simd_supported()))]
    assert _level_in_child("avx2")[0] == want
    level, err = _level_in_child("fast")  # unknown: ignored, with a warning
    assert level == ml.simd_supported()
    assert "MESOLITH_SIMD" in err


def _fracture_run(level, steps=1500):
    ml.set_simd(level)
    scene = ml.Scene(dt=0.01)
    s = ml.lattice.triangular(scene, nx=12, ny=24, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2, eps_m=0.0075, C=0.5,
                              D=1 / 6, mu_s=0.6, mu_d=0.5)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), ml.friction.Coulomb(),
                     ml.load.Velocity(bodies=s.bottom, velocity=(0.0, 0.1), dofs="xyt"),
                     ml.load.Velocity(bodies=s.top, velocity=(0.0, -0.1), dofs="xyt"),
                     ml.fracture.Combined(), ml.contact.Grid(), ml.friction.States()]
    scene.run(steps=steps, progress=False)
    b, L = scene.bodies, scene.interactions
    cols = [np.array(c).copy() for c in (b.pos, b.vel, b.theta, b.omega, b.force, b.torque, L.state, L.force, L.geom)]
    return cols, scene.energy()


def test_every_level_gives_the_same_bits(restore_level):
    ref, eref = _fracture_run("scalar")
    assert (ref[6] != 0).sum() > 20  # links broke: the fracture path ran
    for level in supported_levels()[1:]:
        got, e = _fracture_run(level)
        for a, g in zip(ref, got):
            assert a.shape == g.shape and a.tobytes() == g.tobytes(), level
        assert e == eref, level


@pytest.mark.parametrize("bond", ["Linear", "Central"])
def test_geometry_table_gives_the_columns_results_and_rejects_other_values(restore_level, bond):
    """geometry_table (n0 and L0 read through a table of their distinct values) changes no bit:
    a compressed lattice run 12 steps with it on and off, at every level, from 4 steps on with the
    table (it is built at the third force evaluation). The C++ test Simd.GeometryTable* covers
    changed columns, anchors and the fallback."""
    def run(table, level):
        ml.set_simd(level)
        s = ml.Scene(dt=0.01)
        smp = ml.lattice.triangular(s, nx=20, ny=41, r0=1.0, Kr=1000.0, nu=0.2)
        s.engines = [ml.integrate.Verlet(), getattr(ml.bond, bond)(geometry_table=table),
                     ml.load.Velocity(bodies=smp.bottom, velocity=(0.0, 0.0), dofs="xyt"),
                     ml.load.Velocity(bodies=smp.top, velocity=(0.0, -0.05), dofs="xyt", label="top")]
        s.run(steps=12, progress=False)
        return [np.asarray(getattr(s.bodies, c)).tobytes() for c in ("pos", "vel", "theta", "omega")] + \
            [repr(s.energy())]
    ref = run("off", "scalar")
    for level in supported_levels():
        for table in ("on", "auto", "off"):
            assert run(table, level) == ref, (level, table)
    with pytest.raises(ml.ParameterError, match=r"geometry_table = 'yes' is out of range: allowed one of 'auto', "):
        getattr(ml.bond, bond)(geometry_table="yes")
