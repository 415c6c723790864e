"""Event joining: hand-made micro-event sequences give the expected earthquakes; the energies
of a run's catalog add up to the released energy of the ledger."""
import os

import numpy as np
import pytest

import mesolith as ml


def chain_scene(tmp_path, n=12, spacing=4.0, **catalog):
    """n bodies on a line, bonded neighbour to neighbour (link k joins bodies k and k+1)."""
    scene = ml.Scene(dt=0.01)
    for k in range(n):
        scene.bodies.add(pos=(spacing * k, 0.0), mass=1.0, radius=2.0)
    for k in range(n - 1):
        scene.interactions.bond(k, k + 1, Kr=1.0)
    cat = ml.record.Catalog(path=str(tmp_path / "catalog.csv"), micro_path=str(tmp_path / "micro.csv"), **catalog)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), cat]
    return scene


def catalog_of(scene, tmp_path, events):
    for step, link, kind, energy in events:
        scene.add_event(link, kind, energy, step=step, time=0.01 * step)
    scene.run(steps=1)
    return ml.seismic.read_catalog(str(tmp_path / "catalog.csv")), ml.seismic.read_catalog(str(tmp_path / "micro.csv"))


def test_adjacent_in_space_and_time_join_and_gaps_split(tmp_path):
    scene = chain_scene(tmp_path)
    cat, micro = catalog_of(scene, tmp_path, [
        (5, 0, "tensile_break", 1.0),   # bodies 0-1
        (6, 1, "shear_break", 2.0),     # bodies 1-2: shares body 1, next step -> joins
        (6, 6, "tensile_break", 4.0),   # bodies 6-7: far away -> its own
        (9, 2, "slip_onset", 8.0),      # bodies 2-3: shares body 2 but 3 steps later -> its own
    ])
    assert list(cat["energy"]) == [3.0, 4.0, 8.0]
    assert list(cat["start_step"]) == [5, 6, 9] and list(cat["end_step"]) == [6, 6, 9]
    assert list(cat["links"]) == [2, 1, 1]
    assert (list(cat["tensile"]), list(cat["shear"]), list(cat["slip"])) == ([1, 1, 0], [1, 0, 0], [0, 0, 1])
    assert list(micro["earthquake"]) == [0, 0, 1, 2]
    assert list(micro["mechanism"]) == ["tensile", "shear", "tensile", "slip"]
    # Magnitudes: M = c1 + 2/3 log10 E with c1 putting the smallest earthquake (E = 3) at 0.
    assert cat["magnitude"] == pytest.approx(2.0 / 3.0 * np.log10(cat["energy"] / 3.0), abs=1e-12)
    # Energy-weighted centroid of the first: link midpoints x = 2 and 6, weights 1 and 2.
    assert cat["x"][0] == pytest.approx((1.0 * 2.0 + 2.0 * 6.0) / 3.0)


def test_same_step_far_apart_split_and_a_bridge_merges(tmp_path):
    scene = chain_scene(tmp_path)
    cat, micro = catalog_of(scene, tmp_path, [
        (20, 0, "tensile_break", 1.0),  # bodies 0-1
        (20, 2, "tensile_break", 1.0),  # bodies 2-3: no shared body -> a second earthquake
        (21, 1, "shear_break", 1.0),    # bodies 1-2: touches both -> they merge into one
    ])
    assert len(cat["id"]) == 1 and cat["energy"][0] == 3.0 and cat["links"][0] == 3
    assert list(micro["earthquake"]) == [0, 0, 0]


def test_joining_distance(tmp_path):
    """Without a shared particle, micro-events join when within `distance` of each other."""
    events = [(3, 0, "tensile_break", 1.0), (3, 3, "tensile_break", 1.0)]  # midpoints x = 2 and 14
    near = chain_scene(tmp_path, distance=12.5)
    cat, _ = catalog_of(near, tmp_path, events)
    assert len(cat["id"]) == 1
    far = chain_scene(tmp_path, distance=11.5)
    cat, _ = catalog_of(far, tmp_path, events)
    assert len(cat["id"]) == 2


def test_gap_parameter(tmp_path):
    events = [(3, 0, "tensile_break", 1.0), (6, 1, "tensile_break", 1.0)]
    cat, _ = catalog_of(chain_scene(tmp_path, gap=3), tmp_path, events)
    assert len(cat["id"]) == 1
    cat, _ = catalog_of(chain_scene(tmp_path, gap=2), tmp_path, events)
    assert len(cat["id"]) == 2


def test_catalog_energy_equals_released_energy_of_the_ledger(tmp_path):
    """The paper's uniaxial run to a little past failure: the catalog's energies (breaks and
    slips: onset spring energy + the friction work of the episode) add up to
    scene.energy()['released'] + ['slip_work'] (to round-off of the sums)."""
    scene = ml.Scene(dt=0.01)
    sample = ml.lattice.triangular(scene, nx=25, ny=51, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2, eps_m=0.0075, C=0.5,
                                   D=1 / 6)
    cat = ml.record.Catalog(path=str(tmp_path / "c.csv"), micro_path=str(tmp_path / "m.csv"))
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), ml.friction.Coulomb(),
                     ml.load.Stress(bodies=sample.top, direction=(0, -1), rate=0.2),
                     ml.load.Stress(bodies=sample.bottom, direction=(0, 1), rate=0.2, label="bottom"),
                     ml.damping.Pairwise(eta=0.6), ml.fracture.Combined(), ml.contact.Grid(), ml.friction.States(), cat]
    scene.run(until=lambda s: s.published().get("fracture.broken_tension", 0) > 40, check_every=20, max_steps=8000)
    c = ml.seismic.read_catalog(str(tmp_path / "c.csv"))
    m = ml.seismic.read_catalog(str(tmp_path / "m.csv"))
    e = scene.energy()
    released = e["released"] + e["slip_work"]
    assert e["released"] > 0 and e["slip_work"] > 0 and len(c["id"]) > 1
    assert c["energy"].sum() == pytest.approx(released, rel=1e-10)
    assert m["energy"].sum() == pytest.approx(released, rel=1e-10)
    assert len(m["step"]) == len(scene.events()["step"]) - int(np.sum(np.isin(scene.events()["kind"], [3, 4, 5, 6])))


def radiating_chain(tmp_path, moving, events, steps, **catalog):
    """chain_scene with pairwise viscosity (eta 0.5), the bodies `moving` ({body: vx}) in motion,
    hand-made break events (link, energy) at step 1, run for `steps` steps."""
    os.makedirs(str(tmp_path), exist_ok=True)
    scene = chain_scene(tmp_path, **catalog)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), ml.damping.Pairwise(eta=0.5), scene.engines[-1]]
    v = scene.bodies.vel
    for b, vx in moving.items():
        v[b] = (vx, 0.0)
    scene.bodies.vel = v
    for link, energy in events:
        scene.add_event(link, "tensile_break", energy, step=1, time=0.01)
    scene.run(steps=steps)
    return scene, ml.seismic.read_catalog(str(tmp_path / "micro.csv")), ml.seismic.read_catalog(
        str(tmp_path / "catalog.csv"))


def test_radiated_energy_goes_to_the_sources_the_waves_start_from_and_closes_the_damping_books(tmp_path):
    """record.Catalog radiation_radius: the energy the damping removes is booked to the micro-events
    within the radius of the moving bodies, in proportion to their kinetic energy, and what no
    source takes is the background; the two add up to the ledger's damped energy. On a chain at
    rest but for bodies 0-2, the bond forces carry a disturbance one body per step, so after 5
    steps bodies 8-11 move only by what the implicit viscosity (eq. 11, solved over the whole
    chain) passes on, below 1e-20 of the energies here: the micro-event at link 9 (bodies 9-10,
    midpoint x = 38, its bodies within 10 at x = 32..44) takes nothing but that, the one at link 0
    (x = 2) takes what bodies 0-2 dissipate."""
    moving, events = {0: 0.3, 1: -0.2, 2: 0.1}, [(0, 1.0), (9, 4.0)]
    scene, micro, cat = radiating_chain(tmp_path / "a", moving, events, 5, radiation_radius=10.0, radiation_coda=100)
    damped = scene.energy()["dissipated_viscous"]
    pub = scene.published()
    assert damped > 0
    assert 0.0 <= micro["radiated"][1] < 1e-12 * micro["radiated"][0]
    assert micro["radiated"][0] > 0.5 * damped  # bodies 0-2 hold most of the motion
    assert pub["record.Catalog.radiated_background"] > 0  # bodies 3-7 (beyond 10 of x = 2) moved
    # the books close to round-off (sums of a few tens of products)
    assert micro["radiated"].sum() + pub["record.Catalog.radiated_background"] == pytest.approx(damped, rel=1e-12)
    assert pub["record.Catalog.radiated"] == pytest.approx(micro["radiated"].sum(), rel=1e-12)
    assert list(cat["radiated"]) == list(micro["radiated"])  # two earthquakes of one micro-event each
    # without the option: no column, the same energies and motion
    plain, pm, _ = radiating_chain(tmp_path / "b", moving, events, 5)
    assert "radiated" not in pm and list(pm["energy"]) == list(micro["energy"])
    assert plain.energy()["dissipated_viscous"] == damped


def test_radiated_energy_is_split_by_the_stated_rule(tmp_path):
    """Each body's part of the damped energy (by its kinetic energy) goes to the sources within the
    radius in proportion to E (1 - r / radius): the split computed here from the state the
    catalog saw (one step: its kinetic energies, positions and the damped energy of the step)."""
    R = 30.0
    scene, micro, _ = radiating_chain(tmp_path, {5: 0.3, 6: -0.3}, [(4, 1.0), (8, 3.0)], 1,
                                      radiation_radius=R, radiation_coda=100)
    b = scene.bodies
    ke = 0.5 * b.mass * (b.vel ** 2).sum(axis=1) + 0.5 * b.inertia * b.omega ** 2
    dv = scene.energy()["dissipated_viscous"]
    src = np.stack([micro["x"], micro["y"]], axis=1)
    E = np.asarray(micro["energy"])
    r = np.linalg.norm(b.pos[:, None, :] - src[None, :, :], axis=2)
    w = np.where(r < R, E[None, :] * (1.0 - r / R), 0.0)
    W = w.sum(axis=1)
    part = dv * ke / ke.sum()
    has = W > 0
    expect = (part[has, None] * w[has] / W[has, None]).sum(axis=0)
    assert np.all(expect > 0) and expect[1] != pytest.approx(3.0 * expect[0], rel=0.05)  # distance matters
    assert micro["radiated"] == pytest.approx(expect, rel=1e-12)
    assert scene.published()["record.Catalog.radiated_background"] == pytest.approx(part[~has].sum(), abs=1e-15)


def test_radiation_radius_at_its_extremes(tmp_path):
    """A radius below any distance books everything to the background; an infinite one splits every
    body's part by the sources' energies alone (here 1 : 4); the books close in both."""
    moving, events = {0: 0.3, 1: -0.2, 2: 0.1}, [(0, 1.0), (9, 4.0)]
    for R, sub in ((1e-200, "tiny"), (float("inf"), "inf")):
        scene, micro, _ = radiating_chain(tmp_path / sub, moving, events, 5, radiation_radius=R, radiation_coda=100)
        damped, pub = scene.energy()["dissipated_viscous"], scene.published()
        assert micro["radiated"].sum() + pub["record.Catalog.radiated_background"] == pytest.approx(damped, rel=1e-12)
        if sub == "tiny":
            assert micro["radiated"].sum() == 0.0 and pub["record.Catalog.radiated_background"] == damped
        else:
            assert pub["record.Catalog.radiated_background"] == 0.0
            assert micro["radiated"][1] == pytest.approx(4.0 * micro["radiated"][0], rel=1e-12)


def test_radiation_radius_must_be_a_non_negative_length(tmp_path):
    with pytest.raises(ml.ParameterError, match="radiation_radius"):
        ml.record.Catalog(path=str(tmp_path / "c.csv"), radiation_radius=-1.0)
    with pytest.raises(ml.ParameterError, match="radiation_coda"):
        ml.record.Catalog(path=str(tmp_path / "c.csv"), radiation_coda=-1)
