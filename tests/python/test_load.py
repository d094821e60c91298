"""kanesim.load / loads / gen and Model against the CLI: the structure report
equals `kanesim check`'s lines, error messages equal the CLI's error lines
(naming the file and the JSON path), warnings equal its warning lines, and
gen's text equals `kanesim gen`'s output byte for byte."""
import math
import os
import pathlib
import tempfile
import unittest
import warnings

import support
import kanesim

BAD_MASS = """{"bodies": [{"name": "a", "mass": 1, "inertia": [1, 1, 1]},
                          {"name": "b", "mass": -2, "inertia": [1, 1, 1]}],
               "joints": [{"name": "j", "type": "revolute", "parent": "ground", "child": "a"}]}"""
UNKNOWN_KEY = """{"bodies": [{"name": "a", "mass": 1, "inertia": [1, 1, 1], "colour": "red"}],
                  "joints": [{"name": "j", "type": "revolute", "parent": "ground", "child": "a",
                              "child_frame": {"position": [-1, 0, 0]}}]}"""


def check_lines(path):
    """`kanesim check path` as (dict of key=value, list of redundant rows)."""
    out = support.cli("check", path).stdout.splitlines()
    keys = dict(line.split("=", 1) for line in out if not line.startswith("redundant_row="))
    return keys, [line.split("=", 1)[1] for line in out if line.startswith("redundant_row=")]


def cli_error(*args):
    """The CLI's error line for args (without 'error: ')."""
    p = support.cli(*args, check=False)
    assert p.returncode != 0, p
    line = [x for x in p.stderr.splitlines() if x.startswith("error: ")][-1]
    return line[len("error: "):]


class TestLoad(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.tmp.cleanup()

    def write(self, name, text):
        path = os.path.join(self.tmp.name, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def test_model_properties(self):
        m = kanesim.load(support.RHOMBIC)
        self.assertEqual(m.bodies, ("rod1", "rod2", "rod3"))
        self.assertEqual(m.joints, ("pin1", "pin2", "pin3", "pin4"))
        self.assertEqual(m.dof, 1)
        self.assertEqual((m.nq, m.nv), (21, 18))
        self.assertTrue(m.planar)
        self.assertIsNone(m.planar_reason)
        self.assertEqual(m.source, support.RHOMBIC)
        self.assertTrue(m.name.startswith("rhombic linkage"))
        self.assertEqual((m.t_end, m.dt_out), (1.0, 0.01))
        self.assertEqual(m.warnings, ())
        keys, _ = check_lines(support.RHOMBIC)
        self.assertEqual(m.formulation, keys["formulation"])
        self.assertEqual(m.formulation_reason, keys["formulation_reason"])
        with self.assertRaises(AttributeError):
            m.dof = 2
        with self.assertRaises(TypeError):
            kanesim.Model()

    def test_check_equals_cli(self):
        """Model.check() has every key `kanesim check` prints, with its value, on every app scene."""
        scenes = sorted(pathlib.Path(support.SCENES).glob("*.json"))
        self.assertGreaterEqual(len(scenes), 8)
        for path in scenes:
            with self.subTest(scene=path.name):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", kanesim.SceneWarning)
                    d = kanesim.load(path).check()
                keys, redundant = check_lines(str(path))
                self.assertEqual(d["redundant_rows"], redundant)
                self.assertEqual(d["planar"], keys["planar"] == "1")
                self.assertEqual(d["planar_reason"], keys.get("planar_reason"))
                for k, v in keys.items():
                    if k not in ("planar", "planar_reason"):
                        self.assertEqual(str(d[k]), v, k)
                self.assertEqual(set(d), set(keys) | {"planar_reason", "redundant_rows"})

    def test_report_equals_cli(self):
        """Model.report() is `kanesim check`'s standard output byte for byte, JSON, URDF and MJCF."""
        scenes = sorted(pathlib.Path(support.SCENES).glob("*.json"))
        scenes += [support.TESTS / "urdf" / "double_pendulum.urdf", support.TESTS / "mjcf" / "four_bar.xml"]
        for path in scenes:
            with self.subTest(scene=path.name):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", kanesim.SceneWarning)
                    m = kanesim.load(path)
                self.assertEqual(m.report(), support.cli("check", path).stdout)

    def test_check_known_answers(self):
        """The rhombic linkage's report (the paper's counts, in the key order check prints): 3 bodies,
        4 joints, 18 coordinates, 20 constraint rows of which the closure pin's 3 out-of-plane rows are
        dependent, 1 dof, one loop block, planar."""
        d = kanesim.load(support.RHOMBIC).check()
        self.assertEqual(list(d), ["bodies", "joints", "coordinates", "constraints", "redundant", "dof",
                                   "loop_blocks", "loop_closures", "formulation", "formulation_reason",
                                   "integrator", "integrator_reason", "planar", "planar_reason", "redundant_rows"])
        self.assertEqual({k: d[k] for k in ("bodies", "joints", "coordinates", "constraints", "redundant", "dof",
                                            "loop_blocks", "loop_closures")},
                         dict(bodies=3, joints=4, coordinates=18, constraints=20, redundant=3, dof=1,
                              loop_blocks=1, loop_closures=1))
        self.assertIs(d["planar"], True)
        self.assertIsNone(d["planar_reason"])
        self.assertEqual(d["redundant_rows"], ["pin3.fz", "pin3.mx", "pin3.my"])
        self.assertEqual(d["formulation"], "reduced")
        self.assertIsInstance(d["formulation_reason"], str)
        # a 3-D rope: not planar, with the reason as a str; no dependent rows
        rope = kanesim.loads(kanesim.gen("rope", 3)).check()
        self.assertIs(rope["planar"], False)
        self.assertIsInstance(rope["planar_reason"], str)
        self.assertTrue(rope["planar_reason"])
        self.assertEqual((rope["bodies"], rope["dof"], rope["redundant_rows"]), (3, 9, []))

    def test_assembly_report(self):
        """four_bar.json with the rocker held at its q0 and 0.5 rad/s and the crank given 1.25 rad: the
        assembly brings the crank back to 60 degrees (1.25 - pi/3 rad, the other joints' q0 already fit
        that pose) and the coupler pin's rate is the largest (1.80489 rad/s, tests/test_adjustment.c's
        velocity analysis); check() gives the amounts as floats, and the warning equals the CLI's."""
        text = pathlib.Path(support.SCENES, "four_bar.json").read_text()
        text = text.replace('"q0": 1.0471975511965976, "u0": 0}', '"q0": 1.25, "u0": 0}')
        text = text.replace('"q0": 1.4530116432395255, "u0": 0}',
                            '"q0": 1.4530116432395255, "u0": 0.5, "hold": true}')
        path = self.write("moved_crank.json", text)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            d = kanesim.load(path).check()
        self.assertAlmostEqual(d["assembly_q"], 1.25 - math.pi / 3, delta=1e-6)
        self.assertEqual((d["assembly_q_unit"], d["assembly_q_at"]), ("rad", "crank_pin.q"))
        self.assertAlmostEqual(d["assembly_u"], 1.80489, delta=1e-5)
        self.assertEqual((d["assembly_u_unit"], d["assembly_u_at"]), ("rad/s", "coupler_pin.u"))
        cli = support.cli("check", path)
        self.assertEqual([str(w.message) for w in caught],
                         [x[len("warning: "):] for x in cli.stderr.splitlines() if x.startswith("warning: ")])
        self.assertIn("largest q change 0.203 rad at joint 'crank_pin' (crank_pin.q), largest u change 1.8 rad/s "
                      "at joint 'coupler_pin' (coupler_pin.u)", str(caught[0].message))
        keys, _ = check_lines(path)
        self.assertEqual({k: v for k, v in keys.items() if k.startswith("assembly")},
                         {k: str(v) for k, v in d.items() if k.startswith("assembly")})

    def test_load_errors_name_file_and_path(self):
        path = self.write("bad_mass.json", BAD_MASS)
        with self.assertRaises(kanesim.Error) as cm:
            kanesim.load(path)
        msg = str(cm.exception)
        self.assertEqual(msg, cli_error("check", path))
        self.assertTrue(msg.startswith(path + ":2:49: bodies[1].mass"), msg)  # the value -2: line 2, column 49
        self.assertEqual(cm.exception.code, -3)
        self.assertEqual(cm.exception.status, "invalid scene")
        self.assertIsInstance(cm.exception, RuntimeError)
        # os.PathLike and bytes are paths too
        with self.assertRaises(kanesim.Error):
            kanesim.load(pathlib.Path(path))
        with self.assertRaises(kanesim.Error):
            kanesim.load(os.fsencode(path))

    def test_load_missing_file(self):
        path = os.path.join(self.tmp.name, "nowhere.json")
        with self.assertRaises(kanesim.Error) as cm:
            kanesim.load(path)
        self.assertEqual(str(cm.exception), cli_error("check", path))
        self.assertIn(path, str(cm.exception))
        self.assertEqual(cm.exception.code, -1)

    def test_malformed_json_line_and_column(self):
        path = self.write("cut.json", '{"bodies": [\n  {"name": "a", "mass": }\n')
        with self.assertRaises(kanesim.Error) as cm:
            kanesim.load(path)
        self.assertEqual(str(cm.exception), cli_error("check", path))
        self.assertTrue(str(cm.exception).startswith(path + ":2:"), str(cm.exception))
        with self.assertRaises(kanesim.Error) as cm:
            kanesim.loads('{"bodies": [\n  {"name": "a", "mass": }\n')
        self.assertTrue(str(cm.exception).startswith("<string>:2:"), str(cm.exception))

    def test_loads_source_names_messages(self):
        with self.assertRaises(kanesim.Error) as cm:
            kanesim.loads(BAD_MASS, source="mine.json")
        self.assertTrue(str(cm.exception).startswith("mine.json:2:49: bodies[1].mass"), str(cm.exception))
        with self.assertRaises(kanesim.Error) as cm:
            kanesim.loads(BAD_MASS)
        self.assertTrue(str(cm.exception).startswith("<string>:2:49: bodies[1].mass"), str(cm.exception))
        m = kanesim.loads(pathlib.Path(support.RHOMBIC).read_text(), "r.json")
        self.assertEqual(m.source, "r.json")
        self.assertEqual(m.check(), kanesim.load(support.RHOMBIC).check())

    def test_wrong_types(self):
        for bad in (None, 3, ["a.json"]):
            with self.assertRaises(TypeError):
                kanesim.load(bad)
        with self.assertRaises(TypeError):
            kanesim.loads(b"{}")
        with self.assertRaises(TypeError):
            kanesim.loads("{}", source=1)
        with self.assertRaises(ValueError):
            kanesim.load("a\0b.json")

    def test_warnings_equal_cli(self):
        path = self.write("unknown_key.json", UNKNOWN_KEY)
        cli_warnings = [x[len("warning: "):] for x in support.cli("check", path).stderr.splitlines()
                        if x.startswith("warning: ")]
        self.assertEqual(len(cli_warnings), 1, cli_warnings)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            m = kanesim.load(path)
        self.assertEqual(list(m.warnings), cli_warnings)
        self.assertEqual([str(w.message) for w in caught], cli_warnings)
        self.assertTrue(all(issubclass(w.category, kanesim.SceneWarning) for w in caught))
        with warnings.catch_warnings():
            warnings.simplefilter("error", kanesim.SceneWarning)
            with self.assertRaises(kanesim.SceneWarning):
                kanesim.load(path)


class TestGen(unittest.TestCase):
    CASES = [("chain", {"n": 7}, ["chain", "--n", 7], 7),
             ("ladder", {"n": 3}, ["ladder", "--n", 3], 9),
             ("fourbars", {"n": 2}, ["fourbars", "--n", 2], None),
             ("rope", {"n": 4}, ["rope", "--n", 4], 4),
             ("ropeladder", {"n": 2}, ["ropeladder", "--n", 2], 6),
             ("tree", {"depth": 3, "branching": 2}, ["tree", "--depth", 3, "--branching", 2], 7)]

    def test_text_equals_cli_and_loads(self):
        for kind, kw, args, nbody in self.CASES:
            with self.subTest(kind=kind):
                text = kanesim.gen(kind, **kw)
                self.assertEqual(text, support.cli("gen", *args).stdout)
                m = kanesim.loads(text, source=f"<gen {kind}>")
                if nbody is not None:
                    self.assertEqual(len(m.bodies), nbody)
                self.assertGreaterEqual(m.dof, 1)

    def test_positional_n(self):
        self.assertEqual(kanesim.gen("chain", 3), kanesim.gen("chain", n=3))

    def test_errors(self):
        with self.assertRaises(ValueError):
            kanesim.gen("chains", 3)
        with self.assertRaises(ValueError):
            kanesim.gen("chain", 0)
        with self.assertRaises(ValueError):
            kanesim.gen("chain", 10**6 + 1)
        with self.assertRaises(ValueError):
            kanesim.gen("ropeladder", 400000)
        with self.assertRaises(ValueError):
            kanesim.gen("tree", depth=30, branching=3)
        for call in (lambda: kanesim.gen("chain"), lambda: kanesim.gen("chain", "3"),
                     lambda: kanesim.gen("chain", 2.0), lambda: kanesim.gen("chain", True),
                     lambda: kanesim.gen("tree", 3), lambda: kanesim.gen("tree", depth=3),
                     lambda: kanesim.gen("chain", 3, depth=2), lambda: kanesim.gen(3, 3)):
            with self.assertRaises(TypeError):
                call()


if __name__ == "__main__":
    support.main()
