"""Write meshes/scene/fixture.stl: the L-shaped locating fixture of the LIRL15 cell.

An L profile in the xy-plane (m), extruded 0.05 m up from z = 0: a stop
whose inner corner, at (0.03, 0.03), locates a part against two faces.
A closed surface of 20 triangles, outward normals, ASCII STL (what
config/scenes/lirl15_cell.yaml places on the table). Run from the repo root:

    .ws/venv/bin/python3 tools/make_fixture_mesh.py
"""

import numpy as np

PROFILE = [(0.0, 0.0), (0.16, 0.0), (0.16, 0.03), (0.03, 0.03), (0.03, 0.12), (0.0, 0.12)]
HEIGHT = 0.05
# the profile's triangles, counter-clockwise seen from +z
FAN = [(0, 1, 2), (0, 2, 3), (0, 3, 4), (0, 4, 5)]


def triangles():
    bottom = [np.array([x, y, 0.0]) for x, y in PROFILE]
    top = [np.array([x, y, HEIGHT]) for x, y in PROFILE]
    faces = [(top[a], top[b], top[c]) for a, b, c in FAN]
    faces += [(bottom[a], bottom[c], bottom[b]) for a, b, c in FAN]
    for i in range(len(PROFILE)):
        j = (i + 1) % len(PROFILE)
        faces += [(bottom[i], bottom[j], top[j]), (bottom[i], top[j], top[i])]
    return faces


def stl(faces):
    lines = ["solid fixture"]
    for a, b, c in faces:
        normal = np.cross(b - a, c - a)
        normal /= np.linalg.norm(normal)
        lines.append("  facet normal " + " ".join(f"{v:g}" for v in normal))
        lines.append("    outer loop")
        lines += ["      vertex " + " ".join(f"{v:g}" for v in p) for p in (a, b, c)]
        lines += ["    endloop", "  endfacet"]
    return "\n".join(lines + ["endsolid fixture"]) + "\n"


if __name__ == "__main__":
    with open("meshes/scene/fixture.stl", "w", encoding="ascii") as stream:
        stream.write(stl(triangles()))
