"""Make the TDMS test files of this folder (npTDMS 1.14, numpy, scipy 1.17).

rig.tdms: the first 2048 samples of datasets/rig/plant_record.csv (fs 2048 Hz), group
`Measurement`, channels shaker (float64, N), ldv (float64, m/s), acc (float32, m/s^2), written
in two segments by npTDMS, plus group `Notes` with a string and a timestamp channel (skipped).
rig_h1.csv: scipy's H1 of ldv and acc over shaker on that file as npTDMS reads it (Hann,
nperseg 256, 50 % overlap, constant detrend: scipy.signal.csd / welch).
crafted_be.tdms: written byte by byte here (npTDMS cannot write these layouts): big-endian,
interleaved int16 + float64 segment, a raw-data-only segment reusing the object list, and a
segment with incremental metadata ("same raw data index as before" for one channel, a new
channel appended); npTDMS reads it back to the values below.
two_groups.tdms: groups A and B, each with a channel `x` (and `y` in A), 256 seeded normal
samples each, wf_increment 1e-3.

Run: python3 make_tdms.py (from this folder).
"""
import struct
import numpy as np
import scipy.signal as sig
from nptdms import TdmsWriter, ChannelObject, GroupObject, RootObject, TdmsFile

rows = [l for l in open("../../../../datasets/rig/plant_record.csv") if not l.startswith("#")]
head = rows[0].strip().split(",")
data = np.array([[float(x) for x in r.split(",")] for r in rows[1:2049]])
col = lambda n: data[:, head.index(n)]
fs = 2048.0
props = lambda unit: {"wf_increment": 1.0 / fs, "wf_start_offset": 0.0, "unit_string": unit}
with TdmsWriter("rig.tdms") as w:
    for part in (slice(0, 1024), slice(1024, 2048)):
        w.write_segment([
            RootObject({"title": "avc test"}),
            GroupObject("Measurement", {"rig": "virtual"}),
            ChannelObject("Measurement", "shaker", col("shaker")[part], props("N")),
            ChannelObject("Measurement", "ldv", col("ldv")[part], props("m/s")),
            ChannelObject("Measurement", "acc", col("acc")[part].astype(np.float32), props("m/s^2")),
        ])
    w.write_segment([
        ChannelObject("Notes", "comment", np.array(["first", "second"])),
        ChannelObject("Notes", "stamp", np.array(["2026-12-17T20:00:00", "2026-12-17T20:00:01"], dtype="datetime64[us]")),
    ])
f = TdmsFile.read("rig.tdms")
x = f["Measurement"]["shaker"][:]
out = ["# scipy H1 of rig.tdms as npTDMS reads it: hann, nperseg 256, noverlap 128, detrend constant",
       "freq_hz,ldv/shaker.re,ldv/shaker.im,acc/shaker.re,acc/shaker.im"]
fr, pxx = sig.welch(x, fs, nperseg=256, noverlap=128)
cols = [fr]
for y in ("ldv", "acc"):
    _, pxy = sig.csd(x, f["Measurement"][y][:].astype(np.float64), fs, nperseg=256, noverlap=128)
    h = pxy / pxx
    cols += [h.real, h.imag]
for k in range(len(fr)):
    out.append(",".join(repr(float(c[k])) for c in cols))
open("rig_h1.csv", "w").write("\n".join(out) + "\n")

# --- crafted_be.tdms -------------------------------------------------------------------
META, NEW, RAW, INTER, BE = 1 << 1, 1 << 2, 1 << 3, 1 << 5, 1 << 6
def s(text, e):  # TDMS string
    b = text.encode()
    return struct.pack(e + "I", len(b)) + b

def lead(toc, meta, raw):  # the ToC mask is little-endian, the rest of the lead-in as flagged
    rest = struct.pack((">" if toc & BE else "<") + "IQQ", 4713, len(meta) + len(raw), len(meta))
    return b"TDSm" + struct.pack("<I", toc) + rest + meta + raw

e = ">"
i16 = np.array([1, -2, 3, -4], dtype=np.int16)
f64 = np.array([0.5, 1.5, -2.5, 1e-3])
meta1 = struct.pack(e + "I", 3)
meta1 += s("/'g'", e) + struct.pack(e + "I", 0xFFFFFFFF) + struct.pack(e + "I", 0)
for name, ty, unit in (("a", 2, "V"), ("b", 10, "m/s")):
    meta1 += s(f"/'g'/'{name}'", e) + struct.pack(e + "IIIQ", 20, ty, 1, 4)
    meta1 += struct.pack(e + "I", 2) + s("unit_string", e) + struct.pack(e + "I", 0x20) + s(unit, e)
    meta1 += s("wf_increment", e) + struct.pack(e + "I", 10) + struct.pack(e + "d", 0.25)
raw1 = b"".join(struct.pack(e + "h", int(i16[k])) + struct.pack(e + "d", float(f64[k])) for k in range(4))
seg1 = lead(META | NEW | RAW | INTER | BE, meta1, raw1)
# Raw data only: the same list, interleaved again.
raw2 = b"".join(struct.pack(e + "h", int(-i16[k])) + struct.pack(e + "d", float(2 * f64[k])) for k in range(4))
seg2 = lead(RAW | INTER | BE, b"", raw2)
# Incremental metadata, contiguous: `a` same index as before; new channel `c` (uint8, 4 values).
meta3 = struct.pack(e + "I", 2)
meta3 += s("/'g'/'a'", e) + struct.pack(e + "I", 0) + struct.pack(e + "I", 0)
meta3 += s("/'g'/'c'", e) + struct.pack(e + "IIIQ", 20, 5, 1, 4) + struct.pack(e + "I", 0)
raw3 = b"".join(struct.pack(e + "h", int(v)) for v in 10 * i16)
raw3 += b"".join(struct.pack(e + "d", float(v)) for v in 3 * f64)
raw3 += bytes([7, 8, 9, 250])
seg3 = lead(META | RAW | BE, meta3, raw3)
open("crafted_be.tdms", "wb").write(seg1 + seg2 + seg3)
g = TdmsFile.read("crafted_be.tdms")["g"]
assert list(g["a"][:]) == [1, -2, 3, -4, -1, 2, -3, 4, 10, -20, 30, -40], g["a"][:]
assert np.allclose(g["b"][:], np.concatenate([f64, 2 * f64, 3 * f64]), rtol=0, atol=0)
assert list(g["c"][:]) == [7, 8, 9, 250]
print("crafted_be.tdms: npTDMS reads a =", list(g["a"][:]), "b =", list(g["b"][:]), "c =", list(g["c"][:]))

# --- two_groups.tdms -------------------------------------------------------------------
with TdmsWriter("two_groups.tdms") as w:
    p = {"wf_increment": 1e-3}
    rng = np.random.default_rng(19)
    w.write_segment([
        ChannelObject("A", "x", rng.normal(size=256), p),
        ChannelObject("A", "y", rng.normal(size=256), p),
        ChannelObject("B", "x", rng.normal(size=256), p),
    ])
