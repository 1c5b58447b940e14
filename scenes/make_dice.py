#!/usr/bin/env python3
"""Writes scenes/dice.txt (format 1.3): a POV-Ray-style die, a rounded cube (box ∩ sphere)
minus 21 spherical pips, on a plane, with a glass die beside it. Deterministic:
`python3 scenes/make_dice.py` reproduces the committed file."""
import os

FACES = {  # face: (axis, sign, pips), opposite faces add up to 7
    "+z": (2, 1, 1), "-z": (2, -1, 6), "+x": (0, 1, 2), "-x": (0, -1, 5), "+y": (1, 1, 3), "-y": (1, -1, 4),
}
LAYOUT = {  # pip positions on a face, in units of the pip spacing
    1: [(0, 0)], 2: [(-1, -1), (1, 1)], 3: [(-1, -1), (0, 0), (1, 1)],
    4: [(-1, -1), (-1, 1), (1, -1), (1, 1)], 5: [(-1, -1), (-1, 1), (0, 0), (1, -1), (1, 1)],
    6: [(-1, -1), (-1, 0), (-1, 1), (1, -1), (1, 0), (1, 1)],
}


def die(prefix, center, material, color, pip_color):
    out, names = [], []
    cx, cy, cz = center
    out.append("<Box>\nmin: %g, %g, %g\nmax: %g, %g, %g\ncolor: %s\nmaterial: %d\nname: %s_cube\n<end>\n"
               % (cx - 1, cy - 1, cz - 1, cx + 1, cy + 1, cz + 1, color, material, prefix))
    out.append("<Sphere>\nposition: %g, %g, %g\nradius: 1.55\ncolor: %s\nmaterial: %d\nname: %s_round\n"
               "<end>\n" % (cx, cy, cz, color, material, prefix))
    out.append("<CSG>\noperation: intersection\noperands: %s_cube, %s_round\nname: %s_body\n<end>\n"
               % (prefix, prefix, prefix))
    out.append("<Sphere>\n")
    first = True
    for face, (axis, sign, n) in FACES.items():
        other = [a for a in range(3) if a != axis]
        for k, (u, v) in enumerate(LAYOUT[n]):
            p = [cx, cy, cz]
            p[axis] += sign * 1.0
            p[other[0]] += 0.5 * u
            p[other[1]] += 0.5 * v
            name = "%s_pip_%s%d" % (prefix, "p" if sign > 0 else "m", axis * 10 + k)
            names.append(name)
            if not first:
                out.append("<next>\n")
            first = False
            out.append("position: %g, %g, %g\nradius: 0.17\ncolor: %s\nmaterial: %d\nname: %s\n"
                       % (p[0], p[1], p[2], pip_color, material, name))
    out.append("<end>\n")
    out.append("<CSG>\noperation: difference\noperands: %s_body, %s\n<end>\n" % (prefix, ", ".join(names)))
    return "".join(out)


def main():
    text = """scene file version 1.3
# A POV-Ray-style CSG scene: two dice, each a rounded cube (box ∩ sphere) minus 21 pips
# (a difference of 23 primitives, nested 6 deep), on an infinite plane. The left die is white
# plastic, the right one glass (refraction through the CSG solid, filtered shadows). The floor
# lies 0.01 below the dice: a face on the plane itself would be two surfaces at one distance,
# and rounding alone (a fused multiply-add on the GPU, none on the CPU) would pick which one a
# ray through the glass die's bottom meets.
<Camera>
position: 0.5, 4.2, 7.5
look at: 0.3, 0.4, 0
up: 0, 1, 0
fov: 38
<end>

<Screen>
width: 320
height: 240
depth: 4
background: 0.15, 0.18, 0.22
shadows: filtered
<end>

<Light>
position: 4, 9, 6
color: 1, 1, 1
<next>
position: -6, 5, 3
color: 0.4, 0.4, 0.45
<end>

<Material>   # 1: plastic
shininess: 40
specular: 0.4
reflection: 0.05
refraction: 1
transparency: 0
<end>
<Material>   # 2: glass
shininess: 120
specular: 0.8
reflection: 0.05
refraction: 1.45
transparency: 0.85
fresnel: on
<end>
<Material>   # 3: floor
shininess: 10
specular: 0
reflection: 0.1
refraction: 1
transparency: 0
checker: 0.25, 0.25, 0.3
checker size: 0.75
<end>

<Plane>
normal: 0, 1, 0
point: 0, -1.01, 0
color: 0.8, 0.8, 0.75
material: 3
<end>

"""
    text += die("w", (-1.3, 0, 0), 1, "0.95, 0.93, 0.88", "0.08, 0.08, 0.1")
    text += die("g", (1.5, 0, -0.6), 2, "0.03, 0.03, 0.03", "0.6, 0.1, 0.05")
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "dice.txt")
    with open(path, "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
