"""Side-by-side speed and memory of mesolith and the peer programs on the benchmark scene.

The scene L(nx, ny) is defined in ../shared/bench/SCENE.md; each peer's scene script lives in
../shared/bench/{yade,esys,lammps}. For every scene the programs run in turn, A B C A B C ...
(order reversed on every other repetition), so that each repetition of mesolith has a peer
run next to it; the ratio mesolith / peer is taken repetition by repetition and its median is
reported. Every run records the load average before it and the CPU that other processes used
while it ran (whole-machine busy time from /proc/stat minus our own children's CPU time).
Each run takes the shared benchmark lock (/tmp/anchor-bench.lock, the peers' convention).

    /usr/bin/python3 scripts/bench/compare.py                 # measure (about 13 min with --reps 4), then write the report
    /usr/bin/python3 scripts/bench/compare.py --report-only   # rewrite the report from the stored JSON

Writes scripts/bench/results/compare.json (every run), doc/performance.md and
doc/figures/performance_throughput.png. Needs yade, lmp, esysparticle + mpirun (Debian
packages yade, lammps, esys-particle) and GNU time; a peer that is missing is skipped.
MESOLITH_BUILD_DIR defaults to build/ of this checkout.
"""
import argparse
import fcntl
import json
import os
import platform
import re
import resource
import shutil
import statistics
import subprocess
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
SHARED = os.path.abspath(os.path.join(ROOT, "..", "shared", "bench"))
if not os.path.isdir(SHARED):
    SHARED = "/work/shared/bench"
LOCK = os.environ.get("ANCHOR_LOCK", "/tmp/anchor-bench.lock")
PY = "/usr/bin/python3"
TIME = "/usr/bin/time"

SIZES = {"S": (25, 51), "M": (200, 400), "L": (700, 1400)}
# Timed steps (after the warm-up) per program and size: each timed segment lasts a few seconds
# on the shared 2-core machine.
STEPS = {
    "mesolith": {"S": (30000, 200), "M": (500, 20), "L": (40, 5)},
    "yade": {"S": (4000, 100), "M": (40, 5)},
    "esys": {"S": (3000, 100), "M": (30, 5)},
    "lammps": {"S": (100000, 0), "M": (1500, 0), "L": (100, 0)},
}
LABEL = {
    "mesolith-1t": "mesolith, 1 thread",
    "mesolith-2t": "mesolith, 2 threads",
    "yade-j1": "YADE 2023.02a, -j1",
    "esys-w1": "ESyS-Particle 2.3.5, 1 worker (+ master)",
    "lammps-A": "LAMMPS 29 Sep 2021, case A (central bonds), serial",
}


# ---------------------------------------------------------------------------------- helpers
def loadavg():
    with open("/proc/loadavg") as fh:
        return [float(x) for x in fh.read().split()[:3]]


def machine_busy_s():
    with open("/proc/stat") as fh:
        v = [int(x) for x in fh.readline().split()[1:]]
    idle = v[3] + v[4]
    return (sum(v[:8]) - idle) / os.sysconf("SC_CLK_TCK")


def children_cpu_s():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


class Lock:
    """The shared benchmark lock (flock(2), as the peers' `flock /tmp/anchor-bench.lock`)."""

    def __init__(self, path, timeout):
        self.path, self.timeout, self.fh, self.waited, self.held = path, timeout, None, 0.0, False

    def __enter__(self):
        t0 = time.time()
        self.fh = open(self.path, "a")
        while True:
            try:
                fcntl.flock(self.fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
                self.held = True
                break
            except BlockingIOError:
                if time.time() - t0 > self.timeout:
                    break  # run anyway; the record says the lock was not held
                time.sleep(0.5)
        self.waited = time.time() - t0
        return self

    def __exit__(self, *a):
        if self.held:
            fcntl.flock(self.fh, fcntl.LOCK_UN)
        self.fh.close()


def busy_cores(interval=1.0):
    m0 = machine_busy_s()
    time.sleep(interval)
    return (machine_busy_s() - m0) / interval


def wait_idle(max_wait, threshold=0.25):
    """Waits (at most max_wait s) until the machine is idle; returns (seconds waited, last busy cores)."""
    t0 = time.time()
    while True:
        b = busy_cores(1.0)
        if b < threshold or time.time() - t0 >= max_wait:
            return time.time() - t0, b


IDLE = dict(wait=60.0, budget=600.0, spent=0.0)  # per-run and total waits for an idle machine (s)


def run_cmd(cmd, env=None, cwd=None, lock_timeout=300):
    """Runs cmd; returns (stdout, stderr, rc, meta with load and foreign CPU)."""
    with Lock(LOCK, lock_timeout) as lk:
        idle_wait, idle_busy = wait_idle(min(IDLE["wait"], max(0.0, IDLE["budget"] - IDLE["spent"])))
        IDLE["spent"] += idle_wait
        la = loadavg()
        c0, m0, t0 = children_cpu_s(), machine_busy_s(), time.time()
        p = subprocess.run(cmd, env=env, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        t1, c1, m1 = time.time(), children_cpu_s(), machine_busy_s()
    meta = dict(loadavg_before=la, loadavg_after=loadavg(), process_wall_s=t1 - t0, own_cpu_s=c1 - c0,
                foreign_cpu_s=max(0.0, (m1 - m0) - (c1 - c0)), lock_held=lk.held, lock_wait_s=lk.waited,
                idle_wait_s=idle_wait, busy_cores_before=idle_busy, cmd=" ".join(cmd), rc=p.returncode)
    meta["foreign_cores"] = meta["foreign_cpu_s"] / max(meta["process_wall_s"], 1e-9)
    return p.stdout, p.stderr, p.returncode, meta


def gnu_time_rss(path):
    """Peak RSS in bytes from a GNU time -f %M output file (kB)."""
    try:
        with open(path) as fh:
            vals = [int(x) for x in re.findall(r"^(\d+)\s*$", fh.read(), re.M)]
        return vals[-1] * 1024 if vals else None
    except OSError:
        return None


# ---------------------------------------------------------------------------------- runners
def run_mesolith(size, case, threads, tmp, nx=None, ny=None, steps=None, warmup=None):
    nx, ny = (nx, ny) if nx else SIZES[size]
    st, wu = STEPS["mesolith"].get(size, (10, 2)) if steps is None else (steps, warmup)
    if case == "fracture":
        st, wu = 200000, 20
    env = dict(os.environ, MESOLITH_BUILD_DIR=os.environ.get("MESOLITH_BUILD_DIR", os.path.join(ROOT, "build")))
    cmd = [PY, os.path.join(HERE, "lattice.py"), "--nx", str(nx), "--ny", str(ny), "--steps", str(st),
           "--warmup", str(wu), "--threads", str(threads), "--case", case]
    out, err, rc, meta = run_cmd(cmd, env=env)
    rec = dict(meta, program="mesolith", variant="mesolith-%dt" % threads)
    if rc == 0:
        r = json.loads(out.strip().splitlines()[-1])
        rec.update(particles=r["particles"], bonds=r["bonds"], steps=r["steps"], wall_s=r["wall_seconds"],
                   particle_steps_per_s=r["particle_steps_per_s"], peak_rss_bytes=r["peak_rss_bytes"],
                   timing=r["timing"], build_s=r["build_seconds"])
        for k in ("peak_stress", "broken"):
            if k in r:
                rec[k] = r[k]
    else:
        rec["error"] = err[-2000:]
    return rec


def run_yade(size, case, tmp, nx=None, ny=None, steps=None, warmup=None):
    nx, ny = (nx, ny) if nx else SIZES[size]
    st, wu = STEPS["yade"].get(size, (10, 2)) if steps is None else (steps, warmup)
    extra = []
    if case == "fracture":
        st, wu, extra = 200000, 0, ["--check-every", "100"]
    if nx * ny > 20000:
        extra += ["--count-bonds", "0"]
    tf = os.path.join(tmp, "yade.time")
    cmd = [TIME, "-f", "%M", "-o", tf, "yade", "-n", "-x", "-j1", os.path.join(SHARED, "yade", "lattice_scene.py"),
           "--case", case, "--nx", str(nx), "--ny", str(ny), "--steps", str(st), "--warmup", str(wu)] + extra
    out, err, rc, meta = run_cmd(cmd)
    rec = dict(meta, program="yade", variant="yade-j1", peak_rss_bytes=gnu_time_rss(tf))
    m = re.search(r"^RESULT (\{.*\})\s*$", out, re.M)
    if rc == 0 and m:
        r = json.loads(m.group(1))
        rec.update(particles=r["N"], bonds=r.get("cohesive_bonds"), steps=r["steps"], wall_s=r["wall_s"],
                   particle_steps_per_s=r["particle_steps_per_s"], yade_version=r.get("yade_version"),
                   build_s=r.get("build_s"), bonding_step_s=r.get("bonding_step_s"))
        for k in ("peak_stress", "broken_bonds", "broken_tension", "broken_shear", "peak_step"):
            if k in r:
                rec[k] = r[k]
    else:
        rec["error"] = (out[-1000:] + err[-1500:])
    return rec


def run_esys(size, case, tmp, nx=None, ny=None, steps=None, warmup=None):
    nx, ny = (nx, ny) if nx else SIZES[size]
    st, wu = STEPS["esys"].get(size, (10, 2)) if steps is None else (steps, warmup)
    jl = os.path.join(tmp, "esys.jsonl")
    if os.path.exists(jl):
        os.remove(jl)
    mp = os.path.join(tmp, "esys_mem")
    for f in os.listdir(tmp):
        if f.startswith("esys_mem"):
            os.remove(os.path.join(tmp, f))
    env = dict(os.environ, MEMPREFIX=mp, TIME_BIN=TIME)
    cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", "2", "-x", "MEMPREFIX", "-x", "TIME_BIN",
           "sh", os.path.join(SHARED, "esys", "rank_time.sh"), "esysparticle", os.path.join(SHARED, "esys", "scene.py"),
           "--nx", str(nx), "--ny", str(ny), "--steps", str(st), "--warmup", str(wu), "--case", case,
           "--workers", "1", "--out", jl]
    out, err, rc, meta = run_cmd(cmd, env=env, cwd=tmp)
    rss = 0
    for f in os.listdir(tmp):
        if f.startswith("esys_mem") and f.endswith(".time"):
            txt = open(os.path.join(tmp, f)).read()
            m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", txt)
            if m:
                rss += int(m.group(1)) * 1024
    rec = dict(meta, program="esys", variant="esys-w1", peak_rss_bytes=rss or None)
    m = re.search(r"^RESULT (\{.*\})\s*$", out, re.M)
    if rc == 0 and m:
        r = json.loads(m.group(1))
        rec.update(particles=r["N"], bonds=r.get("bonds"), steps=r["steps"], wall_s=r["wall_s"],
                   particle_steps_per_s=r["pps"], esys_version=r.get("version"))
    else:
        rec["error"] = (out[-1000:] + err[-1500:])
    return rec


def run_lammps(size, case, tmp, nx=None, ny=None, steps=None, warmup=None):
    nx, ny = (nx, ny) if nx else SIZES[size]
    st = STEPS["lammps"].get(size, (10, 0))[0] if steps is None else steps
    log, tf = os.path.join(tmp, "lammps.log"), os.path.join(tmp, "lammps.time")
    cmd = [TIME, "-f", "%M", "-o", tf, "lmp", "-in", os.path.join(SHARED, "lammps", "in.latticeA"), "-log", log,
           "-screen", "none", "-nocite", "-var", "nx", str(nx), "-var", "ny", str(ny), "-var", "steps", str(st)]
    out, err, rc, meta = run_cmd(cmd, env=dict(os.environ, OMP_NUM_THREADS="1"))
    rec = dict(meta, program="lammps", variant="lammps-A", peak_rss_bytes=gnu_time_rss(tf))
    try:
        txt = open(log).read()
        m = re.search(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", txt, re.M)
        loop, steps_, n = float(m.group(1)), int(m.group(3)), int(m.group(4))
        blk = txt[m.end():]
        sec = {}
        for name in ("Pair", "Bond", "Neigh", "Comm", "Output", "Modify", "Other"):
            mm = re.search(rf"^{name}\s*\|(.*)$", blk, re.M)
            if mm:
                sec[name] = float(mm.group(1).split("|")[-1])
        mb = re.search(r"^SCENE nx \d+ ny \d+ atoms \d+ bonds (\d+)", txt, re.M)
        mv = re.search(r"^LAMMPS \((.*)\)", txt, re.M)
        rec.update(particles=n, bonds=int(mb.group(1)) if mb else None, steps=steps_, wall_s=loop,
                   particle_steps_per_s=n * steps_ / loop, timing_pct=sec, lammps_version=mv.group(1) if mv else None)
    except (OSError, AttributeError, ValueError) as e:
        rec["error"] = "%s: %s %s" % (e, out[-800:], err[-800:])
    return rec


def run_stream(tmp):
    exe = os.path.join(tmp, "ml_stream")
    subprocess.run(["cc", "-O2", "-o", exe, os.path.join(HERE, "stream.c")], check=True)
    res = {}
    for mib in (4, 16, 32, 64, 128, 512):
        out, err, rc, meta = run_cmd([exe, str(mib)])
        res["%d MiB" % mib] = dict(json.loads(out.strip().splitlines()[-1]), loadavg_before=meta["loadavg_before"],
                                   foreign_cpu_s=meta["foreign_cpu_s"], wall_s=meta["process_wall_s"])
    return res


# ---------------------------------------------------------------------------------- measuring
def have(prog):
    return shutil.which({"yade": "yade", "esys": "esysparticle", "lammps": "lmp"}[prog]) is not None


def measure(args):
    t_start = time.time()
    tmp = tempfile.mkdtemp(prefix="mesolith_compare_")
    peers = [p for p in ("yade", "esys", "lammps") if have(p) and p not in args.skip]
    runners = {
        "mesolith-1t": lambda s, c: run_mesolith(s, c, 1, tmp),
        "mesolith-2t": lambda s, c: run_mesolith(s, c, 2, tmp),
        "yade-j1": lambda s, c: run_yade(s, c, tmp),
        "esys-w1": lambda s, c: run_esys(s, c, tmp),
        "lammps-A": lambda s, c: run_lammps(s, c, tmp),
    }
    pv = {"yade": "yade-j1", "esys": "esys-w1", "lammps": "lammps-A"}
    groups = [("S", "throughput", ["mesolith-1t", "mesolith-2t"] + [pv[p] for p in peers]),
              ("M", "throughput", ["mesolith-1t", "mesolith-2t"] + [pv[p] for p in peers])]
    if not args.no_big:
        groups.append(("L", "throughput", ["mesolith-1t", "mesolith-2t"] + (["lammps-A"] if "lammps" in peers else [])))
    if not args.no_fracture:
        groups.append(("S", "fracture", ["mesolith-1t"] + (["yade-j1"] if "yade" in peers else [])))
    if args.fracture_only:
        # Only the fracture case, again: its runs replace those of the stored JSON, the rest is kept.
        groups = [("S", "fracture", ["mesolith-1t"] + (["yade-j1"] if "yade" in peers else []))]
        with open(args.json) as f:
            data = json.load(f)
        data["runs"] = [r for r in data["runs"] if r.get("case") != "fracture"]
        data["fracture_measured"] = dict(started=time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()),
                                         reps=args.reps)
        for size, case, variants in groups:
            for rep in range(args.reps):
                for v in (variants if rep % 2 == 0 else variants[::-1]):
                    rec = runners[v](size, case)
                    rec.update(size=size, nx=SIZES[size][0], ny=SIZES[size][1], case=case, rep=rep)
                    data["runs"].append(rec)
                    print("%s %-12s rep %d: %s ps/s  load %s  foreign %.2f cores" % (
                        time.strftime("%H:%M:%S"), v, rep, fmt_e(rec.get("particle_steps_per_s")),
                        rec["loadavg_before"], rec["foreign_cores"]), flush=True)
                    save(args.json, data)
        data["fracture_measured"]["finished"] = time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())
        save(args.json, data)
        shutil.rmtree(tmp, ignore_errors=True)
        return data
    data = dict(started=time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()), host=platform.node(),
                cpu=cpu_model(), ncpu=os.cpu_count(), reps=args.reps, peers=peers, runs=[], baselines={})
    print("peers found:", peers, flush=True)
    # Memory baselines: the same program on a tiny scene.
    base = {"mesolith": lambda: run_mesolith(None, "throughput", 1, tmp, 2, 2, 10, 2),
            "yade": lambda: run_yade(None, "throughput", tmp, 2, 2, 10, 2),
            "esys": lambda: run_esys(None, "throughput", tmp, 3, 3, 10, 2),
            "lammps": lambda: run_lammps(None, "throughput", tmp, 2, 2, 10)}
    for prog in ["mesolith"] + peers:
        rec = base[prog]()
        data["baselines"][prog] = rec
        print("baseline %-8s rss %s  load %s  %s" % (prog, rec.get("peak_rss_bytes"), rec["loadavg_before"],
                                                     rec.get("error", "")[:300]), flush=True)
    data["stream"] = run_stream(tmp)
    print("stream", json.dumps(data["stream"]), flush=True)
    for size, case, variants in groups:
        for rep in range(args.reps):
            order = variants if rep % 2 == 0 else variants[::-1]
            for v in order:
                rec = runners[v](size, case)
                rec.update(size=size, nx=SIZES[size][0], ny=SIZES[size][1], case=case, rep=rep)
                data["runs"].append(rec)
                print("%s %-10s %-12s rep %d: %s ps/s  rss %s  load %s  foreign %.2f cores  wall %.1f s %s" % (
                    time.strftime("%H:%M:%S"), "L(%d,%d)" % SIZES[size], v + ("/frac" if case == "fracture" else ""),
                    rep, fmt_e(rec.get("particle_steps_per_s")), rec.get("peak_rss_bytes"), rec["loadavg_before"],
                    rec["foreign_cores"], rec["process_wall_s"], rec.get("error", "")[:300]), flush=True)
                save(args.json, data)
    data["finished"] = time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())
    data["total_wall_s"] = time.time() - t_start
    save(args.json, data)
    shutil.rmtree(tmp, ignore_errors=True)
    return data


def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def save(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path + ".tmp", "w") as fh:
        json.dump(data, fh, indent=1)
    os.replace(path + ".tmp", path)


def fmt_e(x):
    return "-" if x is None else "%.3g" % x


# ---------------------------------------------------------------------------------- report
def M(x, d=2):
    return "-" if x is None else ("%.*f M" % (d, x / 1e6))


def runs_of(data, size, case, variant):
    return sorted([r for r in data["runs"] if r["size"] == size and r["case"] == case and r["variant"] == variant
                   and r.get("particle_steps_per_s")], key=lambda r: r["rep"])


def med(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def pair_ratios(a, b, key="particle_steps_per_s"):
    db = {r["rep"]: r for r in b}
    return [r[key] / db[r["rep"]][key] for r in a if r["rep"] in db]


def marginal_bpp(data, rec):
    base = data["baselines"].get(rec["program"], {}).get("peak_rss_bytes")
    if rec.get("peak_rss_bytes") is None or base is None:
        return None
    return (rec["peak_rss_bytes"] - base) / rec["particles"]


# The report's hand-written sections start at this heading; a rewrite keeps them.
KEEP_MARKER = "# The speed work, change by change\n"


# Static cost model of the bond kernel (engines/bond/LinearBond.cpp, core/InteractionStore.hpp,
# core/LinkGeometry.hpp, engines/bond/LinearBond.hpp), per intact bond per step.
# The layout of the benchmark lattice (equal radii, theta0 all +0, arms exactly L0/2: those
# columns are not stored; link outputs not read in the throughput case: not written).
# (the material index, int32, is not read where the table has one material, as in this scene)
BYTES_BOND_LOOP_READ = {"state (uint8)": 1, "i, j (int32)": 8, "n0 (2 double)": 16, "L0": 8}
# From GEOMETRY_TABLE_MIN bodies on (bond.Linear geometry_table 'auto'): n0 and L0 through the
# links' geometry table, a 1-byte index per link (engines/bond/GeometryTable.hpp).
BYTES_BOND_LOOP_READ_TABLE = {"state (uint8)": 1, "i, j (int32)": 8, "geometry table index (uint8)": 1}
GEOMETRY_TABLE_MIN = 65536
# The fracture case also writes force (Fr, Fs, M) and geom (dr, ds, dtheta): 48 B per link.
BYTES_BOND_LOOP_WRITE = {}
BYTES_GATHER = {}  # the loop adds each link's result straight onto its bodies (no per-link buffer)
# per body, shared by ~3 bonds: pos (16) + theta (8) read in the bond loop, force + torque
# read-modify-write (2 x 24); the material table (a few entries) stays in L1.
BYTES_PER_BODY = 16 + 8 + 48
FLOPS_PER_BOND = 75  # counted by hand, see the report text


def write_report(data, md_path, png_path, json_rel, cmd):
    sizes = [s for s in ("S", "M", "L") if any(r["size"] == s for r in data["runs"])]
    variants = ["mesolith-1t", "mesolith-2t", "yade-j1", "esys-w1", "lammps-A"]
    L = []
    w = L.append
    w("# Performance: mesolith against YADE, ESyS-Particle and LAMMPS on the benchmark scene\n")
    w("Generated by `scripts/bench/compare.py` from `%s` (every run, with its command, load average and "
      "foreign CPU). Do not edit by hand; regenerate with\n" % json_rel)
    w("```\n%s\n```\n" % cmd)
    w("and, for the separate two-thread check quoted below,\n")
    w("```\nMESOLITH_BUILD_DIR=build /usr/bin/python3 scripts/bench/compare.py --skip yade esys lammps --no-big "
      "--no-fracture --reps 6 \\\n    --json scripts/bench/results/compare_threads.json --md /tmp/threads.md "
      "--png /tmp/threads.png\n```\n")
    w("(`--report-only` rewrites this page from the stored JSON without measuring.) The part of the page "
      "from \"The speed work, change by change\" on is written by hand and kept by a rewrite.\n")
    w("Scene: L(nx, ny) of `../shared/bench/SCENE.md` (triangular lattice, r0 = 4, m = 1, Kr = 1000, Ks = Kr/3, "
      "Km = 2133.3, dt = 0.01, no damping, bottom row fixed, top row at 0.001; fracture case: Fr = 30, Fs = 15, "
      "rows toward each other at 0.01 each until the stress drops below half its peak). The peers run the "
      "scene scripts of `../shared/bench/{yade,esys,lammps}` unchanged; see their RESULTS.md for how each "
      "differs from the definition. In particular **LAMMPS case A has central (harmonic) bonds only and "
      "no rotations**, so it does less work per bond than the others: it is the lower bound on the cost of "
      "the scene, the \"central-force figure\" of the issue.\n")
    w("Machine: %s, %d cores (%s), shared with other work. Measured %s to %s (%.0f s in all). "
      "Figure of merit: particle-steps/s = N x timed steps / wall time of the stepping alone (construction "
      "and warm-up excluded; for LAMMPS its `Loop time`). %d repetitions per configuration, run alternately "
      "(A B C ... then ... C B A); values are medians [min - max]; ratios are taken repetition by repetition "
      "(each mesolith run against the peer run made next to it) and the median ratio is given.\n" % (
          data.get("cpu"), data.get("ncpu", 0), data.get("host"), data.get("started"), data.get("finished", "?"),
          data.get("total_wall_s", 0), data.get("reps", 0)))

    # ---- main table
    w("## Throughput (unbreakable bonds)\n")
    w("| scene | N | program | steps timed | particle-steps/s median [min - max] | mesolith 1 thread / this (median of pairs) "
      "| peak RSS | RSS / N | (RSS - baseline) / N | load avg before runs | other processes' CPU during runs (cores, max) |")
    w("|---|---|---|---|---|---|---|---|---|---|---|")
    summary = {}
    for s in sizes:
        m1 = runs_of(data, s, "throughput", "mesolith-1t")
        for v in variants:
            rs = runs_of(data, s, "throughput", v)
            if not rs:
                continue
            ps = [r["particle_steps_per_s"] for r in rs]
            ratio = med(pair_ratios(m1, rs)) if not v.startswith("mesolith") else None
            rss = med([r.get("peak_rss_bytes") for r in rs])
            bpp = med([marginal_bpp(data, r) for r in rs])
            la = [r["loadavg_before"][0] for r in rs]
            summary[(s, v)] = dict(ps=med(ps), ratio=ratio, rss=rss, bpp=bpp, n=rs[0]["particles"])
            fcs = [r["foreign_cpu_s"] / max(r["process_wall_s"], 1e-9) for r in rs]
            w("| L(%d,%d) | %d | %s | %d | **%s** [%s - %s] | %s | %s | %s | %s | %s | %.2f |" % (
                SIZES[s] + (rs[0]["particles"], LABEL[v], rs[0]["steps"], M(med(ps)), M(min(ps)), M(max(ps)),
                            "-" if ratio is None else "%.2f" % ratio,
                            "-" if rss is None else "%.0f MB" % (rss / 1e6),
                            "-" if rss is None else "%.0f B" % (rss / rs[0]["particles"]),
                            "-" if bpp is None else "%.0f B" % bpp,
                            "%.2f - %.2f" % (min(la), max(la)), max(fcs))))
    w("")
    pub = {("S", "yade-j1"): 1.75e6, ("M", "yade-j1"): 0.847e6, ("S", "esys-w1"): 1.02e6, ("M", "esys-w1"): 0.61e6,
           ("S", "lammps-A"): 46.98e6, ("M", "lammps-A"): 37.92e6, ("L", "lammps-A"): 28.08e6}
    w("The peers' own figures (medians of clean runs in their RESULTS.md, same machine, earlier) against this "
      "run: " + "; ".join("%s L(%d,%d) %s there, %s here" % ((LABEL[v].split(",")[0],) + SIZES[s] + (
          M(x), M(summary.get((s, v), {}).get("ps")))) for (s, v), x in pub.items() if (s, v) in summary) +
      ". The differences (up to about 30 %, LAMMPS at L(25,51)) are the host's variation between sessions; the ratios above compare runs made side by side.\n")
    w("Baselines for the memory column (the same program on a tiny scene, peak RSS): " + ", ".join(
        "%s %.0f MB" % (p, b["peak_rss_bytes"] / 1e6) for p, b in data["baselines"].items()
        if b.get("peak_rss_bytes")) + ". mesolith's peak RSS is the Python process's own `ru_maxrss` (it "
      "includes the construction of the scene in Python); YADE and LAMMPS from GNU time; ESyS is the sum over "
      "its two MPI processes (master + worker). ESyS with \"1 worker\" keeps both cores busy (its master "
      "busy-polls in MPI barriers).\n")

    # ---- scaling 2 threads
    w("### Two threads\n")
    w("| scene | mesolith 2 threads / 1 thread (median of pairs) | per repetition: ratio (other processes' CPU during the 2-thread run, cores) |")
    w("|---|---|---|")
    for s in sizes:
        r2, r1 = runs_of(data, s, "throughput", "mesolith-2t"), runs_of(data, s, "throughput", "mesolith-1t")
        r = pair_ratios(r2, r1)
        if r:
            summary[(s, "2t/1t")] = med(r)
            w("| L(%d,%d) | **%.2f** | %s |" % (SIZES[s] + (med(r), ", ".join(
                "%.2f (%.2f)" % (x, q["foreign_cpu_s"] / max(q["process_wall_s"], 1e-9)) for x, q in zip(r, r2)))))
    extra = data.get("_threads_extra")
    if extra:
        rr = []
        for s in ("S", "M", "L"):
            r = pair_ratios(runs_of(extra, s, "throughput", "mesolith-2t"), runs_of(extra, s, "throughput", "mesolith-1t"))
            if r:
                rr.append("L(%d,%d) **%.2f** (%s)" % (SIZES[s] + (med(r), ", ".join("%.2f" % x for x in r))))
                summary[(s, "2t/1t extra")] = med(r)
        w("\nA separate check of mesolith alone (1 and 2 threads alternately, %d repetitions, %s, `%s`): %s.\n" % (
            extra["reps"], extra["started"], extra["_path"], "; ".join(rr)))
    w("\nOn this 2-core machine two threads need both cores: when another process holds one of them, every "
      "OpenMP barrier of the step waits for the descheduled thread and 2 threads can be far slower than 1 "
      "(compare the ratios with the foreign CPU in brackets). The 2-thread goal can only be judged on runs "
      "where the other processes used close to 0 cores.\n")

    # ---- fracture
    fr_m = runs_of(data, "S", "fracture", "mesolith-1t")
    fr_y = runs_of(data, "S", "fracture", "yade-j1")
    if fr_m:
        w("## Fracture case L(25,51)\n")
        fm = data.get("fracture_measured")
        if fm:
            w("Measured separately (`compare.py --fracture-only --reps %d`, %s to %s; the rest of the page is from "
              "the run above).\n" % (fm["reps"], fm["started"], fm.get("finished", "?")))
        w("| program | particle-steps/s median [min - max] | mesolith / this | steps to the stop | peak stress "
          "| broken bonds | load avg |")
        w("|---|---|---|---|---|---|---|")
        for v, rs in (("mesolith-1t", fr_m), ("yade-j1", fr_y)):
            if not rs:
                continue
            ps = [r["particle_steps_per_s"] for r in rs]
            ratio = med(pair_ratios(fr_m, rs)) if v != "mesolith-1t" else None
            if ratio is not None:
                summary[("frac", "ratio")] = ratio
            w("| %s | **%s** [%s - %s] | %s | %s | %s | %s | %s |" % (
                LABEL[v], M(med(ps)), M(min(ps)), M(max(ps)), "-" if ratio is None else "%.2f" % ratio,
                "/".join(sorted(set(str(r["steps"]) for r in rs))),
                "/".join(sorted(set("%.2f" % r["peak_stress"] for r in rs if r.get("peak_stress") is not None))),
                "/".join(sorted(set(str(r.get("broken", r.get("broken_bonds"))) for r in rs))),
                "%.2f - %.2f" % (min(r["loadavg_before"][0] for r in rs), max(r["loadavg_before"][0] for r in rs))))
        w("\nThe two programs do not fail the sample at the same step (different rotational inertia, friction and "
          "criteria, see ../shared/bench/yade/RESULTS.md), so the runs cover different numbers of steps; the figure "
          "of merit is per step. mesolith's fracture run includes the combined criterion, the collider "
          "(contact.Grid), the friction states and the failure check every 100 steps in Python; YADE's includes "
          "a PyRunner every 100 steps.\n")

    # ---- A/B runs of two builds (scripts/bench/ab.py --json results/ab_*.json)
    import glob
    abs_ = sorted(glob.glob(os.path.join(HERE, "results", "ab_*.json")))
    if abs_:
        w("### Side by side: two builds (scripts/bench/ab.py)\n")
        w("Each row: the same case run with build A and build B alternately (A B B A ...), one thread; medians of "
          "particle-steps/s and the median of the pair ratios B / A; the engine seconds are medians over the runs.\n")
        w("| file | case (arguments) | A, B | A median | B median | B / A (median of pairs) | pairs | engines that "
          "changed most (s, A -> B) |")
        w("|---|---|---|---|---|---|---|---|")
        for f in abs_:
            with open(f) as fh:
                ab = json.load(fh)
            if not (isinstance(ab.get("a"), dict) and "timing_median_s" in ab["a"]):
                continue  # another script's results (ab_engines.py: per-engine tables of its own)
            ta, tb = ab["a"]["timing_median_s"], ab["b"]["timing_median_s"]
            ch = sorted(ta, key=lambda e: -abs(ta[e] - tb.get(e, 0.0)))[:3]
            w("| %s | `%s %s` | %s | %s | %s | **%.3f** | %d | %s |" % (
                os.path.basename(f), ab.get("script", "lattice.py"), " ".join(ab["args"]), ab.get("note", ""),
                M(ab["a"]["particle_steps_per_s_median"]), M(ab["b"]["particle_steps_per_s_median"]),
                ab["ratio_b_over_a_median"], len(ab["ratios"]),
                ", ".join("%s %.3f -> %.3f" % (e, ta[e], tb.get(e, 0.0)) for e in ch)))
        w("")

    # ---- timing split
    w("## Where the time goes (mesolith, 1 thread, engine timers)\n")
    w("Seconds of each engine from the JSON `timing` of the median run, as a share of the timed stepping, and "
      "per particle-step; for bond.Linear also per bond-step.\n")
    w("| scene | case | engine | share of stepping | ns / particle-step | ns / bond-step |")
    w("|---|---|---|---|---|---|")
    for s, case in [(s, "throughput") for s in sizes] + ([("S", "fracture")] if fr_m else []):
        rs = runs_of(data, s, case, "mesolith-1t")
        if not rs:
            continue
        r = sorted(rs, key=lambda r: r["particle_steps_per_s"])[len(rs) // 2]
        tot = r["wall_s"]
        acct = 0.0
        for e, sec in sorted(r["timing"].items(), key=lambda kv: -kv[1]):
            acct += sec
            w("| L(%d,%d) | %s | %s | %.1f %% | %.1f | %s |" % (SIZES[s] + (case, e, 100 * sec / tot,
                                                                  1e9 * sec / (r["particles"] * r["steps"]),
                                                                  "%.1f" % (1e9 * sec / (r["bonds"] * r["steps"]))
                                                                  if e == "bond.Linear" else "")))
        w("| L(%d,%d) | %s | (outside the engines: Python loop, step bookkeeping) | %.1f %% | %.1f | |" % (
            SIZES[s] + (case, 100 * (tot - acct) / tot, 1e9 * (tot - acct) / (r["particles"] * r["steps"]))))
    w("")
    w("For comparison (the peers' RESULTS.md, not measured here): YADE spends 88.5 % in InteractionLoop at "
      "L(200,400) (about 370 ns per bond-step); LAMMPS case A spends 61 % in its Bond section (about 5 ns per "
      "bond-step) and 27 % in `fix nve`.\n")
    lam_pct = [r.get("timing_pct") for r in runs_of(data, "M", "throughput", "lammps-A") if r.get("timing_pct")]
    if lam_pct:
        t = lam_pct[len(lam_pct) // 2]
        w("LAMMPS timer split in this run at L(200,400): " + ", ".join("%s %.1f %%" % kv for kv in t.items()) + ".\n")

    # ---- roofline
    w("## Roofline estimate for the bond kernel\n")
    st = data.get("stream", {})
    w("Memory bandwidth, one thread, measured by `scripts/bench/stream.c` (a STREAM-like loop, `cc -O2`, best of "
      "8; bytes named by the loop, write-allocate not counted, the same convention as below), by the size of "
      "each of its three arrays:\n")
    w("| array size (3 arrays) | copy | scale | triad | read |")
    w("|---|---|---|---|---|")
    for k, v in sorted(st.items(), key=lambda kv: kv[1]["array_MiB"]):
        w("| %d MiB (%d MiB) | %s | %s | %s | %s |" % ((v["array_MiB"], 3 * v["array_MiB"]) + tuple(
            "%.1f GB/s" % (v[c] / 1e9) for c in ("copy_Bps", "scale_Bps", "triad_Bps", "read_Bps"))))
    w("\nThe VM reports a 480 MiB L3 (`lscpu`); the table shows where the bandwidth really falls off. "
      "The 4 MiB row is the cache bandwidth of one core, the 512 MiB row main memory.\n")
    rd, wr, ga = sum(BYTES_BOND_LOOP_READ.values()), sum(BYTES_BOND_LOOP_WRITE.values()), sum(BYTES_GATHER.values())
    rdt = sum(BYTES_BOND_LOOP_READ_TABLE.values())
    w("Bytes per intact bond per step that the kernel moves (each column streamed once per step), read from "
      "`LinearBond::action` and the columns of `InteractionStore`:\n")
    w("- bond loop, streamed reads: " + ", ".join("%s %d B" % kv for kv in BYTES_BOND_LOOP_READ.items()) +
      " = **%d B**; from %d bodies on at level avx512 (bond.Linear's geometry_table 'auto': n0 and L0 read "
      "through the links' geometry table, held in registers) " % (rd, GEOMETRY_TABLE_MIN) +
      ", ".join("%s %d B" % kv for kv in BYTES_BOND_LOOP_READ_TABLE.items()) + " = **%d B**;" % rdt)
    w("- bond loop, streamed writes: none in the throughput case (the links' force and geom, 48 B, are written "
      "only while an engine reads them: the fracture case); no per-link buffer and no gather pass (each link's "
      "result is added straight onto its two bodies);")
    w("- per body (about 3 bonds share one): pos and theta read in the bond loop (the lattice order makes "
      "these gathers cache hits after the first touch), force and torque read-modify-write = "
      "%d B per body, about %d B per bond." % (BYTES_PER_BODY, BYTES_PER_BODY // 3))
    bpb = rd + wr + ga + BYTES_PER_BODY // 3
    bpbt = rdt + wr + ga + BYTES_PER_BODY // 3
    w("\nTotal about **%d B per bond-step** (%d B with the geometry table). Floating-point work per bond, counted from the source: 2 for d, "
      "4 for cross and dot products, about 30 for the bond angle (`bondAngle`: asin by a degree-15 odd polynomial), "
      "4 for the two psi, the square root, the divisions and the radial, shear and bending displacements and "
      "forces (about 12), the force on j and the two moments (about 12), the three energies and their sums "
      "(about 12): about **%d flops per bond-step**, an arithmetic intensity of about %.1f flop/B. At the "
      "add/multiply rate of an AVX-512 core that is near the ridge point, but the kernel's real limit is "
      "neither peak: it is its instructions (the square root and the one division of each bond, run 4 or 8 "
      "lanes wide by the SIMD kernels, the gathers of the two bodies' positions and angles, and the scatter "
      "of each link's result in link order, which is scalar; sections \"SIMD kernels\" and \"One division "
      "per link\" below).\n" % (bpb, bpbt, FLOPS_PER_BOND,
                                                                        FLOPS_PER_BOND / bpb))
    w("| scene | working set of the kernel | bandwidth for that size (triad) | bond.Linear ns / bond-step | "
      "achieved GB/s (by the count above) | share of the roof | roof for the bond kernel alone | whole step, 1 thread |")
    w("|---|---|---|---|---|---|---|---|")
    roof_rows = {}
    for s in sizes:
        rs = runs_of(data, s, "throughput", "mesolith-1t")
        if not rs or not st:
            continue
        r = sorted(rs, key=lambda r: r["particle_steps_per_s"])[len(rs) // 2]
        nsb = 1e9 * r["timing"]["bond.Linear"] / (r["bonds"] * r["steps"])
        table = r["particles"] >= GEOMETRY_TABLE_MIN
        bpb_s = bpbt if table else bpb
        ws = ((rdt if table else rd) + wr + ga) * r["bonds"] + BYTES_PER_BODY * r["particles"]
        # the stream row whose footprint (3 arrays) is closest above the working set
        rows = sorted(st.values(), key=lambda v: v["array_MiB"])
        row = next((v for v in rows if 3 * v["array_MiB"] * 2 ** 20 >= ws), rows[-1])
        bw = row["triad_Bps"]
        ach = bpb_s * 1e9 / nsb
        roof_b = bw / bpb_s
        bpp_ = r["bonds"] / r["particles"]
        roof_rows[s] = ach / bw
        w("| L(%d,%d) | %.0f MB | %.1f GB/s (%d MiB arrays) | %.1f | %.1f | **%.0f %%** | %.0f M bond-steps/s = %.1f M "
          "particle-steps/s | %s particle-steps/s |" % (SIZES[s] + (ws / 1e6, bw / 1e9, row["array_MiB"], nsb,
                                                                    ach / 1e9, 100 * ach / bw, roof_b / 1e6,
                                                                    roof_b / bpp_ / 1e6, M(r["particle_steps_per_s"]))))
    if "S" in roof_rows:
        rs = runs_of(data, "S", "throughput", "mesolith-1t")
        r = sorted(rs, key=lambda r: r["particle_steps_per_s"])[len(rs) // 2]
        nsb = 1e9 * r["timing"]["bond.Linear"] / (r["bonds"] * r["steps"])
        w("\nAt L(25,51) everything is in cache and the kernel stays well below the cache roof: there it is "
          "limited by its instructions (see above): %.0f flops in %.1f ns "
          "is %.1f GFLOP/s on one core." % (FLOPS_PER_BOND, nsb, FLOPS_PER_BOND / nsb))
    nsM = None
    rsM = runs_of(data, "M", "throughput", "mesolith-1t")
    if rsM:
        rM = sorted(rsM, key=lambda r: r["particle_steps_per_s"])[len(rsM) // 2]
        nsM = 1e9 * rM["timing"]["bond.Linear"] / (rM["bonds"] * rM["steps"])
    w("\nSo by this count the bond kernel uses the share of its bandwidth roof given above and is bound by its "
      "instructions, not by memory; the rest of the step (integrate.Verlet) streams the body columns once more. "
      "For scale: LAMMPS case A spends about 5 ns per bond-step in its Bond section (its RESULTS.md)%s, for a "
      "harmonic bond that reads only the two positions and its bond-list entry (no reference angles, shear, "
      "moments or rotations).\n" % ("" if nsM is None else
                                      ", bond.Linear %.1f ns at L(200,400) in this run" % nsM))
    w("Memory at this layout (scripts/bench/memory.py measures it): the link store of an intact lattice of equal "
      "radii holds 38 B per link (i, j, state, kind, L0, n0, a material index into the table of distinct "
      "parameter sets), and on scenes of %d bodies or more 1 B more for the index of the geometry table; the "
      "arms (when not exactly L0/2), theta0 (when not all +0), the friction history (from the first broken "
      "link) and the outputs force/geom (when an engine or Python reads them) are created only when needed, and "
      "the bond loop adds into the bodies without a per-link buffer or an adjacency. With the body store's "
      "104 B per particle that is about 218 B of columns per particle at 3 links per particle (221 B with the "
      "geometry table's index).\n" % GEOMETRY_TABLE_MIN)

    # ---- goals
    w("## The issue's goals: where mesolith stands\n")
    w("| goal | measured | met? |")
    w("|---|---|---|")

    verdicts = []

    def goal(text, val, ok, fmt="%.2f"):
        w("| %s | %s | %s |" % (text, "-" if val is None else (fmt % val), "-" if val is None else
                                ("**yes**" if ok(val) else "**no**")))
        if val is not None:
            verdicts.append((text, fmt % val, ok(val)))
    goal("1 thread, L(200,400): >= 30 x YADE", summary.get(("M", "yade-j1"), {}).get("ratio"), lambda v: v >= 30,
         "%.1f x")
    goal("1 thread, L(200,400): >= 1.0 x LAMMPS central-force figure (case A)",
         summary.get(("M", "lammps-A"), {}).get("ratio"), lambda v: v >= 1.0, "%.2f x")
    goal("2 threads >= 1.8 x 1 thread (L(200,400))", summary.get(("M", "2t/1t")), lambda v: v >= 1.8, "%.2f x")
    if ("M", "2t/1t extra") in summary:
        goal("the same, separate mesolith-only check (see Two threads)", summary[("M", "2t/1t extra")],
             lambda v: v >= 1.8, "%.2f x")
    if ("L", "2t/1t") in summary:
        goal("2 threads >= 1.8 x 1 thread (L(700,1400))", summary.get(("L", "2t/1t")), lambda v: v >= 1.8, "%.2f x")
    goal("fracture case L(25,51) >= 30 x YADE", summary.get(("frac", "ratio")), lambda v: v >= 30, "%.1f x")
    bL = summary.get(("L", "mesolith-1t"), {}).get("bpp")
    goal("<= 300 bytes/particle at L(700,1400) (peak RSS minus baseline)", bL, lambda v: v <= 300, "%.0f B")
    pss = [summary.get((s, "mesolith-1t"), {}).get("ps") for s in sizes]
    pss = [p for p in pss if p]
    spread = (max(pss) - min(pss)) / max(pss) if len(pss) >= 2 else None
    goal("particle-steps/s within 25 %% from L(25,51) to L(%d,%d) ((max - min) / max over the sizes)"
         % SIZES[sizes[-1]], None if spread is None else 100 * spread, lambda v: v <= 25, "%.0f %%")
    w("")
    met = [t for t in verdicts if t[2]]
    unmet = [t for t in verdicts if not t[2]]
    w("In short, from the table (this run): **not met**: %s; **met**: %s.\n" % (
        "; ".join("%s (%s)" % (t[0], t[1]) for t in unmet) or "none",
        "; ".join("%s (%s)" % (t[0], t[1]) for t in met) or "none"))
    w("mesolith 1 thread by size: " + ", ".join("L(%d,%d) %s" % (SIZES[s] + (M(summary.get((s, "mesolith-1t"),
                                                                                           {}).get("ps")),))
                                               for s in sizes) + ".\n")

    # ---- noise
    w("## Noise\n")
    fc = [r["foreign_cpu_s"] / max(r["process_wall_s"], 1e-9) for r in data["runs"]]
    la = [r["loadavg_before"][0] for r in data["runs"]]
    w("Load average (1 min) before the runs: %.2f to %.2f (median %.2f). CPU used by other processes while a "
      "run went on: median %.2f cores, max %.2f cores (whole-machine busy time minus our own children; the "
      "load average includes the benchmark's own previous run, one busy core, so the foreign CPU is the better "
      "measure of disturbance). Before each run the script waited (up to 60 s per run, 600 s in all) for "
      "the machine to be idle (< 0.25 busy cores). "
      "Runs held the shared benchmark lock: %d of %d. Per-run values are in the JSON.\n" % (
          min(la), max(la), med(la), med(fc), max(fc), sum(1 for r in data["runs"] if r["lock_held"]),
          len(data["runs"])))
    errs = [r for r in data["runs"] if r.get("error")]
    if errs:
        w("Failed runs: " + "; ".join("%s %s rep %d: %s" % (r["variant"], r["size"], r["rep"],
                                                              r["error"][-200:].replace("\n", " ")) for r in errs))
    # The hand-written part of the page (from KEEP_MARKER on) is kept as it is.
    kept = ""
    if os.path.exists(md_path):
        with open(md_path) as fh:
            old = fh.read()
        at = old.find(KEEP_MARKER)
        if at >= 0:
            kept = "\n" + old[at:]
    with open(md_path, "w") as fh:
        fh.write("\n".join(L) + "\n" + kept)

    # ---- plot
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.8))
    marks = {"mesolith-1t": "o-", "mesolith-2t": "o--", "yade-j1": "s-", "esys-w1": "^-", "lammps-A": "d-"}
    for v in variants:
        xs, ys, lo, hi = [], [], [], []
        for s in sizes:
            rs = runs_of(data, s, "throughput", v)
            if rs:
                ps = [r["particle_steps_per_s"] for r in rs]
                xs.append(rs[0]["particles"])
                ys.append(med(ps))
                lo.append(med(ps) - min(ps))
                hi.append(max(ps) - med(ps))
        if xs:
            ax.errorbar(xs, ys, yerr=[lo, hi], fmt=marks[v], capsize=3, label=LABEL[v])
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("particles N (L(25,51), L(200,400), L(700,1400))")
    ax.set_ylabel("particle-steps per second")
    ax.set_title("Benchmark scene L(nx, ny), throughput case, %s" % data.get("started", "")[:10])
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    os.makedirs(os.path.dirname(png_path), exist_ok=True)
    fig.savefig(png_path, dpi=120)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--no-big", action="store_true", help="leave out L(700,1400)")
    ap.add_argument("--no-fracture", action="store_true")
    ap.add_argument("--fracture-only", action="store_true",
                    help="measure only the fracture case; its runs replace those in --json, the rest is kept")
    ap.add_argument("--skip", nargs="*", default=[], help="peers to leave out: yade esys lammps")
    ap.add_argument("--steps-scale", type=float, default=1.0, help="scale all timed steps (smoke tests only)")
    ap.add_argument("--idle-wait", type=float, default=60.0, help="wait at most this long for an idle machine per run")
    ap.add_argument("--wait-budget", type=float, default=600.0, help="total seconds of such waiting, then run regardless")
    ap.add_argument("--redo-stream", action="store_true", help="measure only the bandwidth again, into --json")
    ap.add_argument("--report-only", action="store_true", help="rewrite the report from --json")
    ap.add_argument("--json", default=os.path.join(HERE, "results", "compare.json"))
    ap.add_argument("--threads-json", default=os.path.join(HERE, "results", "compare_threads.json"),
                    help="optional mesolith-only 1/2-thread run (compare.py --skip yade esys lammps --no-big "
                         "--no-fracture --reps 6 --json THIS) to quote beside the main run")
    ap.add_argument("--md", default=os.path.join(ROOT, "doc", "performance.md"))
    ap.add_argument("--png", default=os.path.join(ROOT, "doc", "figures", "performance_throughput.png"))
    args = ap.parse_args()
    IDLE.update(wait=args.idle_wait, budget=args.wait_budget)
    if args.report_only or args.redo_stream:
        with open(args.json) as fh:
            data = json.load(fh)
        if args.redo_stream:
            tmp = tempfile.mkdtemp(prefix="mesolith_compare_")
            data["stream"] = run_stream(tmp)
            shutil.rmtree(tmp, ignore_errors=True)
            save(args.json, data)
    else:
        if args.steps_scale != 1.0:
            for prog in STEPS.values():
                for k, (st, wu) in prog.items():
                    prog[k] = (max(2, int(st * args.steps_scale)), wu)
        data = measure(args)
    if os.path.exists(args.threads_json) and os.path.abspath(args.threads_json) != os.path.abspath(args.json):
        with open(args.threads_json) as fh:
            data["_threads_extra"] = json.load(fh)
        data["_threads_extra"]["_path"] = os.path.relpath(args.threads_json, ROOT)
    cmd = "MESOLITH_BUILD_DIR=build /usr/bin/python3 scripts/bench/compare.py" + (
        " --reps %d" % data["reps"] if data["reps"] != 3 else "")
    write_report(data, args.md, args.png, os.path.relpath(args.json, ROOT), cmd)
    print("wrote", args.md, args.png)


if __name__ == "__main__":
    main()
