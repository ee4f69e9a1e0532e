"""Make mpstd_trimmed.uff from the pyuff repository's MPSTD#Set001_2024_10_08_10_27_07.uff
(3.5 MB, four 58b records of 222400 float32 points): keep every record, each truncated to its
first N points, with the point count (record 7) and the byte count (58b line) rewritten to match.
Everything else, including the CRLF line ends and the CR/LF before each closing -1, is kept byte for byte.
Usage: python3 trim_mpstd.py SOURCE.uff mpstd_trimmed.uff"""
import re, sys

N = 2000
src = open(sys.argv[1], "rb").read()
out = b""
pos = 0
pat = re.compile(rb"    -1\r\n    58b(.*)\r\n((?:.*\r\n){11})")
while True:
    m = pat.search(src, pos)
    if not m:
        break
    line58b = m.group(1)
    fields = line58b.split()
    nbytes = int(fields[3])
    hdr = m.group(2).split(b"\r\n")
    r7 = hdr[6]
    npts = int(r7[10:20])
    assert nbytes == 4 * npts
    hdr[6] = r7[:10] + b"%10d" % N + r7[20:]
    new58b = line58b.replace(b"%12d" % nbytes, b"%12d" % (4 * N))
    data_start = m.end()
    data = src[data_start : data_start + 4 * N]
    tail_start = data_start + nbytes
    tail = re.match(rb"\r?\n?    -1\r\n", src[tail_start:]).group(0)
    out += b"    -1\r\n    58b" + new58b + b"\r\n" + b"\r\n".join(hdr) + data + tail
    pos = tail_start + len(tail)
open(sys.argv[2], "wb").write(out)
