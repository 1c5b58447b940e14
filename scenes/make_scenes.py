#!/usr/bin/env python3
"""Writes the generated example scenes of this folder (scene file format 1.0, SPEC §1).

    python3 scenes/make_scenes.py          # rewrites whitted.txt, many.txt, refraction.txt

thesis.txt is written by hand. The output is deterministic (fixed seed, fixed number
formatting), so running this again reproduces the committed files byte for byte; after
changing a scene, regenerate the golden references (tests/golden/README.md) and look at them.
"""
import math
import os
import random

HERE = os.path.dirname(os.path.abspath(__file__))


def fmt(x):
    s = f"{x:.6f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def vec(v):
    return ", ".join(fmt(c) for c in v)


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def norm(a):
    n = math.sqrt(sum(c * c for c in a))
    return [c / n for c in a]


class SceneWriter:
    def __init__(self):
        self.lights, self.materials, self.spheres, self.triangles = [], [], [], []
        self.camera = self.screen = None

    def look_at(self, eye, target, width, height, hfov_deg, depth):
        """Camera of SPEC §3: zoom = (W/2)/tan(hfov/2); right = direction × up."""
        d = norm(sub(target, eye))
        r = norm(cross(d, [0.0, 1.0, 0.0]))
        u = cross(r, d)
        zoom = (width / 2) / math.tan(math.radians(hfov_deg) / 2)
        self.camera = (eye, d, u, r, zoom)
        self.screen = (width, height, depth)

    def material(self, shininess, specular, reflection, refraction, transparency):
        self.materials.append((shininess, specular, reflection, refraction, transparency))
        return len(self.materials)  # 1-based, as in the file

    def light(self, pos, color):
        self.lights.append((pos, color))

    def sphere(self, pos, radius, color, mat):
        self.spheres.append((pos, radius, color, mat))

    def triangle(self, a, b, c, color, mat):
        self.triangles.append((a, b, c, color, mat))

    def quad(self, a, b, c, d, color, mat):
        """Two triangles a-b-c and a-c-d (a, b, c, d in order around the quad)."""
        self.triangle(a, b, c, color, mat)
        self.triangle(a, c, d, color, mat)

    def text(self, comment_free_title):
        out = [
            "scene file version 1.0",
            f"Number of lights: {len(self.lights)}",
            f"Number of objects: {len(self.spheres) + len(self.triangles)}",
            f"Number of materials: {len(self.materials)}",
            "",
        ]
        eye, d, u, r, zoom = self.camera
        out += ["<Camera>", f"position: {vec(eye)}", f"direction: {vec(d)}", f"up direction: {vec(u)}",
                f"right direction: {vec(r)}", f"zoom: {fmt(zoom)}", "<end>", ""]
        w, h, depth = self.screen
        out += ["<Screen>", f"width: {w}", f"height: {h}", f"depth: {depth}", "<end>", ""]

        def blocks(tag, items, lines_of):
            if not items:
                return []
            res = [tag]
            for i, it in enumerate(items):
                if i:
                    res.append("<next>")
                res += lines_of(it)
            return res + ["<end>", ""]

        out += blocks("<Light>", self.lights, lambda l: [f"position: {vec(l[0])}", f"color: {vec(l[1])}"])
        out += blocks("<Material>", self.materials, lambda m: [
            f"shininess: {fmt(m[0])}", f"specular: {fmt(m[1])}", f"reflection: {fmt(m[2])}",
            f"refraction: {fmt(m[3])}", f"transparency: {fmt(m[4])}"])
        out += blocks("<Sphere>", self.spheres, lambda s: [
            f"position: {vec(s[0])}", f"radius: {fmt(s[1])}", f"color: {vec(s[2])}", f"material: {s[3]}"])
        out += blocks("<Triangle>", self.triangles, lambda t: [
            f"vertices: {vec(t[0])}; {vec(t[1])}; {vec(t[2])}", f"color: {vec(t[3])}", f"material: {t[4]}"])
        return "\n".join(out).rstrip("\n") + "\n"


def checker_floor(sc, x0, x1, z0, z1, n_x, n_z, y, colors, mat):
    """n_x × n_z squares on the plane y, alternating colors; normals point up (+y)."""
    dx, dz = (x1 - x0) / n_x, (z1 - z0) / n_z
    for i in range(n_x):
        for k in range(n_z):
            xa, xb = x0 + i * dx, x0 + (i + 1) * dx
            za, zb = z0 + k * dz, z0 + (k + 1) * dz
            # a, b, c, d counter-clockwise seen from above: (B−A)×(C−A) points to +y.
            sc.quad([xa, y, za], [xa, y, zb], [xb, y, zb], [xb, y, za], colors[(i + k) % 2], mat)


def whitted():
    """Whitted (1980): checker floor, a mirror sphere and a glass sphere, two lights."""
    sc = SceneWriter()
    sc.look_at([0.0, 3.6, 8.0], [0.0, 0.9, -3.5], 800, 600, 55.0, 5)
    floor = sc.material(20, 0.15, 0.0, 1.0, 0.0)
    mirror = sc.material(120, 0.9, 0.85, 1.0, 0.0)
    glass = sc.material(150, 0.8, 0.1, 1.5, 0.9)
    sc.light([-6.0, 9.0, 6.0], [0.75, 0.75, 0.75])
    sc.light([7.0, 7.0, 1.0], [0.45, 0.45, 0.5])
    checker_floor(sc, -8.0, 8.0, -13.0, 3.0, 8, 8, 0.0, [[0.95, 0.15, 0.1], [0.95, 0.85, 0.2]], floor)
    sc.sphere([-1.7, 1.6, -4.5], 1.6, [0.1, 0.1, 0.12], mirror)
    sc.sphere([1.5, 1.15, -1.0], 1.15, [0.02, 0.02, 0.03], glass)
    return sc


def many():
    """The kind of scene the thesis timed (§6): 111 objects, 5 lights, 700×700, depth 4."""
    rnd = random.Random(20100601)
    sc = SceneWriter()
    sc.look_at([0.0, 9.0, 15.0], [0.0, 0.0, -1.0], 700, 700, 58.0, 4)
    floor = sc.material(10, 0.1, 0.15, 1.0, 0.0)
    mats = [
        sc.material(30, 0.4, 0.0, 1.0, 0.0),   # plastic
        sc.material(80, 0.8, 0.7, 1.0, 0.0),   # mirror
        sc.material(120, 0.8, 0.1, 1.5, 0.85),  # glass
        sc.material(15, 0.2, 0.3, 1.0, 0.0),   # glossy paint
        sc.material(5, 0.05, 0.0, 1.0, 0.0),   # matte
    ]
    sc.light([-10.0, 14.0, 8.0], [0.45, 0.42, 0.4])
    sc.light([10.0, 12.0, 6.0], [0.35, 0.35, 0.45])
    sc.light([0.0, 16.0, -12.0], [0.3, 0.3, 0.3])
    sc.light([-12.0, 5.0, -4.0], [0.25, 0.2, 0.15])
    sc.light([6.0, 20.0, 14.0], [0.3, 0.3, 0.3])
    checker_floor(sc, -14.0, 14.0, -16.0, 12.0, 4, 4, 0.0, [[0.7, 0.7, 0.72], [0.25, 0.25, 0.3]], floor)
    # 8 × 9 grid of spheres, jittered, radius 0.4..0.8 (none overlap), plus 7 big ones behind: 72 + 7 = 79 spheres.
    for gi in range(8):
        for gk in range(9):
            r = rnd.uniform(0.4, 0.8)
            x = -9.0 + gi * (18.0 / 7) + rnd.uniform(-0.3, 0.3)
            z = -13.0 + gk * 2.4 + rnd.uniform(-0.3, 0.3)
            color = [rnd.uniform(0.15, 0.95) for _ in range(3)]
            sc.sphere([x, r, z], r, color, rnd.choice(mats))
    for i in range(7):
        r = 1.1 + 0.1 * i
        x = -7.5 + i * 2.5
        sc.sphere([x, r, -15.5 + 0.3 * (i % 2)], r, [rnd.uniform(0.2, 0.9) for _ in range(3)],
                  mats[[1, 2, 0, 1, 3, 2, 1][i]])
    assert len(sc.spheres) + len(sc.triangles) == 111, len(sc.spheres) + len(sc.triangles)
    return sc


def box(sc, center, size, yaw_deg, color, mat):
    """An axis-aligned box of `size` rotated by `yaw` about +y: 12 triangles."""
    cy, sy = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))

    def p(ix, iy, iz):
        x, y, z = (ix - 0.5) * size[0], (iy - 0.5) * size[1], (iz - 0.5) * size[2]
        return [center[0] + cy * x + sy * z, center[1] + y, center[2] - sy * x + cy * z]

    faces = [  # quads, counter-clockwise seen from outside
        [(0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)],  # +z
        [(1, 0, 0), (0, 0, 0), (0, 1, 0), (1, 1, 0)],  # -z
        [(1, 0, 1), (1, 0, 0), (1, 1, 0), (1, 1, 1)],  # +x
        [(0, 0, 0), (0, 0, 1), (0, 1, 1), (0, 1, 0)],  # -x
        [(0, 1, 1), (1, 1, 1), (1, 1, 0), (0, 1, 0)],  # +y
        [(0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1)],  # -y
    ]
    for f in faces:
        sc.quad(*[p(*v) for v in f], color, mat)


def refraction():
    """Refraction and total internal reflection in front of a striped wall and a checker floor.

    Four spheres of index 1.33, 1.5, 2.4 and 0.7 (an "air bubble": rays entering at more
    than asin(0.7) = 44° from the normal are totally reflected, a mirror ring at its rim),
    and a glass block whose side faces reflect totally what reaches them from inside.
    """
    sc = SceneWriter()
    sc.look_at([0.0, 2.8, 12.0], [0.3, 1.4, -2.0], 800, 500, 60.0, 6)
    wall = sc.material(10, 0.0, 0.0, 1.0, 0.0)
    water = sc.material(200, 0.8, 0.05, 1.33, 0.95)
    glass = sc.material(200, 0.8, 0.05, 1.5, 0.95)
    diamond = sc.material(200, 0.8, 0.1, 2.4, 0.9)
    bubble = sc.material(200, 0.8, 0.0, 0.7, 1.0)  # an "air bubble": index below its outside
    slab = sc.material(200, 0.8, 0.05, 1.5, 0.95)
    sc.light([-3.0, 14.0, 10.0], [0.7, 0.7, 0.7])
    sc.light([5.0, 11.0, 8.0], [0.5, 0.5, 0.5])
    # Vertical stripes on a wall at z = -6 (12 stripes) and a checker floor up to it.
    n = 12
    x0, x1 = -12.0, 12.0
    for i in range(n):
        xa, xb = x0 + i * (x1 - x0) / n, x0 + (i + 1) * (x1 - x0) / n
        color = [[0.9, 0.9, 0.85], [0.1, 0.25, 0.75]][i % 2]
        sc.quad([xa, 0.0, -6.0], [xb, 0.0, -6.0], [xb, 9.0, -6.0], [xa, 9.0, -6.0], color, wall)
    checker_floor(sc, -12.0, 12.0, -6.0, 12.0, 8, 6, 0.0, [[0.85, 0.8, 0.7], [0.8, 0.3, 0.1]], wall)
    # Side walls, so that what the block reflects totally sideways is a colour, not black.
    sc.quad([-12.0, 0.0, 16.0], [-12.0, 0.0, -6.0], [-12.0, 9.0, -6.0], [-12.0, 9.0, 16.0], [0.3, 0.75, 0.35], wall)
    sc.quad([12.0, 0.0, -6.0], [12.0, 0.0, 16.0], [12.0, 9.0, 16.0], [12.0, 9.0, -6.0], [0.95, 0.8, 0.3], wall)
    # A pale ceiling above the lights, so that rays leaving upwards (above all those totally
    # reflected inside the block) show something other than the black background.
    sc.quad([-30.0, 20.0, -6.0], [30.0, 20.0, -6.0], [30.0, 20.0, 16.0], [-30.0, 20.0, 16.0], [0.55, 0.65, 0.9], wall)
    # Horizontal stripes on a wall behind the camera (z = 16, facing it): what the mirror
    # and total-internal-reflection paths see when they turn back towards the viewer.
    for i in range(6):
        ya, yb = 2.0 * i, 2.0 * (i + 1)
        color = [[0.9, 0.9, 0.85], [0.1, 0.6, 0.2]][i % 2]
        sc.quad([14.0, ya, 16.0], [-14.0, ya, 16.0], [-14.0, yb, 16.0], [14.0, yb, 16.0], color, wall)
    sc.sphere([-5.0, 1.0, 0.5], 1.0, [0.02, 0.02, 0.02], water)
    sc.sphere([-2.6, 1.0, 0.5], 1.0, [0.02, 0.02, 0.02], glass)
    sc.sphere([-0.2, 1.0, 0.5], 1.0, [0.02, 0.02, 0.02], diamond)
    sc.sphere([2.2, 1.0, 0.5], 1.0, [0.0, 0.0, 0.0], bubble)
    box(sc, [5.0, 1.55, 0.3], [1.8, 3.0, 1.8], 30.0, [0.02, 0.02, 0.02], slab)
    return sc


def main():
    for name, fn in (("whitted", whitted), ("many", many), ("refraction", refraction)):
        path = os.path.join(HERE, name + ".txt")
        with open(path, "w", newline="\n") as f:
            f.write(fn().text(name))
        print("wrote", path)


if __name__ == "__main__":
    main()
