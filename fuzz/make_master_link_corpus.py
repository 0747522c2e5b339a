#!/usr/bin/env python3
"""Writes the seed corpus of fuzz_master_link (fuzz/corpus/master_link/): record sequences in
the target's input format (see fuzz/fuzz_master_link.cpp) that the target seals with its fixed
key, so that they reach past the tag: a session opened, samples, replays, a flipped bit, a
wrong key, a late sample, a bye, a takeover; the station's welcome, replies, a notice. Run
from the repository root; deterministic."""
import os
import struct

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus", "master_link")

def f64(*v):
    return b"".join(struct.pack("<d", x) for x in v)

def sealed(route, typ, sel, seq, payload, fix=True, flip=None, extra_sel=b""):
    kind = 1 if flip is None else 2
    out = bytes([route | kind << 2, typ | (8 if fix else 0), sel]) + extra_sel
    out += bytes([seq]) if seq < 255 else bytes([255]) + struct.pack("<Q", seq)
    out += payload
    if flip is not None:
        out += struct.pack("<H", flip)
    return out

def copy(route, index):
    return bytes([route | 3 << 2, index])

def raw(route, data):
    return bytes([route, len(data)]) + data

def hello(clock=1000):
    return bytes([0]) + bytes(7) + struct.pack("<Q", clock)

def master(t, x, pedal):
    p = f64(t) + bytes(24) + f64(*x) + f64(0, 0, 0) + f64(0, 0.5, 0) + f64(0, 0, 0)
    return p + bytes([1 if pedal else 0]) + bytes(7)

def slave(t, f, coupled):
    return f64(t) + bytes(24) + f64(*f) + f64(0, 0, 0) + bytes([1 if coupled else 0]) + bytes(7)

seeds = {
    # The arm: a hello of station id 1, samples, a copy (replay), a flipped bit, another key,
    # a late one, a bye, the hello again (a station whose session ended).
    "arm_session_replays": bytes([0])
    + sealed(0, 1, 0x01, 1, hello())
    + sealed(0, 3, 0x00, 1, master(0.001, (0.0, 0.0, 0.0), False))
    + sealed(0, 3, 0x00, 3, master(0.003, (0.001, 0.0, 0.0), True))
    + copy(0, 1)
    + sealed(0, 3, 0x00, 4, master(0.004, (0.002, 0.0, 0.0), True), flip=200)
    + sealed(0, 3, 0x00, 4, master(0.004, (0.002, 0.0, 0.0), True), flip=0xFFFF)
    + sealed(0, 3, 0x00, 2, master(0.002, (0.0005, 0.0, 0.0), True))
    + sealed(0, 5, 0x00, 5, bytes(8))
    + copy(0, 0)
    + sealed(0, 3, 0x00, 6, master(0.006, (0.003, 0.0, 0.0), True)),
    # The arm, takeover at once: station 1's session, then a stranger's hello of station 2,
    # its samples, the first station's samples now foreign, a far sequence number.
    "arm_takeover": bytes([1])
    + sealed(0, 1, 0x01, 1, hello())
    + sealed(0, 3, 0x00, 1, master(0.001, (0.0, 0.0, 0.0), True))
    + sealed(1, 1, 0x05, 1, hello(2000))
    + sealed(1, 3, 0x00, 1, master(0.002, (0.0, 0.0, 0.0), False))
    + sealed(0, 3, 0x00, 2, master(0.002, (0.0, 0.0, 0.0), True))
    + sealed(1, 3, 0x00, 1000, master(0.003, (0.0, 0.0, 0.001), True))
    + sealed(1, 3, 0x00, 1001, master(0.004, (0.0, 0.0, 0.001), True), fix=False),
    # The station: the arm's welcome (session id 0x1111...), replies, a copy of each, a
    # notice (not authenticated), a stranger's reply, a bye, a reply after it.
    "station_session": bytes([0])
    + sealed(2, 2, 0x03, 1, bytes(8) + f64(0.5) + bytes(8), extra_sel=bytes([0x11]) * 8)
    + sealed(2, 4, 0x00, 1, slave(0.5, (0.0, 0.0, 1.0), True))
    + sealed(2, 4, 0x00, 2, slave(0.501, (0.0, 0.0, 1.5), True))
    + copy(2, 1)
    + copy(2, 0)
    + raw(2, struct.pack("<IBBBB", 0x4C4D4D52, 1, 6, 0, 0) + bytes(16) + bytes([1]) + bytes(7))
    + sealed(3, 4, 0x00, 3, slave(0.502, (0.0, 0.0, 2.0), True))
    + sealed(2, 4, 0x00, 3, slave(0.502, (0.0, 0.0, 2.0), True), flip=300)
    + sealed(2, 5, 0x00, 4, bytes(8))
    + sealed(2, 4, 0x00, 5, slave(0.503, (0.0, 0.0, 2.0), True)),
    # Garbage, truncated and oversized datagrams to both ends; a header alone.
    "garbage": bytes([0])
    + raw(0, bytes(range(40)))
    + raw(0, struct.pack("<IBBBB", 0x4C4D4D52, 1, 3, 0, 0) + bytes(16))
    + raw(1, bytes([0xFF]) * 255)
    + raw(2, struct.pack("<IBBBB", 0x4C4D4D52, 1, 4, 0, 0) + bytes(120))
    + raw(3, bytes([0x5A]) * 7),
}

os.makedirs(OUT, exist_ok=True)
for name, data in seeds.items():
    with open(os.path.join(OUT, name), "wb") as f:
        f.write(data)
