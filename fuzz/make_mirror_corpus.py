#!/usr/bin/env python3
"""Writes fuzz/corpus/mirror: one valid datagram of each kind (start, tick, end) of the
mirror protocol, laid out from docs/mirror-protocol.md's tables (not from the encoder), and
two near misses (a wrong version, a tick one byte short). Run from the repository root."""
import os
import struct

out = "fuzz/corpus/mirror"
os.makedirs(out, exist_ok=True)
RUN = 0x1234_5678_9ABC_DEF0


def header(kind, version=1):
    return b"RMSH" + struct.pack("<HHQ", version, kind, RUN)


start = header(1) + struct.pack("<dQQ", 0.001, 1, 0xCAFE) + b"abdominal_exam".ljust(64, b"\0")
assert len(start) == 104

q = [0.1 * (i + 1) for i in range(7)]
tick = header(2) + struct.pack("<Qd", 42, 0.042) + bytes([0, 0, 3, 0]) + struct.pack("<I", 42)
tick += struct.pack("<7d", *q) + struct.pack("<7d", *([0.0] * 7))
tick += struct.pack("<IIQ", 41, 0, 1042) + bytes([3, 0, 0, 0]) + struct.pack("<I", 1042)
tick += struct.pack("<7d", *q) + struct.pack("<7d", *([0.01] * 7)) + struct.pack("<7d", *([1.5] * 7))
tick += struct.pack("<6d", 0.1, -0.2, -4.9, 0.0, 0.01, 0.0) + struct.pack("<7H", *([0x3] * 7)) + b"\0\0"
assert len(tick) == 408

end = header(3) + struct.pack("<Q", 61000)
assert len(end) == 24

for name, data in [("start", start), ("tick", tick), ("end", end),
                   ("start_version_2", header(1, 2) + start[16:]), ("tick_short", tick[:-1])]:
    with open(os.path.join(out, name), "wb") as f:
        f.write(data)
