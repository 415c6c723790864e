"""The Python scene: bodies and interactions as NumPy views, the engine list, run()."""
import enum
import math
import os
import sys

import numpy as np

from . import _mesolith


class LinkState(enum.IntEnum):
    """The link states of Wang et al. (2000), Table 1."""
    INTACT = 0      # A: transmits Fr, Fs and M
    SLIDING = 1     # B: Fr only when r < r0, sliding friction
    LOCKED = 2      # C: Fr only when r < r0, static friction
    DEPARTING = 3   # D: nothing


def _float(name, x):
    try:
        return float(x)
    except (TypeError, ValueError):
        raise _mesolith.ParameterError("%s must be a float (got %r)" % (name, x)) from None


class Bodies:
    """The body columns of a scene, as NumPy views (no copies) of the C++ arrays.

    pos, vel, force: (N, 2) float64; theta, omega, torque, mass, inertia, radius: (N,) float64;
    flags: (N,) uint32 (blocked degrees of freedom: 1 x, 2 y, 4 rotation); group: (N,) uint32.
    id: (N,) int64, read-only: the stable id of the body in each row (its creation index; it
    stays with the body when scene.reorder() moves the rows). Indices passed to engines and
    returned by add()/add_many() are rows; scene.bodies.rows(ids) maps ids to the current rows.
    A view is valid until bodies are added or reordered; fetch it again after that.
    """

    _columns = ("pos", "vel", "force", "theta", "omega", "torque", "mass", "inertia", "radius", "flags", "group")

    def __init__(self, scene):
        self._scene = scene

    def __len__(self):
        return self._scene._s.body_count()

    def __getattr__(self, name):
        if name in Bodies._columns:
            return self._scene._s.body_column(name)
        if name == "id":
            out = self._scene._s.body_column("id")
            out.flags.writeable = False
            return out
        raise AttributeError("bodies have no column '%s'; columns: %s" % (name, ", ".join(Bodies._columns + ("id",))))

    def rows(self, ids):
        """The current rows of the bodies with stable ids `ids` (an int64 array of the same
        shape). ml.ParameterError names an id that no body has."""
        a = np.asarray(ids)
        if a.size and a.dtype.kind not in "iu":
            raise _mesolith.ParameterError("bodies.rows: ids must be integers (got %s)" % (a.dtype,))
        flat = np.ascontiguousarray(a.ravel(), dtype=np.int64)
        return self._scene._s.body_rows(flat).reshape(a.shape)

    def add(self, pos, mass=1.0, radius=1.0, inertia=None, theta=0.0):
        """Adds one body; returns its id. inertia=None: uniform disc, I = m radius^2 / 2."""
        try:
            x, y = (float(c) for c in pos)
        except (TypeError, ValueError):
            raise _mesolith.ParameterError("pos must be a pair of floats (got %r)" % (pos,)) from None
        I = -1.0 if inertia is None else _float("inertia", inertia)
        if inertia is not None and not (I > 0 and math.isfinite(I)):
            raise _mesolith.ParameterError("inertia = %r is out of range: allowed 0 < inertia < inf" % (inertia,))
        return self._scene._s.add_body(x, y, _float("mass", mass), _float("radius", radius), I,
                                       _float("theta", theta))

    def add_many(self, pos, mass, radius, inertia=None):
        """Adds bodies from arrays: pos (N, 2), mass and radius scalars or (N,); returns their ids."""
        pos = np.ascontiguousarray(pos, dtype=np.float64)
        if pos.ndim != 2 or pos.shape[1] != 2:
            raise _mesolith.ParameterError("pos must have shape (N, 2) (got %s)" % (pos.shape,))
        n = pos.shape[0]

        def col(name, v, default=None):
            a = np.ascontiguousarray(np.broadcast_to(np.asarray(default if v is None else v, dtype=np.float64),
                                                     (n,)))
            return a

        m = col("mass", mass)
        r = col("radius", radius)
        I = col("inertia", inertia, default=-1.0)
        if inertia is not None and not np.all((I > 0) & np.isfinite(I)):
            raise _mesolith.ParameterError("inertia is out of range: allowed 0 < inertia < inf")
        first = len(self)
        self._scene._s.add_bodies(pos, m, r, I)
        return np.arange(first, first + n)

    def check_ids(self, ids, what="ids"):
        ids = np.asarray(ids)
        n = len(self)
        if ids.size and (ids.dtype.kind not in "iu" or ids.min() < 0 or ids.max() >= n):
            raise _mesolith.ParameterError("%s: body ids must be integers in 0..%d" % (what, n - 1))
        return ids

    def block(self, ids, dofs="xyt", velocity=None, omega=None):
        """Blocks degrees of freedom ('x', 'y', 't') of bodies; optionally sets their velocity."""
        ids = self.check_ids(ids, "block")
        mask = 0
        for c in dofs:
            if c not in "xyt":
                raise _mesolith.ParameterError("dofs = %r is out of range: allowed a combination of x, y, t" % dofs)
            mask |= {"x": 1, "y": 2, "t": 4}[c]
        flags = self.flags
        flags[ids] |= np.uint32(mask)
        if velocity is not None:
            v = self.vel
            v[ids] = np.asarray(velocity, dtype=float)
        if omega is not None:
            self.omega[ids] = float(omega)
        self._scene._s.invalidate()

    def fix(self, ids):
        """Fixes bodies: all degrees of freedom blocked at zero velocity."""
        self.block(ids, "xyt", velocity=(0.0, 0.0), omega=0.0)


class Interactions:
    """The interaction (link) columns of a scene, as NumPy views.

    i, j: (M,) int32 body ids; state: (M,) uint8 (LinkState); force: (M, 3) last (Fr, Fs, M)
    with Fr > 0 in tension; geom: (M, 3) last (dr, ds, dtheta); L0, us0, vt: (M,)
    float64 views. `ids` is an (M, 2) copy of (i, j). arm_i, arm_j (the contact-point arms):
    read-only (M,) float64 arrays; the store keeps no arms while every link's are 0.5 * L0 (the
    arrays are then computed), so change them with `interactions.set("arm_i", values, ids=None)`
    or `interactions.arm_i = values` (finite values, else ml.ParameterError); reading L0 (a
    writable view) gives the arms their own columns first, so that changing L0 keeps them. The bond engines keep force and geom only
    while an engine of the list reads them (fracture, friction, stress and VTK recorders, Python
    engines); otherwise reading them evaluates them at the current state (the same values).

    The link parameters Kr, Ks, Km, Fr0, Fs0, M0, mu_s, mu_d, Kt live in a table of materials
    (the distinct sets of values) with a material index per link (`material`, an (M,) int32
    view): reading `interactions.Kr` gives a read-only (M,) float64 array of the per-link
    values; change them with `interactions.set("Kr", values, ids=None)` (values: one, or one
    per id) or `interactions.Kr = values` (all links); bad values raise ml.ParameterError.

    slip_d, quiet: (M,) read-only views of the friction history: the slip distance of the link's
    slip episode so far (friction.Coulomb d_c) and its consecutive quiet checks (friction.States
    relock_steps).

    id: (M,) int64, read-only: the stable id of the link in each row (its creation index; kept
    when links are re-sorted by scene.reorder() or others removed by contact.Grid or
    scene.compact_links()). Events name links and bodies by id.
    """

    _columns = ("i", "j", "state", "force", "geom", "L0", "arm_i", "arm_j", "kind", "us0", "vt", "material")
    _params = ("Kr", "Ks", "Km", "Fr0", "Fs0", "M0", "mu_s", "mu_d", "Kt")
    _arms = ("arm_i", "arm_j")
    _history = ("slip_d", "quiet")  # read-only views

    def __init__(self, scene):
        self._scene = scene

    def __len__(self):
        return self._scene._s.link_count()

    def __getattr__(self, name):
        if name in Interactions._arms or name in Interactions._history:
            out = self._scene._s.link_column(name)
            out.flags.writeable = False
            return out
        if name in Interactions._columns:
            return self._scene._s.link_column(name)
        if name == "id":
            out = self._scene._s.link_column("id")
            out.flags.writeable = False
            return out
        if name in Interactions._params:
            return self.get(name)
        raise AttributeError("interactions have no column '%s'; columns: %s"
                             % (name, ", ".join(Interactions._columns + Interactions._history + Interactions._params +
                                          ("ids", "id"))))

    def __setattr__(self, name, value):
        if name in Interactions._params or name in Interactions._arms:
            self.set(name, value)
        elif name in Interactions._history:
            raise AttributeError("interactions.%s is read-only" % name)
        elif name in Interactions._columns:
            raise AttributeError("interactions.%s is a view: assign into it (interactions.%s[...] = v)" % (name, name))
        else:
            object.__setattr__(self, name, value)

    def get(self, name, ids=None):
        """Per-link values of the material parameter `name` (Kr, Ks, Km, Fr0, Fs0, M0, mu_s, mu_d,
        Kt) or arm (arm_i, arm_j), as a read-only float64 array (of the links `ids`, or of all
        links)."""
        if name in Interactions._arms:
            out = getattr(self, name)
            if ids is not None:
                out = np.array(out[np.asarray(ids)])
                out.flags.writeable = False
            return out
        if name not in Interactions._params:
            raise _mesolith.ParameterError("'%s' is not a link parameter; parameters: %s"
                                           % (name, ", ".join(Interactions._params)))
        s = self._scene._s
        idx = s.link_column("material")
        if ids is not None:
            idx = idx[np.asarray(ids)]
        out = s.material_column(name)[idx]
        out.flags.writeable = False
        return out

    def set(self, name, values, ids=None):
        """Sets the material parameter `name` of the links `ids` (all links if None) to `values`
        (a scalar or one value per link); validated like bond(): ml.ParameterError names the
        parameter, and nothing changes on error. name may also be arm_i or arm_j (the contact-
        point arms; finite values)."""
        if name not in Interactions._params and name not in Interactions._arms:
            raise _mesolith.ParameterError("'%s' is not a link parameter; parameters: %s"
                                           % (name, ", ".join(Interactions._params)))
        try:
            v = np.ascontiguousarray(np.asarray(values, dtype=np.float64).ravel())
        except (TypeError, ValueError):
            raise _mesolith.ParameterError("%s must be float values (got %r)" % (name, values)) from None
        if ids is not None:
            ids = np.asarray(ids)
            if ids.dtype == bool:
                ids = np.flatnonzero(ids)
            if ids.size and ids.dtype.kind not in "iu":
                raise _mesolith.ParameterError("%s: link ids must be integers" % name)
            ids = np.ascontiguousarray(ids.ravel(), dtype=np.int64)
        if name in Interactions._arms:
            self._scene._s.set_link_arms(name, ids, v)
        else:
            self._scene._s.set_link_param(name, ids, v)

    @property
    def ids(self):
        s = self._scene._s
        return np.stack([s.link_column("i"), s.link_column("j")], axis=1)

    def bond(self, i, j, Kr, Ks=0.0, Km=0.0, Fr0=math.inf, Fs0=math.inf, M0=math.inf, L0=None, mu_s=0.0,
             mu_d=0.0, Kt=None):
        """Bonds bodies i and j (equilibrium length: their current distance unless L0 is given).

        Fr0, Fs0, M0: strengths of criterion (7); mu_s, mu_d: friction coefficients once broken;
        Kt: stiffness of the static friction spring (default Ks, or Kr where Ks = 0)."""
        for name, v in (("i", i), ("j", j)):
            if isinstance(v, (bool, float)) or not isinstance(v, (int, np.integer)):
                raise _mesolith.ParameterError("bond %s must be an int body id (got %r)" % (name, v))
        L = -1.0 if L0 is None else _float("L0", L0)
        if L0 is not None and not (L > 0 and math.isfinite(L)):
            raise _mesolith.ParameterError("L0 = %r is out of range: allowed 0 < L0 < inf" % (L0,))
        return self._scene._s.add_bond(int(i), int(j), _float("Kr", Kr), _float("Ks", Ks), _float("Km", Km),
                                       _float("Fr0", Fr0), _float("Fs0", Fs0), _float("M0", M0), L,
                                       _float("mu_s", mu_s), _float("mu_d", mu_d),
                                       -1.0 if Kt is None else _float("Kt", Kt))

    def contact(self, i, j, Kr, Ks=0.0, mu_s=0.0, mu_d=0.0, Kt=None):
        """A frictional contact between bodies that were never bonded (state DEPARTING until they
        touch; contact distance = the sum of the radii)."""
        for name, v in (("i", i), ("j", j)):
            if isinstance(v, (bool, float)) or not isinstance(v, (int, np.integer)):
                raise _mesolith.ParameterError("contact %s must be an int body id (got %r)" % (name, v))
        return self._scene._s.add_contact(int(i), int(j), _float("Kr", Kr), _float("Ks", Ks), _float("mu_s", mu_s),
                                          _float("mu_d", mu_d), -1.0 if Kt is None else _float("Kt", Kt))

    def bond_many(self, ij, Kr, Ks, Km, Fr0=math.inf, Fs0=math.inf, M0=math.inf, mu_s=0.0, mu_d=0.0):
        """Bonds many pairs: ij (M, 2) body ids; stiffnesses and strengths scalars or (M,).
        An int32 or int64 ij is used as it is (no copy where C-contiguous); others become int64."""
        first, m = self._bond_many(ij, Kr, Ks, Km, Fr0, Fs0, M0, mu_s, mu_d)
        return np.arange(first, first + m)

    def _bond_many(self, ij, Kr, Ks, Km, Fr0, Fs0, M0, mu_s, mu_d):
        """bond_many without the array of link ids: returns (first link id, number of links),
        so that a caller may drop ij before it makes that array (lattice.triangular)."""
        a = np.asarray(ij)
        ij = np.ascontiguousarray(a if a.dtype in (np.int32, np.int64) else np.asarray(a, dtype=np.int64))
        if ij.ndim != 2 or ij.shape[1] != 2:
            raise _mesolith.ParameterError("ij must have shape (M, 2) (got %s)" % (ij.shape,))
        m = ij.shape[0]

        def col(v):  # a scalar stays one value (no array of m copies)
            a = np.asarray(v, dtype=np.float64)
            if a.ndim == 0 or a.size == 1 and m != 1:
                return np.ascontiguousarray(a.reshape(1))
            return np.ascontiguousarray(np.broadcast_to(a, (m,)))
        cols = [col(v) for v in (Kr, Ks, Km, Fr0, Fs0, M0, mu_s, mu_d)]
        first = len(self)
        self._scene._s.add_bonds(ij, *cols)
        return first, m

    def set_state(self, k, state):
        """Sets the link state of interaction k (LinkState or 0..3)."""
        self._scene._s.set_link_state(int(k), int(state))


class Scene:
    """A scene: bodies, interactions, time and the ordered engine list.

    scene = ml.Scene(dt=0.01); scene.engines = [...]; scene.run(steps=1000)
    """

    def __init__(self, dt=0.01):
        self._s = _mesolith.Scene()
        self.dt = dt
        self._engines = []
        self.bodies = Bodies(self)
        self.interactions = Interactions(self)

    # -- time -------------------------------------------------------------------------
    @property
    def dt(self):
        return self._s.dt

    @dt.setter
    def dt(self, value):
        self._s.dt = _float("dt", value)

    @property
    def time(self):
        return self._s.time

    @time.setter
    def time(self, t):
        self._s.time = _float("time", t)

    @property
    def step(self):
        return self._s.step

    @property
    def reevaluate_forces(self):
        """Re-evaluate forces after link state changes within a step (the paper's t- -> t+)."""
        return self._s.reevaluate_forces

    @reevaluate_forces.setter
    def reevaluate_forces(self, v):
        self._s.reevaluate_forces = bool(v)

    # -- engines ----------------------------------------------------------------------
    @property
    def engines(self):
        return list(self._engines)

    @engines.setter
    def engines(self, engines):
        engines = list(engines)
        self._s.set_engines(engines)
        for e in engines:
            if hasattr(e, "_attach"):
                e._attach(self)
        self._engines = engines

    def engine(self, label_or_type):
        """The first engine whose label or registry name is `label_or_type`."""
        for e in self._engines:
            if e._get("label") == label_or_type or e._type == label_or_type:
                return e
        raise KeyError(label_or_type)

    # -- body order ---------------------------------------------------------------------
    def reorder(self, order="hilbert"):
        """Reorders the bodies in memory for locality; the physics is unchanged.

        order: "hilbert" (a Hilbert curve through the body positions), "morton" (Z curve),
        "rows" (by y, then x: the row order of a lattice), or an int array, a permutation of
        0..N-1 (order[r] = the current row of the body that goes to row r). Every body column
        moves; links follow their bodies and are re-sorted by (min row, max row); stable ids
        (bodies.id, interactions.id) move with their rows. Engines are told: their body groups
        (load.Velocity.bodies, ...) keep naming the same bodies, Python engines that define
        remap(body_row, link_row) get both maps.

        Returns (body_row, link_row): the new row of every old body row and old link row, to
        map arrays a script keeps (`top = body_row[top]`), or keep ids and call
        bodies.rows(ids). NumPy views of the columns taken before are invalid afterwards (as
        after adding bodies): fetch them again. ml.ParameterError on an unknown name or an
        order that is not a permutation of the rows."""
        if isinstance(order, str):
            perm = self._s.curve_order(order)
        else:
            a = np.asarray(order)
            if a.ndim != 1 or (a.size and a.dtype.kind not in "iu"):
                raise _mesolith.ParameterError(
                    "order must be 'hilbert', 'morton', 'rows' or a 1-D int array, a permutation of 0..%d"
                    % (len(self.bodies) - 1))
            perm = np.ascontiguousarray(a, dtype=np.int64)
        body_row, link_row = self._s.reorder_bodies(perm)
        from .engines import PyEngine
        for e in self._engines:
            if isinstance(e, PyEngine) and hasattr(e, "remap"):
                e.remap(body_row, link_row)
        return body_row, link_row

    def compact_links(self):
        """Parks the broken bonds that have departed (state DEPARTING, pair farther apart than
        1.25 L0) outside the link store, so that the per-step loops no longer visit them; returns
        how many. The physics is unchanged: friction.States returns a parked bond before its
        pair can touch again (when it is closer than 1.1 L0), to its place among the other
        links, and contact.Grid counts parked bonds as links of their bodies. Automatic with
        contact.Grid(compact_every=N). Link rows change (scene.interactions views and link
        indices a script keeps are stale; link ids stay); scene.interactions holds the links in
        the store only: count broken bonds from the fracture engine's published counters, or
        call scene.return_parked_links() first. Saving a checkpoint returns every parked link."""
        return self._s.compact_links()

    def return_parked_links(self):
        """Returns every parked link to the store (at its place); returns how many."""
        return self._s.return_parked_links()

    @property
    def parked_links(self):
        """The number of links parked by compaction (not in scene.interactions)."""
        return self._s.parked_link_count()

    # -- running ----------------------------------------------------------------------
    def compute_forces(self):
        """Forces, moments and strain energies at the current state, without advancing time."""
        self._s.invalidate()
        self._s.compute_forces()

    def run(self, steps=None, until=None, check_every=1, max_steps=None, progress=None):
        """Advances the scene.

        run(steps=N): N steps. run(until=f): steps until f(scene) is true, checked every
        `check_every` steps (at most max_steps steps, if given). progress: show a progress bar
        (default: only when stderr is a terminal and the run is long).
        """
        if (steps is None) == (until is None):
            raise _mesolith.ParameterError("run: give exactly one of steps=N or until=callable")
        self._s.invalidate()
        if steps is not None:
            if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 0:
                raise _mesolith.ParameterError("steps = %r is out of range: allowed an int >= 0" % (steps,))
            steps = int(steps)
            bar = self._bar(progress, steps)
            chunk = max(1, steps // 200) if bar is not None else steps
            done = 0
            try:
                while done < steps:
                    n = min(chunk, steps - done)
                    self._s.advance(n)
                    done += n
                    if bar is not None:
                        bar.update(n)
            finally:
                if bar is not None:
                    bar.close()
                self._s.flush()
            return self
        if not callable(until):
            raise _mesolith.ParameterError("run: until must be a callable taking the scene")
        if isinstance(check_every, bool) or not isinstance(check_every, (int, np.integer)) or check_every < 1:
            raise _mesolith.ParameterError("check_every = %r is out of range: allowed an int >= 1" % (check_every,))
        done = 0
        bar = self._bar(progress, max_steps)
        try:
            while not until(self):
                if max_steps is not None and done >= max_steps:
                    break
                n = check_every if max_steps is None else min(check_every, max_steps - done)
                self._s.advance(n)
                done += n
                if bar is not None:
                    bar.update(n)
        finally:
            if bar is not None:
                bar.close()
            self._s.flush()
        return self

    @staticmethod
    def _bar(progress, total):
        if progress is None:
            progress = sys.stderr.isatty() and (total is None or total >= 2000)
        if not progress:
            return None
        try:
            from tqdm import tqdm
        except ImportError:  # pragma: no cover
            return None
        return tqdm(total=total, unit="step", leave=False)

    # -- checkpoint and restart ---------------------------------------------------------
    def save(self, path):
        """Writes a checkpoint of everything a run needs to continue bit for bit: bodies,
        interactions with their states and friction history, clock, energy books, published
        values, pending events, and the engines with their parameters and internal state
        (recorders' file positions, the catalog's open earthquakes, ...). The file is an .npz
        archive (numpy.load reads it), written atomically: on failure (folder not writable,
        disk full) ml.CheckpointError is raised, the previous file at `path` is untouched and
        the scene is unchanged, so it can be saved elsewhere.

        Python engines are saved by label; one that defines checkpoint_state() (a dict of
        float arrays) gets it back through restore_state(dict) on load (doc/checkpoint.md)."""
        from .engines import PyEngine
        extra = {}
        for k, e in enumerate(self._engines):
            if isinstance(e, PyEngine) and hasattr(e, "checkpoint_state"):
                for key, v in dict(e.checkpoint_state()).items():
                    a = np.ascontiguousarray(np.asarray(v, dtype=np.float64).ravel())
                    extra["engines/%d/python/%s" % (k, key)] = a
        self._s.save(os.fspath(path), extra)

    @classmethod
    def load(cls, path, python_engines=None):
        """A scene restored from a checkpoint written by save(). A run continued from it gives
        bitwise the results of the run that was saved. python_engines: the Python engines of
        the saved scene (new instances), keyed by their label or by their index in the engine
        list. A corrupt, truncated or foreign file raises ml.CheckpointError naming the file
        and what is wrong."""
        from .engines import PyEngine, engine_class
        ck = _mesolith.read_checkpoint(os.fspath(path))
        given = dict(python_engines or {})
        objs = []
        for k, e in enumerate(ck.engines()):
            if e["type"] == "python":
                obj = given.get(e["label"]) if e["label"] in given else given.get(k)
                if obj is None:
                    raise _mesolith.CheckpointError(
                        "%s: engine %d is a Python engine (label %r); pass a new instance with "
                        "Scene.load(path, python_engines={%r: MyEngine(...)})" % (path, k, e["label"], e["label"] or k))
                if not isinstance(obj, PyEngine):
                    raise _mesolith.ParameterError("python_engines[%r] must be a ml.PyEngine" % (e["label"] or k))
            else:
                if e["type"] not in _mesolith.registered_engines():
                    raise _mesolith.CheckpointError("%s: engine %d has unknown type %r" % (path, k, e["type"]))
                obj = engine_class(e["type"])()
            objs.append(obj)
        scene = cls()
        scene._s.restore(ck, objs)
        scene._engines = objs
        for k, e in enumerate(objs):
            if hasattr(e, "_attach"):
                e._attach(scene)
            if isinstance(e, PyEngine) and hasattr(e, "restore_state"):
                pre = "engines/%d/python/" % k
                e.restore_state({n[len(pre):]: ck.reals(n) for n in ck.names() if n.startswith(pre)})
        return scene

    # -- results ----------------------------------------------------------------------
    def energy(self):
        """The energy ledger: kinetic, strain, strain_<kind>, boundary_work, boundary_work_<source>,
        dissipated, dissipated_<mechanism>, released, total (kinetic + strain) and balance
        (total + dissipated + released - boundary_work: constant when the books close)."""
        return dict(self._s.energy())

    EVENT_KINDS = ("tensile_break", "shear_break", "slip_onset", "lock", "depart", "touch", "slip_end")

    def events(self):
        """Link events since the last clear_events(), in order: a dict of arrays step, time, link,
        i, j, kind (index into Scene.EVENT_KINDS), from_state, to_state, energy, x, y."""
        return dict(self._s.events())

    def clear_events(self):
        self._s.clear_events()

    def add_event(self, link, kind, energy, step=None, time=None):
        """Appends a link event (kind: an index into EVENT_KINDS or its name), at the current step
        and time unless given: for state engines written in Python."""
        if isinstance(kind, str):
            if kind not in self.EVENT_KINDS:
                raise _mesolith.ParameterError("kind = %r is out of range: allowed %s" % (kind, ", ".join(self.EVENT_KINDS)))
            kind = self.EVENT_KINDS.index(kind)
        self._s.add_event(int(self.step if step is None else step), float(self.time if time is None else time),
                          int(link), int(kind), float(energy))

    def published(self):
        """Quantities the engines published at their last call ("axial.stress", "strain.axial", ...)."""
        return dict(self._s.published())

    def timing(self):
        """Wall seconds and calls per engine (exclusive: force engines are not counted in the
        integrator that calls them)."""
        return list(self._s.timing())

    def reset_timing(self):
        self._s.reset_timing()
