"""The cost of one controller step called from Python (a release build: `pip install ./python`).

Designs the README pipeline's repetitive MPC, feeds it the measurements of the Rust pulse run
and times `step(float)`, `step(array)` and `step_into(array, out)` with timeit (best of 7
repeats of 20000 steps). Run from the repository root: `python python/examples/step_cost.py`.
"""

import timeit
from pathlib import Path

import numpy as np

import avc

DATA = Path(__file__).resolve().parents[2] / "datasets"

f, h, _ = avc.read_frf(DATA / "rig" / "plant_frf.csv")
plant = avc.identify(f, h, 6, fmax=250.0, d_zero=True,
                     inputs=["piezo1", "piezo2", "shaker"], outputs=["ldv"])
design = avc.design(plant, DATA / "appendix_a" / "disturbance.json", DATA / "rig" / "design.toml")
y = avc.simulate(design, "pulse", ["mpc"])["mpc"]["ldv"]
ys = [float(v) for v in y]
ya = [np.array([v]) for v in y]
out = np.empty(len(design.inputs))
ctl = design.controller(drc=False)


def loop_float():
    for v in ys:
        ctl.step(v)


def loop_array():
    for v in ya:
        ctl.step(v)


def loop_into():
    for v in ya:
        ctl.step_into(v, out)


def loop_python_only():
    for v in ya:
        pass


for name, fn in [("step(float)", loop_float), ("step(array)", loop_array),
                 ("step_into(array, out)", loop_into), ("empty loop", loop_python_only)]:
    ctl.reset()
    best = min(timeit.repeat(fn, number=1, repeat=7)) / len(y)
    print(f"{name:24s} {best * 1e6:7.3f} us per step")
