"""Checkpoint and restart from Python (doc/checkpoint.md): bitwise restart of a fracture run
with every recorder, a run killed with SIGKILL and restarted whose output files equal those of
a run never stopped, Python engines' state, corrupt and foreign files, an unwritable folder
and a full disk."""
import os
import resource
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import mesolith as ml
import mesolith.experiments as ex

STEPS = 1000  # the small sample below: 18 bonds broken at step 400, 76 at 500, crumbling from 600


def small_scene(out, checkpoint_every=0, extra=(), radiation=0.0):
    """A 10 x 21 sample of the paper's lattice with Weibull strengths (modulus 2) under a fast
    axial ramp, with the engines of the compression experiments (fracture, friction states,
    collider, viscosity, strain, stress, CSV, VTK) and an event catalog."""
    scene = ml.Scene(dt=0.01)
    sample = ml.lattice.triangular(scene, nx=10, ny=21, r0=4.0, Kr=1000.0, nu=0.2, eps_m=0.0075,
                                   rows="outset")
    ml.defects.weibull(scene, sample.bonds, 2.0, seed=3)
    eng = ex.compression_engines(sample, out=out, name="run", rate=4.0, csv_every=5, vtk_every=400)
    eng.append(ml.record.Catalog(path=os.path.join(out, "cat.csv"), micro_path=os.path.join(out, "micro.csv"),
                                 radiation_radius=radiation))
    for e in eng:
        if e._type == "record.CSV":
            e.flush_every = 1  # every row reaches the file: a killed run leaves rows after its checkpoint
    if checkpoint_every:
        eng.append(ml.record.Checkpoint(path=os.path.join(out, "ck.npz"), every=checkpoint_every))
    scene.engines = eng + list(extra)
    return scene


def redirect_recorders(scene, tmp_path, old, new):
    """Points the file recorders of a restored scene from folder tmp_path/old to tmp_path/new
    (created), so that a restarted run writes beside the original one."""
    a, b = os.sep + old + os.sep, os.sep + new + os.sep
    for e in scene.engines:
        if e._type in ("record.CSV", "record.Catalog"):
            e.path = e.path.replace(a, b)
            if e._type == "record.Catalog":
                e.micro_path = e.micro_path.replace(a, b)
        if e._type == "record.VTK":
            e.directory = e.directory.replace(a, b)
    os.makedirs(str(tmp_path / new), exist_ok=True)


def columns(scene):
    b, i = scene.bodies, scene.interactions
    cols = {"b." + n: getattr(b, n).copy() for n in ml.Scene().bodies._columns}
    cols.update({"i." + n: getattr(i, n).copy() for n in ml.Scene().interactions._columns})
    cols.update({"i." + n: getattr(i, n).copy() for n in ml.Scene().interactions._params})  # the material table
    return cols


def assert_same_bits(a, b):
    ca, cb = columns(a), columns(b)
    for k in ca:
        assert ca[k].dtype == cb[k].dtype and ca[k].shape == cb[k].shape, k
        assert ca[k].tobytes() == cb[k].tobytes(), "column %s differs" % k
    assert a.step == b.step and a.time == b.time
    assert a.energy() == b.energy()
    assert a.published() == b.published()
    ea, eb = a.events(), b.events()
    for k in ea:
        assert np.array_equal(ea[k], eb[k]), "events %s differ" % k


def broken_bonds(scene):
    i = scene.interactions
    return int(np.count_nonzero((i.kind == 0) & (i.state != 0)))


def test_restart_is_bitwise_with_fracture_friction_and_recorders(tmp_path, single_thread):
    # (the catalog also books the radiated energy: its sources and sums are restored too)
    a = small_scene(str(tmp_path / "a"), radiation=12.0)
    a.run(steps=400)
    assert broken_bonds(a) > 0, "the checkpoint must be taken during fracture"
    a.save(str(tmp_path / "a.npz"))
    a.run(steps=STEPS - 400)
    assert broken_bonds(a) > 300

    b = ml.Scene.load(str(tmp_path / "a.npz"))
    assert b.step == 400 and [e._type for e in b.engines] == [e._type for e in a.engines]
    assert [repr(e) for e in b.engines] == [repr(e) for e in a.engines]
    redirect_recorders(b, tmp_path, "a", "b")  # the restarted recorders write beside the original ones
    b.run(steps=STEPS - 400)
    assert_same_bits(a, b)
    # The catalog holds the whole run (its state was in the checkpoint), so the files agree.
    assert (tmp_path / "a" / "cat.csv").read_bytes() == (tmp_path / "b" / "cat.csv").read_bytes()
    assert (tmp_path / "a" / "micro.csv").read_bytes() == (tmp_path / "b" / "micro.csv").read_bytes()
    assert "radiated" in ml.seismic.read_catalog(str(tmp_path / "b" / "micro.csv"))


def test_checkpoint_is_an_npz_numpy_reads(tmp_path):
    s = small_scene(str(tmp_path))
    s.run(steps=10)
    s.save(str(tmp_path / "s.npz"))
    z = np.load(str(tmp_path / "s.npz"))
    assert bytes(z["mesolith/format"]) == b"mesolith-checkpoint"
    assert z["bodies/pos"].tobytes() == s.bodies.pos.tobytes()
    assert z["links/force"].shape == (len(s.interactions), 3)
    assert int(z["scene/step"][0]) == 10


KILLED = textwrap.dedent("""
    import os, signal, sys
    sys.path.insert(0, {tests!r})
    from test_checkpoint import small_scene, Killer
    out = sys.argv[1]
    scene = small_scene(out, checkpoint_every=250, extra=[Killer(at={kill_at}, label="killer")])
    scene.run(steps={steps})
    print("not killed")
""")


class Killer(ml.PyEngine):
    """Kills its own process with SIGKILL at step `at` (0: never): a crash in the middle of a
    step, with no flush and no clean-up."""

    def __init__(self, at=0, label=""):
        super().__init__(label=label)
        self.at = at

    def action(self, scene):
        if self.at and scene.step == self.at:
            os.kill(os.getpid(), signal.SIGKILL)


def test_killed_run_restarts_without_losing_or_duplicating_rows(tmp_path, single_thread):
    ref_dir, run_dir = str(tmp_path / "ref"), str(tmp_path / "run")
    ref = small_scene(ref_dir, checkpoint_every=250, extra=[Killer(label="killer")])
    ref.run(steps=STEPS)

    env = dict(os.environ, OMP_NUM_THREADS="1")
    code = KILLED.format(tests=os.path.dirname(__file__), kill_at=734, steps=STEPS)
    p = subprocess.run([sys.executable, "-c", code, run_dir], env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == -signal.SIGKILL, p.stdout + p.stderr
    csv = os.path.join(run_dir, "run.csv")
    rows_at_kill = open(csv).read().count("\n")
    assert rows_at_kill > 1 + 500 // 5, "the killed run wrote rows after its last checkpoint (step 500)"

    b = ml.Scene.load(os.path.join(run_dir, "ck.npz"), python_engines={"killer": Killer(label="killer")})
    assert b.step == 500
    b.run(steps=STEPS - b.step)
    assert_same_bits(ref, b)
    for f in ("run.csv", "cat.csv", "micro.csv", os.path.join("vtk", "run.pvd")):
        assert open(os.path.join(ref_dir, f), "rb").read() == open(os.path.join(run_dir, f), "rb").read(), f
    assert open(csv).read().count("\n") == 1 + STEPS // 5


class Counter(ml.PyEngine):
    """A Python engine with state of its own, kept across a restart."""

    def __init__(self, label=""):
        super().__init__(label=label)
        self.sum = 0.0
        self.calls = 0

    def action(self, scene):
        self.sum += float(scene.bodies.pos[:, 1].sum())
        self.calls += 1

    def checkpoint_state(self):
        return {"sum": [self.sum], "calls": [self.calls]}

    def restore_state(self, state):
        self.sum = float(state["sum"][0])
        self.calls = int(state["calls"][0])


def test_python_engines_are_restored_by_label(tmp_path):
    a = small_scene(str(tmp_path), extra=[Counter(label="counter")])
    a.run(steps=20)
    a.save(str(tmp_path / "c.npz"))
    with pytest.raises(ml.CheckpointError, match="counter"):
        ml.Scene.load(str(tmp_path / "c.npz"))
    b = ml.Scene.load(str(tmp_path / "c.npz"), python_engines={"counter": Counter(label="counter")})
    a.run(steps=20)
    b.run(steps=20)
    ca, cb = a.engine("counter"), b.engine("counter")
    assert cb.calls == ca.calls == 40 and cb.sum == ca.sum


def test_corrupt_truncated_and_foreign_files_raise_checkpoint_error(tmp_path):
    s = small_scene(str(tmp_path))
    s.run(steps=5)
    path = str(tmp_path / "good.npz")
    s.save(path)
    good = open(path, "rb").read()

    def expect_error(data, match=None):
        bad = str(tmp_path / "bad.npz")
        with open(bad, "wb") as f:
            f.write(data)
        with pytest.raises(ml.CheckpointError, match=match):
            ml.Scene.load(bad)

    expect_error(good[: len(good) // 2], "truncated|not a checkpoint")
    expect_error(b"", "too short")
    expect_error(b"hello world\n" * 10, "no ZIP end record")
    flipped = bytearray(good)
    flipped[len(good) // 3] ^= 0x40
    expect_error(bytes(flipped), "CRC|corrupt")
    np.savez(str(tmp_path / "foreign.npz"), a=np.arange(3))
    expect_error(open(str(tmp_path / "foreign.npz"), "rb").read(), "not a mesolith checkpoint")
    np.savez_compressed(str(tmp_path / "zipped.npz"), a=np.arange(3))
    expect_error(open(str(tmp_path / "zipped.npz"), "rb").read(), "compressed")
    with pytest.raises(ml.CheckpointError, match="cannot open"):
        ml.Scene.load(str(tmp_path / "missing.npz"))
    with pytest.raises(ml.CheckpointError):
        ml.Scene.load(str(tmp_path))  # a folder

    # Random truncations and byte flips through the same parser (the C++ suite runs
    # thousands more, also under AddressSanitizer).
    rng = np.random.default_rng(5)
    for k in range(300):
        m = bytearray(good)
        if k % 2:  # every truncation is rejected
            m = m[: rng.integers(0, len(m))]
            with pytest.raises(ml.CheckpointError):
                ml._mesolith.checkpoint_from_bytes(bytes(m))
            continue
        for at in rng.integers(0, len(m), size=rng.integers(1, 5)):
            m[at] ^= int(rng.integers(1, 256))
        try:  # a flip is rejected, or lies in bytes no reader uses (then the data are the original)
            ck = ml._mesolith.checkpoint_from_bytes(bytes(m))
        except ml.CheckpointError:
            continue
        assert ck.reals("scene/time").tobytes() == np.array([s.time]).tobytes()


def test_unwritable_folder_leaves_scene_and_old_file_intact(tmp_path):
    s = small_scene(str(tmp_path))
    s.run(steps=5)
    not_a_dir = tmp_path / "file.txt"
    not_a_dir.write_text("x")
    with pytest.raises(ml.CheckpointError, match="save it to another place"):
        s.save(str(not_a_dir / "ck.npz"))
    with pytest.raises(ml.CheckpointError):
        s.save(str(tmp_path / "no" / "such" / "folder" / "ck.npz"))
    s.save(str(tmp_path / "elsewhere.npz"))
    assert ml.Scene.load(str(tmp_path / "elsewhere.npz")).step == 5


FULL_DISK = textwrap.dedent("""
    import os, resource, signal, sys
    sys.path.insert(0, {tests!r})
    import mesolith as ml
    from test_checkpoint import small_scene
    out = sys.argv[1]
    scene = small_scene(out)
    scene.run(steps=5)
    scene.save(os.path.join(out, "ck.npz"))          # the checkpoint before the disk fills
    scene.run(steps=5)
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)    # writes past the limit fail with EFBIG
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    resource.setrlimit(resource.RLIMIT_FSIZE, (100000, hard))
    try:
        scene.save(os.path.join(out, "ck.npz"))
        print("saved?!")
    except ml.CheckpointError as e:
        print("ERROR", e)
    resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
    print("OLD", ml.Scene.load(os.path.join(out, "ck.npz")).step)
    print("LEFT", sorted(f for f in os.listdir(out) if ".tmp" in f))
    scene.save(os.path.join(out, "other.npz"))
    print("NEW", ml.Scene.load(os.path.join(out, "other.npz")).step)
""")


def test_full_disk_raises_and_keeps_previous_checkpoint(tmp_path):
    code = FULL_DISK.format(tests=os.path.dirname(__file__))
    p = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True, text=True, timeout=120,
                       env=dict(os.environ, OMP_NUM_THREADS="1"))
    assert p.returncode == 0, p.stdout + p.stderr
    out = p.stdout
    assert "ERROR" in out and "File too large" in out and "save it to another place" in out, out
    assert "OLD 5" in out, "the checkpoint written before the failure is intact"
    assert "LEFT []" in out, "no temporary file left behind"
    assert "NEW 10" in out, "the scene in memory is unchanged and saves elsewhere"


def test_recorder_on_a_full_device_raises_state_error_and_scene_saves(tmp_path):
    s = small_scene(str(tmp_path))
    for e in s.engines:
        if e._type == "record.CSV":
            e.path = "/dev/full"
    with pytest.raises(ml.StateError, match="No space left"):
        s.run(steps=200)
    s.save(str(tmp_path / "after.npz"))
    assert ml.Scene.load(str(tmp_path / "after.npz")).step == s.step



class _Touch(ml.PyEngine):
    """Does nothing; being a Python engine it is opaque: the scene's epoch changes after it at
    every step, so every cache keyed on the epoch is rebuilt at every step."""

    def action(self, scene):
        pass


def test_caches_kept_within_a_run_give_the_bits_of_caches_rebuilt_every_step(tmp_path, single_thread):
    """The engines keep caches while the epoch lasts (damping.Pairwise's pair lists and
    contraction bound, the viscous solver's packed masses and blocked dofs, the collider's and
    the bond loop's lists) and rebuild them when it changes. A run with an opaque engine in the
    list (a new epoch at every step) gives the same bits as one without, through fracture,
    friction and new contacts. A Python engine may read the links' geom at every step, so with
    it the bond engines write the geom at every evaluation; without it only where it is read
    (a break's energy, a VTK frame, the comparison here): the same bits, break energies
    included. (Separate run() calls are not the same test: each re-evaluates the forces at its
    start, with the full-step velocities; doc/user-guide.md.)"""
    a = small_scene(str(tmp_path / "a"))
    a.run(steps=STEPS)
    assert broken_bonds(a) > 300
    b = small_scene(str(tmp_path / "b"), extra=[_Touch(label="touch")])
    b.run(steps=STEPS)
    assert_same_bits(a, b)


def test_reevaluation_reusing_the_bond_sums_gives_the_bits_of_a_fresh_evaluation(tmp_path, single_thread):
    """A re-evaluation of the forces after friction state changes, in the step of an evaluation
    at the same positions with no bond broken since, adds the bond loop's kept sums
    (engines/bond/BondLoop.hpp, "Re-evaluation"). An opaque engine right after the integrator
    gives every re-evaluation a new epoch, so that none reuses: the same bits, through
    fracture, sliding and locking."""
    a = small_scene(str(tmp_path / "a"))
    a.run(steps=STEPS)
    assert broken_bonds(a) > 300 and a.published()["friction.locks"] > 100
    b = small_scene(str(tmp_path / "b"))
    eng = b.engines
    b.engines = eng[:1] + [_Touch(label="touch")] + eng[1:]
    b.run(steps=STEPS)
    assert_same_bits(a, b)
