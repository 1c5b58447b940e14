#!/usr/bin/env python3
"""Writes meshes/cornell.obj and meshes/cornell.mtl (scenes/cornell.txt, the golden image of the
lit Cornell box): a box of the project's own making in the manner of the Cornell box -- 2 x 2 x 2,
open at the front (+z), red left wall, green right wall, white floor, ceiling and back wall, a
square ceiling lamp whose material has Ke (so its two triangles become triangle lights), a short
white block and a tall glossy one. Quads are written as two triangles each, counter-clockwise
seen from inside the room, so every face's front (and the lamp's lit side) faces the room.
Deterministic; no dependencies."""
from pathlib import Path

HERE = Path(__file__).resolve().parent

MTL = """# Materials of cornell.obj (written by scenes/make_cornell.py).
newmtl white
Kd 0.73 0.71 0.68
newmtl red
Kd 0.63 0.06 0.05
newmtl green
Kd 0.14 0.45 0.09
newmtl lamp
Kd 0.78 0.78 0.78
Ke 40 36 30
newmtl block
Kd 0.73 0.71 0.68
Ks 0.2 0.2 0.2
Ns 40
newmtl glossy
Kd 0.25 0.25 0.28
Ks 0.5 0.5 0.5
Ns 80
illum 3
"""

verts = []
faces = []  # (material, [vertex numbers])


def quad(material, a, b, c, d):
    """a b c d counter-clockwise seen from the side the face lights (its front)."""
    base = len(verts)
    verts.extend([a, b, c, d])
    faces.append((material, [base + 1, base + 2, base + 3]))
    faces.append((material, [base + 1, base + 3, base + 4]))


def block(material, x0, z0, x1, z1, h):
    """An axis-aligned block on the floor, its faces' fronts outwards."""
    quad(material, (x0, h, z0), (x0, h, z1), (x1, h, z1), (x1, h, z0))  # top, up
    quad(material, (x0, 0, z1), (x1, 0, z1), (x1, h, z1), (x0, h, z1))  # front, +z
    quad(material, (x1, 0, z0), (x0, 0, z0), (x0, h, z0), (x1, h, z0))  # back, -z
    quad(material, (x0, 0, z0), (x0, 0, z1), (x0, h, z1), (x0, h, z0))  # left, -x
    quad(material, (x1, 0, z1), (x1, 0, z0), (x1, h, z0), (x1, h, z1))  # right, +x


def main():
    quad("white", (-1, 0, 1), (1, 0, 1), (1, 0, -1), (-1, 0, -1))  # floor, up
    quad("white", (-1, 2, -1), (1, 2, -1), (1, 2, 1), (-1, 2, 1))  # ceiling, down
    quad("white", (-1, 0, -1), (1, 0, -1), (1, 2, -1), (-1, 2, -1))  # back wall, +z
    quad("red", (-1, 0, 1), (-1, 0, -1), (-1, 2, -1), (-1, 2, 1))  # left wall, +x
    quad("green", (1, 0, -1), (1, 0, 1), (1, 2, 1), (1, 2, -1))  # right wall, -x
    quad("lamp", (-0.3, 1.99, -0.3), (0.3, 1.99, -0.3), (0.3, 1.99, 0.3), (-0.3, 1.99, 0.3))  # lamp, down
    block("block", 0.1, 0.05, 0.7, 0.65, 0.6)
    block("glossy", -0.7, -0.6, -0.1, 0.0, 1.2)
    lines = ["# A Cornell-like box of the project's own making (scenes/make_cornell.py).", "mtllib cornell.mtl"]
    lines += ["v %g %g %g" % v for v in verts]
    current = None
    for material, f in faces:
        if material != current:
            lines.append("usemtl " + material)
            current = material
        lines.append("f " + " ".join(str(i) for i in f))
    (HERE / "meshes" / "cornell.obj").write_text("\n".join(lines) + "\n")
    (HERE / "meshes" / "cornell.mtl").write_text(MTL)


if __name__ == "__main__":
    main()
