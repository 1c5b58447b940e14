#!/usr/bin/env python3
"""Writes a gpurt scene file (version 1.0 or 1.1) as a POV-Ray 3.7 scene, for the CPU
benchmark against POV-Ray (docs/performance.md). Same camera, lights, objects, colours,
materials and depth: POV-Ray's max_trace_level is depth + 1 (it counts the primary ray).
The mapping of shading terms:
  diffuse  C_o ⊙ C_L · max(0, n·L)           -> finish { diffuse 1 ambient 0 }
  specular k_s · C_L · max(0, R·L)^shininess  -> finish { phong k_s phong_size shininess }
  reflection weight r                          -> finish { reflection r }
  transparency t, index η                      -> pigment transmit t, interior { ior η }
POV-Ray differs on purpose in two ways that PEERS.md notes: light passes through
transparent objects into shadows, and it prunes weak rays (adc_bailout, set to 0 here).
Usage: scene_to_pov.py SCENE.txt OUT.pov [--mesh-dir DIR]
"""
import math
import os
import sys


def vec(s):
    return [float(x) for x in s.split(",")]


def parse(path):
    blocks = []
    cur = None
    obj = None
    with open(path, encoding="utf-8-sig") as f:
        lines = [l.strip() for l in f.read().splitlines()]
    for l in lines[4:]:
        if not l:
            continue
        if l in ("<next>", "<end>"):
            blocks.append((cur, obj))
            obj = {} if l == "<next>" else None
            if l == "<end>":
                cur = None
            continue
        if l.startswith("<"):
            cur, obj = l, {}
            continue
        k, v = l.split(":", 1)
        obj[" ".join(k.split())] = v.strip()
    return blocks


def load_obj(path, scale, pos, rot):
    verts, faces = [], []
    with open(path, encoding="latin-1") as f:
        for line in f:
            p = line.split()
            if not p:
                continue
            if p[0] == "v":
                verts.append([float(p[1]), float(p[2]), float(p[3])])
            elif p[0] == "f":
                idx = []
                for t in p[1:]:
                    i = int(t.split("/")[0])
                    idx.append(i - 1 if i > 0 else len(verts) + i)
                for k in range(1, len(idx) - 1):
                    faces.append((idx[0], idx[k], idx[k + 1]))
    rx, ry, rz = [math.radians(a) for a in rot]

    def xf(v):
        x, y, z = v[0] * scale[0], v[1] * scale[1], v[2] * scale[2]
        y, z = math.cos(rx) * y - math.sin(rx) * z, math.sin(rx) * y + math.cos(rx) * z
        x, z = math.cos(ry) * x + math.sin(ry) * z, -math.sin(ry) * x + math.cos(ry) * z
        x, y = math.cos(rz) * x - math.sin(rz) * y, math.sin(rz) * x + math.cos(rz) * y
        return [x + pos[0], y + pos[1], z + pos[2]]

    return [xf(v) for v in verts], faces


def main():
    src, dst = sys.argv[1], sys.argv[2]
    mesh_dir = None
    if "--mesh-dir" in sys.argv:
        mesh_dir = sys.argv[sys.argv.index("--mesh-dir") + 1]
    blocks = parse(src)
    mats = [o for t, o in blocks if t == "<Material>"]
    out = ["#version 3.7;"]
    cam = next(o for t, o in blocks if t == "<Camera>")
    scr = next(o for t, o in blocks if t == "<Screen>")
    w, h, depth = int(scr["width"]), int(scr["height"]), int(scr["depth"])
    out.append("global_settings { max_trace_level %d adc_bailout 0 assumed_gamma 1.0 ambient_light rgb 0 }" % (depth + 1))
    out.append("background { rgb 0 }")
    norm = lambda v: [x / math.sqrt(sum(y * y for y in v)) for x in v]
    d, u, r = norm(vec(cam["direction"])), norm(vec(cam["up direction"])), norm(vec(cam["right direction"]))
    zoom = float(cam["zoom"])
    p = vec(cam["position"])
    fmt = lambda v: "<%.9g, %.9g, %.9g>" % tuple(v)
    out.append("camera { perspective location %s direction %s right %s up %s }" % (
        fmt(p), fmt([x * zoom / w for x in d]), fmt(r), fmt([x * h / w for x in u])))
    for t, o in blocks:
        if t == "<Light>":
            out.append("light_source { %s color rgb %s }" % (fmt(vec(o["position"])), fmt(vec(o["color"]))))

    def texture(color, m):
        mat = mats[int(m) - 1]
        tr = float(mat["transparency"])
        s = "texture { pigment { color rgbt <%g, %g, %g, %g> } " % (*color, tr)
        s += "finish { ambient 0 diffuse 1 phong %g phong_size %g reflection { %g } } } " % (
            float(mat["specular"]), float(mat["shininess"]), float(mat["reflection"]))
        if tr > 0:
            s += "interior { ior %g } " % float(mat["refraction"])
        return s

    for t, o in blocks:
        if t == "<Sphere>":
            out.append("sphere { %s, %g %s}" % (fmt(vec(o["position"])), float(o["radius"]), texture(vec(o["color"]), o["material"])))
        elif t == "<Triangle>":
            a, b, c = [vec(x) for x in o["vertices"].split(";")]
            out.append("triangle { %s, %s, %s %s}" % (fmt(a), fmt(b), fmt(c), texture(vec(o["color"]), o["material"])))
        elif t == "<Mesh>":
            f = o["file"]
            path = os.path.join(mesh_dir, os.path.basename(f)) if mesh_dir else os.path.join(os.path.dirname(src), f)
            sc = o.get("scale", "1")
            scale = vec(sc) if "," in sc else [float(sc)] * 3
            verts, faces = load_obj(path, scale, vec(o.get("position", "0,0,0")), vec(o.get("rotation", "0,0,0")))
            color = vec(o.get("color", "0.8, 0.8, 0.8"))
            out.append("mesh2 { vertex_vectors { %d, %s }" % (len(verts), ", ".join(fmt(v) for v in verts)))
            out.append("face_indices { %d, %s }" % (len(faces), ", ".join("<%d,%d,%d>" % f for f in faces)))
            out.append("%s}" % texture(color, o["material"]))
    with open(dst, "w") as f:
        f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
