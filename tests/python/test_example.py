"""lib/python/examples/plot_reaction.py runs: it prints the closure pin's
force at 0, 0.25, .. 1 s equal (to its printed digits) to the CLI's pin4.Fx,
pin4.Fy at those times, and with matplotlib installed (Debian
python3-matplotlib; otherwise that half says it is skipped) writes a PNG."""
import os
import re
import subprocess
import sys
import tempfile
import unittest

import support

EXAMPLE = os.path.join(os.path.dirname(__file__), "..", "..", "lib", "python", "examples", "plot_reaction.py")


class TestExample(unittest.TestCase):
    def run_example(self, *args):
        return subprocess.run([sys.executable, EXAMPLE, *args], capture_output=True, text=True, check=True,
                              env=dict(os.environ)).stdout

    def test_numbers(self):
        out = self.run_example("--no-plot")
        got = [tuple(map(float, m)) for m in re.findall(r"t = ([0-9.]+) s: pin4 F = \(\s*([-0-9.]+),\s*([-0-9.]+)\) N", out)]
        self.assertEqual([g[0] for g in got], [0.0, 0.25, 0.5, 0.75, 1.0])
        header, rows = support.cli_run(support.RHOMBIC, "--reactions", "--rtol", "1e-8", "--atol", "1e-10")
        ix, iy = header.index("pin4.Fx"), header.index("pin4.Fy")
        for t, fx, fy in got:
            k = int(round(t / 0.01))
            self.assertAlmostEqual(rows[k][ix], fx, places=6)
            self.assertAlmostEqual(rows[k][iy], fy, places=6)

    def test_plot(self):
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            self.skipTest("matplotlib not installed (Debian python3-matplotlib)")
        with tempfile.TemporaryDirectory() as d:
            png = os.path.join(d, "pin4.png")
            self.run_example(png)
            with open(png, "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")


if __name__ == "__main__":
    unittest.main(verbosity=2)
