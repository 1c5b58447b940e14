#!/usr/bin/env python3
"""Writes meshes/crate.png and meshes/crate.obj (scenes/texture.txt): a unit cube with texture
coordinates on every face, and a 64x64 texture of the project's own making (planks with a
border and a diagonal brace, drawn here pixel by pixel). Deterministic; no dependencies."""
import struct
import zlib
from pathlib import Path

HERE = Path(__file__).resolve().parent
W = H = 64


def texel(x, y):
    border = x < 5 or y < 5 or x >= W - 5 or y >= H - 5
    brace = abs(x - y) < 4 or abs(x - (W - 1 - y)) < 4
    if border or brace:
        return (196, 140, 72)  # light wood
    plank = (y // 9) % 2
    grain = ((x * 7 + y * 3) % 11) * 3
    base = (140, 88, 40) if plank else (118, 72, 32)
    return tuple(max(0, min(255, c - grain)) for c in base)


def png(path):
    raw = b"".join(b"\0" + bytes(c for x in range(W) for c in texel(x, y)) for y in range(H))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    data = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", W, H, 8, 2, 0, 0, 0))
    data += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    path.write_bytes(data)


def obj(path):
    lines = ["# A unit cube centred at the origin, each face mapped to the whole texture (crate.png)."]
    corners = [(x, y, z) for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)]
    for c in corners:
        lines.append("v %g %g %g" % c)
    lines += ["vt 0 0", "vt 1 0", "vt 1 1", "vt 0 1"]
    idx = {c: i + 1 for i, c in enumerate(corners)}
    faces = [  # counter-clockwise seen from outside
        [(-0.5, -0.5, 0.5), (0.5, -0.5, 0.5), (0.5, 0.5, 0.5), (-0.5, 0.5, 0.5)],  # +z
        [(0.5, -0.5, -0.5), (-0.5, -0.5, -0.5), (-0.5, 0.5, -0.5), (0.5, 0.5, -0.5)],  # -z
        [(0.5, -0.5, 0.5), (0.5, -0.5, -0.5), (0.5, 0.5, -0.5), (0.5, 0.5, 0.5)],  # +x
        [(-0.5, -0.5, -0.5), (-0.5, -0.5, 0.5), (-0.5, 0.5, 0.5), (-0.5, 0.5, -0.5)],  # -x
        [(-0.5, 0.5, 0.5), (0.5, 0.5, 0.5), (0.5, 0.5, -0.5), (-0.5, 0.5, -0.5)],  # +y
        [(-0.5, -0.5, -0.5), (0.5, -0.5, -0.5), (0.5, -0.5, 0.5), (-0.5, -0.5, 0.5)],  # -y
    ]
    for f in faces:
        lines.append("f " + " ".join("%d/%d" % (idx[c], k + 1) for k, c in enumerate(f)))
    path.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    png(HERE / "meshes" / "crate.png")
    obj(HERE / "meshes" / "crate.obj")
