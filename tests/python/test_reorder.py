"""Stable ids, body reordering (scene.reorder, lattice.triangular(order=...)) and link
compaction (scene.compact_links, contact.Grid(compact_every=N)) from Python."""
import numpy as np
import pytest

import mesolith as ml
from conftest import omp_threads


def fracture_scene(order=None, compact_every=0, nx=10, ny=16):
    scene = ml.Scene(dt=0.01)
    s = ml.lattice.triangular(scene, nx=nx, ny=ny, r0=4.0, Kr=1000.0, nu=0.2, eps_m=0.0075, order=order)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), ml.friction.Coulomb(),
                     ml.load.Velocity(bodies=s.bottom, velocity=(0.0, 0.02), dofs="xyt"),
                     ml.load.Velocity(bodies=s.top, velocity=(0.0, -0.02), dofs="xyt", label="top"),
                     ml.fracture.Combined(), ml.contact.Grid(compact_every=compact_every), ml.friction.States()]
    return scene, s


def test_ids_are_creation_indices_read_only_and_map_to_rows():
    scene, s = fracture_scene()
    n = len(scene.bodies)
    assert np.array_equal(scene.bodies.id, np.arange(n))
    assert np.array_equal(scene.interactions.id, np.arange(len(scene.interactions)))
    with pytest.raises(ValueError):
        scene.bodies.id[0] = 5
    assert np.array_equal(scene.bodies.rows([3, 1]), [3, 1])
    with pytest.raises(ml.ParameterError, match="unknown body id"):
        scene.bodies.rows([n])
    with pytest.raises(ml.ParameterError, match="integers"):
        scene.bodies.rows([0.5])
    body_row, link_row = scene.reorder("hilbert")
    ids = scene.bodies.id
    assert sorted(ids.tolist()) == list(range(n))
    assert np.array_equal(scene.bodies.rows(np.arange(n)), body_row)
    assert np.array_equal(scene.bodies.rows([[0, 1], [2, 3]]), body_row[[[0, 1], [2, 3]]])
    with pytest.raises(ml.ParameterError, match="unknown body id"):
        scene.bodies.rows([-1])


def test_bad_orders_raise_parameter_error_naming_the_allowed_values():
    scene, s = fracture_scene()
    n = len(scene.bodies)
    pos = scene.bodies.pos.copy()
    for bad in ("peano", np.zeros(n, int), np.arange(n - 1), np.arange(n).reshape(-1, 2), np.arange(n) * 1.0,
                np.arange(1, n + 1)):
        with pytest.raises(ml.ParameterError, match="permutation|allowed"):
            scene.reorder(bad)
    assert np.array_equal(scene.bodies.pos, pos)
    with pytest.raises(ml.ParameterError, match="order"):
        ml.lattice.triangular(ml.Scene(), nx=3, ny=3, Kr=1.0, order="zigzag")


def _match(pa, pb):
    """Rows in b of the bodies of a, by position (the same sites in another order)."""
    ia, ib = np.lexsort((pa[:, 0], pa[:, 1])), np.lexsort((pb[:, 0], pb[:, 1]))
    assert np.array_equal(pa[ia], pb[ib])
    m = np.empty(len(pa), np.int64)
    m[ia] = ib
    return m


def test_lattice_built_in_curve_order_is_the_same_sample(single_thread):
    a, sa = fracture_scene(nx=12, ny=12)
    b, sb = fracture_scene(order="hilbert", nx=12, ny=12)
    m = _match(a.bodies.pos, b.bodies.pos)
    assert not np.array_equal(m, np.arange(len(m)))
    # The sample's groups are rows of b naming the same sites, in the same order (along the edge).
    for g in ("top", "bottom", "left", "right"):
        assert np.array_equal(getattr(sb, g), m[getattr(sa, g)]), g
    # The same bonds (same i/j roles), sorted by (min, max) row; the ids are the creation order.
    ia, ja = m[a.interactions.i], m[a.interactions.j]
    ib, jb = b.interactions.i, b.interactions.j
    assert sorted(zip(ia.tolist(), ja.tolist())) == sorted(zip(ib.tolist(), jb.tolist()))
    key = np.minimum(ib, jb).astype(np.int64) * len(m) + np.maximum(ib, jb)
    assert np.all(np.diff(key) > 0)
    assert np.array_equal(b.bodies.id, np.arange(len(m)))
    assert np.array_equal(b.engine("top").bodies, sb.top)
    # Bodies already in a scene stay where they are.
    c = ml.Scene()
    c.bodies.add((-100.0, 0.0))
    sc = ml.lattice.triangular(c, nx=5, ny=5, Kr=1.0, order="morton")
    assert c.bodies.pos[0, 0] == -100.0 and sc.ids.min() == 1


def test_reordered_run_matches_by_id_and_groups_stay_on_their_bodies(single_thread):
    a, sa = fracture_scene(nx=12, ny=12)
    b, sb = fracture_scene(nx=12, ny=12)
    body_row, link_row = b.reorder("hilbert")
    assert not np.array_equal(b.bodies.id, np.arange(len(b.bodies)))
    assert np.array_equal(b.bodies.id[body_row[sb.top]], a.bodies.id[sa.top])
    # The engines' groups follow: the top row of b is the top row of a, by id.
    top = np.asarray(b.engine("top").bodies)
    assert np.array_equal(b.bodies.id[top], a.bodies.id[sa.top])
    a.run(steps=2400, progress=False)  # bonds break from step ~2200 on
    b.run(steps=2400, progress=False)
    assert np.all(b.bodies.vel[top, 1] == -0.02)
    r = b.bodies.rows(a.bodies.id)
    # Force sums over up to six links per body are added in another order: round-off only.
    assert np.abs(a.bodies.pos - b.bodies.pos[r]).max() < 1e-9
    assert np.abs(a.bodies.vel - b.bodies.vel[r]).max() < 1e-9
    ea, eb = a.energy(), b.energy()
    for k in ea:
        assert eb[k] == pytest.approx(ea[k], rel=1e-9, abs=1e-9), k
    # Events name bodies and links by id.
    key = lambda e: sorted(zip(e["step"].tolist(), e["link"].tolist(), e["i"].tolist(), e["j"].tolist()))
    ev_a, ev_b = a.events(), b.events()
    assert len(ev_a["step"]) > 0
    assert key(ev_a) == key(ev_b)


def test_checkpoint_of_a_reordered_scene_round_trips(tmp_path, single_thread):
    a, _ = fracture_scene(order="morton")
    a.run(steps=50, progress=False)
    a.save(tmp_path / "r.npz")
    b = ml.Scene.load(tmp_path / "r.npz")
    assert np.array_equal(a.bodies.id, b.bodies.id)
    assert np.array_equal(a.interactions.id, b.interactions.id)
    a.run(steps=100, progress=False)
    b.run(steps=100, progress=False)
    assert a.bodies.pos.tobytes() == b.bodies.pos.tobytes()
    z = np.load(tmp_path / "r.npz")
    assert z["bodies/id"].dtype == np.int64


def test_python_engines_are_told_the_new_rows():
    class Holder(ml.PyEngine):
        def __init__(self, rows):
            super().__init__()
            self.rows = np.asarray(rows)

        def remap(self, body_row, link_row):
            self.rows = body_row[self.rows]

        def action(self, scene):
            pass

    scene, s = fracture_scene()
    h = Holder(s.top)
    scene.engines = scene.engines + [h]
    ids = scene.bodies.id[s.top].copy()
    scene.reorder(np.arange(len(scene.bodies))[::-1])
    assert np.array_equal(scene.bodies.id[h.rows], ids)


def test_compaction_leaves_the_run_bitwise_the_same(single_thread):
    a, sa = fracture_scene(nx=12, ny=12)
    b, sb = fracture_scene(nx=12, ny=12, compact_every=5)
    parked = 0
    for _ in range(9):  # bonds break from step ~2200, depart, are parked, some come back
        a.run(steps=300, progress=False)
        b.run(steps=300, progress=False)
        parked = max(parked, b.parked_links)
        assert len(a.interactions) == len(b.interactions) + b.parked_links
    assert parked > 0
    assert b._s.parked_totals()[1] > 0  # some came back
    for c in ("pos", "vel", "theta", "omega", "force", "torque"):
        assert getattr(a.bodies, c).tobytes() == getattr(b.bodies, c).tobytes(), c
    assert b.compact_links() >= 0
    n = b.return_parked_links()
    assert b.parked_links == 0 and len(b.interactions) == len(a.interactions) and n >= 0
    assert np.array_equal(a.interactions.state, b.interactions.state)
    assert np.array_equal(a.interactions.id, b.interactions.id)


def test_reordered_and_compacted_run_is_the_same_with_one_and_two_threads():
    def run(threads):
        with omp_threads(threads):
            scene, _ = fracture_scene(order="hilbert", compact_every=3, nx=12, ny=12)
            scene.run(steps=2700, progress=False)
            return scene.bodies.pos.copy(), scene.energy()
    p1, e1 = run(1)
    p2, e2 = run(2)
    assert p1.tobytes() == p2.tobytes()
    assert e1 == e2


def test_vtk_output_names_bodies_and_links_by_id(tmp_path):
    vtk = pytest.importorskip("vtkmodules.vtkIOXML")
    from vtkmodules.util.numpy_support import vtk_to_numpy
    scene, s = fracture_scene(nx=4, ny=4)
    scene.reorder("hilbert")
    assert not np.array_equal(scene.bodies.id, np.arange(len(scene.bodies)))
    scene.engines = scene.engines + [ml.record.VTK(directory=str(tmp_path), name="r", every=1)]
    scene.run(steps=1, progress=False)
    for part, ids in (("particles", scene.bodies.id), ("links", scene.interactions.id)):
        reader = vtk.vtkXMLPolyDataReader()
        reader.SetFileName(str(tmp_path / ("r_%s_000000.vtp" % part)))
        reader.Update()
        data = reader.GetOutput().GetPointData() if part == "particles" else reader.GetOutput().GetCellData()
        assert np.array_equal(vtk_to_numpy(data.GetArray("id")), ids)


def test_ids_are_not_stored_until_they_stop_being_the_rows(tmp_path, single_thread):
    # Lazy ids: a lattice built and stepped keeps no id columns (id == row), yet bodies.id and
    # interactions.id read as every id, read-only, and checkpoints hold them.
    scene = ml.Scene(dt=0.01)
    s = ml.lattice.triangular(scene, nx=8, ny=10, r0=4.0, Kr=1000.0, nu=0.2)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(),
                     ml.load.Velocity(bodies=s.top, velocity=(0.0, -0.01), dofs="xyt")]
    scene.run(steps=20, progress=False)
    n, m = len(scene.bodies), len(scene.interactions)
    assert not scene._s.body_ids_stored() and not scene._s.link_ids_stored()
    for ids, k in ((scene.bodies.id, n), (scene.interactions.id, m)):
        assert ids.dtype == np.int64 and np.array_equal(ids, np.arange(k))
        with pytest.raises(ValueError):
            ids[0] = 5
    scene.save(tmp_path / "a.npz")
    z = np.load(tmp_path / "a.npz")
    assert np.array_equal(z["bodies/id"], np.arange(n)) and np.array_equal(z["links/id"], np.arange(m))
    b = ml.Scene.load(tmp_path / "a.npz")
    assert not b._s.body_ids_stored() and not b._s.link_ids_stored()
    b.save(tmp_path / "b.npz")
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()

    # Reordered: the columns exist, the views are read-only and hold the moved ids.
    body_row, link_row = scene.reorder("hilbert")
    assert scene._s.body_ids_stored() and scene._s.link_ids_stored()
    expect = np.empty(n, dtype=np.int64)
    expect[body_row] = np.arange(n)
    assert np.array_equal(scene.bodies.id, expect)
    lexpect = np.empty(m, dtype=np.int64)
    lexpect[link_row] = np.arange(m)
    assert np.array_equal(scene.interactions.id, lexpect)
    with pytest.raises(ValueError):
        scene.bodies.id[0] = 5
    with pytest.raises(ValueError):
        scene.interactions.id[0] = 5
    scene.save(tmp_path / "c.npz")
    c = ml.Scene.load(tmp_path / "c.npz")
    assert c._s.body_ids_stored() and c._s.link_ids_stored()
    assert np.array_equal(c.bodies.id, expect) and np.array_equal(c.interactions.id, lexpect)
    c.save(tmp_path / "d.npz")
    assert (tmp_path / "c.npz").read_bytes() == (tmp_path / "d.npz").read_bytes()
    # Back in the creation order: the ids are the rows again and the columns go.
    scene.reorder(np.argsort(scene.bodies.id))
    assert not scene._s.body_ids_stored() and not scene._s.link_ids_stored()
    assert np.array_equal(scene.bodies.id, np.arange(n))
