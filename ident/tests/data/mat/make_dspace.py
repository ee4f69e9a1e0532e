"""Write dspace_run.mat and mixed_v5.mat with SciPy's MAT v5 writer (scipy.io.savemat).

dspace_run.mat imitates a dSPACE ControlDesk recording: one struct variable `run` with
`X(1).Name/Data` (time, 0.5 ms steps) and `Y(k).Name/Data/Unit` (three signals), compressed.
mixed_v5.mat holds a real and a complex double matrix, single/int16/uint8 arrays, a char array
and a cell, uncompressed, to exercise every class the reader maps.
Usage: python3 make_dspace.py   (writes both files next to this script)"""
import numpy as np
import scipy.io as sio

n = 200
t = np.arange(n) * 5e-4
sig = {
    "Model Root/Plant/ldv": np.sin(2 * np.pi * 40 * t),
    "Model Root/Ctrl/piezo1": 0.5 * np.cos(2 * np.pi * 40 * t),
    "Model Root/Shaker/force": np.linspace(-1.0, 1.0, n),
}
X = np.zeros((1, 1), dtype=[("Name", object), ("Type", object), ("Data", object), ("Unit", object)])
X[0, 0] = ("Time", "Time", t.reshape(1, -1), "s")
Y = np.zeros((1, 3), dtype=[("Name", object), ("Type", object), ("Data", object), ("Unit", object)])
for k, (name, v) in enumerate(sig.items()):
    Y[0, k] = (name, "Value", v.reshape(1, -1), "V")
run = {"Description": "avc test recording", "X": X, "Y": Y, "Capture": {"SamplingPeriod": 5e-4}}
sio.savemat("dspace_run.mat", {"run": run}, do_compression=True)

sio.savemat(
    "mixed_v5.mat",
    {
        "m": np.arange(6.0).reshape(2, 3),
        "z": np.array([[1 + 2j, 3 - 4j]]),
        "s": np.array([1.5, -2.25], dtype=np.float32),
        "i": np.array([[-3, 7]], dtype=np.int16),
        "u": np.array([[250]], dtype=np.uint8),
        "c": "hello",
        "cell": np.array([[np.array([[1.0]]), "x"]], dtype=object),
    },
    do_compression=False,
)
