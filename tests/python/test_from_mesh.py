"""Surface.from_mesh: polygon meshes in, surfaces at the surface density out."""

import re

import numpy as np
import pytest

import velogrow as vg
from _helpers import (
    boundary_loops,
    components,
    cube_mesh,
    edge_lengths,
    euler_characteristic,
    grid_sheet,
    num_components,
)


def cube_distance(p, side=2.0, center=(0.0, 0.0, 0.0)):
    """Signed distance of each point (in the max norm) from the cube surface; < 0 inside."""
    q = np.abs(np.asarray(p, dtype=np.float64) - np.asarray(center))
    return q.max(axis=1) - side / 2.0


def on_cube(p, side=2.0, center=(0.0, 0.0, 0.0), tol=1e-4):
    """Every point lies on the surface of the axis-aligned cube."""
    return np.all(np.abs(cube_distance(p, side, center)) < tol * side / 2.0)


def assert_closed_single(s):
    rep = s.check()
    assert rep.components == 1
    assert rep.boundary_points == 0
    assert boundary_loops(s) == 0
    assert euler_characteristic(s) == 2
    return rep


def test_cube_quads_as_array():
    v, f = cube_mesh()
    assert f.shape == (6, 4)
    s = vg.Surface.from_mesh(v, f)
    assert_closed_single(s)
    assert on_cube(s.positions)
    assert s.num_points >= 8
    # outward orientation: normals point away from the centre
    assert np.all(np.einsum("ij,ij->i", s.normals, s.positions) > 0)
    # triangles CCW seen from outside
    p = s.positions.astype(np.float64)
    t = s.triangles
    n = np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]])
    assert np.all(np.einsum("ij,ij->i", n, p[t].mean(axis=1)) > 0)
    # colors white, velocities zero, uvs in [0, 1]
    np.testing.assert_array_equal(s.colors, 1.0)
    np.testing.assert_array_equal(s.velocities, 0.0)
    assert s.uvs.min() >= 0.0 and s.uvs.max() <= 1.0


def test_cube_as_list_of_lists_equals_array():
    v, f = cube_mesh()
    a = vg.Surface.from_mesh(v, f)
    b = vg.Surface.from_mesh(v.tolist(), f.tolist())
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.edges, b.edges)


def test_inward_faces_are_reoriented_outward():
    v, f = cube_mesh()
    s = vg.Surface.from_mesh(v, f[:, ::-1].copy())
    assert_closed_single(s)
    assert np.all(np.einsum("ij,ij->i", s.normals, s.positions) > 0)


def test_mixed_orientation_is_made_consistent():
    v, f = cube_mesh()
    f = f.copy()
    f[[0, 3]] = f[[0, 3], ::-1]  # two faces flipped
    s = vg.Surface.from_mesh(v, f)
    assert_closed_single(s)
    assert np.all(np.einsum("ij,ij->i", s.normals, s.positions) > 0)


def test_triangulated_cube_int32_faces():
    v, f = cube_mesh()
    tris = np.concatenate([f[:, [0, 1, 2]], f[:, [0, 2, 3]]]).astype(np.int32)
    s = vg.Surface.from_mesh(v.astype(np.float32), tris)
    assert_closed_single(s)
    assert on_cube(s.positions)


def test_ngon_faces():
    # a hexagonal prism: two hexagon caps (n-gons) and six quad sides
    k = 6
    ang = np.arange(k) * 2 * np.pi / k
    ring = np.stack([2.0 * np.cos(ang), 2.0 * np.sin(ang)], axis=1)
    v = np.vstack([np.c_[ring, np.full(k, -1.0)], np.c_[ring, np.full(k, 1.0)]])
    bottom = list(range(k))[::-1]
    top = list(range(k, 2 * k))
    sides = [[i, (i + 1) % k, k + (i + 1) % k, k + i] for i in range(k)]
    s = vg.Surface.from_mesh(v, [bottom, top] + sides)
    assert_closed_single(s)
    p = s.positions
    assert np.abs(p[:, 2]).max() <= 1.0 + 1e-4
    assert np.linalg.norm(p[:, :2], axis=1).max() <= 2.0 + 1e-4
    # the caps are covered (points inside the hexagons, not only on the rim)
    cap = np.abs(np.abs(p[:, 2]) - 1.0) < 1e-4
    assert (np.linalg.norm(p[cap, :2], axis=1) < 1.0).sum() >= 2


def test_single_ngon_open_with_one_loop():
    k = 12
    ang = np.arange(k) * 2 * np.pi / k
    v = np.stack([3 * np.cos(ang), 3 * np.sin(ang), np.zeros(k)], axis=1)
    s = vg.Surface.from_mesh(v, [list(range(k))])
    rep = s.check()
    assert rep.components == 1
    assert boundary_loops(s) == 1
    assert euler_characteristic(s) == 1
    np.testing.assert_allclose(s.positions[:, 2], 0.0, atol=1e-5)


def test_concave_ngon():
    # an L-shaped hexagon (concave): ear clipping must stay inside it
    v = np.array([[0, 0, 0], [4, 0, 0], [4, 2, 0], [2, 2, 0], [2, 4, 0], [0, 4, 0]], float)
    s = vg.Surface.from_mesh(v, [[0, 1, 2, 3, 4, 5]])
    s.check()
    assert boundary_loops(s) == 1
    p = s.positions
    # no point in the missing quadrant (2, 4] x (2, 4]
    assert not np.any((p[:, 0] > 2.0 + 1e-4) & (p[:, 1] > 2.0 + 1e-4))
    # triangle area equals the L area (12)
    t = s.triangles
    pp = p.astype(np.float64)
    area = 0.5 * np.linalg.norm(np.cross(pp[t[:, 1]] - pp[t[:, 0]], pp[t[:, 2]] - pp[t[:, 0]]), axis=1).sum()
    assert area == pytest.approx(12.0, rel=1e-3)


def test_duplicate_vertices_are_welded():
    # every face with its own 4 vertices: 24 vertices, must weld into a closed cube
    v, f = cube_mesh()
    v2 = v[f.ravel()]
    f2 = np.arange(24).reshape(6, 4)
    s = vg.Surface.from_mesh(v2, f2)
    assert_closed_single(s)
    assert on_cube(s.positions)
    ref = vg.Surface.from_mesh(v, f)
    assert abs(s.num_points - ref.num_points) <= 0.1 * ref.num_points


def test_nearly_duplicate_vertices_are_welded():
    v, f = cube_mesh()
    rng = np.random.default_rng(0)
    v2 = v[f.ravel()] + rng.uniform(-1e-8, 1e-8, size=(24, 3))
    s = vg.Surface.from_mesh(v2, np.arange(24).reshape(6, 4))
    assert_closed_single(s)


def test_unused_vertices_ignored():
    v, f = cube_mesh()
    v2 = np.vstack([v, [[100.0, 100.0, 100.0], [-50.0, 3.0, 0.0]]])
    s = vg.Surface.from_mesh(v2, f)
    assert_closed_single(s)
    assert np.abs(s.positions).max() <= 1.0 + 1e-4


def test_two_loose_cubes_make_two_components():
    v1, f = cube_mesh(center=(-3.0, 0.0, 0.0))
    v2, _ = cube_mesh(center=(3.0, 0.0, 0.0))
    v = np.vstack([v1, v2])
    faces = np.vstack([f, f + 8])
    s = vg.Surface.from_mesh(v, faces)
    rep = s.check()
    assert rep.components == 2
    lab = components(s.num_points, s.edges)
    ids = np.unique(lab)
    assert len(ids) == 2
    x = s.positions[:, 0]
    side = [np.sign(x[lab == i]) for i in ids]
    # each component is exactly one cube
    assert all(len(np.unique(sd)) == 1 for sd in side)
    assert {int(sd[0]) for sd in side} == {-1, 1}
    assert euler_characteristic(s) == 4
    # and the parts stay separate while evolving
    s.velocities = s.normals * 0.5
    s.step(5)
    assert s.check().components == 2
    assert num_components(s.num_points, s.edges) == 2


def test_open_sheet_has_one_boundary_loop():
    v, f = grid_sheet(4, 5.0, 0.0, flip=False)
    s = vg.Surface.from_mesh(v, f)
    rep = s.check()
    assert rep.components == 1
    assert boundary_loops(s) == 1
    assert euler_characteristic(s) == 1
    np.testing.assert_allclose(s.normals[:, 2], 1.0, atol=1e-5)
    lo, hi = s.positions.min(axis=0), s.positions.max(axis=0)
    np.testing.assert_allclose(lo[:2], -2.5, atol=1e-4)
    np.testing.assert_allclose(hi[:2], 2.5, atol=1e-4)


def test_open_tube_has_two_boundary_loops():
    k = 8
    ang = np.arange(k) * 2 * np.pi / k
    ring = np.stack([2 * np.cos(ang), 2 * np.sin(ang)], axis=1)
    v = np.vstack([np.c_[ring, np.full(k, -2.0)], np.c_[ring, np.full(k, 2.0)]])
    f = [[i, (i + 1) % k, k + (i + 1) % k, k + i] for i in range(k)]
    s = vg.Surface.from_mesh(v, f)
    s.check()
    assert boundary_loops(s) == 2
    assert euler_characteristic(s) == 0


def test_torus_keeps_genus():
    R, r, nu, nv = 4.0, 1.5, 12, 8
    u = np.arange(nu) * 2 * np.pi / nu
    w = np.arange(nv) * 2 * np.pi / nv
    uu, ww = np.meshgrid(u, w, indexing="ij")
    v = np.stack(
        [(R + r * np.cos(ww)) * np.cos(uu), (R + r * np.cos(ww)) * np.sin(uu), r * np.sin(ww)], -1
    ).reshape(-1, 3)
    idx = lambda i, j: (i % nu) * nv + (j % nv)  # noqa: E731
    f = [[idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)] for i in range(nu) for j in range(nv)]
    s = vg.Surface.from_mesh(v, f)
    rep = s.check()
    assert rep.components == 1 and rep.boundary_points == 0
    assert euler_characteristic(s) == 0


def test_tiny_mesh_error_mentions_r_max():
    v, f = cube_mesh(side=0.2)
    with pytest.raises(vg.InvalidInputError, match="r_max") as ei:
        vg.Surface.from_mesh(v, f)
    assert isinstance(ei.value, ValueError)
    # the suggested spacing works
    s = vg.Surface.from_mesh(v, f, vg.Params.for_spacing(0.05))
    assert_closed_single(s)


@pytest.mark.parametrize("where", [(0, 0), (3, 1), (7, 2)])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_vertex_rejected(where, bad):
    v, f = cube_mesh()
    v[where] = bad
    with pytest.raises(vg.InvalidInputError, match="non-finite"):
        vg.Surface.from_mesh(v, f)


@pytest.mark.parametrize("bad_index", [8, 100, -1])
def test_index_out_of_range_rejected(bad_index):
    v, f = cube_mesh()
    f = f.copy()
    f[2, 1] = bad_index
    with pytest.raises(vg.InvalidInputError, match=str(bad_index)):
        vg.Surface.from_mesh(v, f)
    with pytest.raises(vg.InvalidInputError):
        vg.Surface.from_mesh(v, f.tolist())


@pytest.mark.parametrize(
    "verts,faces",
    [
        (np.zeros((0, 3)), np.zeros((0, 3), np.int64)),
        (np.zeros((0, 3)), []),
        (cube_mesh()[0], np.zeros((0, 4), np.int64)),
        (cube_mesh()[0], []),
    ],
)
def test_empty_mesh_rejected(verts, faces):
    with pytest.raises(vg.InvalidInputError, match="empty"):
        vg.Surface.from_mesh(verts, faces)


def test_degenerate_inputs_rejected():
    v, f = cube_mesh()
    with pytest.raises(vg.InvalidInputError, match="at least 3"):
        vg.Surface.from_mesh(v, [[0, 1]])
    with pytest.raises(vg.InvalidInputError):
        vg.Surface.from_mesh(np.zeros((4, 3)), [[0, 1, 2], [0, 2, 3]])  # no area
    with pytest.raises(vg.InvalidInputError, match="reshape"):
        vg.Surface.from_mesh(v.ravel(), f)
    with pytest.raises(vg.InvalidInputError):
        vg.Surface.from_mesh(v[:, :2], f)


@pytest.mark.parametrize("faces", [np.array(5), np.array([0, 1, 2]), np.zeros((2, 3, 3), int)])
def test_faces_array_of_wrong_rank_rejected_with_its_shape(faces):
    # A 0-d array used to leak numpy's IndexError from iterating it.
    v, _ = cube_mesh()
    shape = {0: "()", 1: "(%d,)" % faces.size}.get(faces.ndim, str(faces.shape))
    with pytest.raises(vg.InvalidInputError, match="got an array of shape " + re.escape(shape)):
        vg.Surface.from_mesh(v, faces)


def test_ragged_faces_as_object_array_accepted():
    v, f = cube_mesh()
    ragged = np.empty(len(f), dtype=object)
    ragged[:] = [list(face) for face in f]
    assert_closed_single(vg.Surface.from_mesh(v, ragged))


def test_mesh_too_far_for_float32_rejected():
    v, f = cube_mesh()
    prm = vg.Params.for_spacing(0.1)  # r_min 0.05: coordinates up to 1638.4
    with pytest.raises(vg.InvalidInputError, match="the mesh reaches 1e\\+04 from the origin"):
        vg.Surface.from_mesh(v + 1e4, f, prm)
    # Only the vertices the faces use count.
    far = np.vstack([v, [[1e9, 0.0, 0.0]]])
    assert_closed_single(vg.Surface.from_mesh(far, f, prm))
    assert_closed_single(vg.Surface.from_mesh(v + 1500.0, f, prm))


def test_non_manifold_edge_rejected():
    # three triangles sharing one edge
    v = np.array([[0, 0, 0], [0, 0, 3], [3, 0, 0], [0, 3, 0], [-3, -3, 0]], float)
    with pytest.raises(vg.InvalidInputError):
        vg.Surface.from_mesh(v, [[0, 1, 2], [0, 1, 3], [0, 1, 4]])


@pytest.mark.parametrize(
    "verts,faces",
    [
        ("vertices-str", "faces-ok"),
        ("vertices-complex", "faces-ok"),
        ("vertices-ok", "faces-float"),
        ("vertices-ok", "faces-str"),
        ("vertices-ok", "faces-bool"),
        ("vertices-ok", "faces-none"),
    ],
)
def test_wrong_dtype_rejected_with_type_error(verts, faces):
    v, f = cube_mesh()
    V = {"vertices-ok": v, "vertices-str": v.astype(str), "vertices-complex": v.astype(complex)}[verts]
    F = {
        "faces-ok": f,
        "faces-float": f.astype(float),
        "faces-str": "012",
        "faces-bool": f.astype(bool),
        "faces-none": None,
    }[faces]
    with pytest.raises(TypeError) as ei:
        vg.Surface.from_mesh(V, F)
    assert isinstance(ei.value, vg.InvalidTypeError)


def test_float_indices_in_list_of_lists_rejected():
    v, f = cube_mesh()
    with pytest.raises(vg.InvalidTypeError):
        vg.Surface.from_mesh(v, [[0.0, 1.0, 3.0, 2.0]] + f[1:].tolist())


def test_cube_side_2_at_spacing_0_1():
    v, f = cube_mesh(side=2.0)
    prm = vg.Params.for_spacing(0.1)
    s = vg.Surface.from_mesh(v, f, prm)
    rep = assert_closed_single(s)
    assert s.num_points >= 2400
    # triangle area of an r_max-edged equilateral: the surface area 24 bounds N from below
    assert s.num_points < 24 / (np.sqrt(3) / 4 * 0.05**2) / 2 + 100
    L = edge_lengths(s)
    assert L.max() <= 0.1 * (1 + 1e-4)
    assert np.mean((L >= 0.05) & (L <= 0.1 * (1 + 1e-4))) >= 0.95
    assert L.min() >= 0.6 * 0.05
    assert rep.long_edges == 0
    assert on_cube(s.positions)
    # surface area preserved
    p = s.positions.astype(np.float64)
    t = s.triangles
    area = 0.5 * np.linalg.norm(np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]]), axis=1).sum()
    # (triangles across the cube's edges cut them a little)
    assert area == pytest.approx(24.0, rel=1e-2)
    assert area <= 24.0 + 1e-3


def test_transformed_cube():
    # translated and scaled input: the output follows the transform
    center, side = (10.0, -5.0, 3.0), 3.0
    v, f = cube_mesh(side=side, center=center)
    s = vg.Surface.from_mesh(v, f, vg.Params.for_spacing(0.5))
    assert_closed_single(s)
    d = cube_distance(s.positions, side=side, center=center)
    # close to the cube's surface (remeshing relaxes points a little off the
    # cube's edges at this coarse spacing)
    assert np.abs(d).max() <= 0.1 * 0.5
    assert np.mean(np.abs(d) < 1e-4) > 0.9
    np.testing.assert_allclose(s.positions.min(axis=0), np.array(center) - side / 2, atol=0.05)
    np.testing.assert_allclose(s.positions.max(axis=0), np.array(center) + side / 2, atol=0.05)
    # the same cube at the origin gives the same surface, shifted
    v0, f0 = cube_mesh(side=side)
    s0 = vg.Surface.from_mesh(v0, f0, vg.Params.for_spacing(0.5))
    assert abs(s0.num_points - s.num_points) <= 0.02 * s0.num_points
    L = edge_lengths(s)
    assert L.max() <= 0.5 * (1 + 1e-4)
    # a rotation of the input: still on the rotated cube
    th = 0.3
    rot = np.array([[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0], [0, 0, 1]])
    v0, f0 = cube_mesh(side=2.0)
    s2 = vg.Surface.from_mesh(v0 @ rot.T, f0)
    back = s2.positions.astype(np.float64) @ rot
    ref = vg.Surface.from_mesh(v0, f0)
    assert on_cube(back, side=2.0, tol=1e-4) == on_cube(ref.positions, side=2.0, tol=1e-4)
    assert np.abs(cube_distance(back, side=2.0)).max() < 0.1 * ref.params.r_max


def test_from_mesh_surface_can_grow():
    v, f = cube_mesh(side=2.0)
    s = vg.Surface.from_mesh(v, f)
    s.velocities = s.normals * 1.0
    n0 = s.num_points
    s.step(10)
    s.check()
    assert s.num_points > n0


def test_parts_touching_at_a_vertex_are_split_there():
    # Two closed boxes sharing one corner: two fans meet at that vertex.
    # (Blender's monkey has such vertices.) Each box becomes its own part.
    import velogrow as vg
    box_v = np.array([[x, y, z] for x in (0, 4) for y in (0, 4) for z in (0, 4)], dtype=np.float32)
    quads = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
    v = np.vstack([box_v, box_v[1:] + 4.0])  # second box starts at the first's corner (4,4,4)
    remap = np.array([7] + list(range(8, 15)))  # its vertex 0 is box one's vertex 7
    faces = quads + [[int(remap[i]) for i in q] for q in quads]
    s = vg.Surface.from_mesh(v, faces)
    s.check()
    p = s.positions
    near = np.linalg.norm(p - 4.0, axis=1) < 1e-4
    assert near.sum() == 2  # the shared corner became two points
    i, j = np.flatnonzero(near)
    e = {tuple(x) for x in s.edges.tolist()}
    assert (min(i, j), max(i, j)) not in e  # ...that are not linked
    assert p[:, 0].max() == pytest.approx(8.0, abs=1e-4)


def test_a_strip_too_thin_for_the_spacing_is_refused_with_a_spacing_that_fits():
    # Two triangles, a strip one r_max wide: built, it kept 5 of its 39 edges
    # short (check() allows 5%), so the constructor returned a surface that
    # failed check().
    v = np.array([[-2, -2, 0], [2, -1, 0], [-4, -1, 0], [5, -2, 0]], np.float32)
    f = np.array([[0, 1, 2], [3, 2, 1]])
    with pytest.raises(vg.InvalidInputError, match=r"too small .* use r_max <= 0\.8 ") as e:
        vg.Surface.from_mesh(v, f)
    assert "more than 5%" in str(e.value)
    s = vg.Surface.from_mesh(v, f, params=vg.Params.for_spacing(0.8))
    s.check()


def test_random_small_meshes_build_sound_surfaces_or_are_refused():
    # Every constructor's surface passes check(); a mesh that cannot hold one
    # at this spacing is refused (it was 16 of 1932 such meshes before).
    rng = np.random.default_rng(5)
    built = refused = 0
    for _ in range(600):
        nv = int(rng.integers(5, 12))
        v = rng.normal(size=(nv, 3)) * rng.choice([1.5, 3.0, 6.0])
        if rng.random() < 0.3:
            v = np.round(v)
        if rng.random() < 0.2:
            v[:, 2] = 0
        faces = [list(rng.choice(nv, size=int(rng.choice([3, 3, 3, 4, 5])),
                                 replace=bool(rng.random() < 0.2)))
                 for _ in range(int(rng.integers(1, 12)))]
        try:
            s = vg.Surface.from_mesh(v, faces)
        except vg.InvalidInputError:
            refused += 1
            continue
        built += 1
        s.check()
    assert built > 100 and refused > 100
