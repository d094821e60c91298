"""Shared by the Python tests (tests/python.cmake runs each test_*.py with
Debian's python3): where the CLI and the scenes are, running the CLI, reading
its CSV. The environment comes from ctest: PYTHONPATH (build/python),
KANESIM_CLI (build/bin/kanesim), KANESIM_SCENES (apps/scenes)."""
import os
import pathlib
import subprocess
import sys

import numpy as np

CLI = os.environ.get("KANESIM_CLI", "kanesim")
SCENES = os.environ.get("KANESIM_SCENES", os.path.join(os.path.dirname(__file__), "..", "..", "apps", "scenes"))
RHOMBIC = os.path.join(SCENES, "rhombic_linkage.json")
TESTS = pathlib.Path(__file__).resolve().parent.parent / "scenes"  # tests/scenes: URDF, MJCF, bad scenes


def cli(*args, check=True, env=None):
    """Run the CLI with args; its CompletedProcess (stdout, stderr as str)."""
    p = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, env=env)
    if check and p.returncode != 0:
        raise AssertionError(f"kanesim {' '.join(map(str, args))}: exit {p.returncode}: {p.stderr}")
    return p


def parse_csv(text):
    """The header (list of names) and the rows (float64 array) of a CSV that
    `kanesim run -o -` wrote. It prints %.17g, which float() reads back to the
    same double, so rows compare exactly."""
    lines = text.splitlines()
    header = lines[0].split(",")
    rows = np.array([[float(x) for x in line.split(",")] for line in lines[1:]], dtype=np.float64)
    return header, rows.reshape(len(lines) - 1, len(header))


def cli_run(scene, *args, env=None):
    """`kanesim run scene args -o -`: (header, rows)."""
    return parse_csv(cli("run", scene, *args, "-o", "-", env=env).stdout)


def write_temp(test, name, text):
    """Write text to a file called name in a temporary folder removed after test (a unittest.TestCase)."""
    import tempfile
    tmp = tempfile.TemporaryDirectory()
    test.addCleanup(tmp.cleanup)
    path = os.path.join(tmp.name, name)
    with open(path, "w") as f:
        f.write(text)
    return path


def pendulum_scene(damping=False):
    """One uniform rod (1 kg, 1 m) on a revolute joint about z at its end,
    released from 60 degrees at rest under gravity 9.81 in -y: E = T + V is
    conserved."""
    return """{
  "name": "rod pendulum",
  "gravity": [0, -9.81, 0],
  "bodies": [{"name": "rod", "mass": 1, "inertia": [1e-4, 0.08333333333333333, 0.08333333333333333]}],
  "joints": [{"name": "pin", "type": "revolute", "parent": "ground", "child": "rod",
              "parent_frame": {"position": [0, 0, 0], "rotation": [0.7071067811865476, 0, 0, -0.7071067811865476]},
              "child_frame": {"position": [-0.5, 0, 0]}, "q0": 1.0471975511965976, "u0": 0}]
}"""


def main():
    """unittest.main with verbose output and the exit status ctest reads."""
    import unittest
    unittest.main(module="__main__", verbosity=2, argv=[sys.argv[0]])


def sigint_child(test, code, *args, delay=0.3, timeout=20.0):
    """Run `python3 -c code args` (the module's interpreter and environment), send it SIGINT delay
    seconds after it prints "ready": (its last stdout line as JSON, seconds from the signal to its
    exit). Fails test when it does not answer within timeout or exits non-zero."""
    import json
    import signal
    import time
    p = subprocess.Popen([sys.executable, "-c", code, *map(str, args)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=os.environ)
    try:
        test.assertEqual(p.stdout.readline().strip(), "ready", p.stderr.read() if p.poll() is not None else "")
        time.sleep(delay)
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        try:
            out, err = p.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            test.fail(f"{' '.join(map(str, args))}: no answer {timeout:.0f} s after SIGINT")
        latency = time.monotonic() - sent
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    test.assertEqual(p.returncode, 0, err)
    return json.loads(out.strip().splitlines()[-1]), latency
