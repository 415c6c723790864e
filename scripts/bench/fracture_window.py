"""Per-engine timing of a window of the benchmark fracture case (scripts/bench/lattice.py
--case fracture): runs to step START, resets the timers, runs N steps, prints us/step per engine.

    MESOLITH_BUILD_DIR=$PWD/build PYTHONPATH=$PWD/py /usr/bin/python3 scripts/bench/fracture_window.py 25 51 17400 300
"""
import sys, time
import mesolith as ml
nx, ny, t0, n = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
scene = ml.Scene(dt=0.01)
sample = ml.lattice.triangular(scene, nx=nx, ny=ny, r0=4.0, mass=1.0, Kr=1000.0, nu=0.2, eps_m=0.0075, C=0.5, D=1/6, mu_s=0.6, mu_d=0.5)
scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(), ml.friction.Coulomb(),
                 ml.load.Velocity(bodies=sample.bottom, velocity=(0.0, 0.01), dofs="xyt"),
                 ml.load.Velocity(bodies=sample.top, velocity=(0.0, -0.01), dofs="xyt", label="top"),
                 ml.fracture.Combined(), ml.contact.Grid(), ml.friction.States()]
scene.run(steps=t0, progress=False)
scene.reset_timing()
w=time.time()
scene.run(steps=n, progress=False)
w=time.time()-w
tot=0
for e in scene.timing():
    print("%-20s %8.2f us/step" % (e["label"], e["seconds"]/n*1e6)); tot+=e["seconds"]
print("outside %8.2f us/step, whole %8.2f" % ((w-tot)/n*1e6, w/n*1e6))
p=scene.published(); print({k:v for k,v in p.items() if "contact" in k or "broken" in k})
