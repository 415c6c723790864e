"""The links' force and geom are kept by the bond engines only while an engine reads them; a
script reading them gets the values the kernel would have written (the same bits)."""
import numpy as np

import mesolith as ml


class Reader(ml.PyEngine):
    role = "output"

    def action(self, scene):
        pass


def _scene(reader, nu=0.2):
    scene = ml.Scene(dt=0.01)
    smp = ml.lattice.triangular(scene, nx=12, ny=14, r0=4.0, mass=1.0, Kr=1000.0, nu=nu, C=0.5, D=1 / 6,
                                mu_s=0.6, mu_d=0.5)
    scene.engines = [ml.integrate.Verlet(), ml.bond.Linear(),
                     ml.load.Velocity(bodies=smp.bottom, velocity=(0.0, 0.0), dofs="xyt"),
                     ml.load.Velocity(bodies=smp.top, velocity=(0.0, -0.01), dofs="xyt", label="top")]
    if reader:
        scene.engines = list(scene.engines) + [Reader()]
    return scene


def test_link_outputs_on_demand_equal_the_kernels():
    a, b = _scene(True), _scene(False)
    for n in (30, 1, 7):
        a.run(steps=n, progress=False)
        b.run(steps=n, progress=False)
        assert a.bodies.pos.tobytes() == b.bodies.pos.tobytes()
        assert a.bodies.force.tobytes() == b.bodies.force.tobytes()
        fa, ga = a.interactions.force.copy(), a.interactions.geom.copy()
        fb, gb = b.interactions.force.copy(), b.interactions.geom.copy()
        assert fa.shape == fb.shape == (len(a.interactions), 3)
        assert fa.tobytes() == fb.tobytes() and ga.tobytes() == gb.tobytes()
        assert np.abs(fa[:, 0]).max() > 0  # loaded: the values are not trivially zero


def test_checkpoint_without_link_outputs_restarts_bit_for_bit(tmp_path):
    a, b = _scene(False), _scene(False)
    a.run(steps=20, progress=False)
    a.save(str(tmp_path / "c.npz"))
    a.run(steps=15, progress=False)
    b.run(steps=20, progress=False)
    c = ml.Scene.load(str(tmp_path / "c.npz"))
    c.run(steps=15, progress=False)
    b.run(steps=15, progress=False)
    for s in (b, c):
        assert s.bodies.pos.tobytes() == a.bodies.pos.tobytes()
        assert s.bodies.omega.tobytes() == a.bodies.omega.tobytes()
        assert s.interactions.force.tobytes() == a.interactions.force.tobytes()
