"""Smoke runs of the benchmark scripts (scripts/bench/): they run, and print or write what
doc/performance.md and the issue's interface promise. Not timed: speed goals are measured by
`scripts/bench/compare.py` on a quiet machine, never here."""
import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BENCH = os.path.join(ROOT, "scripts", "bench")
KEYS = ("particles", "steps", "threads", "particle_steps_per_s", "peak_rss_bytes")


def _env(tmp_path):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.path.join(ROOT, "py")
    env["ANCHOR_LOCK"] = str(tmp_path / "bench.lock")  # not the machine's shared lock
    return env


@pytest.mark.parametrize("case", ["throughput", "fracture"])
def test_lattice_prints_one_json_line_with_the_promised_keys(tmp_path, case):
    r = subprocess.run([sys.executable, os.path.join(BENCH, "lattice.py"), "--nx", "10", "--ny", "21", "--steps",
                        "30", "--warmup", "5", "--threads", "1", "--case", case],
                       capture_output=True, text=True, env=_env(tmp_path), timeout=120)
    assert r.returncode == 0, r.stderr
    last = json.loads(r.stdout.strip().splitlines()[-1])
    for k in KEYS:
        assert k in last, k
    assert last["particles"] == 10 * 21  # L(nx, ny): nx particles in every row (SCENE.md)
    assert last["threads"] == 1 and last["case"] == case
    assert 0 < last["steps"] <= 30
    assert last["particle_steps_per_s"] > 0 and last["peak_rss_bytes"] > 0


def test_compare_writes_its_report_json_and_plot(tmp_path):
    """compare.py with the peers left out and the steps scaled down: the report, the JSON of
    every run and the figure are written (the full run is `scripts/bench/compare.py`)."""
    out = tmp_path
    cmd = [sys.executable, os.path.join(BENCH, "compare.py"), "--skip", "yade", "esys", "lammps", "--reps", "1",
           "--no-big", "--steps-scale", "0.001", "--idle-wait", "0", "--wait-budget", "0",
           "--json", str(out / "c.json"), "--threads-json", str(out / "absent.json"),
           "--md", str(out / "p.md"), "--png", str(out / "p.png")]
    r = subprocess.run(cmd, capture_output=True, text=True, env=_env(tmp_path), timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    data = json.loads((out / "c.json").read_text())
    variants = {(x["variant"], x["size"], x["case"]) for x in data["runs"]}
    assert ("mesolith-1t", "S", "throughput") in variants
    assert ("mesolith-1t", "M", "throughput") in variants
    assert any(v[2] == "fracture" for v in variants)
    for x in data["runs"]:
        assert x["rc"] == 0 and x["particle_steps_per_s"] > 0
    md = (out / "p.md").read_text()
    assert md.startswith("# Performance") and "particle-steps" in md
    assert (out / "p.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
