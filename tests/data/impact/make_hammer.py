"""Synthetic hammer test for tests/impact_cli.rs, and its H1 by an independent numpy
implementation of the same windows (issue 15).

Record: fs = 2048 Hz, 6 hits every 1.25 s (half-sine pulses of 4 ms), one clipped by the ADC
range (hit 3: 3x the force, clipped at 100 N) and one double hit (hit 5: a second pulse of 40 %
30 ms later). Response `acc`: two modes (35 Hz, 2 %; 120 Hz, 1 %) excited by the force
(impulse-invariant discretisation of the modal sum, applied by convolution with a 1.25 s
impulse response), plus noise. Seed 15 (numpy default_rng).

Reference: the same trigger rule (median, 1.4826 MAD, trigger = max(0.05 peak, 5 sigma)), records
of N = 2048 from 20 samples before the trigger, force window 0.05 (first floor(0.05 N) samples),
exponential window exp(-n / (fs tau)) with tau = 0.25 s on force and response, H1 =
sum conj(F) X / sum |F|^2 over the 4 good hits, lines 2..400 Hz.

Run: python3 make_hammer.py  (writes hammer.csv and h1_reference.csv)
"""
import numpy as np

fs, N, pre, fw, tau = 2048.0, 2048, 20, 0.05, 0.25
rng = np.random.default_rng(15)
n_total = int(7.5 * fs)
force = np.zeros(n_total)
pulse = np.sin(np.pi * np.arange(1, 9) / 9)  # 8 samples, ~4 ms
starts = [int((0.2 + 1.25 * k) * fs) for k in range(6)]
amps = [40.0, 50.0, 150.0, 45.0, 55.0, 35.0]
for k, (s, a) in enumerate(zip(starts, amps)):
    force[s:s + 8] += a * pulse
    if k == 4:
        d = s + int(0.030 * fs)
        force[d:d + 8] += 0.4 * a * pulse
# Response to the true force (before the ADC).
t = np.arange(int(1.25 * fs)) / fs
h = np.zeros_like(t)
for f0, z, r in [(35.0, 0.02, 1.0), (120.0, 0.01, 2.5)]:
    wn = 2 * np.pi * f0
    wd = wn * np.sqrt(1 - z * z)
    h += r * np.exp(-z * wn * t) * np.sin(wd * t) / fs
acc = np.convolve(force, h)[:n_total] + 1e-4 * rng.standard_normal(n_total)
meas = np.clip(force + 0.01 * rng.standard_normal(n_total), -100.0, 100.0)

with open("hammer.csv", "w") as out:
    out.write("# synthetic hammer test, tests/data/impact/make_hammer.py (seed 15)\n")
    out.write("# fs_hz=2048\n")
    out.write("k,force,acc\n")
    for i in range(n_total):
        out.write(f"{i},{float(meas[i])!r},{float(acc[i])!r}\n")

# Independent reference.
b = np.median(meas)
e = np.abs(meas - b)
sigma = 1.4826 * np.median(e)
trigger = max(0.05 * e.max(), 5 * sigma)
good = []
i = 0
while i < n_total:
    if e[i] >= trigger:
        s = i - pre
        rec_f = meas[s:s + N]
        clipped = np.sum(np.abs(rec_f) == np.abs(rec_f).max()) >= 3
        seg = e[s:s + N]
        j = i - s
        fall = j + np.argmax(seg[j:] < 0.5 * trigger)
        double = np.any(seg[fall:] >= trigger)
        if not clipped and not double:
            good.append(s)
        i = s + N
    else:
        i += 1
assert len(good) == 4, good
n = np.arange(N)
w_exp = np.exp(-n / (fs * tau))
w_force = (n < int(np.floor(fw * N))).astype(float)
Sff = np.zeros(N // 2 + 1)
Sfx = np.zeros(N // 2 + 1, dtype=complex)
for s in good:
    F = np.fft.rfft(meas[s:s + N] * w_force * w_exp)
    X = np.fft.rfft(acc[s:s + N] * w_exp)
    Sff += np.abs(F) ** 2
    Sfx += np.conj(F) * X
H1 = Sfx / Sff
freqs = np.fft.rfftfreq(N, 1 / fs)
keep = (freqs >= 2) & (freqs <= 400)
with open("h1_reference.csv", "w") as out:
    out.write("# H1 of the 4 good hits of hammer.csv by numpy (make_hammer.py)\n")
    out.write("freq_hz,acc/force.re,acc/force.im\n")
    for f, v in zip(freqs[keep], H1[keep]):
        out.write(f"{float(f)!r},{float(v.real)!r},{float(v.imag)!r}\n")
print("good records start at", good, "trigger", trigger)
