"""scripts/b_value_study.py --reuse takes the runs already in <out>/runs only when they were made
with the options asked: it refuses runs made with other friction options, another hold_vt or
another slip energy (the run records of seismicity_run carry them; experiments.friction_record)."""
import os
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "b_value_study.py")
# two small runs (10 x 21, faults 2-4 r0): about a second each
SMALL = ["--nx", "10", "--ny", "21", "--lmax", "4", "--seeds", "1", "--densities", "0.004", "0.008", "--series", "c",
         "--boot", "5", "--t-end", "60"]


def _run(out, *extra):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.path.join(ROOT, "py")
    env["MESOLITH_OUT"] = str(out)
    env.setdefault("MESOLITH_BUILD_DIR", os.path.join(ROOT, "build"))
    env["MPLBACKEND"] = "Agg"
    return subprocess.run(["/usr/bin/python3", SCRIPT] + SMALL + list(extra), capture_output=True, text=True, env=env,
                          timeout=300, cwd=ROOT)


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """The runs, made with the default options."""
    out = tmp_path_factory.mktemp("bvs")
    r = _run(out)
    assert r.returncode == 0, r.stdout + r.stderr
    assert len([f for f in os.listdir(out / "runs") if f.endswith("_run.json")]) == 2
    return out


def test_reuse_takes_runs_made_with_the_same_options(made):
    before = {f: os.path.getmtime(made / "runs" / f) for f in os.listdir(made / "runs")}
    r = _run(made, "--reuse")
    assert r.returncode == 0, r.stdout + r.stderr
    assert {f: os.path.getmtime(made / "runs" / f) for f in os.listdir(made / "runs")} == before  # not rerun


@pytest.mark.parametrize("extra, says", [
    (["--relock-steps", "3"], "friction options"),
    (["--relock-vt", "0.01"], "friction options"),
    (["--d-c", "0.005"], "friction options"),
    (["--anchor-on-lock", "sliding_force"], "friction options"),
    (["--relock", "cone"], "friction options"),
    (["--hold-vt", "0.03"], "hold_vt"),
    (["--slip-energy", "onset"], "slip energy"),
    (["--radiation", "5"], "radiated energy with radius"),
    (["--energy", "radiated"], "--radiation R > 0"),
])
def test_reuse_refuses_runs_made_with_other_options(made, extra, says):
    r = _run(made, "--reuse", *extra)
    assert r.returncode != 0
    assert any(w in r.stderr for w in ("RuntimeError", "ParameterError", "error:")) and says in r.stderr, r.stderr[-2000:]


def test_breaks_only_fits_the_catalog_of_the_bond_breaks(made):
    """--breaks-only: each run's catalog rebuilt from its micro-event log without the slips
    (seismic.rejoin slips=False), the same earthquakes as rejoin gives directly; fewer than with
    the slips, which these runs have."""
    import json

    import numpy as np

    import mesolith as ml

    def events(extra):
        r = _run(made, "--reuse", *extra)
        assert r.returncode == 0, r.stdout + r.stderr
        with open(made / "summary.json") as f:
            return {run["name"]: run for run in json.load(f)["runs"]}

    default, breaks = events([]), events(["--breaks-only"])
    assert set(default) == set(breaks) and len(breaks) == 2
    for name, run in breaks.items():
        assert run["catalog"] == "bond breaks only, rejoined from the micro-event log"
        micro = ml.seismic.read_catalog(str(made / "runs" / (name + "_micro.csv")))
        assert np.any(np.asarray(micro["mechanism"]) == "slip")
        cat = ml.seismic.rejoin(micro, gap=3, distance=1.5 * 4.0, slips=False)
        assert run["n_events"] == int(np.count_nonzero(cat["energy"] > 0))
        assert run["n_events"] < default[name]["n_events"]


def test_breaks_only_and_another_rebuilt_catalog_is_refused(made):
    r = _run(made, "--reuse", "--breaks-only", "--no-slip-hold")
    assert r.returncode != 0 and "give one" in r.stderr, r.stderr[-2000:]


def test_reuse_rebuilds_another_hold_vt_from_runs_made_with_the_vt_log(tmp_path):
    """Runs made with --vt-log carry record.Catalog's checks of the sliding contacts, so --reuse
    --hold-vt h fits the catalog of hold_vt h rebuilt from them (seismic.rejoin with vt_log): the
    same earthquakes and b values as runs made with --hold-vt h directly (the catalog does not
    change the simulation); relock 3, so that the slip episodes last."""
    import json

    def summary(out):
        with open(out / "summary.json") as f:
            return {run["name"]: run for run in json.load(f)["runs"]}

    logged, direct = tmp_path / "logged", tmp_path / "direct"
    r = _run(logged, "--relock-steps", "3", "--vt-log")
    assert r.returncode == 0, r.stdout + r.stderr
    r = _run(direct, "--relock-steps", "3", "--hold-vt", "0.03")
    assert r.returncode == 0, r.stdout + r.stderr
    r = _run(logged, "--relock-steps", "3", "--reuse", "--hold-vt", "0.03")
    assert r.returncode == 0, r.stdout + r.stderr
    a, b = summary(logged), summary(direct)
    assert set(a) == set(b) and len(a) == 2
    for name in a:
        assert a[name]["catalog"] == "hold_vt 0.03, rebuilt from the slip checks (vt log)"
        assert a[name]["n_events"] == b[name]["n_events"], name
        for est in b[name]["b"]:
            x, y = a[name]["b"][est], b[name]["b"][est]
            assert (x is None) == (y is None), (name, est)
            if x is not None:
                assert x["b"] == pytest.approx(y["b"], rel=1e-9), (name, est)
    # without the log, the refusal names it
    r = _run(direct, "--relock-steps", "3", "--reuse", "--hold-vt", "0.3")
    assert r.returncode != 0 and "--vt-log" in r.stderr, r.stderr[-2000:]


def test_energy_radiated_fits_the_radiated_energies_of_runs_made_with_the_radiation(tmp_path):
    """--radiation 5 books the radiated energy (the catalog's column); --reuse --energy radiated then
    fits magnitudes of it, M = 2/3 log10(E_radiated / E_unit): the per-run earthquake counts are
    those of the radiated column's positive entries."""
    import json
    import numpy as np
    import mesolith as ml
    r = _run(tmp_path, "--radiation", "5")
    assert r.returncode == 0, r.stdout + r.stderr
    r = _run(tmp_path, "--reuse", "--radiation", "5", "--energy", "radiated")
    assert r.returncode == 0, r.stdout + r.stderr
    with open(tmp_path / "summary.json") as f:
        runs = json.load(f)["runs"]
    for run in runs:
        cat = ml.seismic.read_catalog(str(tmp_path / "runs" / (run["name"] + "_catalog.csv")))
        assert run["n_events"] == int(np.sum(cat["radiated"] > 0))
        assert run["radiated"] + run["radiated_background"] == pytest.approx(run["damped"], rel=1e-12)
    # --mechanisms with it: the earthquakes above mc are counted on the radiated magnitudes
    r = _run(tmp_path, "--reuse", "--radiation", "5", "--energy", "radiated", "--mechanisms")
    assert r.returncode == 0, r.stdout + r.stderr
    with open(tmp_path / "summary.json") as f:
        runs = json.load(f)["runs"]
    for run in runs:
        cat = ml.seismic.read_catalog(str(tmp_path / "runs" / (run["name"] + "_catalog.csv")))
        E = cat["radiated"]
        M = 2.0 / 3.0 * np.log10(E[E > 0] / (0.5 * 1000.0 * (4.0 * 0.0075) ** 2))
        assert run["mechanism"]["n_above_mc"] == int(np.sum(M >= run["mechanism"]["mc"]))
