"""Validating setters of the per-point attribute arrays."""

import numpy as np
import pytest

import velogrow as vg

SETTABLE = [("velocities", 3), ("colors", 3), ("uvs", 2), ("normals", 3), ("positions", 3)]


@pytest.fixture
def s():
    return vg.Surface.sphere(3.0)


def valid_values(s, name, cols, dtype=np.float64, seed=0):
    rng = np.random.default_rng(seed)
    n = s.num_points
    if name == "normals":
        v = rng.normal(size=(n, 3))
        v /= np.linalg.norm(v, axis=1, keepdims=True)
        v *= rng.uniform(0.5, 2.0, size=(n, 1))  # not unit: the setter normalizes
    elif name == "colors":
        v = rng.uniform(0.0, 1.0, size=(n, 3))
        v[0] = [0.0, 1.0, 0.5]  # bounds are inclusive
    elif name == "positions":
        v = np.asarray(s.positions, dtype=np.float64) * 1.01
    else:
        v = rng.uniform(-2.0, 2.0, size=(n, cols))
    return v.astype(dtype)


@pytest.mark.parametrize("name,cols", SETTABLE)
def test_accepts_float64_and_converts(s, name, cols):
    v = valid_values(s, name, cols, np.float64)
    setattr(s, name, v)
    got = getattr(s, name)
    assert got.dtype == np.float32
    assert got.shape == (s.num_points, cols)
    expected = v.astype(np.float32)
    if name == "normals":
        expected = (v / np.linalg.norm(v, axis=1, keepdims=True)).astype(np.float32)
        np.testing.assert_allclose(np.linalg.norm(got, axis=1), 1.0, atol=1e-6)
        np.testing.assert_allclose(got, expected, atol=1e-6)
    else:
        np.testing.assert_array_equal(got, expected)


@pytest.mark.parametrize("name,cols", SETTABLE)
def test_accepts_float32_exactly_and_lists(s, name, cols):
    v = valid_values(s, name, cols, np.float32, seed=1)
    if name == "normals":
        v /= np.linalg.norm(v, axis=1, keepdims=True)
    setattr(s, name, v.tolist())  # array-like input
    np.testing.assert_allclose(getattr(s, name), v, atol=1e-6)
    setattr(s, name, v)
    if name != "normals":
        np.testing.assert_array_equal(getattr(s, name), v)


def test_accepts_integer_arrays(s):
    v = np.ones((s.num_points, 3), dtype=np.int64)
    s.velocities = v
    np.testing.assert_array_equal(s.velocities, 1.0)
    s.colors = np.zeros((s.num_points, 3), dtype=np.uint8)
    np.testing.assert_array_equal(s.colors, 0.0)


def test_accepts_non_contiguous_input(s):
    big = np.random.default_rng(3).uniform(-1, 1, size=(s.num_points, 6))
    view = big[:, ::2]
    assert not view.flags.c_contiguous
    s.velocities = view
    np.testing.assert_array_equal(s.velocities, view.astype(np.float32))
    s.uvs = np.asfortranarray(big[:, :2])
    np.testing.assert_array_equal(s.uvs, big[:, :2].astype(np.float32))


@pytest.mark.parametrize("name,cols", SETTABLE)
@pytest.mark.parametrize("rows_delta", [-1, 1, None])
def test_rejects_wrong_shape_with_message(s, name, cols, rows_delta):
    n = s.num_points
    before = np.array(getattr(s, name))
    if rows_delta is None:
        bad = np.zeros((n, cols + 1))
    else:
        bad = np.zeros((n + rows_delta, cols))
    with pytest.raises(vg.InvalidInputError) as ei:
        setattr(s, name, bad)
    msg = str(ei.value)
    assert isinstance(ei.value, ValueError)
    assert str(bad.shape) in msg  # the shape received
    assert str(n) in msg  # the expected N
    assert f"({n}, {cols})" in msg
    assert name in msg
    np.testing.assert_array_equal(getattr(s, name), before)


@pytest.mark.parametrize("name,cols", SETTABLE)
def test_rejects_3d_array(s, name, cols):
    with pytest.raises(vg.InvalidInputError, match=r"\(1, %d, %d\)" % (s.num_points, cols)):
        setattr(s, name, np.zeros((1, s.num_points, cols)))


@pytest.mark.parametrize("name,cols", SETTABLE)
def test_flat_array_hint_mentions_reshape(s, name, cols):
    flat = np.zeros(s.num_points * cols)
    with pytest.raises(ValueError, match="reshape") as ei:
        setattr(s, name, flat)
    assert isinstance(ei.value, vg.InvalidInputError)
    assert f"reshape(-1, {cols})" in str(ei.value)
    assert f"({s.num_points * cols},)" in str(ei.value)


@pytest.mark.parametrize("name,cols", SETTABLE)
@pytest.mark.parametrize("bad_value", [np.nan, np.inf, -np.inf])
def test_rejects_non_finite(s, name, cols, bad_value):
    before = np.array(getattr(s, name))
    v = valid_values(s, name, cols)
    row = s.num_points // 2
    v[row, cols - 1] = bad_value
    with pytest.raises(vg.InvalidInputError, match="non-finite") as ei:
        setattr(s, name, v)
    assert f"row {row}" in str(ei.value)
    np.testing.assert_array_equal(getattr(s, name), before)


@pytest.mark.parametrize("bad", [-0.01, 1.01, 255.0])
def test_colors_outside_unit_interval_rejected(s, bad):
    s.colors = np.full((s.num_points, 3), 0.25)
    v = np.full((s.num_points, 3), 0.5)
    v[7, 1] = bad
    with pytest.raises(vg.InvalidInputError, match=r"\[0, 1\]") as ei:
        s.colors = v
    assert "row 7" in str(ei.value)
    np.testing.assert_array_equal(s.colors, 0.25)  # unchanged


def test_zero_normal_rejected_and_unchanged(s):
    before = np.array(s.normals)
    v = np.array(before, dtype=np.float64)
    v[5] = 0.0
    with pytest.raises(vg.InvalidInputError, match="row 5"):
        s.normals = v
    np.testing.assert_array_equal(s.normals, before)


@pytest.mark.parametrize("name,cols", SETTABLE)
@pytest.mark.parametrize("kind", ["object", "complex", "string", "bool"])
def test_rejects_non_real_dtypes_with_type_error(s, name, cols, kind):
    n = s.num_points
    before = np.array(getattr(s, name))
    if kind == "object":
        bad = np.empty((n, cols), dtype=object)
        bad[:] = 0.5
    elif kind == "complex":
        bad = np.full((n, cols), 0.5 + 0.5j)
    elif kind == "string":
        bad = np.full((n, cols), "0.5")
    else:
        bad = np.ones((n, cols), dtype=bool)
    with pytest.raises(TypeError) as ei:
        setattr(s, name, bad)
    assert isinstance(ei.value, vg.InvalidTypeError)
    assert isinstance(ei.value, vg.VelogrowError)
    assert "dtype" in str(ei.value)
    np.testing.assert_array_equal(getattr(s, name), before)


def test_rejects_non_array_objects(s):
    with pytest.raises((vg.InvalidTypeError, vg.InvalidInputError)):
        s.velocities = None
    with pytest.raises(vg.InvalidTypeError):
        s.velocities = "fast"


def test_rejected_assignment_after_valid_one_keeps_valid_values(s):
    good = valid_values(s, "velocities", 3)
    s.velocities = good
    bad = good.copy()
    bad[-1, 0] = np.nan
    with pytest.raises(vg.InvalidInputError):
        s.velocities = bad
    np.testing.assert_array_equal(s.velocities, good.astype(np.float32))
    with pytest.raises(vg.InvalidInputError):
        s.velocities = good[:-1]
    np.testing.assert_array_equal(s.velocities, good.astype(np.float32))
    s.check()


def test_setter_copies_input(s):
    v = valid_values(s, "velocities", 3, np.float32)
    s.velocities = v
    v[:] = 99.0  # mutating the source afterwards does not affect the surface
    assert np.all(np.abs(s.velocities) <= 2.0)
    assert not np.shares_memory(s.velocities, v)


def test_set_velocities_drive_motion(s):
    s.velocities = np.tile([1.0, 0.0, 0.0], (s.num_points, 1))
    c0 = s.positions.mean(axis=0)
    s.step(5)  # 0.5 s at 1 unit/s in +x
    c1 = s.positions.mean(axis=0)
    np.testing.assert_allclose(c1 - c0, [0.5, 0.0, 0.0], atol=0.02)
    s.check()


def test_read_only_properties_cannot_be_set(s):
    for name in ("edges", "triangles", "valences", "boundary", "num_points", "time", "channels"):
        with pytest.raises(AttributeError):
            setattr(s, name, np.zeros(3))


def test_normals_far_from_unit_length_are_normalized_in_double(s):
    # The float32 square of 1e20 overflows and that of 1e-20 underflows:
    # the setter stored a zero normal for the first and refused the second.
    n = np.array(s.normals, dtype=np.float32)
    n[0] = [1e20, 0.0, 0.0]
    n[1] = [1e-20, 1e-20, 0.0]
    n[2] = [3e38, -3e38, 3e38]
    s.normals = n
    np.testing.assert_allclose(s.normals[0], [1, 0, 0], atol=1e-7)
    np.testing.assert_allclose(s.normals[1], [2 ** -0.5, 2 ** -0.5, 0], atol=1e-7)
    np.testing.assert_allclose(s.normals[2], np.array([1, -1, 1]) / 3 ** 0.5, atol=1e-7)
    np.testing.assert_allclose(np.linalg.norm(s.normals, axis=1), 1.0, atol=1e-6)
    s.check()


def test_a_channel_name_too_long_to_save_is_refused_when_set(s):
    # It was accepted, and then save(), to_bytes() and pickling all failed.
    with pytest.raises(vg.InvalidInputError, match="longer than 4096"):
        s.set_channel("x" * 4097, np.zeros(s.num_points, np.float32))
    with pytest.raises(vg.InvalidInputError, match="longer than 4096"):
        s.set_channel("x" * 4097, np.zeros(s.num_points, np.int32))
    assert s.channels == {}
    s.set_channel("x" * 4096, np.zeros(s.num_points, np.float32))
    assert vg.Surface.from_bytes(s.to_bytes()).channels == s.channels


def test_integers_past_what_the_core_takes_name_the_parameter():
    # They got pybind11's list of signatures, naming no parameter.
    s = vg.Surface.sphere(3.0)
    cases = [(lambda: vg.ops.crater(s, 0, seed=-1), r"seed = -1 is out of range \[0, "),
             (lambda: vg.ops.roughen(s, regions=2 ** 40), r"regions = 1099511627776 is out of"),
             (lambda: vg.ops.crack(s, 0, max_width=-2 ** 40), r"max_width = -1099511627776"),
             (lambda: vg.ops.voronoi_regions(s, m=17, seed=2 ** 64), r"seed = 18446744073709551616"),
             (lambda: s.step(2 ** 40), r"step\(n\): n = 1099511627776 is more than 2147483647"),
             (lambda: setattr(s.params, "threads", 2 ** 40),
              r"Params.threads = 1099511627776 is out of range")]
    for call, words in cases:
        with pytest.raises(vg.InvalidInputError, match=words):
            call()
    with pytest.raises(vg.InvalidTypeError, match="m must be an integer, got 1.5"):
        vg.ops.voronoi_regions(s, m=1.5)
    assert s.num_points == vg.Surface.sphere(3.0).num_points and s.time == 0.0
