"""Lifetime and misuse: a Simulation keeps its Model alive (del of the last
other reference, gc, then the same rows as a Simulation of a live Model);
wrong types raise TypeError, bad values ValueError, options the model cannot
run with kanesim.Error; advancing backwards or past t_stop is refused; no
call crashes. (The sanitizer build runs these under ASan: a model freed under
its Simulation would be a use-after-free there.)"""
import gc
import math
import unittest

import numpy as np

import support
import kanesim


def orphan_simulation(**options):
    """A Simulation whose Model has no other reference left."""
    model = kanesim.load(support.RHOMBIC)
    sim = kanesim.Simulation(model, **options)
    del model
    gc.collect()
    return sim


class TestLifetime(unittest.TestCase):
    def test_simulation_outlives_model(self):
        _, ref = kanesim.Simulation(kanesim.load(support.RHOMBIC), reactions=True).run()
        sim = orphan_simulation(reactions=True)
        junk = [kanesim.loads(kanesim.gen("chain", 50)) for _ in range(20)]  # reuse freed memory
        _, rows = sim.run()
        self.assertTrue(np.array_equal(rows, ref))
        self.assertEqual(sim.model.bodies, ("rod1", "rod2", "rod3"))
        self.assertEqual(len(sim.columns), rows.shape[1])
        del junk
        sim2 = kanesim.Simulation(kanesim.loads(kanesim.gen("chain", 5)))  # a temporary model
        gc.collect()
        sim2.run(t_end=0.1)
        self.assertEqual(sim2.model.dof, 5)

    def test_model_shared_and_released(self):
        model = kanesim.load(support.RHOMBIC)
        sims = [kanesim.Simulation(model) for _ in range(3)]
        for s in sims:
            self.assertIs(s.model, model)
        del model
        for s in sims:
            s.advance(0.1)
        sims.clear()
        gc.collect()

    def test_arrays_are_copies(self):
        sim = kanesim.Simulation(kanesim.load(support.RHOMBIC))
        q, row = sim.q, sim.row()
        q[:] = 0
        row[:] = 0
        self.assertNotEqual(np.abs(sim.q).max(), 0)
        self.assertNotEqual(np.abs(sim.row()).max(), 0)
        self.assertEqual(sim.q.shape, (sim.model.nq,))
        self.assertEqual(sim.v.shape, (sim.model.nv,))
        sim.advance(0.5)
        self.assertTrue(np.array_equal(sim.body_point("rod1"), sim.body_point(0)))
        self.assertTrue(np.array_equal(sim.body_point("rod1"), sim.row()[[sim.column(c) for c in
                                                                          ("rod1.x", "rod1.y", "rod1.z")]]))
        tip = sim.body_point("rod1", (0.25, 0, 0))
        self.assertAlmostEqual(np.linalg.norm(tip), 0.5, delta=1e-12)  # pin1 at the origin, rod 0.5 m

    def test_advance_misuse(self):
        sim = kanesim.Simulation(kanesim.load(support.RHOMBIC), t_stop=1.0)
        sim.advance(0.5)
        with self.assertRaises(ValueError) as cm:
            sim.advance(0.25)
        self.assertIn("before the current time", str(cm.exception))
        for bad in (math.nan, math.inf, 1.5):
            with self.assertRaises(ValueError):
                sim.advance(bad)
        for bad in ("1", None, [1.0]):
            with self.assertRaises(TypeError):
                sim.advance(bad)
        sim.advance(0.5)  # the current time: nothing to do
        self.assertEqual(sim.time, 0.5)
        with self.assertRaises(ValueError):
            sim.run(t_end=0.4)
        with self.assertRaises(TypeError):
            sim.run("1")
        with self.assertRaises(ValueError):
            sim.run(t_end=1.0, dt_out=0)
        with self.assertRaises(ValueError):
            sim.run(t_end=1.0, dt_out=-0.1)
        with self.assertRaises(ValueError):
            sim.run(t_end=1.0, dt_out=1e-300)  # more rows than a double counts
        columns, rows = sim.run(t_end=1.0, dt_out=0.1)
        self.assertEqual(list(rows[:, 0]), [0.5, 0.6000000000000001, 0.7000000000000001, 0.8, 0.9, 1.0])
        with self.assertRaises(KeyError):
            sim.body_point("nobody")
        with self.assertRaises(ValueError):
            sim.body_point("ground")
        with self.assertRaises(ValueError):
            sim.body_point(3)
        with self.assertRaises(TypeError):
            sim.body_point("rod1", (1, 2))

    def test_constructor_misuse(self):
        model = kanesim.load(support.RHOMBIC)
        for args, kw in (((), {}), (("rhombic.json",), {}), ((model, 1e-6), {}), ((model,), {"tolerance": 1}),
                         ((model,), {"rtol": "1e-6"}), ((model,), {"max_steps": 1.5}),
                         ((model,), {"formulation": 1}), ((model,), {"integrator": None}),
                         ((model,), {"ordering": 2})):
            with self.subTest(args=args, kw=kw):
                with self.assertRaises(TypeError):
                    kanesim.Simulation(*args, **kw)
        for kw in ({"rtol": 0}, {"rtol": -1e-6}, {"atol": math.nan}, {"t_stop": -1}, {"max_steps": -1},
                   {"formulation": "Joint"}, {"integrator": "rk4"}, {"ordering": "best"}):
            with self.subTest(kw=kw):
                with self.assertRaises(ValueError):
                    kanesim.Simulation(model, **kw)
        with self.assertRaises(kanesim.Error) as cm:
            kanesim.Simulation(model, formulation="maximal", integrator="erk")
        self.assertEqual(cm.exception.code, -9)  # KS_ERR_UNSUPPORTED
        sim = kanesim.Simulation(model, rtol=1e-7, atol=1e-9, reactions=1, max_steps=10**6, formulation="joint",
                                 ordering="amd", no_planar=True, integrator="bdf", fd_jacobian=False, poses=True)
        self.assertEqual(sim.options, {"rtol": 1e-7, "atol": 1e-9, "threads": 1, "reactions": True,
                                       "fd_jacobian": False, "max_steps": 10**6, "t_stop": None,
                                       "formulation": "joint", "ordering": "amd", "no_planar": True,
                                       "integrator": "bdf", "poses": True, "energy": False})
        self.assertEqual(sim.columns[sim.column("rod1.z") + 1:sim.column("rod1.z") + 5],
                         ["rod1.qw", "rod1.qx", "rod1.qy", "rod1.qz"])
        sim.run(t_end=0.1)
        self.assertEqual(sim.options["t_stop"], 0.1)  # run() set it, as the CLI does
        with self.assertRaises(AttributeError):
            sim.time = 3.0


if __name__ == "__main__":
    support.main()
