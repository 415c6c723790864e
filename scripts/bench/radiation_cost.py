"""What record.Catalog's radiated energy costs: process CPU of one seismicity run
(experiments.seismicity_run, 50 x 101, seed 1 by default) without and with radiation_radius,
alternately, --pairs times; prints both lists, the median ratio, and the catalog's own seconds
(scene.timing) with the option. One OpenMP thread.

    MESOLITH_BUILD_DIR=build /usr/bin/python3 scripts/bench/radiation_cost.py [--pairs 3] [--radius 5]
"""
import argparse
import os
import statistics
import sys
import tempfile
import time

p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
p.add_argument("--pairs", type=int, default=3)
p.add_argument("--radius", type=float, default=5.0, help="radiation_radius, in r0")
p.add_argument("--coda", type=int, default=30)
p.add_argument("--nx", type=int, default=50)
p.add_argument("--ny", type=int, default=101)
p.add_argument("--seed", type=int, default=1)
args = p.parse_args()
os.environ["OMP_NUM_THREADS"] = "1"
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "py"))
import mesolith.experiments as ex  # noqa: E402

cpu = {0.0: [], args.radius: []}
catalog = []
with tempfile.TemporaryDirectory() as d:
    for _ in range(args.pairs):
        for R in (0.0, args.radius):
            t = time.process_time()
            r = ex.seismicity_run(d, "s", nx=args.nx, ny=args.ny, seed=args.seed, radiation_r0=R,
                                  radiation_coda=args.coda)
            cpu[R].append(time.process_time() - t)
            if R:
                catalog.append({e["label"]: e["seconds"] for e in r["scene"].timing()}["record.Catalog"])
print("process CPU without: %s s" % ", ".join("%.2f" % x for x in cpu[0.0]))
print("process CPU with radiation_radius %g r0, coda %d: %s s" % (args.radius, args.coda,
                                                                   ", ".join("%.2f" % x for x in cpu[args.radius])))
print("median ratio %.2f; record.Catalog with it: %s s" % (statistics.median(cpu[args.radius]) /
                                                          statistics.median(cpu[0.0]),
                                                          ", ".join("%.2f" % x for x in catalog)))
