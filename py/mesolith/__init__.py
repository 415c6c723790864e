"""mesolith: rock failure and earthquakes on the mesoscopic scale.

The 2-D lattice particle model of Wang, Yin, Ke, Xia and Peng (Pure appl. geophys. 157, 2000),
in a YADE-style framework: a scene of bodies and interactions advanced by an ordered list of
engines, assembled from Python.

    import mesolith as ml
    scene = ml.Scene(dt=0.01)
    sample = ml.lattice.triangular(scene, nx=25, ny=51, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), ...]
    scene.run(steps=1000)
"""
import os as _os

# The compiled module lives in the build folder (<build>/python/mesolith/_mesolith*.so);
# MESOLITH_BUILD_DIR selects another build (for example a sanitizer build).
_here = _os.path.dirname(_os.path.abspath(__file__))
_build = _os.environ.get("MESOLITH_BUILD_DIR", _os.path.join(_here, "..", "..", "build"))
__path__.append(_os.path.join(_build, "python", "mesolith"))

try:
    from . import _mesolith
except ImportError as _e:  # pragma: no cover - a clear message instead of a bare ImportError
    raise ImportError(
        "mesolith: the compiled module _mesolith was not found in %s; build it first "
        "(./dev build) or set MESOLITH_BUILD_DIR" % _os.path.join(_build, "python", "mesolith")
    ) from _e

ParameterError = _mesolith.ParameterError
InstabilityError = _mesolith.InstabilityError
StateError = _mesolith.StateError
CheckpointError = _mesolith.CheckpointError


def simd():
    """The SIMD level the bond and integrator kernels use now: 'scalar', 'avx2' or 'avx512'
    (the best the CPU supports, capped by the environment variable MESOLITH_SIMD). Every level
    gives the same bits; the level changes the speed only."""
    return _mesolith.simd()


def simd_supported():
    """The best SIMD level this CPU supports ('scalar', 'avx2' or 'avx512')."""
    return _mesolith.simd_supported()


def set_simd(level):
    """Sets the SIMD level ('scalar', 'avx2' or 'avx512'); raises ParameterError naming the
    parameter and the allowed values when the level is unknown or above the CPU's."""
    if not isinstance(level, str):
        raise ParameterError("simd = %r is not a SIMD level: allowed 'scalar', 'avx2', 'avx512'" % (level,))
    _mesolith.set_simd(level)


if _os.environ.get("MESOLITH_SIMD", "") not in ("", "scalar", "avx2", "avx512"):
    import warnings as _warnings
    _warnings.warn("MESOLITH_SIMD=%r is not a SIMD level (scalar, avx2, avx512): ignored" % _os.environ["MESOLITH_SIMD"])

from .calibration import calibrate, moduli  # noqa: E402
from .scene import Scene, LinkState  # noqa: E402
from .engines import PyEngine, engine_names, engine_class  # noqa: E402
from . import engines as _engines  # noqa: E402

integrate = _engines.namespace("integrate")
bond = _engines.namespace("bond")
load = _engines.namespace("load")
damping = _engines.namespace("damping")
record = _engines.namespace("record")
fracture = _engines.namespace("fracture")
friction = _engines.namespace("friction")
contact = _engines.namespace("contact")

from . import lattice, analysis, defects, seismic, presets  # noqa: E402
from .output import output_dir  # noqa: E402
from .stability import critical_dt  # noqa: E402

__all__ = [
    "Scene", "LinkState", "PyEngine", "calibrate", "moduli", "lattice", "analysis", "defects", "seismic", "integrate", "bond",
    "load", "damping", "record", "fracture", "friction", "contact", "ParameterError", "InstabilityError", "StateError", "CheckpointError", "output_dir",
    "engine_names", "engine_class", "critical_dt", "presets", "simd", "simd_supported", "set_simd",
]
