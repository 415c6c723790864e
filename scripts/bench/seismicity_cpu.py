"""CPU seconds (process time, one OpenMP thread) of one run of the seismicity model of
doc/seismicity.md (experiments.seismicity_run: 50 x 101, faults, Weibull strengths, pairwise
viscosity, friction, collider, catalog; seed 1) and each engine's seconds; one JSON line.
For side-by-side comparisons of builds (alternate A B A B, medians):

    MESOLITH_BUILD_DIR=B/build PYTHONPATH=B/py /usr/bin/python3 scripts/bench/seismicity_cpu.py OUTDIR
"""
import json
import os
import sys
import time

os.environ["OMP_NUM_THREADS"] = "1"
import mesolith.experiments as ex  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else "out/seismicity_cpu"
t0 = time.process_time()
r = ex.seismicity_run(out, nx=50, ny=101, seed=1)
cpu = time.process_time() - t0
s = r["scene"]
print(json.dumps({"cpu_s": cpu, "steps": s.step, "earthquakes": len(r["catalog"]["energy"]),
                  "engines": {e["label"]: round(e["seconds"], 3) for e in s.timing()}}))
