"""Simulation.cancel() from another thread, and Ctrl-C for Sims integrating
outside the main thread (Python runs signal handlers in the main thread only):
  * cancel() from the main thread stops a worker's advance before the
    integrator's next step: kanesim.Cancelled (a kanesim.Error), the state
    at the last time reached, and advance again takes the steps of an
    uninterrupted call (the same row bit for bit, the same step count);
    from run(), the rows so far equal an uninterrupted run's first rows;
  * cancel() with no call running: the next advance stops at once (time
    unchanged), the one after runs;
  * a python3 child runs two Sims in two threads and waits for them; SIGINT
    gives the main thread KeyboardInterrupt and each worker kanesim.Cancelled
    within a few seconds (the calls would take a minute); with a SIGINT handler
    of the child's own that returns, the workers are left to finish."""
import threading
import time
import unittest

import numpy as np

import support
import kanesim

LATENCY_S = 5.0

# the child: two 40-rod chains integrated to 5000 s (about a minute each) in two threads
CHILD = r"""
import concurrent.futures, json, signal, sys, kanesim
own_handler = sys.argv[1] == "own"
t_end = float(sys.argv[2])
if own_handler:
    signal.signal(signal.SIGINT, lambda sig, frame: None)  # a handler that returns: nothing is stopped
sims = [kanesim.Sim(kanesim.gen.chain(40)) for _ in range(2)]
out = {"workers": [], "main": None}
# the pattern FORMAT.md / the docstrings give: futures (an interrupted Thread.join() of CPython
# 3.11 can take a running thread for ended), KeyboardInterrupt caught where the main thread waits
with concurrent.futures.ThreadPoolExecutor(max_workers=2) as ex:
    futures = [ex.submit(s.run, t_end=t_end, dt_out=t_end) for s in sims]
    print("ready", flush=True)
    try:
        concurrent.futures.wait(futures)
        out["main"] = "waited"
    except KeyboardInterrupt:
        out["main"] = "KeyboardInterrupt"
        concurrent.futures.wait(futures)
for f in futures:
    try:
        f.result()
        out["workers"].append("done")
    except kanesim.Cancelled as e:
        out["workers"].append("cancelled at %g with %d rows" % (e.time, len(e.result)))
out["times"] = [s.time for s in sims]
print(json.dumps(out), flush=True)
"""


class TestCancel(unittest.TestCase):
    def setUp(self):
        self.scene = kanesim.gen.chain(40)

    def worker(self, sim, call, *args):
        """Run sim.call(*args) in a thread: (the thread, a dict that gets 'exc' or 'done')."""
        out = {}

        def target():
            try:
                out["value"] = getattr(sim, call)(*args)
                out["done"] = True
            except kanesim.Cancelled as e:
                out["exc"] = e

        t = threading.Thread(target=target)
        t.start()
        return t, out

    def test_cancel_advance_from_another_thread(self):
        sim = kanesim.Sim(self.scene, t_stop=5000.0)
        t, out = self.worker(sim, "advance", 5000.0)
        time.sleep(0.3)
        sent = time.monotonic()
        sim.cancel()
        t.join(LATENCY_S * 4)
        self.assertFalse(t.is_alive(), "cancel() did not stop the advance")
        self.assertLess(time.monotonic() - sent, LATENCY_S)
        e = out.get("exc")
        self.assertIsInstance(e, kanesim.Cancelled, out)
        self.assertIsInstance(e, kanesim.Error)
        self.assertIn("cancelled at t = 0", str(e))
        self.assertEqual(e.code, -7)
        self.assertEqual(sim.time, 0.0)  # the state stays at the last time reached (the call's start)
        self.assertGreater(sim.stats["steps"], 0)  # it was inside the integration
        # advance again goes on with the steps of an uninterrupted call: to 2 s, the same row and step count
        short = kanesim.Sim(self.scene, t_stop=5000.0)
        sim2 = kanesim.Sim(self.scene, t_stop=5000.0)
        t, out = self.worker(sim2, "advance", 2.0)
        sim2.cancel()  # before or during the call: it stops at once or before its next step
        t.join()
        self.assertIn("exc", out)
        sim2.advance(2.0)
        short.advance(2.0)
        self.assertTrue(np.array_equal(sim2.row(), short.row()))
        self.assertEqual(sim2.stats["steps"], short.stats["steps"])

    def test_cancel_run_keeps_rows(self):
        sim = kanesim.Sim(self.scene)
        t, out = self.worker(sim, "run", 5000.0, 0.5)
        time.sleep(0.5)
        sim.cancel()
        t.join(LATENCY_S * 4)
        self.assertFalse(t.is_alive())
        e = out["exc"]
        n = len(e.result)
        self.assertGreater(n, 0)
        self.assertEqual(e.result.columns, sim.columns)
        full = kanesim.Sim(self.scene, t_stop=5000.0).run(t_end=0.5 * (n - 1), dt_out=0.5)
        # the first n rows of an uninterrupted run with the same t_stop (5000: the cancelled run's)
        self.assertTrue(np.array_equal(e.result.rows, full.rows[:n]), (e.result.rows[-1], full.rows[n - 1]))

    def test_cancel_before_a_call(self):
        sim = kanesim.Sim(kanesim.gen.chain(3))
        sim.cancel()
        with self.assertRaises(kanesim.Cancelled):
            sim.advance(0.1)
        self.assertEqual(sim.time, 0.0)
        sim.advance(0.1)  # the request was used up
        self.assertEqual(sim.time, 0.1)


class TestCtrlCWorkers(unittest.TestCase):
    def child(self, mode, t_end):
        """The child in mode ('default' or 'own' handler), SIGINT 0.5 s after it is ready: (answer, latency)."""
        return support.sigint_child(self, CHILD, mode, t_end, delay=0.5, timeout=120.0)

    def test_ctrl_c_cancels_workers(self):
        ans, latency = self.child("default", 5000.0)
        self.assertEqual(ans["main"], "KeyboardInterrupt", ans)
        for w in ans["workers"]:
            self.assertTrue(w and w.startswith("cancelled at "), ans)
        self.assertLess(latency, LATENCY_S, ans)
        self.assertTrue(all(t < 5000.0 for t in ans["times"]), ans)

    def test_own_handler_leaves_workers(self):
        ans, _ = self.child("own", 60.0)  # a few seconds each
        self.assertEqual(ans["main"], "waited", ans)
        self.assertEqual(ans["workers"], ["done", "done"], ans)
        self.assertEqual(ans["times"], [60.0, 60.0], ans)


if __name__ == "__main__":
    unittest.main()
