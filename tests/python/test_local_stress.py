"""Local stresses (record.VirialStress over a grid of cells) and the local stress drops of the
earthquakes (ml.seismic.local_stress_drops, drop_significance): Fig. 12's "stress drops
correspond to earthquakes", read where the earthquakes are (doc/seismicity.md, "Local stress
drops")."""
import math

import numpy as np
import pytest

import mesolith as ml
import mesolith.experiments as ex


def _strained(strain, nx=30, ny=36, nu=0.2):
    """A lattice under a homogeneous (affine) strain, every body at rest and unrotated."""
    scene = ml.Scene(dt=1e-9)
    ml.lattice.triangular(scene, nx=nx, ny=ny, r0=4.0, Kr=1000.0, nu=nu, rows="outset")
    p0 = scene.bodies.pos.copy()
    c = p0.mean(axis=0)
    scene.bodies.pos[:] = p0 + (p0 - c) @ np.asarray(strain, float).T
    lo, hi = p0.min(axis=0) - 1e-6, p0.max(axis=0) + 1e-6
    return scene, p0, (lo[0], hi[0]), (lo[1], hi[1])


def _cells(P, label, nx, ny, comp):
    return np.array([[P["%s.cell_%d_%d.%s" % (label, ix, iy, comp)] for ix in range(nx)] for iy in range(ny)])


def test_cells_of_a_homogeneous_strain_read_the_elastic_stress():
    """Under an affine strain eps the interior cells read the stress of the calibrated lattice,
    sigma = E / (1 - nu^2) (eps + nu tr-part) with E = sqrt(3) (1 - nu) Kr (eqs. 2-6, the plane
    law the calibration tests check to 0.5 %): here to 1e-4, the geometric non-linearity of a
    strain of 1e-6 being far below that; every interior cell the same value, at every cell size
    (the half-link-per-end rule does not depend on where the grid cuts the lattice)."""
    exx, eyy, nu, Kr = 0.5e-6, -2e-6, 0.2, 1000.0
    scene, p0, xr, yr = _strained([[exx, 0.0], [0.0, eyy]], nu=nu)
    E = math.sqrt(3.0) * (1.0 - nu) * Kr
    syy = E / (1.0 - nu * nu) * (eyy + nu * exx)
    sxx = E / (1.0 - nu * nu) * (exx + nu * eyy)
    for cells in ((12, 14), (6, 7), (3, 4)):
        vs = ml.record.VirialStress(label="g", x_range=xr, y_range=yr, cells_x=cells[0], cells_y=cells[1])
        scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), vs]
        scene.run(1)
        P = scene.published()
        inner = (slice(1, -1), slice(1, -1))
        s1 = _cells(P, "g", *cells, "s1")[inner]
        yy = _cells(P, "g", *cells, "yy")[inner]
        xx = _cells(P, "g", *cells, "xx")[inner]
        assert np.allclose(yy, syy, rtol=1e-4, atol=0), cells
        assert np.allclose(xx, sxx, rtol=1e-4, atol=0), cells
        assert np.allclose(s1, -syy, rtol=1e-4, atol=0), cells  # the axis of most compression is y
        assert np.ptp(s1) <= 1e-7 * abs(syy)  # round-off: positions ~ 100 carry displacements ~ 1e-4


def test_cells_add_up_to_the_sample_and_s1_is_the_principal_stress():
    """Sum over the cells of (stress x bodies' area) = the virial of all links (the whole-sample
    stress x its area), component by component, to round-off; s1 is the most compressive
    eigenvalue of (xx, xy; xy, yy)."""
    scene, p0, xr, yr = _strained([[0.0, 0.0], [0.0, 0.0]])
    xr, yr = (xr[0] - 1.0, xr[1] + 1.0), (yr[0] - 1.0, yr[1] + 1.0)  # every perturbed body inside
    rng = np.random.default_rng(3)
    scene.bodies.pos[:] += rng.uniform(-0.02, 0.02, scene.bodies.pos.shape)
    scene.bodies.theta[:] = rng.uniform(-0.01, 0.01, len(scene.bodies))
    nx, ny = 5, 7
    vs = ml.record.VirialStress(label="g", x_range=xr, y_range=yr, cells_x=nx, cells_y=ny)
    whole = ml.record.VirialStress()  # every link, area = the bodies' lattice cells
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), vs, whole]
    scene.run(1)
    P = scene.published()
    pos = scene.bodies.pos
    ix = np.minimum((pos[:, 0] - xr[0]) // ((xr[1] - xr[0]) / nx), nx - 1).astype(int)
    iy = np.minimum((pos[:, 1] - yr[0]) // ((yr[1] - yr[0]) / ny), ny - 1).astype(int)
    area = np.zeros((ny, nx))
    np.add.at(area, (iy, ix), 2.0 * math.sqrt(3.0) * scene.bodies.radius ** 2)
    total_area = area.sum()
    for comp in ("xx", "yy", "xy"):
        c = _cells(P, "g", nx, ny, comp)
        ref = P["stress." + comp] * total_area
        assert (c * area).sum() == pytest.approx(ref, rel=1e-10, abs=1e-12 * np.abs(c * area).sum())
    xx, yy, xy = (_cells(P, "g", nx, ny, k) for k in ("xx", "yy", "xy"))
    for a, b, d, s1 in zip(xx.ravel(), yy.ravel(), xy.ravel(), _cells(P, "g", nx, ny, "s1").ravel()):
        assert s1 == pytest.approx(-np.linalg.eigvalsh([[a, d], [d, b]]).min(), rel=1e-12, abs=1e-12)


def test_a_label_keeps_instances_apart_and_bad_grids_raise():
    scene, p0, xr, yr = _strained([[0.0, 0.0], [0.0, -1e-4]], nx=8, ny=9)
    a = ml.record.VirialStress(label="left", x_range=(xr[0], 0.5 * sum(xr)), y_range=yr)
    b = ml.record.VirialStress()
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), a, b]
    scene.run(1)
    P = scene.published()
    assert "left.axial" in P and "stress.axial" in P and P["left.axial"] != P["stress.axial"]
    for kw, what in ((dict(cells_x=3), "both"), (dict(cells_x=3, cells_y=2), "region"),
                     (dict(cells_x=400, cells_y=400, x_range=xr, y_range=yr), "100000")):
        scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), ml.record.VirialStress(**kw)]
        with pytest.raises(ml.ParameterError, match=what):
            scene.run(1)
    with pytest.raises(ml.ParameterError, match="cells_x"):
        ml.record.VirialStress(cells_x=-1)


def test_an_empty_cell_reads_nan():
    scene, p0, xr, yr = _strained([[0.0, 0.0], [0.0, -1e-4]], nx=8, ny=9)
    wide = (xr[0], xr[1] + 10 * (xr[1] - xr[0]))  # the right cells hold no body
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(),
                     ml.record.VirialStress(label="g", x_range=wide, y_range=yr, cells_x=11, cells_y=1)]
    scene.run(1)
    P = scene.published()
    assert np.isfinite(P["g.cell_0_0.s1"]) and P["g.cell_0_0.s1"] > 0
    assert math.isnan(P["g.cell_10_0.s1"])


def _synthetic_local(drop_at, drop=0.05, n_cells=4, t_end=100.0, noise=0.002, seed=0):
    """A local-stress series of n_cells cells (one row of cells), every 0.1, k = 1 + noise,
    whose cell 1 steps down by `drop` at each time of drop_at; the sample's stress ramps."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.1, t_end, 0.1)
    sig = 0.2 * t
    k = 1.0 + noise * rng.standard_normal((n_cells, t.size))
    for t0 in drop_at:
        k[1, t > t0 + 0.05] *= 1.0 - drop
    ser = {"time": t, "stress.axial": sig}
    for c in range(n_cells):
        ser["g.cell_%d_0.s1" % c] = k[c] * sig
    return {"label": "g", "series": ser, "x_edges": np.arange(n_cells + 1, dtype=float), "y_edges": np.array([0.0, 1.0]),
            "cells_x": n_cells, "cells_y": 1}


def test_local_stress_drops_recover_a_known_drop_and_the_null_does_not():
    """Earthquakes in cell 1 at the times the cell's k steps down by 5 % read a drop of 5 %
    (to the noise, 0.2 % per record, averaged over 10 records: tolerance 0.5 %); the same events
    placed in cell 2, which never drops, read about 0; the null windows of cell 1 (random times
    within 5 of each event) see drops only when they straddle another one; drop_significance
    puts all of cell 1's drops above the null's 90th percentile."""
    times = np.arange(15.0, 90.0, 7.0)
    local = _synthetic_local(times)
    cat = {"start_time": times + 0.02, "end_time": times + 0.08, "x": np.full(times.size, 1.5),
           "y": np.full(times.size, 0.5)}
    r = ml.seismic.local_stress_drops(cat, local, window=1.0, t_range=(10.0, 95.0), null_draws=50, seed=1)
    assert np.all(r["cell"] == 1)
    assert np.allclose(r["drop"], 0.05, atol=0.005)
    q = ml.seismic.drop_significance(r["drop"], r["null"])
    assert q["n"] == times.size and q["above"] == 1.0 and q["p"] < 1e-9
    assert abs(q["null_median"]) < 0.005
    # the other cells never drop: all of cell 1's drops lie above their 90th percentile too
    assert np.all(np.abs(r["null_cells"]) < 0.005)
    qc = ml.seismic.drop_significance(r["drop"], r["null_cells"])
    assert qc["above"] == 1.0 and abs(qc["null_median"]) < 0.005
    other = dict(cat, x=np.full(times.size, 2.5))
    r2 = ml.seismic.local_stress_drops(other, local, window=1.0, t_range=(10.0, 95.0), seed=1)
    assert np.all(r2["cell"] == 2) and np.all(np.abs(r2["drop"]) < 0.005)
    q2 = ml.seismic.drop_significance(r2["drop"], r2["null"])
    assert q2["above"] < 0.5


def test_local_stress_drops_leave_unmeasurable_events_nan_and_refuse_bad_input():
    local = _synthetic_local([50.0])
    cat = {"start_time": np.array([5.0, 50.0, 99.5, 50.0]), "end_time": np.array([5.1, 50.1, 99.6, 50.1]),
           "x": np.array([1.5, 1.5, 1.5, 7.0]), "y": np.array([0.5, 0.5, 0.5, 0.5])}
    r = ml.seismic.local_stress_drops(cat, local, window=1.0, t_range=(10.0, 95.0))
    assert r["cell"].tolist() == [1, 1, 1, -1]
    assert np.isnan(r["drop"][0]) and np.isnan(r["drop"][2]) and np.isnan(r["drop"][3])
    assert r["drop"][1] == pytest.approx(0.05, abs=0.005)
    for kw, name in ((dict(window=0.0), "window"), (dict(null_span=-1.0), "null_span"),
                     (dict(null_draws=0), "null_draws"), (dict(null_draws=2.5), "null_draws")):
        with pytest.raises(ml.ParameterError, match=name):
            ml.seismic.local_stress_drops(cat, local, **kw)
    with pytest.raises(ml.ParameterError, match="no column"):
        ml.seismic.local_stress_drops(cat, dict(local, label="other"))


def test_drop_significance_binomial_tail():
    """k of n above the null's 90th percentile: the p-value is the binomial tail P[X >= k],
    X ~ B(n, 0.1), here against the sum written out."""
    null = np.linspace(0.0, 1.0, 1001)  # its 90th percentile is 0.9
    drops = np.array([0.95, 0.99, 0.5, 0.2, 0.1, 0.3, 0.4, 0.6, 0.7, 0.8])  # 2 of 10 above 0.9
    q = ml.seismic.drop_significance(drops, null)
    expect = sum(math.comb(10, j) * 0.1 ** j * 0.9 ** (10 - j) for j in range(2, 11))
    assert q["n"] == 10 and q["above"] == pytest.approx(0.2) and q["null_q"] == pytest.approx(0.9)
    assert q["p"] == pytest.approx(expect, rel=1e-12)
    assert math.isnan(ml.seismic.drop_significance([], null)["median"])


def test_seismicity_run_local_stresses_are_outputs_only(tmp_path, single_thread):
    """The local stresses change nothing of the run: the catalog, the micro-event log and the
    time series are the same files with or without them; read_local_stress gives back the grid
    and series the run returned; and the grid covers every body."""
    kw = dict(nx=12, ny=25, seed=2, t_max=8.0, vtk_every=0)
    a = ex.seismicity_run(str(tmp_path / "a"), **kw)
    b = ex.seismicity_run(str(tmp_path / "b"), local_cell_r0=[3.0, 6.0], **kw)
    for f in ("seismicity_catalog.csv", "seismicity_micro.csv", "seismicity.csv"):
        assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes(), f
    assert "local" not in a and [g["side_r0"] for g in b["local"]] == [3.0, 6.0]
    g = b["local"][0]
    back = ex.read_local_stress(str(tmp_path / "b"), "seismicity", 3.0)
    assert back["cells_x"] == g["cells_x"] and np.array_equal(back["x_edges"], g["x_edges"])
    S, sig = ml.seismic.local_stress_cells(back)
    assert S.shape == (g["cells_x"] * g["cells_y"], len(back["series"]["time"])) and np.all(np.isfinite(S))
    with pytest.raises(ml.ParameterError, match="local_cell_r0"):
        ex.seismicity_run(str(tmp_path / "c"), local_cell_r0=-1.0, **kw)
    with pytest.raises(ml.ParameterError, match="no local stresses"):
        ex.read_local_stress(str(tmp_path / "b"), "seismicity", 4.0)


def test_a_link_between_two_cells_gives_half_to_each():
    """One stretched bond whose bodies lie in two cells: each cell holds half of its virial over
    its one body's lattice cell, so both read the same tension (a rule that gave the whole link
    to one end would read twice that in one cell and nothing in the other)."""
    scene = ml.Scene(dt=1e-9)
    i = scene.bodies.add(pos=(0.0, 0.0), mass=1.0, radius=2.0)
    j = scene.bodies.add(pos=(4.0, 0.0), mass=1.0, radius=2.0)
    scene.interactions.bond(i, j, Kr=1000.0, Ks=300.0, Km=10.0)
    pos = scene.bodies.pos
    pos[1, 0] += 0.01  # stretch: tension Kr * 0.01 = 10
    mid = 0.5 * (pos[0, 0] + pos[1, 0])
    xr, yr = (pos[0, 0] - 2.0, 2 * mid - pos[0, 0] + 2.0), (pos[0, 1] - 2.0, pos[0, 1] + 2.0)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(),
                     ml.record.VirialStress(label="g", x_range=xr, y_range=yr, cells_x=2, cells_y=1)]
    scene.run(1)
    P = scene.published()
    a_body = 2.0 * math.sqrt(3.0) * scene.bodies.radius[0] ** 2
    expect = 0.5 * 1000.0 * 0.01 * (pos[1, 0] - pos[0, 0]) / a_body  # half of f d over one body's cell
    assert P["g.cell_0_0.xx"] == pytest.approx(expect, rel=1e-6)
    assert P["g.cell_1_0.xx"] == pytest.approx(expect, rel=1e-6)


def _script(name, out, *args):
    import os
    import subprocess
    import sys
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    r = subprocess.run([sys.executable, "-m", "mesolith", "run", os.path.join(root, "scripts", name), "--out",
                        str(out)] + list(args), capture_output=True, text=True, timeout=300,
                       env=dict(os.environ, OMP_NUM_THREADS="1"))
    assert r.returncode == 0, r.stderr
    return r


def test_the_scripts_write_the_local_stress_drops(tmp_path):
    """scripts/local_stress_drops.py and seismicity.py on a 12 x 25 sample (a few seconds):
    the figures, and summary.json's numbers, which are drop_significance's of the runs' files
    read back (the same seed gives the same null)."""
    import json
    out = tmp_path / "lsd"
    _script("local_stress_drops.py", out, "--nx", "12", "--ny", "25", "--seeds", "1", "2", "--sides", "3",
            "--windows", "1", "--show-side", "3", "--show-window", "1", "--m-min", "-1")
    s = json.loads((out / "summary.json").read_text())
    assert (out / "local_mt.png").stat().st_size > 0 and (out / "stack.png").stat().st_size > 0
    (row,) = s["table"]
    assert row["side_r0"] == 3.0 and row["window"] == 1.0 and len(row["above_per_seed"]) == 2
    # seed 1 again from its files
    rd = out / "runs" / "seed_1"
    cat = ml.seismic.read_catalog(str(rd / "seismicity_catalog.csv"))
    grid = ex.read_local_stress(str(rd), "seismicity", 3.0)
    t_peak = s["runs"][0]["t_peak"]
    with np.errstate(divide="ignore"):
        M = 2.0 / 3.0 * np.log10(np.maximum(cat["energy"], 0.0) / ex.E_UNIT)
    pre = (cat["start_time"] >= 10.0) & (cat["end_time"] < t_peak) & (M >= -1.0)
    r = ml.seismic.local_stress_drops(cat, grid, window=1.0, t_range=(10.0, t_peak), seed=1)
    q = ml.seismic.drop_significance(r["drop"][pre], r["null"][pre])
    assert q["n"] == row["n_per_seed"][0] and q["above"] == pytest.approx(row["above_per_seed"][0], rel=1e-12)
    seis = tmp_path / "seis"
    _script("seismicity.py", seis, "--nx", "12", "--ny", "25", "--vtk-every", "0", "--local-cell", "3")
    run = json.loads((seis / "summary.json").read_text())["runs"][0]
    assert (seis / "local_mt.png").stat().st_size > 0
    assert set(run["local_stress_drops"]["M_unit_ge"]) == {"-1", "-0.5", "0"}
