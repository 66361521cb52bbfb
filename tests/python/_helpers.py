"""Shared helpers for the velogrow Python tests (not a test module)."""

from __future__ import annotations

import numpy as np

import velogrow as vg


def components(n: int, edges: np.ndarray) -> np.ndarray:
    """Component label per point from an (E, 2) edge list (union-find)."""
    parent = np.arange(n)

    def find(a: int) -> int:
        root = a
        while parent[root] != root:
            root = parent[root]
        while parent[a] != root:
            parent[a], a = root, parent[a]
        return root

    for i, j in np.asarray(edges).tolist():
        ri, rj = find(i), find(j)
        if ri != rj:
            parent[max(ri, rj)] = min(ri, rj)
    return np.array([find(i) for i in range(n)])


def num_components(n: int, edges: np.ndarray) -> int:
    return len(np.unique(components(n, edges)))


def triangle_edges(tris: np.ndarray) -> np.ndarray:
    """All (sorted) edges of a triangle list, one row per triangle side."""
    t = np.asarray(tris)
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    return np.sort(e, axis=1)


def boundary_edges(tris: np.ndarray) -> np.ndarray:
    """Edges used by exactly one triangle."""
    e = triangle_edges(tris)
    if len(e) == 0:
        return e
    uniq, counts = np.unique(e, axis=0, return_counts=True)
    return uniq[counts == 1]


def boundary_loops(s: vg.Surface) -> int:
    """Number of boundary loops (components of the boundary-edge graph)."""
    b = boundary_edges(s.triangles)
    if len(b) == 0:
        return 0
    verts, inv = np.unique(b, return_inverse=True)
    return num_components(len(verts), inv.reshape(-1, 2))


def euler_characteristic(s: vg.Surface) -> int:
    return s.num_points - len(s.edges) + len(s.triangles)


def edge_lengths(s: vg.Surface) -> np.ndarray:
    p = s.positions
    e = s.edges
    return np.linalg.norm(p[e[:, 0]] - p[e[:, 1]], axis=1)


def cube_mesh(side: float = 2.0, center=(0.0, 0.0, 0.0)):
    """An axis-aligned cube as 8 vertices and 6 outward quads (F, 4)."""
    h = side / 2.0
    c = np.asarray(center, dtype=np.float64)
    # vertex index = 4 * (x > 0) + 2 * (y > 0) + (z > 0)
    v = np.array(
        [[x, y, z] for x in (-h, h) for y in (-h, h) for z in (-h, h)], dtype=np.float64
    ) + c
    f = np.array(
        [
            [0, 1, 3, 2],  # x = -h
            [4, 6, 7, 5],  # x = +h
            [0, 4, 5, 1],  # y = -h
            [2, 3, 7, 6],  # y = +h
            [0, 2, 6, 4],  # z = -h
            [1, 5, 7, 3],  # z = +h
        ],
        dtype=np.int64,
    )
    return v, f


def grid_sheet(n: int, size: float, z: float, flip: bool):
    """A flat square sheet of n x n quads in the plane z, normal +z (or -z if flip)."""
    xs = np.linspace(-size / 2.0, size / 2.0, n + 1)
    v = np.array([[x, y, z] for y in xs for x in xs], dtype=np.float64)
    faces = []
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i
            q = [a, a + 1, a + n + 2, a + n + 1]
            faces.append(q[::-1] if flip else q)
    return v, np.array(faces, dtype=np.int64)


def bits(a: np.ndarray) -> np.ndarray:
    """The raw bit patterns of a float32/int32 array (for bit-exact comparisons)."""
    a = np.ascontiguousarray(a)
    assert a.dtype.itemsize == 4
    return a.view(np.uint32)
