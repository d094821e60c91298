"""Threads: the threads option reaches the library (with OpenMP vectors on a
small model, KS_OMP_VECTORS=1: threads=2 gives the CLI's --threads 2 rows
bitwise, within the tolerance of threads=1; a 3-D chain above the split
solver's size takes the split solver on two threads only); two Simulations run in two
Python threads at once give the rows they give one after the other; the GIL
is released while integrating (another Python thread runs meanwhile); one
Simulation used from two threads at once raises RuntimeError, no crash."""
import os

os.environ["KS_OMP_VECTORS"] = "1"  # before the library reads its knobs

import threading
import time
import unittest

import numpy as np

import support
import kanesim


class TestThreads(unittest.TestCase):
    def test_threads_option(self):
        text = kanesim.gen("chain", 30)
        path = os.path.join(os.environ.get("TMPDIR", "/tmp"), f"kanesim_py_chain30_{os.getpid()}.json")
        with open(path, "w") as f:
            f.write(text)
        try:
            env = dict(os.environ, KS_OMP_VECTORS="1")
            model = kanesim.load(path)
            rows = {}
            for threads in (1, 2):
                header, ref = support.cli_run(path, "--t-end", 0.5, "--threads", threads, env=env)
                sim = kanesim.Simulation(model, threads=threads)
                self.assertEqual(sim.options["threads"], threads)
                columns, rows[threads] = sim.run(t_end=0.5)
                self.assertEqual(columns, header)
                self.assertTrue(np.array_equal(rows[threads], ref), f"threads={threads}: rows differ from the CLI's")
        finally:
            os.unlink(path)
        self.assertLess(np.abs(rows[1] - rows[2]).max(), 1e-4)
        # the option reaches the library: a 3-D maximal chain above the split solver's size
        # (20000 unknowns) takes it on two threads only (stats' ordering "-": the split
        # solver's own orders), KLU in the chosen order on one
        big = kanesim.loads(kanesim.gen("chain", 1000))
        for threads, split in ((1, False), (2, True)):
            sim = kanesim.Simulation(big, threads=threads, formulation="maximal", no_planar=True)
            sim.advance(1e-3)
            self.assertEqual(sim.stats()["ordering"] == "-", split, f"threads={threads}: {sim.stats()['ordering']}")
        for bad in (0, 1025, -1):
            with self.assertRaises(ValueError):
                kanesim.Simulation(model, threads=bad)
        for bad in ("2", 2.0, True, None):
            with self.assertRaises(TypeError):
                kanesim.Simulation(model, threads=bad)

    def test_two_python_threads(self):
        """Two sims (of one model and of another) in two threads at once: the serial rows, bit for bit."""
        models = [kanesim.load(support.RHOMBIC), kanesim.loads(kanesim.gen("chain", 60))]
        jobs = [(models[0], dict(reactions=True)), (models[1], {}), (models[0], dict(formulation="maximal"))]
        serial = [kanesim.Simulation(m, **o).run(t_end=1.0)[1] for m, o in jobs]
        results = [None] * len(jobs)

        def work(i):
            m, o = jobs[i]
            results[i] = kanesim.Simulation(m, **o).run(t_end=1.0)[1]

        threads = [threading.Thread(target=work, args=(i,)) for i in range(len(jobs))]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        for i in range(len(jobs)):
            self.assertTrue(np.array_equal(results[i], serial[i]), f"job {i}: rows differ from the serial run")

    def test_gil_released_and_busy(self):
        """While run() integrates in one thread the main thread keeps running Python, and using that
        same Simulation from it raises RuntimeError."""
        sim = kanesim.Simulation(kanesim.loads(kanesim.gen("chain", 100)), integrator="bdf")
        span = {}

        def work():
            span["start"] = time.perf_counter()
            span["rows"] = sim.run(t_end=10.0)[1]
            span["end"] = time.perf_counter()

        worker = threading.Thread(target=work)
        ticks, busy, other = [], 0, []
        worker.start()
        while worker.is_alive():
            ticks.append(time.perf_counter())
            try:
                sim.time
            except RuntimeError as e:
                self.assertIn("in use by another thread", str(e))
                busy += 1
            except Exception as e:  # anything else is a failure
                other.append(e)
            time.sleep(0.001)
        worker.join()
        inside = sum(span["start"] < t < span["end"] for t in ticks)
        duration = span["end"] - span["start"]
        print(f"\n  run() took {duration:.2f} s; the main thread ran {inside} times meanwhile, "
              f"{busy} times refused", end=" ")
        self.assertEqual(other, [])
        self.assertGreater(duration, 0.05)
        self.assertGreaterEqual(inside, 10)
        self.assertGreaterEqual(busy, 1)
        self.assertEqual(span["rows"].shape[0], 1001)
        self.assertEqual(sim.time, 10.0)  # usable again afterwards


if __name__ == "__main__":
    support.main()
