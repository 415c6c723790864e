"""Outputs: the uniaxial script's VTK frames read back with VTK's own reader, its CSV and
summary; the engine reference in doc/ is the one generated from the declarations."""
import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import mesolith as ml
from mesolith.docgen import engine_reference

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# The paper's sample as scripts/uniaxial.py builds it (rows="outset", mesolith.experiments): 26
# rows of 25 (the even ones, the loaded top and bottom among them) and 25 rows of 26; bonds: 24
# or 25 along each row, and 2 x 25 between each of the 50 pairs of adjacent rows.
N_BODIES = 26 * 25 + 25 * 26
N_BONDS = 26 * 24 + 25 * 25 + 50 * 2 * 25


@pytest.fixture(scope="module")
def uniaxial_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("uniaxial")
    env = dict(os.environ)
    r = subprocess.run([sys.executable, "-m", "mesolith", "run", os.path.join(ROOT, "scripts", "uniaxial.py"),
                        "--out", str(out), "--t-end", "10", "--vtk-every", "250"],
                       capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    return out


def test_uniaxial_vtk_frames_read_back(uniaxial_run):
    vtk = pytest.importorskip("vtkmodules.vtkIOXML")
    from vtkmodules.util.numpy_support import vtk_to_numpy
    d = uniaxial_run / "vtk"
    pvd = ET.parse(d / "uniaxial.pvd").getroot()
    sets = pvd.find("Collection").findall("DataSet")
    assert len(sets) == 2 * 4  # steps 250, 500, 750, 1000; two parts each
    times = sorted({float(s.get("timestep")) for s in sets})
    assert times == pytest.approx([2.5, 5.0, 7.5, 10.0], rel=1e-12)
    for s in sets:
        reader = vtk.vtkXMLPolyDataReader()
        reader.SetFileName(str(d / s.get("file")))
        reader.Update()
        poly = reader.GetOutput()
        assert poly.GetNumberOfPoints() == N_BODIES
        if s.get("part") == "0":
            pd = poly.GetPointData()
            for name, comps in (("id", 1), ("radius", 1), ("velocity", 3), ("theta", 1), ("omega", 1),
                                ("force", 3), ("mass", 1), ("torque", 1)):
                arr = pd.GetArray(name)
                assert arr is not None, name
                assert arr.GetNumberOfComponents() == comps
                assert arr.GetNumberOfTuples() == N_BODIES
            assert np.allclose(vtk_to_numpy(pd.GetArray("radius")), 2.0)
            assert np.array_equal(vtk_to_numpy(pd.GetArray("id")), np.arange(N_BODIES))
        else:
            assert poly.GetNumberOfLines() == N_BONDS  # all bonds intact
            cd = poly.GetCellData()
            for name in ("id", "state", "Fr", "Fs", "M", "dr", "ds", "dtheta"):
                assert cd.GetArray(name) is not None, name
                assert cd.GetArray(name).GetNumberOfTuples() == poly.GetNumberOfLines()
            assert np.all(vtk_to_numpy(cd.GetArray("state")) == 0)
            # Compression: the vertical-ish bonds are compressed on average.
            assert vtk_to_numpy(cd.GetArray("Fr")).mean() < 0


def test_uniaxial_csv_png_and_summary(uniaxial_run):
    from mesolith.plot import read_csv
    data = read_csv(str(uniaxial_run / "stress_strain.csv"))
    assert len(data["time"]) == 100  # every 10 steps up to step 1000
    assert data["axial.stress"][-1] == pytest.approx(0.2 * 10.0, rel=1e-12)
    assert np.all(np.diff(data["time"]) > 0)
    assert data["strain.axial"][-1] < 0 < data["strain.lateral"][-1]  # shortens, widens
    for png in ("stress_strain.png", "lattice.png"):
        with open(uniaxial_run / png, "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    summary = json.loads((uniaxial_run / "summary.json").read_text())
    run = summary["runs"][0]
    for key in ("peak_axial_stress", "axial_strain_at_peak", "bonds_broken_tension", "bonds_broken_shear", "steps",
                "wall_seconds"):
        assert key in run
    assert run["bonds_broken_tension"] == run["bonds_broken_shear"] == 0  # sigma = 2 is far below failure
    assert run["steps"] == 1000 and run["stop"] == "t_max"
    # The energy books close: (kinetic + strain - work) / work at round-off level.
    assert abs(summary["energy_balance_error"]) < 1e-6


def test_engine_reference_is_generated_from_declarations():
    with open(os.path.join(ROOT, "doc", "engines.md")) as f:
        on_disk = f.read()
    assert on_disk == engine_reference(), "doc/engines.md is stale: run ./dev doc"
    for name in ml.engine_names():
        assert "## " + name in on_disk
