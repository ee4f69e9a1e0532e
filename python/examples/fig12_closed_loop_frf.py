"""Fig. 12 of the paper from Python: the closed-loop FRF shaker -> tip velocity of every
controller in the random test, the way `avc paper` makes it.

1. identify the 6-state plant (1-250 Hz) and the 12-state disturbance path (1-800 Hz) from the
   rig's measured FRFs (datasets/rig), D = 0, as `analysis::paper::stages::identify`;
2. the disturbance generator S = the path's A (no inputs), the repetitive MPC with the rig
   settings of datasets/rig/design.toml (`analysis::paper::stages::design`);
3. the random scenario (0-800 Hz, 58.7 s) on the rig's truth model for open, mpc, mpc-drc,
   pid and lqg;
4. each run's H1 shaker -> ldv with the paper's plan (Hann, 0.125 Hz lines = 16000 samples,
   2/3 overlap), written as one FRF CSV (one output column per controller) and, with
   matplotlib installed, drawn; the attenuation per mode (`avc.analyze` with the same plan)
   is printed next to the committed reports/paper/summary.json.

Run from anywhere: `python python/examples/fig12_closed_loop_frf.py [OUT_DIR]` (default
./fig12). About a minute with a release build.
"""

import json
import sys
from pathlib import Path

import numpy as np

import avc

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "datasets" / "rig"
CONTROLLERS = ["open", "mpc", "mpc-drc", "pid", "lqg"]

out = Path(sys.argv[1] if len(sys.argv) > 1 else "fig12")
out.mkdir(parents=True, exist_ok=True)

# 1. identification
f, h, _ = avc.read_frf(DATA / "plant_frf.csv")
plant = avc.identify(f, h, 6, fmin=1.0, fmax=250.0, d_zero=True,
                     inputs=["piezo1", "piezo2", "shaker"], outputs=["ldv"])
f, h, _ = avc.read_frf(DATA / "disturbance_frf.csv")
path = avc.identify(f, h, 12, fmin=1.0, fmax=800.0, d_zero=True,
                    inputs=["shaker"], outputs=["ldv"])
print("plant modes (Hz, damping):\n", plant.modes())

# 2. the generator S and the design
n = path.a.shape[0]
generator = avc.Model(path.a, np.zeros((n, 0)), path.c, np.zeros((1, 0)), outputs=["d"])
design = avc.design(plant, generator, DATA / "design.toml")
print(design)

# 3. the random test
runs = avc.simulate(design, "random", CONTROLLERS)
fs = runs.fs

# 4. Fig. 12's data: H1 shaker -> ldv per controller, the paper's Welch plan
nperseg = round(fs / 0.125)
plan = dict(nperseg=nperseg, noverlap=round(2 * nperseg / 3), window="hann",
            detrend="constant", fmin=0.0, fmax=800.0)
frfs = {c: avc.frf(runs[c]["shaker"], runs[c]["ldv"], fs, **plan) for c in CONTROLLERS}
lines = frfs["open"].f
h = np.stack([frfs[c].h[:, 0, 0] for c in CONTROLLERS], axis=1)[:, :, None]
coh = np.stack([frfs[c].coherence[:, 0, 0] for c in CONTROLLERS], axis=1)[:, :, None]
avc.write_frf(out / "fig12_closed_loop_frf.csv", lines, h, coh, outputs=CONTROLLERS,
              inputs=["shaker"], comments=["Fig. 12: closed-loop H1 shaker -> ldv per controller "
                                           "(random test), the paper's Welch plan"])
print(f"wrote {out / 'fig12_closed_loop_frf.csv'} ({len(lines)} lines, {frfs['open'].averages} averages)")

# the numbers of the figure against the committed report
results = avc.analyze(runs, nperseg=nperseg)
summary = json.loads((REPO / "reports" / "paper" / "summary.json").read_text())
paper = {c["controller"]: c for s in summary["scenarios"] if s["scenario"] == "random"
         for c in s["controllers"]}
print(f"{'controller':10s} {'mode Hz':>9s} {'here dB':>9s} {'report dB':>10s}")
for run in results["runs"][1:]:
    reported = {round(m["mode_hz"], 2): m["attenuation_db"]
                for m in paper[run["controller"]]["attenuation"]}
    for m in run["versus_open"]["modes"]:
        here = (m["attenuation"] or {}).get("attenuation_db", float("nan"))
        print(f"{run['controller']:10s} {m['freq_hz']:9.2f} {here:9.2f} "
              f"{reported.get(round(m['freq_hz'], 2), float('nan')):10.2f}")

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.exit(0)
fig, (mag, ph) = plt.subplots(2, 1, figsize=(10, 7), sharex=True,
                             gridspec_kw={"height_ratios": [2, 1]})
keep = lines >= 1.0
styles = {"open": ("black", "-"), "mpc": ("tab:blue", "-"), "mpc-drc": ("tab:orange", "--"),
          "pid": ("tab:green", "-"), "lqg": ("tab:pink", "-")}
for c in CONTROLLERS:
    color, ls = styles[c]
    hc = frfs[c].h[keep, 0, 0]
    mag.semilogx(lines[keep], 20 * np.log10(np.abs(hc)), color=color, ls=ls, lw=1.2, label=c)
    ph.semilogx(lines[keep], np.degrees(np.unwrap(np.angle(hc))), color=color, ls=ls, lw=1.2)
mag.set(ylabel="magnitude [dB re 1 m/s per N]", xlim=(1, 800),
        title="Fig. 12: closed-loop FRF shaker -> ldv (random 0-800 Hz)")
ph.set(xlabel="frequency [Hz]", ylabel="phase [deg]")
for a in (mag, ph):
    a.grid(True, which="both", lw=0.3)
mag.legend(ncol=5, loc="upper left")
fig.savefig(out / "fig12_closed_loop_frf.png", dpi=110, bbox_inches="tight")
print(f"wrote {out / 'fig12_closed_loop_frf.png'}")
