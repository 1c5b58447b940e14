#!/usr/bin/env python3
"""Writes meshes/crate.gltf with meshes/crate.bin, and meshes/crate.glb (scenes/gltf.txt, the
quick look of docs/cli.md, the golden glTF box): the unit cube of make_texture.py as a glTF 2.0
model, 24 vertices (four a face, each with the face's normal and texture coordinates) and 36
indices, its base color texture the crate's own meshes/crate.png. The .gltf names the .bin and
the image by file; the .glb carries both in its binary chunk. Deterministic; no dependencies."""
import json
import struct
from pathlib import Path

HERE = Path(__file__).resolve().parent

FACES = [  # (normal, corners counter-clockwise seen from outside), as make_texture.py's cube
    ((0, 0, 1), [(-0.5, -0.5, 0.5), (0.5, -0.5, 0.5), (0.5, 0.5, 0.5), (-0.5, 0.5, 0.5)]),
    ((0, 0, -1), [(0.5, -0.5, -0.5), (-0.5, -0.5, -0.5), (-0.5, 0.5, -0.5), (0.5, 0.5, -0.5)]),
    ((1, 0, 0), [(0.5, -0.5, 0.5), (0.5, -0.5, -0.5), (0.5, 0.5, -0.5), (0.5, 0.5, 0.5)]),
    ((-1, 0, 0), [(-0.5, -0.5, -0.5), (-0.5, -0.5, 0.5), (-0.5, 0.5, 0.5), (-0.5, 0.5, -0.5)]),
    ((0, 1, 0), [(-0.5, 0.5, 0.5), (0.5, 0.5, 0.5), (0.5, 0.5, -0.5), (-0.5, 0.5, -0.5)]),
    ((0, -1, 0), [(-0.5, -0.5, -0.5), (0.5, -0.5, -0.5), (0.5, -0.5, 0.5), (-0.5, -0.5, 0.5)]),
]
# OBJ's vt 0 0, 1 0, 1 1, 0 1 per face; glTF's v runs down the image, so v' = 1 - v.
UV = [(0, 1), (1, 1), (1, 0), (0, 0)]


def geometry():
    pos, nrm, uv, idx = b"", b"", b"", b""
    for f, (n, corners) in enumerate(FACES):
        for k, c in enumerate(corners):
            pos += struct.pack("<3f", *c)
            nrm += struct.pack("<3f", *n)
            uv += struct.pack("<2f", *UV[k])
        b = 4 * f
        idx += struct.pack("<6H", b, b + 1, b + 2, b, b + 2, b + 3)
    return pos, nrm, uv, idx


def model(bin_uri, image):
    pos, nrm, uv, idx = geometry()
    views, offset = [], 0
    for part in (pos, nrm, uv, idx):
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(part)})
        offset += len(part)
    data = pos + nrm + uv + idx
    g = {
        "asset": {"version": "2.0", "generator": "gpurt scenes/make_gltf.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "crate", "mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
                                    "indices": 3, "material": 0}]}],
        "materials": [{"name": "wood", "pbrMetallicRoughness": {
            "baseColorTexture": {"index": 0}, "metallicFactor": 0.0, "roughnessFactor": 0.9}}],
        "textures": [{"source": 0}],
        "images": [image],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 24, "type": "VEC3",
             "min": [-0.5, -0.5, -0.5], "max": [0.5, 0.5, 0.5]},
            {"bufferView": 1, "componentType": 5126, "count": 24, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 24, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": 36, "type": "SCALAR"},
        ],
        "bufferViews": views,
        "buffers": [{"byteLength": len(data)}],
    }
    if bin_uri:
        g["buffers"][0]["uri"] = bin_uri
    return g, data


def write_gltf(folder):
    g, data = model("crate.bin", {"uri": "crate.png"})
    (folder / "crate.gltf").write_text(json.dumps(g, indent=1) + "\n")
    (folder / "crate.bin").write_bytes(data)


def write_glb(folder):
    png = (folder / "crate.png").read_bytes()
    g, data = model(None, {"bufferView": 4, "mimeType": "image/png"})
    pad = (4 - len(data) % 4) % 4
    g["bufferViews"].append({"buffer": 0, "byteOffset": len(data) + pad, "byteLength": len(png)})
    data = data + b"\0" * pad + png
    data += b"\0" * ((4 - len(data) % 4) % 4)
    g["buffers"][0]["byteLength"] = len(data)
    text = json.dumps(g, separators=(",", ":")).encode()
    text += b" " * ((4 - len(text) % 4) % 4)
    body = struct.pack("<I4s", len(text), b"JSON") + text + struct.pack("<I4s", len(data), b"BIN\0") + data
    (folder / "crate.glb").write_bytes(struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)


if __name__ == "__main__":
    write_gltf(HERE / "meshes")
    write_glb(HERE / "meshes")
