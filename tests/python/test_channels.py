"""Named per-point channels: float (interpolated) and int (max rule)."""

import numpy as np
import pytest

import velogrow as vg

R0 = 3.0


@pytest.fixture
def s():
    return vg.Surface.sphere(R0)


def inflate(s, speed=1.0, steps=30):
    s.velocities = s.normals * speed
    st = s.step(steps)
    s.check()
    return st


def test_float_channel_roundtrip_and_view(s):
    x = np.array(s.positions[:, 0])
    s.set_channel("x", x)
    assert s.channels == {"x": "float32"}
    c = s.channel("x")
    assert c.dtype == np.float32 and c.shape == (s.num_points,)
    assert not c.flags.writeable
    np.testing.assert_array_equal(c, x)
    with pytest.raises(ValueError):
        c[0] = 1.0
    # float64 input is converted, making a float channel too
    s.set_channel("y", np.asarray(s.positions[:, 1], dtype=np.float64))
    assert s.channels["y"] == "float32"
    np.testing.assert_array_equal(s.channel("y"), s.positions[:, 1])


def test_float_channel_interpolated_through_resampling(s):
    x0 = np.array(s.positions[:, 0])
    s.set_channel("x", x0)
    n0 = s.num_points
    st = inflate(s, speed=1.0, steps=30)
    assert st.spawned > 2 * n0  # most points are new
    assert s.num_points > 2 * n0
    c = s.channel("x")
    assert c.shape == (s.num_points,)
    p = s.positions
    r = np.linalg.norm(p, axis=1)
    growth = r.mean() / R0
    assert growth > 1.8
    # interpolation is convex: values stay within the original range
    assert c.min() >= x0.min() - 1e-5
    assert c.max() <= x0.max() + 1e-5
    # the channel follows the material: x / growth factor
    expected = p[:, 0] / growth
    assert np.corrcoef(c, expected)[0, 1] > 0.95
    assert np.abs(c - expected).max() < 0.2 * R0
    assert np.abs(c - expected).mean() < 0.05 * R0
    # spawned points did not get a placeholder (0) but interpolated values
    far = np.abs(p[:, 0]) > 0.5 * r
    assert np.all(np.sign(c[far]) == np.sign(p[far, 0]))
    assert np.all(np.abs(c[far]) > 0.3 * R0)


def test_int_channel_from_int32(s):
    ids = np.arange(s.num_points, dtype=np.int32)
    s.set_channel("id", ids)
    assert s.channels == {"id": "int32"}
    c = s.channel("id")
    assert c.dtype == np.int32
    np.testing.assert_array_equal(c, ids)
    assert not c.flags.writeable


@pytest.mark.parametrize("dtype", [np.int8, np.int64, np.uint16, np.uint32])
def test_other_integer_dtypes_make_int_channels(s, dtype):
    v = (np.arange(s.num_points) % 100).astype(dtype)
    s.set_channel("k", v)
    assert s.channels["k"] == "int32"
    np.testing.assert_array_equal(s.channel("k"), v.astype(np.int32))


def test_uint64_past_int64_is_reported_as_itself(s):
    # 2**63 wrapped to -9223372036854775808 in the message.
    v = np.zeros(s.num_points, dtype=np.uint64)
    v[3] = 2**63
    with pytest.raises(vg.InvalidInputError, match=r"value 9223372036854775808 does not fit"):
        s.set_channel("big", v)
    assert "big" not in s.channels
    s.set_channel("ok", np.full(s.num_points, 2**31 - 1, np.uint64))
    assert s.channel("ok").max() == 2**31 - 1


def test_int64_out_of_int32_range_rejected(s):
    v = np.zeros(s.num_points, dtype=np.int64)
    v[3] = 2**40
    with pytest.raises(vg.InvalidInputError, match="int32"):
        s.set_channel("big", v)
    assert "big" not in s.channels


def test_bool_array_makes_int_channel(s):
    m = np.asarray(s.positions[:, 2] > 0)
    assert m.dtype == np.bool_
    s.set_channel("top", m)
    assert s.channels["top"] == "int32"
    c = s.channel("top")
    assert c.dtype == np.int32
    np.testing.assert_array_equal(c, m.astype(np.int32))
    assert set(np.unique(c).tolist()) == {0, 1}


def test_int_mask_max_rule_through_growth(s):
    x0 = np.array(s.positions[:, 0])
    mask = (x0 > 0).astype(np.int32)
    s.set_channel("mask", mask)
    s.set_channel("x", x0)
    inflate(s, speed=1.0, steps=30)
    m = s.channel("mask")
    p = s.positions
    r = np.linalg.norm(p, axis=1)
    assert m.dtype == np.int32
    assert set(np.unique(m).tolist()) == {0, 1}  # no interpolated fractions/garbage
    # every point in the +x hemisphere stays 1 (max rule: spawned/fused take the larger)
    assert np.all(m[p[:, 0] > 0.1 * r] == 1)
    # and the far -x side stays 0 (the mask was not broadcast)
    assert np.all(m[p[:, 0] < -0.4 * r] == 0)
    # the 1-region can only grow: at the material level x>0 is all ones
    assert np.all(m[s.channel("x") > 0] == 1)


def test_int_channel_not_averaged():
    # an int channel with large values would show non-members if it were averaged
    s = vg.Surface.sphere(R0)
    v = np.where(s.positions[:, 2] > 0, 1000, 0).astype(np.int32)
    s.set_channel("v", v)
    inflate(s, speed=1.0, steps=20)
    assert set(np.unique(s.channel("v")).tolist()) <= {0, 1000}


def test_name_clash_between_kinds_raises(s):
    n = s.num_points
    s.set_channel("a", np.zeros(n, np.float32))
    with pytest.raises(vg.InvalidInputError, match="float"):
        s.set_channel("a", np.zeros(n, np.int32))
    assert s.channels == {"a": "float32"}
    s.set_channel("b", np.ones(n, np.int32))
    with pytest.raises(vg.InvalidInputError, match="int"):
        s.set_channel("b", np.ones(n, np.float64))
    with pytest.raises(vg.InvalidInputError):
        s.set_channel("b", np.zeros(n, np.float32))
    np.testing.assert_array_equal(s.channel("b"), 1)
    # same kind overwrites
    s.set_channel("a", np.full(n, 2.5))
    np.testing.assert_array_equal(s.channel("a"), 2.5)
    # after removal the name may be reused with the other kind
    s.remove_channel("a")
    s.set_channel("a", np.arange(n))
    assert s.channels["a"] == "int32"


def test_missing_channel_raises(s):
    with pytest.raises(vg.InvalidInputError, match="nope"):
        s.channel("nope")
    with pytest.raises(ValueError):
        s.channel("nope")
    with pytest.raises(vg.InvalidInputError):
        s.remove_channel("nope")


def test_remove_channel(s):
    s.set_channel("a", np.zeros(s.num_points))
    s.set_channel("b", np.zeros(s.num_points, np.int32))
    s.remove_channel("a")
    assert s.channels == {"b": "int32"}
    with pytest.raises(vg.InvalidInputError):
        s.channel("a")


def test_bad_channel_values(s):
    n = s.num_points
    with pytest.raises(vg.InvalidInputError, match=r"\(%d,\)" % n):
        s.set_channel("c", np.zeros(n + 1))
    with pytest.raises(vg.InvalidInputError, match=r"\(%d, 1\)" % n):
        s.set_channel("c", np.zeros((n, 1)))
    with pytest.raises(vg.InvalidTypeError):
        s.set_channel("c", np.zeros(n, complex))
    with pytest.raises(vg.InvalidTypeError):
        s.set_channel("c", np.full(n, "a"))
    v = np.zeros(n)
    v[2] = np.nan
    with pytest.raises(vg.InvalidInputError, match="non-finite"):
        s.set_channel("c", v)
    with pytest.raises(vg.InvalidInputError):
        s.set_channel("", np.zeros(n))
    assert "c" not in s.channels and "" not in s.channels


def test_failed_set_keeps_existing_channel(s):
    n = s.num_points
    s.set_channel("a", np.full(n, 0.5))
    v = np.full(n, 9.0)
    v[-1] = np.inf
    with pytest.raises(vg.InvalidInputError):
        s.set_channel("a", v)
    np.testing.assert_array_equal(s.channel("a"), 0.5)


def test_channel_view_before_step_stays_valid(s):
    s.set_channel("a", np.arange(s.num_points, dtype=np.float32))
    n0 = s.num_points
    old = s.channel("a")
    inflate(s, speed=2.0, steps=20)
    assert old.shape == (n0,)
    assert np.isfinite(np.array(old)).all()
    assert s.channel("a").shape == (s.num_points,)


def test_channels_follow_copy(s):
    s.set_channel("a", np.arange(s.num_points, dtype=np.float32))
    c = s.copy()
    c.set_channel("a", np.zeros(c.num_points))
    np.testing.assert_array_equal(s.channel("a"), np.arange(s.num_points))
