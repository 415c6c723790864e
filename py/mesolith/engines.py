"""Python classes for the C++ engines, generated from their declarations, and PyEngine.

Every engine registered in C++ (`MESOLITH_REGISTER_ENGINE`) appears here as a class in its
role namespace: "bond.Linear" is `mesolith.bond.Linear`. Its constructor takes the declared
parameters as keywords; each parameter is an attribute, validated on assignment (a bad value
raises mesolith.ParameterError naming the parameter and the allowed range).
"""
import types
import weakref

from . import _mesolith

_classes = {}


def _make_property(pname, pinfo):
    def fget(self):
        return self._get(pname)

    def fset(self, value):
        self._set(pname, value)

    doc = "%s [%s], default %s, allowed %s" % (pinfo["doc"], pinfo["unit"] or "-", pinfo["default_text"],
                                               pinfo["range"])
    return property(fget, fset, doc=doc)


class _CppEngineMixin:
    """Behaviour shared by the generated engine classes."""

    _engine_name = None
    _param_names = ()

    def __init__(self, **params):
        _mesolith.Engine.__init__(self, self._engine_name)
        for k, v in params.items():
            if k not in self._param_names:
                raise _mesolith.ParameterError(
                    "%s has no parameter '%s'; its parameters are: %s"
                    % (self._engine_name, k, ", ".join(self._param_names)))
            setattr(self, k, v)

    def __setattr__(self, name, value):
        if name in self._param_names or name.startswith("_"):
            object.__setattr__(self, name, value)
        else:
            raise _mesolith.ParameterError(
                "%s has no parameter '%s'; its parameters are: %s"
                % (self._engine_name, name, ", ".join(self._param_names)))

    def params(self):
        """The current parameter values as a dict."""
        return {n: self._get(n) for n in self._param_names}

    def __repr__(self):
        shown = []
        for p in _mesolith.engine_info(self._engine_name)["params"]:
            v = self._get(p["name"])
            if v != p["default"]:
                if isinstance(v, list) and len(v) > 6:
                    v = "[%d items]" % len(v)
                shown.append("%s=%r" % (p["name"], v))
        ns, short = self._engine_name.split(".", 1)
        return "ml.%s.%s(%s)" % (ns, short, ", ".join(shown))


def engine_class(name):
    """The Python class of the registered engine `name` ("bond.Linear")."""
    if name in _classes:
        return _classes[name]
    info = _mesolith.engine_info(name)
    ns = {
        "_engine_name": name,
        "_param_names": tuple(p["name"] for p in info["params"]),
        "__doc__": _class_doc(info),
        "__module__": "mesolith." + name.split(".")[0],
    }
    for p in info["params"]:
        ns[p["name"]] = _make_property(p["name"], p)
    cls = type(name.split(".", 1)[1], (_CppEngineMixin, _mesolith.Engine), ns)
    _classes[name] = cls
    return cls


def _class_doc(info):
    lines = [info["doc"], "", "Role: %s." % info["role"], "", "Parameters:"]
    for p in info["params"]:
        lines.append("  %s (%s, %s): %s; default %s; allowed %s" % (
            p["name"], p["type"], p["unit"] or "-", p["doc"], p["default_text"], p["range"]))
    return "\n".join(lines)


def engine_names():
    """Registry names of all C++ engines."""
    return list(_mesolith.registered_engines())


def namespace(role):
    """A module-like namespace with the engine classes registered under `role.`."""
    mod = types.ModuleType("mesolith." + role)
    for name in engine_names():
        ns, short = name.split(".", 1)
        if ns == role:
            setattr(mod, short, engine_class(name))
    return mod


class PyEngine(_mesolith.PyEngineBase):
    """Base class of engines written in Python.

    Subclass it and define action(self, scene); set the class attribute `role` to "force" for a
    force law (it is then called inside every force evaluation and must add to
    scene.bodies.force / torque), "state" for a state-changing engine, "output" for a recorder,
    or leave "generic". `every` sets the interval in steps. Python engines run in the same list
    as the C++ ones, outside the inner loops.
    """

    role = "generic"

    def __init__(self, every=1, label=""):
        _mesolith.PyEngineBase.__init__(self, self.role)
        self._scene_ref = None
        self._set("every", every)
        self._set("label", label)

    @property
    def every(self):
        return self._get("every")

    @every.setter
    def every(self, v):
        self._set("every", v)

    @property
    def label(self):
        return self._get("label")

    @label.setter
    def label(self, v):
        self._set("label", v)

    def _attach(self, scene):
        self._scene_ref = weakref.ref(scene)

    def _dispatch(self):
        scene = self._scene_ref() if self._scene_ref is not None else None
        if scene is None:
            raise _mesolith.StateError("%s is not attached to a scene" % type(self).__name__)
        self.action(scene)

    def action(self, scene):  # pragma: no cover - to be overridden
        raise NotImplementedError("%s must define action(self, scene)" % type(self).__name__)
