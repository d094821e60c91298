"""The rhombic linkage through the Python module against the paper's exact
solution, eq. (83) (kanesim.exact_pendulum): theta = pin1.q of rod 1 at
every 0.01 s over 1 s within 1e-8 rad at rtol 1e-10, atol 1e-12 (the joint
and the maximal path; the error seen is ~1e-10), and theta(1) itself; the
exact solution's own known values: theta(0) = theta0 and theta(T/2) =
-theta0 with the period of the amplitude-20-degree pendulum."""
import math
import unittest

import numpy as np

import support
import kanesim

THETA0 = 0.3490658503988659  # 20 degrees
OMEGA = math.sqrt(6 * 9.81 / (5 * 0.5))


class TestExact(unittest.TestCase):
    def test_exact_solution(self):
        th, thd, thdd = kanesim.exact_pendulum(THETA0, OMEGA, 0.0)
        self.assertEqual(th, THETA0)
        self.assertLess(abs(thd), 1e-15)  # at rest: 0 up to the round-off of the elliptic functions
        self.assertAlmostEqual(thdd, -OMEGA ** 2 * math.sin(THETA0), places=12)
        # the period of the 20-degree pendulum: 2 pi / omega (1 + theta0^2 / 16 + 11 theta0^4 / 3072 + ...)
        T = 2 * math.pi / OMEGA * (1 + THETA0 ** 2 / 16 + 11 * THETA0 ** 4 / 3072 + 173 * THETA0 ** 6 / 737280)
        self.assertAlmostEqual(kanesim.exact_pendulum(THETA0, OMEGA, T / 2)[0], -THETA0, places=7)
        self.assertAlmostEqual(kanesim.exact_pendulum(THETA0, OMEGA, T)[0], THETA0, places=7)

    def test_rhombic_against_eq83(self):
        model = kanesim.load(support.RHOMBIC)
        for formulation in ("joint", "maximal"):
            sim = kanesim.Simulation(model, rtol=1e-10, atol=1e-12, formulation=formulation)
            columns, rows = sim.run(t_end=1.0, dt_out=0.01)
            q = rows[:, sim.column("pin1.q")]
            exact = np.array([kanesim.exact_pendulum(THETA0, OMEGA, t)[0] for t in rows[:, 0]])
            err = np.abs(q - exact).max()
            self.assertLess(err, 1e-8, f"{formulation}: theta error {err:.3g}")
            print(f"{formulation}: max |theta - eq. 83| = {err:.3g} rad")
            self.assertAlmostEqual(rows[-1, 0], 1.0, places=15)
            self.assertLess(abs(q[-1] - kanesim.exact_pendulum(THETA0, OMEGA, 1.0)[0]), 1e-8)


if __name__ == "__main__":
    unittest.main(verbosity=2)
