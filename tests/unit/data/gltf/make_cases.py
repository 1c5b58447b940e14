#!/usr/bin/env python3
"""Writes the glTF 2.0 files of tests/unit/test_gltf.cpp: small models whose JSON is written
here key by key (not by a glTF library), their buffers as data URIs or beside them, each
meant to exercise one part of io/gltf.hpp or one error. Deterministic; no dependencies."""
import base64
import json
import struct
from pathlib import Path

HERE = Path(__file__).resolve().parent


def f32(*v):
    return struct.pack("<%df" % len(v), *v)


def u16(*v):
    data = struct.pack("<%dH" % len(v), *v)
    return data + b"\0" * ((4 - len(data) % 4) % 4)


class Builder:
    """Appends binary parts to one buffer and makes a bufferView and accessor of each."""

    def __init__(self):
        self.data = b""
        self.views = []
        self.accessors = []

    def add(self, data, component, count, kind, **extra):
        self.views.append({"buffer": 0, "byteOffset": len(self.data), "byteLength": len(data)})
        self.data += data
        acc = {"bufferView": len(self.views) - 1, "componentType": component, "count": count, "type": kind}
        acc.update(extra)
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def vec3(self, points):
        flat = [c for p in points for c in p]
        lo = [min(p[i] for p in points) for i in range(3)]
        hi = [max(p[i] for p in points) for i in range(3)]
        return self.add(f32(*flat), 5126, len(points), "VEC3", min=lo, max=hi)

    def vec2(self, points):
        return self.add(f32(*[c for p in points for c in p]), 5126, len(points), "VEC2")

    def indices(self, idx):
        return self.add(u16(*idx), 5123, len(idx), "SCALAR")

    def gltf(self, body, uri=None):
        g = {"asset": {"version": "2.0", "generator": "gpurt tests/unit/data/gltf/make_cases.py"}}
        g.update(body)
        g["accessors"] = self.accessors
        g["bufferViews"] = self.views
        buf = {"byteLength": len(self.data)}
        buf["uri"] = uri if uri else "data:application/octet-stream;base64," + base64.b64encode(self.data).decode()
        g["buffers"] = [buf]
        return g


def write(name, g):
    (HERE / name).write_text(json.dumps(g, indent=1) + "\n")


def triangle(b):
    """One triangle in the z = 0 plane, facing +z."""
    return {"attributes": {"POSITION": b.vec3([(0, 0, 0), (1, 0, 0), (0, 1, 0)])}}


def modes():
    # Triangles (non-indexed), a strip and a fan (indexed), points and lines: 1 + 2 + 3
    # triangles, all facing +z; the points and lines skipped with one warning.
    b = Builder()
    tri = triangle(b)
    strip_pos = b.vec3([(0, 0, 1), (1, 0, 1), (0, 1, 1), (1, 1, 1)])
    strip = {"attributes": {"POSITION": strip_pos}, "indices": b.indices([0, 1, 2, 3]), "mode": 5}
    fan_pos = b.vec3([(0, 0, 2), (1, 0, 2), (1, 1, 2), (0, 1, 2), (-1, 1, 2)])
    fan = {"attributes": {"POSITION": fan_pos}, "indices": b.indices([0, 1, 2, 3, 4]), "mode": 6}
    points = {"attributes": {"POSITION": strip_pos}, "mode": 0}
    lines = {"attributes": {"POSITION": strip_pos}, "mode": 1}
    write("modes.gltf", b.gltf({"scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
                                "meshes": [{"primitives": [tri, strip, fan, points, lines]}]}))


def nodes():
    # Root: translation (10, 0, 0), rotation 90° about +z (quaternion (0, 0, sin 45°, cos 45°)),
    # scale 2. Its child: a matrix that translates by (0, 0, 5). The child's triangle's vertex
    # (1, 0, 0) lands at (10, 0, 0) + Rz(90°)(2 · (1, 0, 5)) = (10, 2, 10). A second scene
    # (not the default) holds another node that must not appear.
    b = Builder()
    s = 0.7071067811865476
    write("nodes.gltf", b.gltf({
        "scene": 1,
        "scenes": [{"nodes": [2]}, {"nodes": [0]}],
        "nodes": [
            {"translation": [10, 0, 0], "rotation": [0, 0, s, s], "scale": [2, 2, 2], "children": [1]},
            {"matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1], "mesh": 0},
            {"mesh": 0, "translation": [-100, 0, 0]},
        ],
        "meshes": [{"primitives": [triangle(b)]}],
    }))


def lights_camera():
    # A point light at (0, 4, 0) of color (1, 0.5, 0.25), intensity 8; a spot light at (0, 0, 6)
    # aimed along its node's -z, outer 0.5 rad, inner 0.25; a directional light whose node turns
    # 90° about +x, which sends its -z to +y: it shines upward. The camera at (0, 0, 3), looking
    # down -z, yfov 0.8, aspect ratio 1.5.
    b = Builder()
    s = 0.7071067811865476
    write("lights_camera.gltf", b.gltf({
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"type": "point", "color": [1, 0.5, 0.25], "intensity": 8},
            {"type": "spot", "intensity": 2, "spot": {"innerConeAngle": 0.25, "outerConeAngle": 0.5}},
            {"type": "directional", "color": [0.5, 0.5, 0.5], "intensity": 3},
        ]}},
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2, 3, 4]}],
        "nodes": [
            {"mesh": 0},
            {"translation": [0, 4, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
            {"translation": [0, 0, 6], "extensions": {"KHR_lights_punctual": {"light": 1}}},
            {"rotation": [s, 0, 0, s], "extensions": {"KHR_lights_punctual": {"light": 2}}},
            {"translation": [0, 0, 3], "camera": 0},
        ],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "aspectRatio": 1.5}}],
        "meshes": [{"primitives": [triangle(b)]}],
    }))


def materials():
    # Five triangles, each with one material (docs/scene-format.md, "glTF 2.0 models"), and one
    # without: 0 a polished metal, 1 a half-rough plastic, 2 glass with ior and volume, 3 a
    # blended (alpha) one, 4 a default material (metallic 1, roughness 1).
    b = Builder()
    prims = []
    for m in range(5):
        p = triangle(b)
        p["material"] = m
        prims.append(p)
    prims.append(triangle(b))
    write("materials.gltf", b.gltf({
        "extensionsUsed": ["KHR_materials_transmission", "KHR_materials_ior", "KHR_materials_volume"],
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": prims}],
        "materials": [
            {"pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.8, 0.7, 1], "metallicFactor": 1,
                                      "roughnessFactor": 0}},
            {"pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.6, 1], "metallicFactor": 0.25,
                                      "roughnessFactor": 0.5}},
            {"pbrMetallicRoughness": {"metallicFactor": 0, "roughnessFactor": 0},
             "extensions": {"KHR_materials_transmission": {"transmissionFactor": 0.9},
                            "KHR_materials_ior": {"ior": 1.33},
                            "KHR_materials_volume": {"attenuationDistance": 2,
                                                     "attenuationColor": [0.5, 1, 0.25]}}},
            {"alphaMode": "BLEND", "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 0.4],
                                                            "metallicFactor": 0}},
            {},
        ],
    }))


def textured():
    # A quad with TEXCOORD_0, textured by a 2 x 1 PNG (a data URI): left texel red, right texel
    # white (sRGB 255 decodes to 1), base color factor (1, 0.5, 1). v = 0 is the image's top.
    import zlib
    raw = b"\0" + bytes([255, 0, 0, 255, 255, 255])

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 2, 1, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    b = Builder()
    pos = b.vec3([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)])
    uv = b.vec2([(0, 1), (1, 1), (1, 0), (0, 0)])
    prim = {"attributes": {"POSITION": pos, "TEXCOORD_0": uv}, "indices": b.indices([0, 1, 2, 0, 2, 3]),
            "material": 0}
    write("textured.gltf", b.gltf({
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [prim]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0},
                                                "baseColorFactor": [1, 0.5, 1, 1]}}],
        "textures": [{"source": 0}],
        "images": [{"uri": "data:image/png;base64," + base64.b64encode(png).decode()}],
    }))


def unsupported():
    # What gpurt leaves out, all in one file: a skin, a morph target, a sparse accessor, and
    # extensions for Draco, meshopt and KTX2 (basisu) named as used. The plain triangle renders.
    b = Builder()
    tri = triangle(b)
    morphed = triangle(b)
    morphed["targets"] = [{"POSITION": morphed["attributes"]["POSITION"]}]
    sparse_pos = b.vec3([(0, 0, 3), (1, 0, 3), (0, 1, 3)])
    b.accessors[sparse_pos]["sparse"] = {"count": 1, "indices": {"bufferView": 0, "componentType": 5125},
                                         "values": {"bufferView": 0}}
    sparse = {"attributes": {"POSITION": sparse_pos}}
    write("unsupported.gltf", b.gltf({
        "extensionsUsed": ["KHR_draco_mesh_compression", "EXT_meshopt_compression", "KHR_texture_basisu"],
        "scene": 0, "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0, "skin": 0}, {"name": "joint"}],
        "skins": [{"joints": [1]}],
        "meshes": [{"primitives": [tri, morphed, sparse]}],
    }))


def bad_cases():
    # Each breaks one rule (test_gltf.cpp's error tests).
    b = Builder()
    prim = {"attributes": {"POSITION": b.vec3([(0, 0, 0), (1, 0, 0), (0, 1, 0)])}, "indices": b.indices([0, 1, 3])}
    write("bad_index.gltf", b.gltf({"scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
                                    "meshes": [{"primitives": [prim]}]}))

    b = Builder()
    prim = triangle(b)
    write("bad_missing_bin.gltf", b.gltf({"scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
                                          "meshes": [{"primitives": [prim]}]}, uri="missing.bin"))

    b = Builder()
    prim = triangle(b)
    b.accessors[0]["count"] = 4  # 48 bytes from a 36-byte view
    write("bad_accessor.gltf", b.gltf({"scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
                                       "meshes": [{"primitives": [prim]}]}))

    for name, value in (("bad_nan.gltf", float("nan")), ("bad_inf.gltf", float("inf"))):
        b = Builder()
        pos = b.add(f32(0, 0, 0, 1, value, 0, 0, 1, 0), 5126, 3, "VEC3")
        write(name, b.gltf({"scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
                            "meshes": [{"primitives": [{"attributes": {"POSITION": pos}}]}]}))

    b = Builder()
    prim = triangle(b)
    write("bad_cycle.gltf", b.gltf({"scene": 0, "scenes": [{"nodes": [0]}],
                                    "nodes": [{"mesh": 0, "children": [1]}, {"children": [2]}, {"children": [0]}],
                                    "meshes": [{"primitives": [prim]}]}))

    b = Builder()
    prim = triangle(b)
    write("bad_mesh_index.gltf", b.gltf({"scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 3}],
                                         "meshes": [{"primitives": [prim]}]}))

    # An image in a bufferView that reaches past its buffer (tinygltf 2.7 does not check it).
    b = Builder()
    prim = triangle(b)
    prim["material"] = 0
    g = b.gltf({"scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}], "meshes": [{"primitives": [prim]}],
                "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
                "textures": [{"source": 0}], "images": [{"bufferView": 1, "mimeType": "image/png"}]})
    g["bufferViews"].append({"buffer": 0, "byteOffset": 32, "byteLength": 100})
    write("bad_image_view.gltf", g)

    (HERE / "bad_json.gltf").write_text('{"asset": {"version": "2.0"}, "nodes": [\n')


if __name__ == "__main__":
    modes()
    nodes()
    lights_camera()
    materials()
    textured()
    unsupported()
    bad_cases()
