"""python.install: `cmake --install BUILD --prefix WORK/prefix`, then the
module imported from WORK/prefix/INSTALL_DIR alone (a fresh interpreter,
PYTHONPATH the installed folder only, run from an empty folder): it is the
installed file, and its rows of the rhombic linkage equal the CLI's, through
Simulation.run and through Sim.run's Result.

    check_install.py CMAKE BUILD WORK INSTALL_DIR"""
import io
import os
import shutil
import subprocess
import sys

import numpy as np

import support

cmake, build, work, install_dir = sys.argv[1:5]
prefix = os.path.join(work, "prefix")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
subprocess.run([cmake, "--install", build, "--prefix", prefix], check=True, stdout=subprocess.DEVNULL)
if os.path.isabs(install_dir):
    sys.exit(f"python.install: KANESIM_PYTHON_INSTALL_DIR is absolute ({install_dir}): not under the prefix")
site = os.path.join(prefix, install_dir)
env = dict(os.environ, PYTHONPATH=site)
env.pop("KS_OMP_VECTORS", None)
code = f"""
import sys, numpy as np, kanesim
assert kanesim.__file__.startswith({site!r}), kanesim.__file__
sim = kanesim.Simulation(kanesim.load({support.RHOMBIC!r}), reactions=True)
columns, rows = sim.run()
res = kanesim.Sim(kanesim.Scene.load({support.RHOMBIC!r}), reactions=True).run()  # the issue's names
assert res.columns == columns and np.array_equal(res.rows, rows) and np.array_equal(res["pin4.Fy"], rows[:, sim.column("pin4.Fy")])
np.save(sys.stdout.buffer, rows)
print(",".join(columns), file=sys.stderr)
"""
p = subprocess.run([sys.executable, "-c", code], env=env, cwd=work, capture_output=True)
if p.returncode != 0:
    sys.exit(f"python.install: the installed module failed:\n{p.stderr.decode()}")
rows = np.load(io.BytesIO(p.stdout))
header, ref = support.cli_run(support.RHOMBIC, "--reactions")
if p.stderr.decode().strip().split(",") != header or not np.array_equal(rows, ref):
    sys.exit("python.install: the installed module's rows differ from the CLI's")
print(f"python.install: {os.path.relpath(site, prefix)}/kanesim*.so imported from the prefix; "
      f"{rows.shape[0]} rows equal the CLI's")
