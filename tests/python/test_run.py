"""Simulation.run against `kanesim run -o -`: the same columns and the same
rows to the last digit the CSV prints (%.17g: every double exactly), also
at an end time off the output grid and when continued; column lookup; the
statistics' keys; an integrator failure (max_steps) and Ctrl-C raising with
the rows computed before them."""
import os
import signal
import threading
import unittest

import numpy as np

import support
import kanesim

STATS_KEYS = {"steps", "res_evals", "jac_evals", "lin_setups", "newton_iters", "newton_fails", "error_test_fails",
              "accel_solves", "colours", "rank_checks", "rank_switches", "tolerance_relaxations", "wall_s",
              "max_position_violation", "max_velocity_violation", "singular_projections", "t", "formulation",
              "planar", "unknowns",
              "newton_nnz", "ordering", "linsol", "integrator"}
LINSOL_KEYS = {"analyses", "factors", "refactors", "rejected", "solves", "analyse_s", "factor_s", "refactor_s",
               "solve_s", "lu_nnz"}


class TestRun(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.model = kanesim.load(support.RHOMBIC)

    def assertRowsEqual(self, rows, ref):
        self.assertEqual(rows.shape, ref.shape)
        self.assertEqual(rows.dtype, np.float64)
        bad = np.argwhere(rows != ref)
        self.assertEqual(len(bad), 0, f"{len(bad)} entries differ, first at {bad[:1]}: "
                         f"{rows[tuple(bad[0])] if len(bad) else ''} vs {ref[tuple(bad[0])] if len(bad) else ''}")

    def test_rows_equal_cli(self):
        for reactions, args in ((True, ["--reactions"]), (False, [])):
            with self.subTest(reactions=reactions):
                header, ref = support.cli_run(support.RHOMBIC, *args)
                sim = kanesim.Simulation(self.model, reactions=reactions)
                columns, rows = sim.run()
                self.assertEqual(columns, header)
                self.assertEqual(sim.columns, header)
                self.assertEqual(rows.shape, (101, len(header)))
                self.assertRowsEqual(rows, ref)
                self.assertEqual(sim.time, 1.0)
                self.assertRowsEqual(sim.row(), ref[-1])

    def test_rows_equal_cli_off_grid_and_options(self):
        """t_end off the dt_out grid (the last row at t_end itself; at 0.33 / 0.03 the grid's 11 dt is
        0.32999999999999996, within 1e-12 of t_end: t_end's row, no extra one), other tolerances, the
        maximal formulation."""
        for t_end, dt, last in ((0.5, 0.03, [0.48, 0.5]), (0.33, 0.03, [0.3, 0.33])):
            with self.subTest(t_end=t_end, dt_out=dt):
                header, ref = support.cli_run(support.RHOMBIC, "--t-end", t_end, "--dt-out", dt, "--rtol", 1e-8,
                                              "--atol", 1e-10, "--formulation", "maximal", "--reactions")
                sim = kanesim.Simulation(self.model, rtol=1e-8, atol=1e-10, formulation="maximal", reactions=True)
                columns, rows = sim.run(t_end=t_end, dt_out=dt)
                self.assertEqual(columns, header)
                self.assertEqual(list(rows[-2:, 0]), last)
                self.assertRowsEqual(rows, ref)
                self.assertEqual(sim.stats()["formulation"], "maximal")

    def test_continued_run(self):
        """With t_stop given the first run() to it gives the CLI's rows; a second one starts with the
        row at the current time; going past t_stop is refused."""
        header, ref = support.cli_run(support.RHOMBIC, "--t-end", 0.5)
        sim = kanesim.Simulation(self.model, t_stop=0.5)
        _, first = sim.run(t_end=0.5)
        self.assertRowsEqual(first, ref)
        _, again = sim.run(t_end=0.5)
        self.assertRowsEqual(again, ref[-1:])
        with self.assertRaises(ValueError) as cm:
            sim.run(t_end=0.6)
        self.assertIn("t_stop", str(cm.exception))

    def test_advance_and_row(self):
        """advance to the CLI's output times gives its rows too, with t_stop = t_end."""
        header, ref = support.cli_run(support.RHOMBIC, "--reactions")
        sim = kanesim.Simulation(self.model, reactions=True, t_stop=1.0)
        rows = [sim.row()]
        for k in range(1, 101):
            sim.advance(1.0 if k == 100 else k * 0.01)
            rows.append(sim.row())
        self.assertRowsEqual(np.array(rows), ref)

    def test_column_lookup(self):
        sim = kanesim.Simulation(self.model, reactions=True)
        columns = sim.columns
        for i, name in enumerate(columns):
            self.assertEqual(sim.column(name), i)
        self.assertEqual(sim.column("t"), 0)
        self.assertEqual(columns[sim.column("pin4.Fy")], "pin4.Fy")
        for name in ("", "pin4", "pin4.fy", "pin5.Fy", "pin4.Fy "):
            with self.assertRaises(KeyError):
                sim.column(name)
        with self.assertRaises(TypeError):
            sim.column(3)
        with self.assertRaises(KeyError):
            kanesim.Simulation(self.model).column("pin4.Fy")

    def test_stats_keys(self):
        sim = kanesim.Simulation(self.model)
        sim.run(t_end=0.2)
        st = sim.stats()
        self.assertEqual(set(st), STATS_KEYS)
        self.assertEqual(set(st["linsol"]), LINSOL_KEYS)
        self.assertGreater(st["steps"], 0)
        self.assertGreaterEqual(st["res_evals"], st["steps"])
        self.assertEqual(st["t"], 0.2)
        self.assertEqual(st["formulation"], self.model.formulation)
        self.assertIn(st["integrator"], ("bdf", "erk"))
        self.assertIsInstance(st["planar"], bool)
        self.assertLess(st["max_position_violation"], 1e-8)
        maximal = kanesim.Simulation(self.model, formulation="maximal")
        maximal.run(t_end=0.2)
        ms = maximal.stats()
        self.assertEqual(ms["formulation"], "maximal")
        self.assertGreater(ms["linsol"]["factors"], 0)
        self.assertGreater(ms["newton_nnz"], 0)

    def test_failure_keeps_rows(self):
        """max_steps reached: kanesim.Error with the library's message and the rows computed before it,
        equal to the first rows of the run without a limit."""
        _, full = kanesim.Simulation(self.model).run()
        sim = kanesim.Simulation(self.model, max_steps=30)
        with self.assertRaises(kanesim.Error) as cm:
            sim.run()
        e = cm.exception
        self.assertRegex(str(e), r"^.*rhombic_linkage\.json: integration stopped at t = [0-9.e-]+: "
                                 r"max_steps \(30\) reached$")
        self.assertEqual(e.code, -7)
        self.assertEqual(e.columns, sim.columns)
        self.assertEqual(e.rows.ndim, 2)
        self.assertEqual(e.rows.shape[1], len(e.columns))
        self.assertTrue(1 <= len(e.rows) < len(full), e.rows.shape)
        self.assertRowsEqual(e.rows, full[:len(e.rows)])
        self.assertEqual(e.time, e.rows[-1, 0])
        self.assertEqual(sim.time, e.time)
        # the failed simulation reports again, without crashing
        with self.assertRaises(kanesim.Error):
            sim.advance(1.0)

    def test_interrupt_keeps_rows(self):
        """SIGINT while run() integrates: KeyboardInterrupt after the row being computed, carrying the rows."""
        model = kanesim.loads(kanesim.gen("chain", 40))
        sim = kanesim.Simulation(model)
        timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
        timer.start()
        try:
            with self.assertRaises(KeyboardInterrupt) as cm:
                sim.run(t_end=1000.0, dt_out=0.01)
        finally:
            timer.cancel()
        rows = cm.exception.rows
        self.assertGreaterEqual(len(rows), 1)
        self.assertLess(len(rows), 100001)
        self.assertEqual(rows[-1, 0], sim.time)
        self.assertEqual(cm.exception.columns, sim.columns)


if __name__ == "__main__":
    support.main()
