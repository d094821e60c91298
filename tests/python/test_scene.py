"""The issue's names for making scenes: kanesim.Scene (the Model type) with
Scene.load / Scene.loads / Scene.from_dict, and kanesim.gen.chain(n) and the
other generators giving Scenes; each against the CLI (its check report byte
for byte, its rows bit for bit, its error lines)."""
import copy
import json
import math
import re
import unittest
import warnings

import numpy as np

import support
import kanesim


def rhombic_dict():
    with open(support.RHOMBIC) as f:
        return json.load(f)


class TestScene(unittest.TestCase):
    def test_scene_is_model(self):
        self.assertIs(kanesim.Scene, kanesim.Model)
        s = kanesim.Scene.load(support.RHOMBIC)
        self.assertIsInstance(s, kanesim.Scene)
        self.assertEqual(s.source, support.RHOMBIC)
        self.assertEqual(s.report(), support.cli("check", support.RHOMBIC).stdout)
        self.assertEqual(kanesim.Scene.loads(open(support.RHOMBIC).read(), source="r.json").report(), s.report())

    def test_load_urdf_and_mjcf(self):
        """Scene.load takes every model the CLI takes: URDF and MJCF too."""
        for path in (support.TESTS / "urdf" / "double_pendulum.urdf", support.TESTS / "mjcf" / "four_bar.xml"):
            with self.subTest(model=path.name):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", kanesim.SceneWarning)
                    s = kanesim.Scene.load(path)
                self.assertEqual(s.report(), support.cli("check", path).stdout)
                header, ref = support.cli_run(path, "--t-end", 0.2)
                columns, rows = kanesim.Simulation(s).run(t_end=0.2)
                self.assertEqual(columns, header)
                self.assertTrue(np.array_equal(rows, ref))

    def test_from_dict_equals_file(self):
        s = kanesim.Scene.from_dict(rhombic_dict())
        self.assertEqual(s.source, "<dict>")
        self.assertEqual(s.check(), kanesim.Scene.load(support.RHOMBIC).check())
        header, ref = support.cli_run(support.RHOMBIC, "--reactions")
        columns, rows = kanesim.Simulation(s, reactions=True).run()
        self.assertEqual(columns, header)
        self.assertTrue(np.array_equal(rows, ref), "from_dict's rows differ from the file's")
        self.assertEqual(kanesim.Scene.from_dict(rhombic_dict(), source="mine").source, "mine")

    def test_from_dict_numpy_values(self):
        """numpy arrays and scalars are lists and numbers: the same scene."""
        d = rhombic_dict()
        for b in d["bodies"]:
            b["inertia"] = np.array(b["inertia"])
            b["mass"] = np.float64(b["mass"])
        d["gravity"] = [np.int64(x) if x == 0 else x for x in d["gravity"]]  # not a float: json needs tolist()
        plain = rhombic_dict()
        self.assertEqual(kanesim.Scene.from_dict(d).check(), kanesim.Scene.from_dict(plain).check())
        _, a = kanesim.Simulation(kanesim.Scene.from_dict(d)).run(t_end=0.1)
        _, b = kanesim.Simulation(kanesim.Scene.from_dict(plain)).run(t_end=0.1)
        self.assertTrue(np.array_equal(a, b))

    def test_from_dict_errors(self):
        """A bad value: the CLI's message for the same scene in a file, with <dict> for the file name and
        no line:column (json.dumps's text is not the user's)."""
        d = rhombic_dict()
        d["bodies"][1]["mass"] = -2
        path = support.write_temp(self, "bad.json", json.dumps(d))
        cli_line = [x for x in support.cli("check", path, check=False).stderr.splitlines()
                    if x.startswith("error: ")][-1][len("error: "):]
        with self.assertRaises(kanesim.Error) as cm:
            kanesim.Scene.from_dict(d)
        self.assertTrue(cli_line.startswith(path + ":1:"), cli_line)  # the file: one line of json.dumps
        self.assertEqual(str(cm.exception), re.sub("^" + re.escape(path) + r":1:[0-9]+: ", "<dict>: ", cli_line))
        self.assertTrue(str(cm.exception).startswith("<dict>: bodies[1].mass"), str(cm.exception))
        bad = copy.deepcopy(rhombic_dict())
        bad["gravity"][1] = math.nan
        with self.assertRaises(ValueError):
            kanesim.Scene.from_dict(bad)
        bad["gravity"][1] = object()
        with self.assertRaises(TypeError):
            kanesim.Scene.from_dict(bad)
        for notdict in ([], "{}", None):
            with self.assertRaises(TypeError):
                kanesim.Scene.from_dict(notdict)


class TestGenScenes(unittest.TestCase):
    CASES = [("chain", (7,), "gen:chain:n=7", 7), ("ladder", (3,), "gen:ladder:n=3", 9),
             ("fourbars", (2,), "gen:fourbars:n=2", None), ("rope", (4,), "gen:rope:n=4", 4),
             ("ropeladder", (2,), "gen:ropeladder:n=2", 6), ("tree", (3, 2), "gen:tree:depth=3:branching=2", 7)]

    def test_generators_equal_cli(self):
        for kind, args, spec, nbody in self.CASES:
            with self.subTest(kind=kind):
                s = getattr(kanesim.gen, kind)(*args)
                self.assertIsInstance(s, kanesim.Scene)
                self.assertEqual(s.source, f"<gen {kind}>")
                self.assertEqual(s.report(), support.cli("check", spec).stdout)
                if nbody is not None:
                    self.assertEqual(len(s.bodies), nbody)

    def test_chain_rows_equal_cli(self):
        header, ref = support.cli_run("gen:chain:n=12", "--t-end", 0.3)
        columns, rows = kanesim.Simulation(kanesim.gen.chain(12)).run(t_end=0.3)
        self.assertEqual(columns, header)
        self.assertTrue(np.array_equal(rows, ref))
        self.assertEqual(kanesim.gen.chain(n=3).report(), kanesim.loads(kanesim.gen("chain", 3)).report())

    def test_errors(self):
        for call in (lambda: kanesim.gen.chain(0), lambda: kanesim.gen.chain(10**6 + 1),
                     lambda: kanesim.gen.ropeladder(400000), lambda: kanesim.gen.tree(30, 3)):
            with self.assertRaises(ValueError):
                call()
        for call in (lambda: kanesim.gen.chain(), lambda: kanesim.gen.chain("3"), lambda: kanesim.gen.chain(2.0),
                     lambda: kanesim.gen.chain(True), lambda: kanesim.gen.tree(3), lambda: kanesim.gen.rope(3, 4),
                     lambda: type(kanesim.gen)()):
            with self.assertRaises(TypeError):
                call()
        self.assertIn("gen.chain(n)", kanesim.gen.__doc__)


if __name__ == "__main__":
    support.main()
