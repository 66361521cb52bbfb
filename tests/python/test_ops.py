"""velogrow.ops: the deformation operators' described effects, masks, blends, errors."""

import numpy as np
import pytest

import velogrow as vg


def plane(size=20.0):
    return vg.Surface.plane(size, size)


def test_gaussian_profile_follows_the_gaussian_after_steps():
    s = plane(24.0)
    pts = vg.ops.gaussian(s, center=(0.0, 0.0, 0.0), sigma=2.25, distance=8.0, scale=1.0)
    o = s.positions[pts[0]].copy()
    s.step(20)
    p = s.positions
    r = np.linalg.norm(p[:, :2] - o[:2], axis=1)
    near = r < 7.0
    expect = 2.0 * np.exp(-r**2 / (2 * 2.25**2))
    assert np.abs(p[near, 2] - expect[near]).max() < 0.16
    # radially symmetric: within each ring the deviation from the profile is uniform
    for lo in (1.0, 2.0, 3.0, 4.0, 5.0):
        ring = (r > lo) & (r < lo + 0.5)
        assert np.std(p[ring, 2] - expect[ring]) < 0.04
    s.check()


def test_center_index_or_position_and_bad_inputs():
    s = plane(10.0)
    i = vg.ops.snap(s, (0.2, 0.1, 5.0))
    assert i == np.argmin(np.linalg.norm(s.positions - [0.2, 0.1, 5.0], axis=1))
    with pytest.raises(vg.InvalidInputError):
        vg.ops.gaussian(s, center=s.num_points)
    # A float is neither an index nor a position (it said "must have shape (3,), got ()").
    with pytest.raises(vg.InvalidTypeError, match=r"point index \(an int\).*got 3\.0"):
        vg.ops.snap(s, 3.0)
    assert vg.ops.snap(s, np.int64(3)) == 3
    with pytest.raises(ValueError):
        vg.ops.thorn(s, center=0, radius=-1.0)
    with pytest.raises(ValueError):
        vg.ops.thorn(s, center=0, trend=(np.nan, 0, 0))
    with pytest.raises(ValueError):
        vg.ops.pull(s, direction=(0, 0, 0))
    with pytest.raises(ValueError):
        vg.ops.voronoi_regions(s, m=s.num_points + 1)
    with pytest.raises(ValueError):
        vg.ops.inflate(s, mask=np.ones(3, bool))
    with pytest.raises(ValueError):
        vg.ops.inflate(s, blend="mix")


def test_masks_as_channel_array_or_selection_and_blends():
    s = vg.Surface.sphere(4.0)
    top = vg.ops.select_half_space(s, origin=(0, 0, 0), normal=(0, 0, 1), channel="top")
    assert s.channel("top").sum() == top.sum()
    vg.ops.inflate(s, speed=1.0, mask="top")
    speed = np.linalg.norm(s.velocities, axis=1)
    np.testing.assert_allclose(speed[top], 1.0, atol=1e-5)
    assert np.all(speed[~top] == 0)
    vg.ops.inflate(s, speed=0.5, mask=~top, blend="add")
    vg.ops.inflate(s, speed=2.0, mask=top, blend="max")
    speed = np.linalg.norm(s.velocities, axis=1)
    np.testing.assert_allclose(speed[top], 2.0, atol=1e-5)
    np.testing.assert_allclose(speed[~top], 0.5, atol=1e-5)
    pts = vg.ops.gaussian(s, center=(0, 0, 4), sigma=1.0, distance=3.0,
                          blend="subtract_from_unit")
    assert np.linalg.norm(s.velocities[pts[0]]) < 1e-6  # 1 - 1 at the centre
    vg.ops.erase(s, mask=top)
    assert np.all(s.velocities[top] == 0)
    vg.ops.color_by_speed(s)
    np.testing.assert_allclose(s.colors[~top, 0], 1.0, atol=1e-5)


def test_selections():
    s = vg.Surface.sphere(5.0)
    c = vg.ops.snap(s, (0, 0, 5))
    disc = vg.ops.select_plane_radius(s, c, radius=2.0, depth=3.0)
    assert disc.sum() > 5 and np.all(s.positions[disc, 2] > 2.0)
    reach = vg.ops.select_reach(s, c, 3.0)
    assert np.all(np.linalg.norm(s.positions[reach] - s.positions[c], axis=1) < 3.0)
    band = vg.ops.select_height_band(s, -1.0, 1.0)
    assert np.array_equal(band, np.abs(s.positions[:, 2]) <= 1.0)
    s.set_channel("w", s.positions[:, 0].astype(np.float32))
    assert np.array_equal(vg.ops.select_weight(s, "w", 2.0), s.positions[:, 0] >= 2.0)


def test_thorn_bends_toward_trend_and_stays_attached():
    s = vg.Surface.plane(14.0, 14.0)
    r = vg.ops.thorn(s, center=(0, 0, 0), radius=4.0, thinness=2.0, trend=(1, 0, 0))
    assert vg.ops.active(s) == [r.active]
    s.step(50)
    p = s.positions
    tip = p[np.argmax(p[:, 2])]
    assert tip[0] > 0.3 * tip[2]
    vg.ops.detach(s, r.active)
    assert vg.ops.active(s) == [] and r.active not in s.channels
    assert np.all(s.velocities == 0)
    s.check()


def test_crater_crack_roughen_voronoi_effects():
    s = vg.Surface.plane(22.0, 22.0)
    cr = vg.ops.crater(s, center=(0, 0, 0), radius=6.0, peaks=6, peak_radius=1.5, seed=4)
    assert cr.peak_centres.shape == (6, 3)
    v = s.velocities[:, 2]
    assert v[vg.ops.snap(s, (0, 0, 0))] < -0.9 and v.max() > 0.9

    s = vg.Surface.plane(30.0, 30.0)
    ck = vg.ops.crack(s, center=(0, 0, 0), radius=12.0, max_width=3, seed=1, channel="crack")
    assert len(ck.path) > 10 and s.channel("crack").sum() == ck.selected.sum()
    assert np.all(s.velocities[ck.selected, 2] < 0) and np.all(s.velocities[~ck.selected] == 0)

    s = vg.Surface.plane(30.0, 30.0)
    rr = vg.ops.roughen(s, regions=5, multiplier=3, height=1.0, seed=2)
    tops = [int((o > 0.999 * o.max()).sum()) for o in rr.octaves]
    assert tops == [5, 15, 45]
    np.testing.assert_allclose([o.max() for o in rr.octaves], [1.0, 1 / 3, 1 / 9], rtol=1e-5)

    s = plane(20.0)
    res = vg.ops.voronoi_regions(s, m=17, iterations=6, seed=0, full=True)
    assert set(np.unique(res.labels)) == set(range(1, 18))
    assert np.array_equal(s.channel("region"), res.labels)
    assert res.shifts[-1] < res.shifts[0]
    labels = vg.ops.voronoi_regions(s, m=17, iterations=6, seed=0)
    assert np.array_equal(labels, res.labels)


def test_voronoi_stops_at_its_fixed_point():
    # Asking for many passes used to run every one of them (2^31 would take
    # days); the passes stop once no centre moves, which changes nothing.
    s = plane(12.0)
    res = vg.ops.voronoi_regions(s, m=9, iterations=1000, seed=3, full=True)
    done = len(res.shifts)
    assert done < 1000 and res.shifts[-1] == 0.0 and res.shifts[-2] > 0.0
    exact = vg.ops.voronoi_regions(s, m=9, iterations=done, seed=3, full=True)
    assert np.array_equal(exact.labels, res.labels)
    np.testing.assert_array_equal(exact.centroids, res.centroids)


@pytest.mark.parametrize(
    "call,match",
    [
        (lambda s: vg.ops.voronoi_regions(s, m=5, iterations=1001), r"iterations = 1001 must be in \[1, 1000\]"),
        (lambda s: vg.ops.roughen(s, regions=2, iterations=2**31 - 1), r"iterations must be in \[1, 1000\]"),
        (lambda s: vg.ops.crater(s, center=0, peaks=2**31 - 1), r"peaks must be in \[0, 10000\]"),
        (lambda s: vg.ops.crater(s, center=0, base_segments=10**9), r"base_segments must be in \[1, 10000\]"),
    ],
)
def test_unbounded_operator_counts_rejected(call, match):
    s = plane(12.0)
    before = s.velocities.copy()
    with pytest.raises(vg.InvalidInputError, match=match):
        call(s)
    np.testing.assert_array_equal(s.velocities, before)


def test_same_seed_same_result():
    a, b = plane(16.0), plane(16.0)
    for s in (a, b):
        vg.ops.crater(s, center=0, seed=5)
        vg.ops.roughen(s, regions=4, seed=5, blend="add")
    np.testing.assert_array_equal(a.velocities, b.velocities)


def test_gravity_and_twist_run_inside_step():
    s = plane(12.0)
    r0 = np.linalg.norm(s.positions, axis=1)
    g = vg.ops.gravity(s, strength=0.1, duration=1.0)
    s.step(12)
    assert vg.ops.active(s) == []
    assert g not in s.channels
    assert np.all(np.abs(s.positions[:, 2] + 0.1 * r0) < 0.03 + 0.03 * r0)

    d = vg.Surface.disc(5.0)
    vg.ops.twist(d, angular_speed=0.5, angle=np.pi / 2)
    d.step(40)
    assert vg.ops.active(d) == []
    rim = np.linalg.norm(d.positions[d.boundary], axis=1)
    assert abs(rim.mean() - 5.0) < 0.1


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_operator_combinations_keep_invariants(seed):
    rng = np.random.default_rng(seed)
    s = vg.Surface.sphere(6.0)
    ops = [
        lambda: vg.ops.inflate(s, speed=rng.uniform(0.1, 0.4), blend="add"),
        lambda: vg.ops.gaussian(s, center=int(rng.integers(s.num_points)),
                                scale=rng.uniform(-0.5, 0.5), blend="add"),
        lambda: vg.ops.thorn(s, center=int(rng.integers(s.num_points)), radius=3.0,
                             thinness=2.0, scale=0.4, duration=5.0, blend="add"),
        lambda: vg.ops.crater(s, center=int(rng.integers(s.num_points)), peak_height=0.3,
                              depth=0.3, seed=int(rng.integers(100)), blend="add"),
        lambda: vg.ops.roughen(s, regions=6, height=0.3, seed=int(rng.integers(100)),
                               blend="add"),
        lambda: vg.ops.crack(s, center=int(rng.integers(s.num_points)), radius=5.0,
                             max_width=2, speed=0.3, seed=int(rng.integers(100)), blend="add"),
        lambda: vg.ops.gravity(s, strength=0.02, duration=3.0),
        lambda: vg.ops.twist(s, angular_speed=0.1, angle=0.3,
                             mask=vg.ops.select_half_space(s, normal=(0, 0, 1))),
        lambda: vg.ops.erase(s, mask=vg.ops.select_half_space(s, normal=(1, 0, 0))),
    ]
    for k in range(200):
        if k % 40 == 0:
            for j in rng.choice(len(ops), size=2, replace=False):
                ops[j]()
            vg.ops.color_by_speed(s)
        s.step(1)
        if k % 10 == 9:
            s.check()
        if k % 40 == 39:
            vg.ops.erase(s)  # keep the surface small and the test fast
    s.check()


def test_copy_keeps_active_operators_and_runs_them_independently():
    s = vg.Surface.plane(12.0, 12.0)
    vg.ops.thorn(s, center=(0.0, 0.0, 0.0), radius=3.0, trend=(1.0, 0.0, 0.0))
    s.step(5)
    c = s.copy()
    assert vg.ops.active(c) == vg.ops.active(s) != []
    s.step(5)
    c.step(5)
    assert np.array_equal(s.positions, c.positions)
    vg.ops.detach(c)
    assert vg.ops.active(c) == [] and vg.ops.active(s) != []


def test_paint_channel_refuses_out_of_range_results_and_keeps_ints_exact():
    s = plane(6.0)
    vg.ops.paint_channel(s, "q", 3e38)
    with pytest.raises(vg.InvalidInputError, match="'q' at point 0 would become 6e\\+38, beyond float32"):
        vg.ops.paint_channel(s, "q", 3e38, blend="add")
    assert np.all(s.channel("q") == np.float32(3e38))  # nothing was painted
    s.set_channel("k", np.full(s.num_points, 2**24 + 1, np.int32))
    with pytest.raises(vg.InvalidInputError, match="outside int32"):
        vg.ops.paint_channel(s, "k", 1e30)
    assert np.all(s.channel("k") == 2**24 + 1)
    # Through float32 this was 2^24: ints are blended exactly.
    vg.ops.paint_channel(s, "k", 1.0, blend="add")
    assert np.all(s.channel("k") == 2**24 + 2)


@pytest.mark.parametrize("index", [np.int64(5), np.int32(5), np.uint32(5), np.array(5),
                                   np.array(5, np.uint16)])
def test_numpy_integers_are_point_indices(index):
    # np.argmax(...) and friends give NumPy integers: they were refused with
    # "center must have shape (3,), got ()".
    a, b = vg.Surface.sphere(4.0), vg.Surface.sphere(4.0)
    vg.ops.gaussian(a, center=5, scale=0.5)
    vg.ops.gaussian(b, center=index, scale=0.5)
    np.testing.assert_array_equal(a.velocities, b.velocities)
    assert np.abs(b.velocities).max() > 0
    for bad in (np.True_, True):
        with pytest.raises(TypeError, match="bool"):
            vg.ops.gaussian(b, center=bad)
    with pytest.raises(vg.InvalidInputError, match="out of range"):
        vg.ops.gaussian(b, center=np.int64(2 ** 40))


@pytest.mark.parametrize("attach", [
    lambda s: vg.ops.twist(s, angular_speed=1e30),
    lambda s: vg.ops.gravity(s, strength=1e38),
])
def test_a_step_whose_active_operator_overflows_changes_nothing(attach, tmp_path):
    # The operator's velocities overflow to inf: step() refuses, and leaves
    # velocities, channels and operators as they were (they were left NaN,
    # so save, to_mesh and every later step failed).
    s = vg.Surface.sphere(3.0)
    vg.ops.inflate(s, 0.5)
    s.step(2)
    attach(s)
    before = s.to_bytes()
    # twist: inf ("active operator 'twist1' ... non-finite"); gravity: finite
    # but far too fast (refused by the substep limit, after the operator ran)
    with pytest.raises(vg.InvalidInputError, match="active operator .* non-finite|substeps"):
        s.step(1)
    assert s.to_bytes() == before
    s.save(tmp_path / "kept.vgs")
    vg.ops.detach(s)
    s.step(1)
    s.check()
    assert s.steps_done == 3


def test_settings_that_were_silently_wrong_are_refused():
    s = vg.Surface.sphere(4.0)
    # The borders overwrote the labels: the channel held only 0 and 1.
    with pytest.raises(vg.InvalidInputError, match="two channels"):
        vg.ops.voronoi_regions(s, channel="x", border_channel="x")
    assert "x" not in s.channels
    # A zero falloff axis was taken as "no axis".
    with pytest.raises(vg.InvalidInputError, match="falloff axis must not be zero"):
        vg.ops.pull(s, falloff="linear", origin=(0, 0, 0), axis=(0, 0, 0), radius=2.0)
    vg.ops.pull(s, falloff="linear", origin=(0, 0, 0), axis=None, radius=2.0)
