"""ml.presets: the accuracy presets of doc/accuracy.md set the time step, the viscosity solve,
the force re-evaluation and the collider interval, and nothing else."""
import pytest

import mesolith as ml
import mesolith.experiments as ex


def fracture_scene():
    scene = ml.Scene(dt=0.01)
    sample = ex.paper_sample(scene)
    scene.engines = ex.compression_engines(sample, out=None)
    return scene


def engine(scene, kind):
    return next(e for e in scene.engines if e._type == kind)


def test_fast_preset_sets_its_values_and_runs():
    scene = fracture_scene()
    dtc = ml.critical_dt(scene)
    got = ml.presets.fast(scene)
    s = ml.presets.PRESETS["fast"]
    assert scene.dt == pytest.approx(s["safety"] * dtc, rel=1e-6)
    assert got["dt"] == scene.dt and got["dt_crit"] == pytest.approx(dtc, rel=1e-6)
    visc = engine(scene, "damping.Pairwise")
    assert visc.tolerance == s["tolerance"] and visc.solver == s["solver"]
    assert engine(scene, "contact.Grid").every == s["collider_every"]
    assert scene.reevaluate_forces is s["reevaluate_forces"]
    assert len(scene.engines) == 12  # nothing added or removed
    scene.run(steps=300)
    assert scene.step == 300
    assert scene.time == pytest.approx(300 * scene.dt)
    assert scene.published()["stress.axial"] > 0.0  # the sample is being compressed


@pytest.mark.parametrize("name", ["default", "accurate"])
def test_other_presets_apply(name):
    scene = fracture_scene()
    got = ml.presets.apply(scene, name)
    s = ml.presets.PRESETS[name]
    assert scene.dt == pytest.approx(s["safety"] * got["dt_crit"], rel=1e-12)
    assert engine(scene, "damping.Pairwise").tolerance == s["tolerance"]
    assert engine(scene, "contact.Grid").every == s["collider_every"]
    assert scene.reevaluate_forces is s["reevaluate_forces"]


def test_presets_are_ordered_and_unknown_names_rejected():
    p = ml.presets.PRESETS
    assert p["fast"]["safety"] > p["default"]["safety"] > p["accurate"]["safety"]
    assert p["fast"]["tolerance"] >= p["default"]["tolerance"] >= p["accurate"]["tolerance"]
    with pytest.raises(ml.ParameterError, match="preset"):
        ml.presets.apply(fracture_scene(), "fastest")
