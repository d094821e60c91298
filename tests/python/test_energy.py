"""Simulation.energy() on a rod pendulum (1 kg, 1 m, pivoted at its end,
released at rest from 60 degrees, no damping; support.pendulum_scene):

* the split into kinetic and potential equals what the rows give
  independently: T = I_O u^2 / 2 with I_O = m L^2 / 3 = 1/3 kg m^2 about the
  pivot, V = m g y of the rod's centre (column rod.y), within rtol E_s (the
  joint path: round-off, 4e-16 J; the maximal path's speeds keep the joint
  rows only to the tolerance, so T from them and from the joint rate u
  differ at that level: 1.1e-9 J observed);
* T + V is conserved over 1 s (0.6 of the period 2 pi / 3.84 s) within
  100 rtol E_s, E_s = m g L / 2 = 4.905 J the energy scale. Why that bound:
  each accepted step keeps its local error within rtol |y| + atol of the
  coordinates and speeds (atol = rtol / 100 here, below rtol |y| except at
  the turning points); for an oscillator over less than one period the
  local errors add up at most linearly, to a global error of a few rtol per
  unit time in theta and in theta' / omega, and the energy error is to first
  order E_s (|d theta| + |d theta'| / omega). Observed at rtol 1e-8: 0.25
  to 3 rtol E_s on the three paths (joint/bdf, joint/erk, maximal/bdf;
  printed), so 100 rtol E_s leaves a margin of 30 and still fails by orders
  of magnitude for a wrong energy (T alone changes by over 1 J) or state."""
import math
import unittest

import numpy as np

import support
import kanesim

M, L, G = 1.0, 1.0, 9.81
E_SCALE = M * G * L / 2
RTOL = 1e-8


class TestEnergy(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.model = kanesim.loads(support.pendulum_scene(), source="<pendulum>")

    def energies(self, **options):
        sim = kanesim.Simulation(self.model, rtol=RTOL, atol=RTOL / 100, t_stop=1.0, **options)
        rows, energies = [], []
        for k in range(101):
            if k:
                sim.advance(1.0 if k == 100 else k * 0.01)
            rows.append(sim.row())
            energies.append(sim.energy())
        return sim, np.array(rows), np.array(energies)

    def test_initial_energy(self):
        sim = kanesim.Simulation(self.model)
        kinetic, potential = sim.energy()
        self.assertEqual(kinetic, 0.0)
        self.assertAlmostEqual(potential, -M * G * L / 2 * math.cos(math.pi / 3), delta=1e-14)

    def test_conserved_and_split(self):
        for formulation, integrator in (("joint", "bdf"), ("joint", "erk"), ("maximal", "bdf")):
            with self.subTest(formulation=formulation, integrator=integrator):
                sim, rows, e = self.energies(formulation=formulation, integrator=integrator)
                self.assertEqual(sim.stats()["integrator"], integrator)
                u = rows[:, sim.column("pin.u")]
                y = rows[:, sim.column("rod.y")]
                split = max(np.abs(e[:, 0] - (M * L * L / 3) * u * u / 2).max(),
                            np.abs(e[:, 1] - M * G * y).max())
                self.assertLess(split, RTOL * E_SCALE)
                total = e.sum(axis=1)
                drift = np.abs(total - total[0]).max()
                print(f"\n  {formulation}/{integrator}: energy drift {drift:.3g} J = "
                      f"{drift / (RTOL * E_SCALE):.3g} rtol E_s; split {split:.2g} J", end=" ")
                self.assertLess(drift, 100 * RTOL * E_SCALE)
                self.assertGreater(np.ptp(e[:, 0]), 1.0)  # it does swing: T goes from 0 to over 1 J


if __name__ == "__main__":
    support.main()
