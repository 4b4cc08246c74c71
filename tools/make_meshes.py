#!/usr/bin/env python3
"""Writes the shipped mesh assets of scenarios/surfaces/ as binary STL.

Run from the crate root: `python3 tools/make_meshes.py` (standard library
only). dynimp checks the meshes when a scenario loads them (closed meshes
must face outward, every edge consistently oriented, no degenerate
triangle), and tests/mesh_surfaces_match_analytic_shapes.rs loads them.

- assets/meshes/plane.stl: the nominal wall as two triangles, the square
  |x|, |z| <= 1 m in the plane y = 0 facing -y. plane_as_mesh.toml places
  it at the wall's point with `position_m`, so every vertex coordinate is
  exact in the STL's f32.
- assets/meshes/panel.stl: a doubly curved panel, a closed slab whose front
  is the elliptic paraboloid y = x^2 / (2 RX) + z^2 / (2 RZ) (radii of
  curvature RX, RZ at the apex, the origin; facing -y) over |x| <= HALF_X,
  |z| <= HALF_Z, and whose back is the plane y = BACK_Y; N x N vertices per
  face: 2 * 2 (N-1)^2 + 8 (N-1) = 9996 triangles for N = 50.
"""

import struct

RX = 0.6  # radius of curvature along x at the apex (m)
RZ = 1.0  # radius of curvature along z at the apex (m)
HALF_X = 0.2  # half width along x (m)
HALF_Z = 0.15  # half height along z (m)
BACK_Y = 0.06  # the flat back (m, along +y from the apex)
N = 50  # vertices per side of each face's grid


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


def write_stl(path, vertices, triangles):
    with open(path, "wb") as f:
        f.write(b"dynimp tools/make_meshes.py".ljust(80, b" "))
        f.write(struct.pack("<I", len(triangles)))
        for t in triangles:
            a, b, c = (vertices[k] for k in t)
            n = cross(sub(b, a), sub(c, a))
            length = dot(n, n) ** 0.5
            f.write(struct.pack("<3f", *[x / length for x in n]))
            for v in (a, b, c):
                f.write(struct.pack("<3f", *v))
            f.write(b"\0\0")


def volume(vertices, triangles):
    """Signed volume (m^3): > 0 when triangles are counter-clockwise from outside."""
    return sum(dot(vertices[a], cross(vertices[b], vertices[c])) for a, b, c in triangles) / 6.0


def plane():
    v = [[-1.0, 0.0, -1.0], [1.0, 0.0, -1.0], [1.0, 0.0, 1.0], [-1.0, 0.0, 1.0]]
    t = [[0, 1, 2], [0, 2, 3]]
    # Facing -y: the first triangle's normal (b - a) x (c - a).
    if cross(sub(v[1], v[0]), sub(v[2], v[0]))[1] > 0:
        t = [[a, c, b] for a, b, c in t]
    return v, t


def panel():
    coord = lambda i, half: -half + 2.0 * half * i / (N - 1)
    vertices = []
    for k in range(2):  # front, then back: index k N^2 + i N + j
        for i in range(N):
            for j in range(N):
                x, z = coord(i, HALF_X), coord(j, HALF_Z)
                y = x * x / (2 * RX) + z * z / (2 * RZ) if k == 0 else BACK_Y
                vertices.append([x, y, z])
    idx = lambda k, i, j: k * N * N + i * N + j
    triangles = []
    for i in range(N - 1):
        for j in range(N - 1):
            a, b, c, d = idx(0, i, j), idx(0, i + 1, j), idx(0, i + 1, j + 1), idx(0, i, j + 1)
            triangles += [[a, b, c], [a, c, d]]
            a, b, c, d = idx(1, i, j), idx(1, i + 1, j), idx(1, i + 1, j + 1), idx(1, i, j + 1)
            triangles += [[a, c, b], [a, d, c]]
    # Sides: the front grid's boundary loop joined to the back's.
    ring = [(i, 0) for i in range(N - 1)] + [(N - 1, j) for j in range(N - 1)]
    ring += [(i, N - 1) for i in range(N - 1, 0, -1)] + [(0, j) for j in range(N - 1, 0, -1)]
    for s in range(len(ring)):
        p, q = ring[s], ring[(s + 1) % len(ring)]
        f0, f1 = idx(0, *p), idx(0, *q)
        b0, b1 = idx(1, *p), idx(1, *q)
        triangles += [[f0, b0, b1], [f0, b1, f1]]
    # Outward: a positive volume (the winding above is consistent either way).
    if volume(vertices, triangles) < 0:
        triangles = [[a, c, b] for a, b, c in triangles]
    return vertices, triangles


if __name__ == "__main__":
    for name, (v, t) in [("plane", plane()), ("panel", panel())]:
        write_stl(f"assets/meshes/{name}.stl", v, t)
        print(f"assets/meshes/{name}.stl: {len(t)} triangles")
