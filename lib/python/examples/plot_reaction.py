"""Plot a joint reaction of the rhombic linkage with matplotlib.

    PYTHONPATH=build/python /usr/bin/python3 lib/python/examples/plot_reaction.py [OUT.png]

Runs apps/scenes/rhombic_linkage.json with joint loads for 1 s, prints the
closure pin's force at a few times, and plots pin4.Fx and pin4.Fy against t
into OUT.png (default rhombic_pin4.png) when matplotlib is installed (Debian:
python3-matplotlib); --no-plot only prints.
"""
import os
import sys

import kanesim

here = os.path.dirname(os.path.abspath(__file__))
scene = os.path.join(here, "..", "..", "..", "apps", "scenes", "rhombic_linkage.json")
args = [a for a in sys.argv[1:] if a != "--no-plot"]
out = args[0] if args else "rhombic_pin4.png"

sim = kanesim.Sim(kanesim.Scene.load(scene), reactions=True, rtol=1e-8, atol=1e-10)
res = sim.run(t_end=1.0, dt_out=0.01)  # a kanesim.Result: columns by name
t, fx, fy = res["t"], res["pin4.Fx"], res["pin4.Fy"]
for k in range(0, len(t), 25):
    print(f"t = {t[k]:.2f} s: pin4 F = ({fx[k]: .6f}, {fy[k]: .6f}) N")

if "--no-plot" not in sys.argv[1:]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(t, fx, label="pin4.Fx")
    ax.plot(t, fy, label="pin4.Fy")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("force on rod 3 (N)")
    ax.set_title("rhombic linkage: the closure pin's reaction")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")
