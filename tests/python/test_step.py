"""Stepping: determinism, statistics, time, evolution control, robustness."""

import subprocess
import sys
import textwrap

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import velogrow as vg
from _helpers import bits, components, edge_lengths, grid_sheet, num_components


def grow_run(threads=0, steps=25, seed=0):
    s = vg.Surface.sphere(3.0, vg.Params(threads=threads))
    rng = np.random.default_rng(seed)
    # bumpy inflation: normal speed varying over the surface
    speed = 1.0 + 0.5 * np.sin(2.0 * s.positions[:, 0]) + 0.2 * rng.uniform(size=s.num_points)
    s.velocities = s.normals * speed[:, None]
    s.set_channel("x", s.positions[:, 0].copy())
    stats = [s.step(1) for _ in range(steps)]
    return s, stats


def assert_identical(a, b):
    assert a.num_points == b.num_points
    np.testing.assert_array_equal(bits(a.positions), bits(b.positions))
    np.testing.assert_array_equal(bits(a.normals), bits(b.normals))
    np.testing.assert_array_equal(bits(a.velocities), bits(b.velocities))
    np.testing.assert_array_equal(a.edges, b.edges)
    np.testing.assert_array_equal(a.triangles, b.triangles)
    np.testing.assert_array_equal(bits(a.channel("x")), bits(b.channel("x")))
    assert a.time == b.time


def test_two_identical_runs_are_bit_identical():
    a, sa = grow_run()
    b, sb = grow_run()
    assert a.num_points > 2 * 252  # the run actually resampled
    assert_identical(a, b)
    for x, y in zip(sa, sb):
        assert (x.spawned, x.fused, x.flipped, x.held, x.substeps) == (
            y.spawned,
            y.fused,
            y.flipped,
            y.held,
            y.substeps,
        )


def test_thread_count_does_not_change_result():
    a, _ = grow_run(threads=1)
    b, _ = grow_run(threads=2)
    assert_identical(a, b)


def test_step_in_one_call_equals_many_calls():
    a, _ = grow_run(steps=12)
    b = vg.Surface.sphere(3.0)
    rng = np.random.default_rng(0)
    speed = 1.0 + 0.5 * np.sin(2.0 * b.positions[:, 0]) + 0.2 * rng.uniform(size=b.num_points)
    b.velocities = b.normals * speed[:, None]
    b.set_channel("x", b.positions[:, 0].copy())
    st_ = b.step(12)
    assert st_.steps == 12
    assert_identical(a, b)


def test_copy_then_step_matches_original():
    a = vg.Surface.sphere(3.0)
    a.velocities = a.normals
    a.step(5)
    b = a.copy()
    a.step(10)
    b.step(10)
    np.testing.assert_array_equal(bits(a.positions), bits(b.positions))
    np.testing.assert_array_equal(a.edges, b.edges)


def test_step_zero_is_noop():
    s = vg.Surface.sphere(3.0)
    s.velocities = s.normals * 5.0
    p0, e0 = np.array(s.positions), s.edges
    st_ = s.step(0)
    assert st_.steps == 0 and st_.substeps == 0 and st_.spawned == 0 and st_.fused == 0
    assert s.time == 0.0 and s.steps_done == 0
    np.testing.assert_array_equal(s.positions, p0)
    np.testing.assert_array_equal(s.edges, e0)


def test_negative_step_count_rejected():
    s = vg.Surface.sphere(3.0)
    with pytest.raises(vg.InvalidInputError):
        s.step(-1)
    assert s.time == 0.0


def test_surface_too_far_for_float32_is_refused_unchanged():
    # At 1e6 from the origin float32 positions are 0.0625 apart, more than
    # r_max: midpoints snapped onto endpoints and one step spawned points
    # without bound. Now the step refuses before anything moves.
    prm = vg.Params(r_min=0.025, r_max=0.05)
    s = vg.Surface.sphere(0.5, params=prm)
    s.positions = s.positions + np.float32(1e6)
    s.velocities = s.normals * np.float32(0.05)
    before = s.copy()
    with pytest.raises(vg.InvalidInputError, match=r"1e\+06 from the origin.*0\.0625 apart"):
        s.step(1)
    np.testing.assert_array_equal(bits(s.positions), bits(before.positions))
    np.testing.assert_array_equal(s.edges, before.edges)
    assert s.steps_done == 0 and s.time == 0.0
    # The limit is 2^23 / 256 r_min = 819.2 here: just inside it steps.
    near = vg.Surface.sphere(0.5, params=prm)
    near.positions = near.positions + np.float32(818.0)
    near.velocities = near.normals * np.float32(0.05)
    near.step(2)
    near.check()


def test_stats_under_free_inflation():
    s = vg.Surface.sphere(3.0)
    n0 = s.num_points
    s.velocities = s.normals * 1.0
    st_ = s.step(20)
    assert st_.steps == 20
    assert st_.substeps >= 20
    assert st_.spawned > 0
    assert st_.held == 0  # nothing to hold on a freely inflating sphere
    assert st_.max_speed == pytest.approx(1.0, rel=1e-3)
    assert st_.ms_total >= 0.0 and st_.ms_move >= 0.0 and st_.ms_resample >= 0.0
    # point count bookkeeping
    assert s.num_points == n0 + st_.spawned - st_.fused
    d = st_.as_dict()
    assert d["spawned"] == st_.spawned and st_["held"] == 0
    assert "spawned" in repr(st_)


def test_substeps_split_fast_motion():
    s = vg.Surface.sphere(3.0)
    s.velocities = s.normals * 10.0  # 1.0 per step; r_min = 0.5, fraction 0.6 -> 4 substeps
    st_ = s.step(1)
    assert st_.substeps == 4
    s.check()


def test_shrinking_sphere_fuses():
    s = vg.Surface.sphere(6.0)
    n0 = s.num_points
    s.velocities = -s.normals * 1.0
    st_ = s.step(20)
    assert st_.fused > 0
    assert s.num_points < n0
    s.check()
    r = np.linalg.norm(s.positions, axis=1)
    assert r.mean() == pytest.approx(4.0, rel=0.05)


def test_fast_uniform_contraction_keeps_invariants():
    # every point moves towards the centre at 1x its distance per second
    # (10% of the radius per step): resampling must fuse fast enough
    s = vg.Surface.sphere(4.0)
    for _ in range(6):
        s.velocities = -np.asarray(s.positions, dtype=np.float64)
        s.step(1)
        s.check()
    r = np.linalg.norm(s.positions, axis=1)
    assert r.mean() == pytest.approx(4.0 * 0.9**6, rel=0.05)


def test_time_advances_by_n_dt():
    s = vg.Surface.sphere(3.0, vg.Params(dt=0.05))
    s.velocities = s.normals * 0.5
    s.step(7)
    assert s.time == pytest.approx(7 * 0.05, rel=1e-6)
    assert s.steps_done == 7
    s.step(3)
    assert s.time == pytest.approx(10 * 0.05, rel=1e-6)
    assert s.steps_done == 10
    r = np.linalg.norm(s.positions, axis=1)
    assert r.mean() == pytest.approx(3.0 + 0.5 * 0.5, rel=1e-2)


def test_zero_velocity_is_stationary():
    s = vg.Surface.sphere(3.0)
    p0 = np.array(s.positions)
    s.step(5)
    assert s.num_points == len(p0)
    # relaxation of an already regular sphere moves points only slightly
    np.testing.assert_allclose(np.linalg.norm(s.positions, axis=1), 3.0, rtol=1e-2)
    assert s.time == pytest.approx(0.5)


# --- evolution control --------------------------------------------------------------


def two_facing_sheets(size=6.0, gap=4.0, n=6):
    v1, f1 = grid_sheet(n, size, -gap / 2, flip=False)  # normal +z, facing the other
    v2, f2 = grid_sheet(n, size, +gap / 2, flip=True)  # normal -z
    v = np.vstack([v1, v2])
    f = np.vstack([f1, f2 + len(v1)])
    return vg.Surface.from_mesh(v, f)


def test_two_sheets_driven_together_stop_apart_and_never_link():
    s = two_facing_sheets()
    rep = s.check()
    assert rep.components == 2
    lab = components(s.num_points, s.edges)
    assert len(np.unique(lab)) == 2
    low = s.positions[:, 2] < 0
    # the two components are exactly the two sheets
    assert len(np.unique(lab[low])) == 1 and len(np.unique(lab[~low])) == 1
    np.testing.assert_allclose(s.normals[low], np.tile([0, 0, 1], (low.sum(), 1)), atol=1e-5)
    np.testing.assert_allclose(s.normals[~low], np.tile([0, 0, -1], ((~low).sum(), 1)), atol=1e-5)

    v = np.zeros((s.num_points, 3), np.float32)
    v[low, 2] = 1.0
    v[~low, 2] = -1.0
    s.velocities = v
    held = 0
    for _ in range(40):  # 4 s at 1 unit/s: free sheets would pass through each other
        held += s.step(1).held
        rep = s.check()
        assert rep.components == 2
        lab = components(s.num_points, s.edges)
        assert len(np.unique(lab)) == 2  # no edge joins the two sheets
        p = s.positions
        ids = np.unique(lab)
        a, b = p[lab == ids[0]], p[lab == ids[1]]
        d = np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(-1)).min()
        assert d > 0.3
    assert held > 0  # evolution control did the stopping
    # the sheets did move towards each other before being held
    za, zb = a[:, 2].mean(), b[:, 2].mean()
    assert abs(za - zb) < 3.0
    # still the same sides: the lower sheet stays below the upper one
    assert (a[:, 2].max() < b[:, 2].min()) or (b[:, 2].max() < a[:, 2].min())


def test_sphere_inflating_against_plane_is_held():
    # a sphere growing against a plane (from_mesh square) stops before touching
    v, f = grid_sheet(8, 16.0, 4.0, flip=True)
    sheet = vg.Surface.from_mesh(v, f)
    sph = vg.Surface.sphere(2.0)
    # one surface with both parts: build from their triangle meshes
    verts = np.vstack([sph.positions, sheet.positions]).astype(np.float64)
    faces = np.vstack([sph.triangles, sheet.triangles + sph.num_points])
    s = vg.Surface.from_mesh(verts, faces)
    assert s.check().components == 2
    lab = components(s.num_points, s.edges)
    ball = lab == lab[np.argmin(s.positions[:, 2])]
    vel = np.zeros((s.num_points, 3), np.float32)
    vel[ball] = s.normals[ball] * 1.0
    s.velocities = vel
    for _ in range(4):
        s.step(5)
        s.check()
    lab = components(s.num_points, s.edges)
    assert len(np.unique(lab)) == 2
    ball = lab == lab[np.argmin(s.positions[:, 2])]
    assert s.positions[ball, 2].max() < 4.0 - 0.3
    # the parts of the ball far from the plane kept inflating
    assert s.positions[ball, 2].min() < -2.0 - 1.5


def test_large_velocities_keep_invariants_and_stay_round():
    s = vg.Surface.sphere(3.0)
    s.velocities = s.normals * 50.0
    for _ in range(3):
        st_ = s.step(1)
        assert st_.substeps > 1
        rep = s.check()
        assert rep.components == 1 and rep.boundary_points == 0
        r = np.linalg.norm(s.positions, axis=1)
        assert r.std() < 0.02 * r.mean()
    assert r.mean() == pytest.approx(3.0 + 3 * 5.0, rel=0.03)
    L = edge_lengths(s)
    assert L.max() <= s.params.r_max * (1 + 1e-4)


def test_large_velocities_open_disc():
    s = vg.Surface.disc(3.0)
    v = np.zeros((s.num_points, 3), np.float32)
    v[:, :2] = s.positions[:, :2] * 10.0  # radial stretch, 50 at the rim
    s.velocities = v
    s.step(2)
    rep = s.check()
    assert rep.components == 1 and rep.boundary_points > 0
    np.testing.assert_allclose(s.positions[:, 2], 0.0, atol=1e-4)


@settings(
    max_examples=25,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    seed=st.integers(0, 2**32 - 1),
    scale=st.floats(0.0, 6.0),
    normal_bias=st.floats(-1.0, 2.0),
    steps=st.integers(1, 4),
)
def test_random_velocity_fields_keep_invariants(seed, scale, normal_bias, steps):
    s = vg.Surface.sphere(2.0)
    rng = np.random.default_rng(seed)
    v = rng.normal(size=(s.num_points, 3)) * scale + s.normals * normal_bias
    s.velocities = v
    for _ in range(steps):
        s.step(1)
        rep = s.check()
        assert rep.ok
        assert rep.components == 1
        assert rep.boundary_points == 0
    assert np.isfinite(s.positions).all()
    e = s.edges
    assert np.all(e[:, 0] < e[:, 1])
    assert num_components(s.num_points, e) == 1
    assert s.num_points - len(e) + len(s.triangles) == 2  # still a sphere topologically


def thorned_tomato(threads):
    """Tomato seed 3, erased, with four thorns on its upper half: their tips
    thin into necks below 0.5 r_min that the link condition refuses to fuse."""
    s = vg.recipes.build("tomato", seed=3)
    p = s.params
    p.threads = threads
    s.params = p
    vg.ops.erase(s)
    P = s.positions.copy()
    c = P.mean(axis=0)
    u = (P - c) / np.linalg.norm(P - c, axis=1)[:, None]
    centers = [int(np.argmax(P[:, 2]))]
    for k in range(3):
        az, el = 2 * np.pi * k / 3, np.pi / 3
        d = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        centers.append(int(np.argmin(np.linalg.norm(u - d, axis=1))))
    for ci in centers:
        vg.ops.thorn(s, ci, radius=4.0)
    return s


def test_thin_thorn_necks_are_capped_and_keep_invariants():
    a, b = thorned_tomato(1), thorned_tomato(2)
    for _ in range(110):  # without the cap, check() failed from t = 24.8 (step 98)
        a.step(1)
        b.step(1)
        rep = a.check()
        assert rep.ok and rep.components == 1 and rep.min_edge >= 0.5 * a.params.r_min
    assert a.num_points - len(a.edges) + len(a.triangles) == 2
    assert np.array_equal(bits(a.positions), bits(b.positions))
    assert np.array_equal(a.edges, b.edges)


def test_a_finite_velocity_too_fast_to_square_in_float_is_not_called_non_finite():
    # |v| above ~1.8e19: its float32 square overflows, and step() said "a
    # non-finite velocity" of velocities that were finite.
    s = vg.Surface.sphere(3.0)
    s.velocities = s.normals * 1e30
    with pytest.raises(vg.InvalidInputError, match=r"moves 1e\+29 per step, which needs 3\.333e\+29 "
                                                  r"substeps \(limit 4096\)"):
        s.step(1)
    assert s.steps_done == 0


def test_ctrl_c_stops_a_long_step_call_between_steps_and_keeps_them():
    code = textwrap.dedent("""
        import os, signal, threading, time
        import velogrow as vg
        s = vg.Surface.sphere(3.0)
        vg.ops.inflate(s, 0.2)
        threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        t0 = time.perf_counter()
        try:
            s.step(10 ** 9)
        except KeyboardInterrupt:
            print("interrupted", s.steps_done, round(time.perf_counter() - t0, 1))
        s.check()
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0, proc.stderr[-2000:]
    word, steps, seconds = proc.stdout.split()
    assert word == "interrupted"
    assert int(steps) > 0  # the steps taken before Ctrl-C are kept
    assert float(seconds) < 30


def test_step_stats_read_by_key_equal_the_attributes():
    # st[key] returned an accessor into a dict already freed (garbage, or a
    # crash); "held_by" and "ms_relax" were missing from as_dict().
    s = vg.Surface.sphere(3.0)
    vg.ops.inflate(s, 2.0)
    st = s.step(3)
    names = sorted(k for k in dir(st) if not k.startswith("_") and k != "as_dict")
    assert sorted(st.as_dict()) == names
    for _ in range(50):
        for k in names:
            assert st[k] == getattr(st, k), k
    assert st["steps"] == 3 and st["held_by"] == st.held_by and "fold" in st["held_by"]
    with pytest.raises(KeyError):
        st["nope"]


def long_inflation(dt=1000.0):
    """A sphere moving out by 1000 x its radius in one step (3,334 substeps)."""
    s = vg.Surface.sphere(3.0)
    p = s.params
    p.dt = dt
    s.params = p
    s.velocities = s.normals.copy()
    return s


def test_a_step_past_max_points_is_refused_before_it_starts_and_changes_nothing():
    s = long_inflation()
    before = s.to_bytes()
    with pytest.raises(vg.PointLimitError, match=r"would grow the surface from \d+ to about "
                                                 r".* more than max_points \(2000000\)"):
        s.step(max_points=2_000_000)
    assert s.to_bytes() == before
    # The error is an InvalidInputError (and so a ValueError) too.
    assert issubclass(vg.PointLimitError, vg.InvalidInputError)
    assert issubclass(vg.PointLimitError, ValueError)
    # An ordinary step with room runs.
    s = vg.Surface.sphere(3.0)
    vg.ops.inflate(s, 1.0)
    st = s.step(3, max_points=2 * s.num_points)
    assert st.steps == 3 and s.steps_done == 3


@pytest.mark.parametrize("bad, error", [(0, ValueError), (-1, ValueError),
                                        (50_000_001, ValueError), ("many", TypeError)])
def test_max_points_out_of_range_is_refused(bad, error):
    s = vg.Surface.sphere(3.0)
    with pytest.raises(error):
        s.step(max_points=bad)
    assert s.steps_done == 0


def test_a_stop_callable_undoes_a_long_step_and_ends_the_call():
    import threading
    s = long_inflation()
    before = s.to_bytes()
    ev = threading.Event()
    threading.Timer(0.3, ev.set).start()
    st = s.step(5, stop=ev.is_set)
    assert st.steps == 0
    assert s.to_bytes() == before
    # Between short steps: the steps completed are kept.
    s = vg.Surface.sphere(3.0)
    vg.ops.inflate(s, 1.0)
    calls = []
    st = s.step(10, stop=lambda: len(calls) >= 3 or calls.append(1))
    assert st.steps == 3 and s.steps_done == 3
    # A stop that raises: the step under way is undone and the error passes.
    s = long_inflation()

    def failing(n=[0]):
        n[0] += 1
        if n[0] == 4:
            raise RuntimeError("stop failed")
        return False

    with pytest.raises(RuntimeError, match="stop failed"):
        s.step(stop=failing)
    assert s.to_bytes() == before
    with pytest.raises(TypeError, match="stop must be a callable .* got int"):
        s.step(stop=3)


def test_ctrl_c_undoes_a_long_step_under_way():
    code = textwrap.dedent("""
        import os, signal, threading
        import velogrow as vg
        s = vg.Surface.sphere(3.0)
        p = s.params
        p.dt = 1000.0
        s.params = p
        s.velocities = s.normals.copy()
        before = s.to_bytes()
        threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        try:
            s.step()
            print("finished")
        except KeyboardInterrupt:
            print("interrupted", s.steps_done, s.to_bytes() == before)
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.split() == ["interrupted", "0", "True"]
