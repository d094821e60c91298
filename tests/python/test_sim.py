"""kanesim.Sim and kanesim.Result, the issue's names: Sim(scene, rtol=, atol=,
formulation=, integrator=, threads=, reactions=, poses=, energy=) runs the
rows `kanesim run` writes with the same options, bit for bit; res['pin1.q']
is that column, against the paper's exact solution (eq. 83); sim.stats is a
dict, sim.check() the structure report with the rhombic linkage's counts;
a failure and Ctrl-C carry the rows so far as a Result."""
import math
import os
import signal
import threading
import unittest

import numpy as np

import support
import kanesim

THETA0 = 0.3490658503988659  # 20 degrees
OMEGA = math.sqrt(6 * 9.81 / (5 * 0.5))


class TestSim(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.scene = kanesim.Scene.load(support.RHOMBIC)

    def test_issue_keywords_equal_cli(self):
        header, ref = support.cli_run(support.RHOMBIC, "--rtol", 1e-8, "--atol", 1e-10, "--formulation", "maximal",
                                      "--integrator", "bdf", "--threads", 1, "--reactions", "--poses", "--energy",
                                      "--t-end", 0.5, "--dt-out", 0.05)
        sim = kanesim.Sim(self.scene, rtol=1e-8, atol=1e-10, formulation="maximal", integrator="bdf", threads=1,
                          reactions=True, poses=True, energy=True)
        self.assertIsInstance(sim, kanesim.Simulation)
        res = sim.run(t_end=0.5, dt_out=0.05)
        self.assertIsInstance(res, kanesim.Result)
        self.assertEqual(res.columns, header)
        self.assertEqual(list(res), header)
        self.assertEqual(res.keys(), header)
        self.assertEqual(len(res), 11)
        self.assertTrue(np.array_equal(res.rows, ref), "Sim.run's rows differ from kanesim run's")
        self.assertIs(np.asarray(res), res.rows)
        for i, name in enumerate(header):
            self.assertIn(name, res)
            self.assertTrue(np.array_equal(res[name], ref[:, i]), name)
        for name in ("pin4.Fy", "rod1.qw", "T", "V"):
            self.assertIn(name, res)
        self.assertEqual(sim.stats["formulation"], "maximal")
        self.assertEqual(sim.stats["integrator"], "bdf")
        self.assertIn("0.5", repr(res))

    def test_column_against_eq83(self):
        res = kanesim.Sim(self.scene, rtol=1e-10, atol=1e-12).run(t_end=1.0, dt_out=0.01)
        exact = np.array([kanesim.exact_pendulum(THETA0, OMEGA, t)[0] for t in res["t"]])
        err = np.abs(res["pin1.q"] - exact).max()
        self.assertLess(err, 1e-8, f"theta error {err:.3g}")
        self.assertEqual(res["t"][-1], 1.0)

    def test_scene_keyword_and_reduced(self):
        """Sim(scene=...) names the scene as the issue writes it (model= still works, not both); the
        reduced formulation runs from Python with the joint path's rows (same iterates: 1e-12)."""
        a = kanesim.Sim(scene=self.scene, formulation="reduced").run(t_end=0.2, dt_out=0.05)
        b = kanesim.Sim(model=self.scene, formulation="joint").run(t_end=0.2, dt_out=0.05)
        self.assertEqual(a.columns, b.columns)
        self.assertLess(np.abs(a.rows - b.rows).max(), 1e-12 * (1 + np.abs(b.rows).max()))
        self.assertEqual(kanesim.Sim(scene=self.scene, formulation="reduced").stats["formulation"], "reduced")
        with self.assertRaises(TypeError):
            kanesim.Sim(scene=self.scene, model=self.scene)

    def test_stats_and_check(self):
        sim = kanesim.Sim(self.scene)
        self.assertEqual(sim.stats["steps"], 0)
        sim.run(t_end=0.2)
        st = sim.stats
        self.assertIsInstance(st, dict)
        self.assertGreater(st["steps"], 0)
        self.assertEqual(st["t"], 0.2)
        self.assertEqual(set(st), set(kanesim.Simulation(self.scene).stats()))
        self.assertIs(sim.scene, self.scene)
        d = sim.check()
        # at the default options: the scene's report, and this Sim's threads and tolerances after the integrator
        self.assertEqual({k: v for k, v in d.items() if k not in ("threads", "rtol", "atol")}, self.scene.check())
        self.assertEqual((d["threads"], d["rtol"], d["atol"]), (1, 1e-6, 1e-8))
        self.assertEqual(list(d).index("threads"), list(d).index("integrator_reason") + 1)
        self.assertEqual((d["bodies"], d["joints"], d["coordinates"], d["constraints"], d["dof"], d["planar"]),
                         (3, 4, 18, 20, 1, True))
        self.assertEqual(kanesim.Sim(kanesim.gen.chain(5)).check()["dof"], 5)

    def test_check_at_options(self):
        """Sim.check() reports what this Sim runs: the formulation and integrator its options choose
        (auto's pick named in the reason), auto's integrator reason at its rtol, its threads and
        tolerances; the formulation agrees with the stats of the run."""
        self.assertEqual(self.scene.check()["formulation"], "reduced")
        d = kanesim.Sim(self.scene, formulation="maximal", threads=2, rtol=1e-9, atol=1e-11).check()
        self.assertEqual((d["formulation"], d["formulation_reason"]),
                         ("maximal", "chosen in the options (auto would pick reduced)"))
        self.assertEqual((d["integrator"], d["integrator_reason"]),
                         ("bdf", "the explicit integrator runs on the joint-coordinate path only (formulation maximal)"))
        self.assertEqual((d["threads"], d["rtol"], d["atol"]), (2, 1e-9, 1e-11))
        sim = kanesim.Sim(self.scene, formulation="joint")
        sim.run(t_end=0.05)
        self.assertEqual(sim.check()["formulation"], sim.stats["formulation"])
        self.assertEqual(sim.check()["formulation"], "joint")
        chain = kanesim.gen.chain(5)
        self.assertIn("at rtol 1e-06)", chain.check()["integrator_reason"])
        self.assertIn("at rtol 1e-09)", kanesim.Sim(chain, rtol=1e-9).check()["integrator_reason"])
        d = kanesim.Sim(chain, integrator="erk").check()
        self.assertEqual((d["integrator"], d["integrator_reason"]), ("erk", "chosen in the options (auto would pick bdf)"))

    def test_failure_carries_result(self):
        full = kanesim.Sim(self.scene).run()
        sim = kanesim.Sim(self.scene, max_steps=30)
        with self.assertRaises(kanesim.Error) as cm:
            sim.run()
        e = cm.exception
        self.assertIsInstance(e.result, kanesim.Result)
        self.assertTrue(np.array_equal(e.result.rows, e.rows))
        self.assertTrue(1 <= len(e.result) < len(full))
        self.assertTrue(np.array_equal(e.result["pin1.q"], full["pin1.q"][:len(e.result)]))

    def test_interrupt_carries_result(self):
        sim = kanesim.Sim(kanesim.gen.chain(40))
        timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
        timer.start()
        self.addCleanup(timer.cancel)
        with self.assertRaises(KeyboardInterrupt) as cm:
            sim.run(t_end=1000.0, dt_out=0.01)
        res = cm.exception.result
        self.assertGreaterEqual(len(res), 1)
        self.assertEqual(res["t"][-1], sim.time)

    def test_misuse(self):
        res = kanesim.Sim(self.scene).run(t_end=0.02)
        with self.assertRaises(KeyError):
            res["pin4.Fy"]  # no reactions asked
        with self.assertRaises(TypeError):
            res[0]
        self.assertNotIn(0, res)
        with self.assertRaises(TypeError):
            kanesim.Result()
        with self.assertRaises(TypeError):
            kanesim.Sim("apps/scenes/rhombic_linkage.json")
        with self.assertRaises(ValueError):
            kanesim.Sim(self.scene, integrator="rk4")
        # the Simulation names stay: run() a (columns, rows) pair, stats() a method
        columns, rows = kanesim.Simulation(self.scene).run(t_end=0.02)
        self.assertTrue(np.array_equal(rows, res.rows))
        self.assertEqual(columns, res.columns)


if __name__ == "__main__":
    support.main()
