"""Make dspace_v73.mat and dspace_v73_bad.mat (h5py 3.16, numpy).

dspace_v73.mat: the recording of dspace_run.mat (make_dspace.py) in MATLAB's v7.3 layout, as
`save -v7.3` writes a struct array: HDF5 behind a 512-byte userblock holding the MATLAB header;
`run` a 1 x 1 struct (a group with MATLAB_class 'struct' and a MATLAB_fields attribute) with
`Description` (char), `X` (1 x 1 struct: fields are datasets), `Y` (1 x 3 struct array: each
field a 3 x 1 dataset of HDF5 object references, one per element, to the element's value in
the root group `#refs#`) and `Capture` (1 x 1 struct). Dimensions are reversed (a MATLAB 1 x n
array is stored n x 1); char arrays are uint16 code units.
dspace_v73_bad.mat: the same with `Y.Data` holding 2 references for the 3 elements.
Run: python3 make_dspace_v73.py (from this folder).
"""
import h5py
import numpy as np

n = 200
t = np.arange(n) * 5e-4
SIGNALS = {
    "Model Root/Plant/ldv": np.sin(2 * np.pi * 40 * t),
    "Model Root/Ctrl/piezo1": 0.5 * np.cos(2 * np.pi * 40 * t),
    "Model Root/Shaker/force": np.linspace(-1.0, 1.0, n),
}
FIELDS = ["Name", "Type", "Data", "Unit"]


def matlab_struct(g, fields):
    g.attrs["MATLAB_class"] = np.bytes_("struct")
    vlen = h5py.vlen_dtype(np.dtype("S1"))
    names = np.empty(len(fields), dtype=object)
    for i, f in enumerate(fields):
        names[i] = np.array(list(f), dtype="S1")
    g.attrs.create("MATLAB_fields", names, dtype=vlen)


def char(g, name, text):
    d = g.create_dataset(name, data=np.array([[ord(c)] for c in text], dtype=np.uint16))
    d.attrs["MATLAB_class"] = np.bytes_("char")
    d.attrs["MATLAB_int_decode"] = np.int32(2)
    return d


def double(g, name, row):
    d = g.create_dataset(name, data=np.asarray(row, dtype=float).reshape(-1, 1))
    d.attrs["MATLAB_class"] = np.bytes_("double")
    return d


def write(path, data_refs):
    with h5py.File(path, "w", userblock_size=512) as f:
        refs = f.create_group("#refs#")
        run = f.create_group("run")
        matlab_struct(run, ["Description", "X", "Y", "Capture"])
        char(run, "Description", "avc test recording")
        x = run.create_group("X")
        matlab_struct(x, FIELDS)
        char(x, "Name", "Time")
        char(x, "Type", "Time")
        double(x, "Data", t)
        char(x, "Unit", "s")
        y = run.create_group("Y")
        matlab_struct(y, FIELDS)
        values = {f: [] for f in FIELDS}
        for k, (name, v) in enumerate(SIGNALS.items()):
            values["Name"].append(char(refs, f"n{k}", name).ref)
            values["Type"].append(char(refs, f"t{k}", "Value").ref)
            values["Data"].append(double(refs, f"d{k}", v).ref)
            values["Unit"].append(char(refs, f"u{k}", "V").ref)
        values["Data"] = values["Data"][:data_refs]
        for field in FIELDS:
            r = np.array(values[field], dtype=h5py.ref_dtype).reshape(-1, 1)
            y.create_dataset(field, data=r, dtype=h5py.ref_dtype)
        cap = run.create_group("Capture")
        matlab_struct(cap, ["SamplingPeriod"])
        double(cap, "SamplingPeriod", [5e-4])
    header = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Fri Dec 18 01:30:00 2026 HDF5 schema 1.00 ."
    b = bytearray(open(path, "rb").read())
    b[: len(header)] = header
    b[len(header):116] = b" " * (116 - len(header))
    b[116:128] = b"\x00" * 8 + b"\x00\x02" + b"IM"
    open(path, "wb").write(bytes(b))


write("dspace_v73.mat", 3)
write("dspace_v73_bad.mat", 2)
