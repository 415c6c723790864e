"""Cost of a checkpoint: file size, save and load time for lattices L(nx, ny) of bonds.

    MESOLITH_BUILD_DIR=build PYTHONPATH=py /usr/bin/python3 scripts/bench/checkpoint.py --sizes 25x51 200x400 700x1400

Prints one line per size and, as the last line, a JSON list (medians of --reps saves and loads).
"""
import argparse
import json
import os
import tempfile
import time

import numpy as np

import mesolith as ml


def measure(nx, ny, reps, folder):
    s = ml.Scene(dt=0.01)
    ml.lattice.triangular(s, nx=nx, ny=ny, r0=4.0, Kr=1000.0, nu=0.2, eps_m=0.0075)
    s.engines = [ml.integrate.Verlet(), ml.bond.Linear()]
    s.run(steps=2)
    path = os.path.join(folder, "bench_checkpoint.npz")
    saves, loads = [], []
    for _ in range(reps):
        t = time.perf_counter()
        s.save(path)
        saves.append(time.perf_counter() - t)
        t = time.perf_counter()
        b = ml.Scene.load(path)
        loads.append(time.perf_counter() - t)
        del b
    size = os.path.getsize(path)
    os.remove(path)
    n = len(s.bodies)
    return {"nx": nx, "ny": ny, "particles": n, "links": len(s.interactions), "bytes": size,
            "bytes_per_particle": size / n, "save_s": float(np.median(saves)), "load_s": float(np.median(loads))}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", nargs="+", default=["25x51", "200x400"], help="lattices as NXxNY")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--folder", default=tempfile.gettempdir(), help="where the checkpoints are written")
    a = ap.parse_args()
    out = []
    for size in a.sizes:
        nx, ny = (int(v) for v in size.lower().split("x"))
        r = measure(nx, ny, a.reps, a.folder)
        print("L(%d,%d): %d particles, %.1f MB (%.0f B/particle), save %.3f s, load %.3f s"
              % (nx, ny, r["particles"], r["bytes"] / 1e6, r["bytes_per_particle"], r["save_s"], r["load_s"]))
        out.append(r)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
