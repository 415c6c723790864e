"""Accuracy presets: the time step, the viscosity solve, the force re-evaluation and the collider
interval of a run, chosen from the speed-against-accuracy study of the paper's uniaxial fracture
run (doc/accuracy.md, scripts/bench/accuracy.py).

    import mesolith as ml
    scene.engines = ex.compression_engines(sample)
    ml.presets.apply(scene, "accurate")      # or "fast", "default"

apply() sets exactly, and only:

* scene.dt = safety * ml.critical_dt(scene) (the stability limit of the scene at its current
  state with its current engine list, which must hold a bond or contact law);
* on every viscosity engine (damping.Pairwise, damping.ContactPoint): tolerance, solver;
* scene.reevaluate_forces;
* on every collider (contact.Grid): every (interval in steps).

Nothing else (loads, strengths, outputs) changes. The presets (PRESETS; the measured error and
cost of each are in doc/accuracy.md):

========  ======  =========  ======  ==========  ==========
preset    safety  tolerance  solver  reevaluate  Grid every
========  ======  =========  ======  ==========  ==========
fast      1/2     1e-3       auto    True        5
default   1/4     1e-6       auto    True        1
accurate  1/32    1e-8       auto    True        1
========  ======  =========  ======  ==========  ==========
"""
from .stability import critical_dt

PRESETS = {
    "fast": dict(safety=0.5, tolerance=1e-3, solver="auto", reevaluate_forces=True, collider_every=5),
    "default": dict(safety=0.25, tolerance=1e-6, solver="auto", reevaluate_forces=True, collider_every=1),
    "accurate": dict(safety=1.0 / 32.0, tolerance=1e-8, solver="auto", reevaluate_forces=True, collider_every=1),
}

VISCOSITY = ("damping.Pairwise", "damping.ContactPoint")
COLLIDERS = ("contact.Grid",)


def settings(preset):
    """The settings of a preset (a copy of PRESETS[preset]); a dict is taken as given."""
    if isinstance(preset, dict):
        return dict(preset)
    if preset not in PRESETS:
        from . import _mesolith
        raise _mesolith.ParameterError("preset = %r is out of range: allowed %s" % (preset, ", ".join(PRESETS)))
    return dict(PRESETS[preset])


def apply(scene, preset="default", engines=None):
    """Applies a preset ('fast', 'default', 'accurate', or a dict with the keys of PRESETS) to the
    scene and its engines (default: scene.engines; a list given here is installed as
    scene.engines first). Returns what was set: dt, dt_crit, and the preset's values."""
    s = settings(preset)
    if engines is not None:
        scene.engines = list(engines)
    engines = scene.engines
    for e in engines:
        kind = getattr(e, "_type", "")
        if kind in VISCOSITY:
            e.tolerance = s["tolerance"]
            e.solver = s["solver"]
        elif kind in COLLIDERS:
            e.every = s["collider_every"]
    scene.engines = engines
    scene.reevaluate_forces = s["reevaluate_forces"]
    dtc = critical_dt(scene)
    scene.dt = s["safety"] * dtc
    s.update(dt=scene.dt, dt_crit=dtc)
    return s


def fast(scene, engines=None):
    """apply(scene, 'fast')."""
    return apply(scene, "fast", engines)


def default(scene, engines=None):
    """apply(scene, 'default')."""
    return apply(scene, "default", engines)


def accurate(scene, engines=None):
    """apply(scene, 'accurate')."""
    return apply(scene, "accurate", engines)
