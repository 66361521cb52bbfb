"""Constructors, topology invariants and the zero-copy array views."""

import copy
import pathlib
import pickle

import numpy as np
import pytest

import velogrow as vg
from _helpers import (
    boundary_edges,
    boundary_loops,
    edge_lengths,
    euler_characteristic,
    num_components,
)

ATTRS = [("positions", 3), ("normals", 3), ("velocities", 3), ("colors", 3), ("uvs", 2)]


@pytest.fixture(params=["sphere", "disc", "plane"])
def primitive(request):
    if request.param == "sphere":
        return vg.Surface.sphere(3.0)
    if request.param == "disc":
        return vg.Surface.disc(4.0)
    return vg.Surface.plane(6.0, 4.0)


# --- constructors -------------------------------------------------------------------


def test_sphere_is_closed_without_boundary():
    s = vg.Surface.sphere(3.0)
    rep = s.check()
    assert rep.ok and rep.problem == ""
    assert rep.components == 1
    assert rep.boundary_points == 0
    assert not s.boundary.any()
    assert len(boundary_edges(s.triangles)) == 0
    assert boundary_loops(s) == 0
    # closed triangle mesh: every edge in exactly two triangles -> 3F = 2E
    assert 3 * len(s.triangles) == 2 * len(s.edges)
    assert euler_characteristic(s) == 2
    r = np.linalg.norm(s.positions, axis=1)
    np.testing.assert_allclose(r, 3.0, rtol=1e-4)
    # outward unit normals
    np.testing.assert_allclose(np.linalg.norm(s.normals, axis=1), 1.0, atol=1e-5)
    assert np.all(np.einsum("ij,ij->i", s.normals, s.positions / r[:, None]) > 0.95)


@pytest.mark.parametrize(
    "make", [lambda: vg.Surface.disc(4.0), lambda: vg.Surface.plane(6.0, 4.0)], ids=["disc", "plane"]
)
def test_open_primitives_have_one_boundary_loop(make):
    s = make()
    rep = s.check()
    assert rep.components == 1
    assert boundary_loops(s) == 1
    assert euler_characteristic(s) == 1
    b = boundary_edges(s.triangles)
    # boundary flags agree with the points on boundary edges
    assert set(np.unique(b).tolist()) == set(np.flatnonzero(s.boundary).tolist())
    assert rep.boundary_points == int(s.boundary.sum()) > 0
    # every boundary vertex has exactly two boundary edges (a simple loop)
    counts = np.bincount(b.ravel(), minlength=s.num_points)
    assert set(counts[s.boundary].tolist()) == {2}
    # flat in z = 0, normals +z
    np.testing.assert_allclose(s.positions[:, 2], 0.0, atol=1e-6)
    np.testing.assert_allclose(s.normals, np.tile([0, 0, 1], (s.num_points, 1)), atol=1e-5)


def test_disc_boundary_on_circle_and_plane_extent():
    d = vg.Surface.disc(4.0)
    r = np.linalg.norm(d.positions[:, :2], axis=1)
    assert r.max() <= 4.0 + 1e-4
    np.testing.assert_allclose(r[d.boundary], 4.0, rtol=1e-4)
    p = vg.Surface.plane(6.0, 4.0)
    lo, hi = p.positions.min(axis=0), p.positions.max(axis=0)
    np.testing.assert_allclose(lo[:2], [-3.0, -2.0], atol=1e-4)
    np.testing.assert_allclose(hi[:2], [3.0, 2.0], atol=1e-4)


def test_primitives_respect_density(primitive):
    prm = primitive.params
    L = edge_lengths(primitive)
    assert L.max() <= prm.r_max * (1 + 1e-4)
    assert L.min() >= 0.75 * prm.r_min
    assert primitive.check().long_edges == 0


@pytest.mark.parametrize("make", [lambda p: vg.Surface.plane(40000.0, 1.0, p),
                                  lambda p: vg.Surface.disc(17000.0, p),
                                  lambda p: vg.Surface.sphere(17000.0, p)])
def test_primitives_too_large_for_float32_at_their_spacing_are_refused_by_size(make):
    # A 40000 x 1 plane was built, then its first step asked to move it (centred) nearer
    # the origin. 32768 r_min across is the most float32 positions hold at r_min.
    with pytest.raises(vg.InvalidInputError, match=r"reaches \d+ from its centre.*too coarse "
                       r"for r_min = 0.5; make it at most 32768 across, or raise r_min"):
        make(vg.Params())
    wide = vg.Surface.plane(32000.0, 1.0)  # within: builds and steps
    wide.step(1)


def test_finer_spacing_gives_more_points():
    coarse = vg.Surface.sphere(3.0, vg.Params.for_spacing(1.0))
    fine = vg.Surface.sphere(3.0, vg.Params.for_spacing(0.5))
    # point count scales roughly with 1 / spacing^2
    assert fine.num_points > 2.5 * coarse.num_points
    assert fine.params.r_max == pytest.approx(0.5)
    assert fine.params.r_min == pytest.approx(0.25)


@pytest.mark.parametrize(
    "call",
    [
        lambda: vg.Surface.sphere(-1.0),
        lambda: vg.Surface.sphere(float("nan")),
        lambda: vg.Surface.sphere(0.01),
        lambda: vg.Surface.disc(0.0),
        lambda: vg.Surface.plane(-2.0, 3.0),
        lambda: vg.Params(r_min=2.0, r_max=1.0),
        lambda: vg.Params(r_min=-0.5),
        lambda: vg.Params(r_min=0.6, r_max=1.0),  # growth cannot hold r_max < 2 r_min
        lambda: vg.Params(dt=float("inf")),
        lambda: vg.Params.for_spacing(0.0),
    ],
)
def test_bad_constructor_arguments_raise_invalid_input(call):
    with pytest.raises(vg.InvalidInputError):
        call()


def test_tiny_sphere_error_mentions_r_max():
    with pytest.raises(vg.InvalidInputError, match="r_max"):
        vg.Surface.sphere(0.01)


def test_exception_hierarchy():
    assert issubclass(vg.InvalidInputError, vg.VelogrowError)
    assert issubclass(vg.InvalidInputError, ValueError)
    assert issubclass(vg.InvalidTypeError, TypeError)
    assert issubclass(vg.FileFormatError, ValueError)
    assert issubclass(vg.FileIOError, OSError)
    assert issubclass(vg.InvariantError, RuntimeError)
    for e in (vg.InvalidTypeError, vg.FileFormatError, vg.FileIOError, vg.InvariantError):
        assert issubclass(e, vg.VelogrowError)


def test_params_keyword_only_and_fields():
    p = vg.Params(r_min=0.3, r_max=0.7, dt=0.05, threads=1)
    assert (p.r_min, p.r_max, p.threads) == (pytest.approx(0.3), pytest.approx(0.7), 1)
    assert p.dt == pytest.approx(0.05)
    with pytest.raises(TypeError):
        vg.Params(0.3, 0.7)  # keyword-only
    s = vg.Surface.sphere(3.0, p)
    assert s.params.r_max == pytest.approx(0.7)


def test_params_field_set_on_the_surface_changes_its_steps():
    # s.params returned a copy, so this line changed nothing and the surface
    # went on stepping at dt = 0.1.
    s = vg.Surface.sphere(3.0)
    s.params.dt = 0.05
    s.params.threads = 1
    assert (s.params.dt, s.params.threads) == (pytest.approx(0.05), 1)
    s.velocities = s.normals.copy()
    s.step(2)
    assert s.time == pytest.approx(0.1)
    # The old pattern still works: a view is taken, changed and assigned.
    p = s.params
    p.dt = 0.2
    s.params = p
    assert s.params.dt == pytest.approx(0.2)


def test_params_field_set_is_validated_and_changes_nothing_when_refused():
    s = vg.Surface.sphere(3.0)
    before = s.params.copy()
    with pytest.raises(vg.InvalidInputError, match=r"r_max = 0.6 .*assign a whole Params"):
        s.params.r_max = 0.6  # under 2 x r_min
    with pytest.raises(vg.InvalidInputError, match=r"Params.dt = nan"):
        s.params.dt = float("nan")
    with pytest.raises(TypeError):
        s.params.dt = "fast"
    assert s.params == before


def test_params_view_copies_detach_and_convert_to_params():
    s = vg.Surface.sphere(3.0)
    s.params.dt = 0.25
    view = s.params
    assert isinstance(view, vg.SurfaceParams)
    detached = [view.copy(), copy.copy(view), copy.deepcopy(view), vg.Params(view),
                pickle.loads(pickle.dumps(view))]
    for d in detached:
        assert type(d) is vg.Params and d.dt == pytest.approx(0.25)
    s.params.dt = 0.5
    assert all(d.dt == pytest.approx(0.25) for d in detached)
    assert view.dt == pytest.approx(0.5)  # the view follows the surface
    t = vg.Surface.sphere(2.0, params=view)  # converts where a Params is taken
    assert t.params == s.params
    t.params.dt = 0.125
    assert s.params.dt == pytest.approx(0.5)  # t got a copy, not s's parameters


@pytest.mark.parametrize("spacing", [1e-7, 2e9, 1e19])
def test_spacings_float32_geometry_cannot_hold_are_refused(spacing):
    # Normals came out zero at a spacing of 1e19 (a squared cross product
    # overflows float32) and of length 0.997 at 1e-22.
    with pytest.raises(vg.InvalidInputError, match="float32 geometry"):
        vg.Params.for_spacing(spacing)
    with pytest.raises(vg.InvalidInputError, match="float32 geometry"):
        vg.Params(r_min=spacing / 2, r_max=spacing)


@pytest.mark.parametrize("spacing", [2e-6, 1e9])
def test_the_extreme_spacings_allowed_give_sound_surfaces(spacing):
    s = vg.Surface.sphere(6 * spacing, params=vg.Params.for_spacing(spacing))
    np.testing.assert_allclose(np.linalg.norm(s.normals, axis=1), 1.0, atol=1e-6)
    vg.ops.inflate(s, 2 * spacing)
    s.step(3)
    s.check()


# --- zero-copy views ----------------------------------------------------------------


@pytest.mark.parametrize("name,cols", ATTRS)
def test_views_are_float32_c_contiguous_readonly(primitive, name, cols):
    a = getattr(primitive, name)
    assert a.dtype == np.float32
    assert a.shape == (primitive.num_points, cols)
    assert a.flags.c_contiguous
    assert not a.flags.writeable
    with pytest.raises(ValueError):
        a[0, 0] = 1.0
    with pytest.raises(ValueError):
        a[...] = 0.0
    # zero copy: two reads share one buffer
    b = getattr(primitive, name)
    assert np.shares_memory(a, b)
    assert a.__array_interface__["data"][0] == b.__array_interface__["data"][0]


def test_positions_view_shares_core_buffer_across_reads():
    s = vg.Surface.sphere(3.0)
    assert np.shares_memory(s.positions, s.positions)
    a = s.positions
    # a setter copies into the core buffer, so an old view sees the new values
    new = np.asarray(a, dtype=np.float32) * 1.5
    s.positions = new
    np.testing.assert_array_equal(a, new)
    np.testing.assert_array_equal(s.positions, new)


def test_edges_and_triangles_are_copies_not_views():
    s = vg.Surface.sphere(3.0)
    e1, e2 = s.edges, s.edges
    assert not np.shares_memory(e1, e2)
    e1[0, 0] = -7  # a copy: writable, and the surface does not change
    assert s.edges[0, 0] != -7


def test_view_taken_before_step_stays_valid():
    s = vg.Surface.sphere(2.0)
    n0 = s.num_points
    old_pos = s.positions
    old_vel = s.velocities
    s.velocities = s.normals * 2.0
    for _ in range(25):
        s.step(2)
    assert s.num_points > 4 * n0  # the surface grew a lot (buffers reallocated)
    # the old view still has its old shape and is readable without a crash
    assert old_pos.shape == (n0, 3)
    assert old_vel.shape == (n0, 3)
    assert not old_pos.flags.writeable
    a = np.array(old_pos)  # touches every element
    assert np.isfinite(a).all()
    assert np.isfinite(np.asarray(old_vel)).all()
    # whatever (possibly stale) state it shows, it is a state of this sphere:
    # radii between the initial and the final radius, not garbage memory
    r_final = np.linalg.norm(s.positions, axis=1).max()
    r_old = np.linalg.norm(a, axis=1)
    assert r_old.min() >= 2.0 * (1 - 1e-3)
    assert r_old.max() <= r_final * (1 + 1e-3)
    assert np.ptp(r_old) < 0.05 * r_old.mean()
    # it is detached from the grown surface; a fresh read reflects the growth
    assert not np.shares_memory(old_pos, s.positions)
    assert s.positions.shape == (s.num_points, 3)
    del s
    import gc

    gc.collect()
    # the view keeps its block alive after the surface is gone
    np.testing.assert_array_equal(old_pos, a)


def test_view_outlives_surface():
    s = vg.Surface.sphere(3.0)
    a = s.positions
    c = np.array(a)
    del s
    import gc

    gc.collect()
    np.testing.assert_array_equal(a, c)


def test_edges_int32_sorted_unique(primitive):
    e = primitive.edges
    assert e.dtype == np.int32
    assert e.ndim == 2 and e.shape[1] == 2
    assert e.shape[0] == primitive.num_edges
    assert np.all(e[:, 0] < e[:, 1])
    assert e.min() >= 0 and e.max() < primitive.num_points
    assert len(np.unique(e, axis=0)) == len(e)
    # valences agree with edge counts
    counts = np.bincount(e.ravel(), minlength=primitive.num_points)
    v = primitive.valences
    assert v.dtype == np.int32 and v.shape == (primitive.num_points,)
    np.testing.assert_array_equal(counts, v)
    assert num_components(primitive.num_points, e) == 1


def test_triangles_consistent_with_edges(primitive):
    t = primitive.triangles
    assert t.dtype == np.int32 and t.shape[1] == 3
    tri_edges = np.unique(np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), 1), axis=0)
    edges = np.unique(primitive.edges, axis=0)
    np.testing.assert_array_equal(tri_edges, edges)
    # each directed half-edge appears at most once (consistent orientation)
    he = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    assert len(np.unique(he, axis=0)) == len(he)


def test_triangles_counter_clockwise_seen_from_outside():
    s = vg.Surface.sphere(3.0)
    p = s.positions.astype(np.float64)
    t = s.triangles
    n = np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]])
    c = p[t].mean(axis=1)
    assert np.all(np.einsum("ij,ij->i", n, c) > 0)


def test_copy_is_independent():
    s = vg.Surface.sphere(3.0)
    s.set_channel("x", s.positions[:, 0].copy())
    for c in (s.copy(), copy.copy(s), copy.deepcopy(s)):
        np.testing.assert_array_equal(c.positions, s.positions)
        assert c.channels == s.channels
        assert not np.shares_memory(c.positions, s.positions)
        c.velocities = c.normals
        c.step(3)
        assert c.num_points != s.num_points or not np.array_equal(c.positions, s.positions)
        assert s.time == 0.0
        np.testing.assert_allclose(np.linalg.norm(s.positions, axis=1), 3.0, rtol=1e-4)


def test_measure_and_check_report_fields():
    s = vg.Surface.sphere(3.0)
    m = s.measure()
    c = s.check()
    assert m.ok and c.ok
    assert m.num_points == s.num_points == c.num_points
    assert m.num_edges == s.num_edges == len(s.edges)
    L = edge_lengths(s)
    assert m.min_edge == pytest.approx(L.min(), rel=1e-5)
    assert m.max_edge == pytest.approx(L.max(), rel=1e-5)
    assert m.mean_edge == pytest.approx(L.mean(), rel=1e-4)
    assert m.max_valence == s.valences.max()
    assert m.min_valence == s.valences.min()
    assert m.mean_valence == pytest.approx(s.valences.mean(), rel=1e-6)
    assert "ok" in repr(c)
    assert m.waist_edges == 0 and "waist" not in repr(c)


def two_spheres(offset):
    """One surface of two radius-3 spheres, the second moved by `offset` along x."""
    a = vg.Surface.sphere(3.0)
    p, t = np.array(a.positions), a.triangles
    return vg.Surface.from_mesh(np.vstack([p, p + [offset, 0.0, 0.0]]),
                                np.vstack([t, t + len(p)]))


def test_check_with_crossings_finds_parts_passing_through_each_other():
    s = two_spheres(2.0)  # they overlap: they cross on the circle x = 1, radius 2.83
    assert s.check().ok and s.check().crossing_pairs == -1  # the ordinary check does not look
    with pytest.raises(vg.InvariantError, match=r"passes through itself: \d+ pairs of triangles "
                       r"cross, the first \(\d+, \d+, \d+\) and \(\d+, \d+, \d+\) near") as e:
        s.check(crossings=True)
    near = np.array([float(x) for x in str(e.value).rsplit("near (", 1)[1].rstrip(")").split(",")])
    assert abs(near[0] - 1.0) < s.params.r_max
    assert abs(np.hypot(near[1], near[2]) - np.sqrt(8.0)) < s.params.r_max
    m = s.measure(crossings=True)
    assert not m.ok and m.crossing_pairs > 20 and "crossing pairs" in repr(m)
    # Two parts 1 apart, and a grown, folded surface, do not cross.
    apart = two_spheres(7.0)
    assert apart.check(crossings=True).crossing_pairs == 0
    g = vg.recipes.build("tomato", seed=1)
    assert g.check(crossings=True).crossing_pairs == 0


def test_check_lets_a_surface_squeezed_to_a_few_spacings_keep_short_edges():
    # An icosahedron squeezed to 0.7 of its size: every one of its 30 edges under r_min, which
    # no fuse can mend (each would change its topology). The 5% share failed it, as it failed
    # surfaces shrunk to 13 to 33 points in the stress sweep and one crushed by a wide crater.
    s = vg.Surface.sphere(0.6)
    assert s.num_edges == 30
    s.positions = np.array(s.positions) * 0.7
    rep = s.check()
    assert rep.short_edges == 30 and rep.min_edge < s.params.r_min
    s.positions = np.array(s.positions) * 0.5  # under 0.5 r_min: still refused
    with pytest.raises(vg.InvariantError, match=r"shorter than 0\.5 x r_min"):
        s.check()
    # From 100 edges on the 5% share holds.
    big = vg.Surface.sphere(1.5)
    p = np.array(big.positions)
    p *= 0.7
    big.positions = p
    assert big.num_edges >= 100
    with pytest.raises(vg.InvariantError, match=r"edges are shorter than r_min .*more than 5%"):
        big.check()


def test_check_tolerates_and_reports_a_short_edge_on_a_waist():
    # A tube of 3-point rings pinched to a 0.2 edge (below 0.5 r_min) with
    # 52 points on each side: pinched_tube(17, 17) of tests/cpp/test_neck.cpp,
    # saved as text. No fuse can take the edge without cutting the tube in two.
    s = vg.Surface.load(pathlib.Path(__file__).parent.parent / "data" / "pinched_tube.vgt")
    rep = s.check()
    assert rep.waist_edges == 1
    assert rep.min_edge == pytest.approx(0.2, abs=1e-4)
    assert "on a waist 1" in repr(rep)


def test_params_pickle_copy_and_compare():
    import copy
    import pickle

    p = vg.Params(r_min=0.3, r_max=0.7, dt=0.05, cell_size=0.9, substep_fraction=0.5, relax=0.1,
                  face_normals=False, threads=1, reorder_fraction=0.2)
    for q in (pickle.loads(pickle.dumps(p)), copy.copy(p), copy.deepcopy(p)):
        assert q == p and q is not p
        assert (q.cell_size, q.substep_fraction, q.relax, q.face_normals, q.reorder_fraction) == (
            pytest.approx(0.9), pytest.approx(0.5), pytest.approx(0.1), False, pytest.approx(0.2))
    assert vg.Params() != p
    q = copy.copy(p)
    q.relax = 0.2
    assert q != p
    for state in ((0.3,), (0.5, 0.6, 0.1, 0.0, 0.6, 0.2, True, 0, 0.1)):  # short; r_max < 2 r_min
        with pytest.raises(vg.InvalidInputError):
            vg.Params.__new__(vg.Params).__setstate__(state)


def test_measure_counts_components_when_an_edge_length_fails():
    # A surface whose links are sound but with an edge too short reported 0 components.
    s = vg.Surface.sphere(3.0)
    p = s.positions.copy()
    i, j = s.edges[0]
    p[i] = p[j] + 0.2 * s.params.r_min * (p[i] - p[j]) / np.linalg.norm(p[i] - p[j])
    s.positions = p
    rep = s.measure()
    assert not rep.ok and ("shorter than" in rep.problem or "longer than" in rep.problem)
    assert rep.components == 1
