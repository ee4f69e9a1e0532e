"""Make rec_v73.mat and rec_v73_h1.csv (h5py 3.16, numpy, scipy 1.17).

rec_v73.mat: MATLAB v7.3 layout (HDF5 behind a 512-byte userblock holding the MATLAB header,
every variable with a `MATLAB_class` attribute, dimensions reversed): `rec`, a 2048 x 3 double
matrix [time_s, shaker, ldv] of the first 2048 samples of datasets/rig/plant_record.csv,
chunked 3 x 512 and deflated; `info`, a 1 x 1 struct with `unit` (char 'm/s') and `fs`
(double 2048). rec_v73_h1.csv: scipy's H1 of ldv over shaker (Hann, nperseg 256, 50 %
overlap, constant detrend). Run: python3 make_v73.py (from this folder).
"""
import h5py
import numpy as np
import scipy.signal as sig

rows = [l for l in open("../../../../datasets/rig/plant_record.csv") if not l.startswith("#")]
head = rows[0].strip().split(",")
data = np.array([[float(x) for x in r.split(",")] for r in rows[1:2049]])
rec = np.stack([data[:, head.index(c)] for c in ("time_s", "shaker", "ldv")])  # 3 x 2048
with h5py.File("rec_v73.mat", "w", userblock_size=512) as f:
    d = f.create_dataset("rec", data=rec, chunks=(3, 512), compression="gzip")
    d.attrs["MATLAB_class"] = np.bytes_("double")
    g = f.create_group("info")
    g.attrs["MATLAB_class"] = np.bytes_("struct")
    u = g.create_dataset("unit", data=np.array([[ord(c)] for c in "m/s"], dtype=np.uint16))
    u.attrs["MATLAB_class"] = np.bytes_("char")
    u.attrs["MATLAB_int_decode"] = np.int32(2)
    s = g.create_dataset("fs", data=np.array([[2048.0]]))
    s.attrs["MATLAB_class"] = np.bytes_("double")
header = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Thu Dec 17 21:00:00 2026 HDF5 schema 1.00 ."
b = bytearray(open("rec_v73.mat", "rb").read())
b[: len(header)] = header
b[len(header):116] = b" " * (116 - len(header))
b[116:128] = b"\x00" * 8 + b"\x00\x02" + b"IM"
open("rec_v73.mat", "wb").write(bytes(b))

fs = 2048.0
x, y = rec[1], rec[2]
fr, pxx = sig.welch(x, fs, nperseg=256, noverlap=128)
_, pxy = sig.csd(x, y, fs, nperseg=256, noverlap=128)
h = pxy / pxx
with open("rec_v73_h1.csv", "w") as out:
    out.write("# scipy H1 of rec_v73.mat: hann, nperseg 256, noverlap 128, detrend constant\n")
    out.write("freq_hz,col3/col2.re,col3/col2.im\n")
    for k in range(len(fr)):
        out.write(f"{float(fr[k])!r},{float(h[k].real)!r},{float(h[k].imag)!r}\n")
