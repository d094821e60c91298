"""Ctrl-C inside one long integration call: a python3 child runs
Simulation.advance / run over a long interval and the test sends it SIGINT:
KeyboardInterrupt comes at once (not at the end of the interval), with the
state at the last time reached and, from run(), the rows computed before it.
In this process: an advance stopped so and called again takes the steps of
an uninterrupted one (same row bit for bit, same step count), and a SIGINT
handler of the caller's that returns, or SIG_IGN, lets the integration go on."""
import os
import signal
import threading
import unittest

import numpy as np

import support
import kanesim

# the child: a 40-rod chain over 5000 s (about a minute of integration), SIGINT expected after "ready"
CHILD = r"""
import json, sys, time, kanesim
call = sys.argv[1]
sim = kanesim.Simulation(kanesim.loads(kanesim.gen("chain", 40)))
out = {"call": call}
try:
    print("ready", flush=True)
    if call == "advance":
        sim.advance(5000.0)
    else:
        sim.run(t_end=5000.0, dt_out=5000.0)  # one output interval: rows at 0 and 5000 only
    out["interrupted"] = False
except KeyboardInterrupt as e:
    out["interrupted"] = True
    out["rows"] = e.rows.tolist() if hasattr(e, "rows") else None
    out["exc_time"] = getattr(e, "time", None)
out["time"] = sim.time
out["steps"] = sim.stats()["steps"]
out["t0_row"] = sim.row().tolist()
print(json.dumps(out), flush=True)
"""

LATENCY_S = 5.0  # SIGINT to the child's answer; the uninterrupted call takes about a minute


class TestInterruptChild(unittest.TestCase):
    def interrupt(self, call):
        """Start the child on call, SIGINT it 0.3 s after it is ready: (its answer, seconds from the signal)."""
        return support.sigint_child(self, CHILD, call, delay=0.3, timeout=LATENCY_S * 4)

    def test_advance(self):
        ans, latency = self.interrupt("advance")
        self.assertTrue(ans["interrupted"], ans)
        self.assertLess(latency, LATENCY_S)
        self.assertGreater(ans["steps"], 0)  # it was inside the integration
        self.assertEqual(ans["time"], 0.0)  # the state stays at the last time reached (the call's start)

    def test_run_one_long_interval(self):
        ans, latency = self.interrupt("run")
        self.assertTrue(ans["interrupted"], ans)
        self.assertLess(latency, LATENCY_S)
        self.assertGreater(ans["steps"], 0)
        self.assertEqual(len(ans["rows"]), 1)  # the row at t = 0, computed before the signal
        self.assertEqual(ans["rows"][0][0], 0.0)
        self.assertEqual(ans["exc_time"], 0.0)
        self.assertEqual(ans["rows"][0], ans["t0_row"])


class TestInterruptHere(unittest.TestCase):
    T = 30.0  # about half a second of the 40-rod chain (SIGINT comes at 0.1 s)

    @classmethod
    def setUpClass(cls):
        cls.model = kanesim.loads(kanesim.gen("chain", 40))
        ref = kanesim.Simulation(cls.model)
        ref.advance(cls.T)
        cls.ref_row, cls.ref_steps = ref.row(), ref.stats()["steps"]

    def sigint_after(self, s):
        timer = threading.Timer(s, os.kill, (os.getpid(), signal.SIGINT))
        timer.start()
        self.addCleanup(timer.cancel)

    def test_resume_takes_the_same_steps(self):
        sim = kanesim.Simulation(self.model)
        self.sigint_after(0.1)
        with self.assertRaises(KeyboardInterrupt):
            sim.advance(self.T)
        self.assertEqual(sim.time, 0.0)
        self.assertLess(sim.stats()["steps"], self.ref_steps)
        sim.advance(self.T)
        self.assertEqual(sim.time, self.T)
        self.assertEqual(sim.stats()["steps"], self.ref_steps)
        self.assertTrue(np.array_equal(sim.row(), self.ref_row), "the resumed advance differs from the uninterrupted")

    def test_own_handler_and_ignore_let_it_go_on(self):
        seen = []
        old = signal.signal(signal.SIGINT, lambda sig, frame: seen.append(sig))
        try:
            sim = kanesim.Simulation(self.model)
            self.sigint_after(0.1)
            sim.advance(self.T)  # the handler returns: no exception
            self.assertEqual(seen, [signal.SIGINT])
            self.assertTrue(np.array_equal(sim.row(), self.ref_row))
            self.assertEqual(sim.stats()["steps"], self.ref_steps)
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            sim = kanesim.Simulation(self.model)
            self.sigint_after(0.1)
            sim.advance(self.T)
            self.assertTrue(np.array_equal(sim.row(), self.ref_row))
            self.assertEqual(signal.getsignal(signal.SIGINT), signal.SIG_IGN)  # left as it was
        finally:
            signal.signal(signal.SIGINT, old)
        self.assertIs(signal.getsignal(signal.SIGINT), old)


if __name__ == "__main__":
    support.main()
