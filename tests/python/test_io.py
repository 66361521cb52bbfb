"""Saving and loading: binary and text files, bytes, and every failure mode."""

import os
import pathlib
import pickle

import numpy as np
import pytest

import velogrow as vg
from _helpers import bits

FLOAT_ATTRS = ["positions", "normals", "velocities", "colors", "uvs"]
PARAM_FIELDS = [
    "r_min",
    "r_max",
    "dt",
    "cell_size",
    "substep_fraction",
    "relax",
    "face_normals",
    "threads",
    "reorder_fraction",
]


def make_state():
    """A grown surface with non-trivial attributes, channels and params."""
    prm = vg.Params(
        r_min=0.4,
        r_max=0.8,
        dt=0.05,
        cell_size=0.9,
        substep_fraction=0.5,
        relax=0.3,
        face_normals=True,
        threads=1,
        reorder_fraction=0.2,
    )
    s = vg.Surface.sphere(2.5, prm)
    rng = np.random.default_rng(42)
    s.velocities = s.normals * (0.6 + 0.3 * np.sin(3 * s.positions[:, 2:3]))
    s.colors = rng.uniform(0, 1, size=(s.num_points, 3))
    s.uvs = rng.normal(size=(s.num_points, 2)) * 1e-3 + np.pi  # awkward decimals
    s.set_channel("x", s.positions[:, 0].copy())
    s.set_channel("tiny", np.full(s.num_points, 1e-38, np.float32))
    s.set_channel("top", s.positions[:, 2] > 0)
    s.set_channel("id", np.arange(s.num_points, dtype=np.int32) - 7)
    s.set_channel("name with spaces%/ü", np.ones(s.num_points, np.float32) / 3)
    s.step(9)
    s.check()
    return s


@pytest.fixture(scope="module")
def state():
    return make_state()


def assert_same_state(a, b):
    assert a.num_points == b.num_points
    for name in FLOAT_ATTRS:
        np.testing.assert_array_equal(bits(getattr(a, name)), bits(getattr(b, name)), err_msg=name)
    np.testing.assert_array_equal(a.edges, b.edges)
    np.testing.assert_array_equal(a.triangles, b.triangles)
    np.testing.assert_array_equal(a.valences, b.valences)
    np.testing.assert_array_equal(a.boundary, b.boundary)
    assert a.channels == b.channels
    for name in a.channels:
        np.testing.assert_array_equal(bits(a.channel(name)), bits(b.channel(name)), err_msg=name)
    assert a.time == b.time  # bit-exact double
    assert a.steps_done == b.steps_done
    for f in PARAM_FIELDS:
        assert getattr(a.params, f) == getattr(b.params, f), f


@pytest.mark.parametrize("suffix", [".vgs", ".bin", ".vgt", ".txt", ".VGT"])
def test_save_load_round_trip_bit_exact(tmp_path, state, suffix):
    path = tmp_path / ("surface" + suffix)
    state.save(path)
    assert path.exists()
    assert not (tmp_path / ("surface" + suffix + ".tmp")).exists()
    head = path.read_bytes()[:30]
    if suffix.lower() in (".vgt", ".txt"):
        assert head.startswith(b"velogrow-surface-text 2")
    else:
        assert head.startswith(b"VELOGROW")
    loaded = vg.Surface.load(path)
    assert_same_state(state, loaded)
    loaded.check()


def test_loaded_surface_continues_identically(tmp_path, state):
    a = state.copy()
    state.save(tmp_path / "a.vgs")
    state.save(tmp_path / "a.vgt")
    b = vg.Surface.load(tmp_path / "a.vgs")
    c = vg.Surface.load(tmp_path / "a.vgt")
    for s in (a, b, c):
        s.step(6)
    assert_same_state(a, b)
    assert_same_state(a, c)


def test_text_and_binary_agree(tmp_path, state):
    state.save(tmp_path / "s.vgt")
    text = (tmp_path / "s.vgt").read_text()
    assert "r_min = 0.4" in text
    assert "num_points = %d" % state.num_points in text
    assert "channel float x" in text or "channel float" in text
    b = vg.Surface.load(tmp_path / "s.vgt").to_bytes()
    assert b == state.to_bytes()


def test_format_recognised_by_content_not_extension(tmp_path, state):
    (tmp_path / "bin.vgt").write_bytes(state.to_bytes())
    assert_same_state(state, vg.Surface.load(tmp_path / "bin.vgt"))
    state.save(tmp_path / "t.txt")
    os.rename(tmp_path / "t.txt", tmp_path / "t.vgs")
    assert_same_state(state, vg.Surface.load(tmp_path / "t.vgs"))


def test_to_bytes_from_bytes(state):
    data = state.to_bytes()
    assert isinstance(data, bytes)
    assert data[:8] == b"VELOGROW"
    again = vg.Surface.from_bytes(data)
    assert_same_state(state, again)
    assert again.to_bytes() == data
    assert state.to_bytes() == data  # deterministic


def test_to_bytes_equals_saved_file(tmp_path, state):
    state.save(tmp_path / "s.vgs")
    assert (tmp_path / "s.vgs").read_bytes() == state.to_bytes()


def test_open_surfaces_and_fresh_primitives_round_trip(tmp_path):
    for s in (vg.Surface.disc(3.0), vg.Surface.plane(4.0, 3.0), vg.Surface.sphere(2.0)):
        assert_same_state(s, vg.Surface.from_bytes(s.to_bytes()))
        s.save(tmp_path / "p.vgt")
        assert_same_state(s, vg.Surface.load(tmp_path / "p.vgt"))


def test_accepts_pathlib_and_str(tmp_path, state):
    p = tmp_path / "x.vgs"
    assert isinstance(p, pathlib.PurePath)
    state.save(p)
    a = vg.Surface.load(str(p))
    state.save(str(tmp_path / "y.vgs"))
    b = vg.Surface.load(tmp_path / "y.vgs")
    assert_same_state(a, b)


def test_path_of_wrong_type_rejected(state):
    with pytest.raises(TypeError):
        state.save(12345)
    with pytest.raises(TypeError):
        vg.Surface.load(None)


# --- failures ------------------------------------------------------------------------


def test_truncated_binary_is_format_error(tmp_path, state):
    data = state.to_bytes()
    cuts = sorted(set([0, 1, 7, 8, 12, 16, 40, 48, 60, 84, 85, 200, len(data) // 2, len(data) - 9, len(data) - 1]))
    for n in cuts:
        with pytest.raises(vg.FileFormatError):
            vg.Surface.from_bytes(data[:n])
        (tmp_path / "t.vgs").write_bytes(data[:n])
        with pytest.raises(vg.FileFormatError) as ei:
            vg.Surface.load(tmp_path / "t.vgs")
        assert isinstance(ei.value, ValueError)
        if n > 0:
            assert "t.vgs" in str(ei.value)


def test_trailing_garbage_is_format_error(state):
    with pytest.raises(vg.FileFormatError):
        vg.Surface.from_bytes(state.to_bytes() + b"\0")


def test_random_binary_corruption_is_format_error(state):
    data = bytearray(state.to_bytes())
    rng = np.random.default_rng(7)
    for trial in range(300):
        bad = bytearray(data)
        k = int(rng.integers(1, 4))
        for pos in rng.integers(0, len(bad), size=k):
            bad[pos] ^= int(rng.integers(1, 256))
        # the checksum protects every byte: a change is always detected
        with pytest.raises(vg.FileFormatError):
            vg.Surface.from_bytes(bytes(bad))


def test_random_binary_garbage_is_format_error():
    rng = np.random.default_rng(3)
    for n in (0, 5, 8, 100, 5000):
        blob = rng.integers(0, 256, size=n, dtype=np.uint8).tobytes()
        with pytest.raises(vg.FileFormatError):
            vg.Surface.from_bytes(blob)
        with pytest.raises(vg.FileFormatError):
            vg.Surface.from_bytes(b"VELOGROW" + blob)


def test_truncated_text_is_format_error(tmp_path, state):
    state.save(tmp_path / "s.vgt")
    text = (tmp_path / "s.vgt").read_bytes()
    lines = text.splitlines(keepends=True)
    for keep in (1, 3, 10, 16, 17, len(lines) // 2, len(lines) - 1):
        (tmp_path / "t.vgt").write_bytes(b"".join(lines[:keep]))
        with pytest.raises(vg.FileFormatError):
            vg.Surface.load(tmp_path / "t.vgt")
    for n in (len(text) // 3, len(text) - 10):
        (tmp_path / "t.vgt").write_bytes(text[:n])
        with pytest.raises(vg.FileFormatError):
            vg.Surface.load(tmp_path / "t.vgt")


def test_random_text_corruption_never_crashes(tmp_path):
    s = vg.Surface.sphere(1.5)
    s.set_channel("c", np.zeros(s.num_points, np.int32))
    s.save(tmp_path / "s.vgt")
    text = (tmp_path / "s.vgt").read_bytes()
    rng = np.random.default_rng(11)
    alphabet = b"0123456789-+.eE naxyz#\n%"
    failures = 0
    for trial in range(150):
        bad = bytearray(text)
        for pos in rng.integers(0, len(bad), size=int(rng.integers(1, 4))):
            bad[pos] = alphabet[int(rng.integers(0, len(alphabet)))]
        (tmp_path / "c.vgt").write_bytes(bytes(bad))
        try:
            loaded = vg.Surface.load(tmp_path / "c.vgt")
        except vg.FileFormatError:
            failures += 1
            continue
        # a file that loads is one the simulation can work on, or that step()
        # refuses with a clear error (a coordinate corrupted to 1e5 makes
        # edges that would need billions of points) -- never a crash
        loaded.measure()
        loaded.to_bytes()
        try:
            loaded.step(1)
        except vg.InvalidInputError as e:
            assert "r_max" in str(e)
    assert failures > 0


def test_text_semantic_corruption_detected(tmp_path):
    s = vg.Surface.sphere(1.5)
    s.save(tmp_path / "s.vgt")
    text = (tmp_path / "s.vgt").read_text()
    cases = [
        text.replace("num_points = %d" % s.num_points, "num_points = %d" % (s.num_points + 1)),
        text.replace("r_min = 0.5", "r_min = 5"),
        text.replace("r_min = 0.5", "r_min = nan"),
        text.replace("velogrow-surface-text 2", "velogrow-surface-text 99"),
        text.replace("\nend", "\nend\ngarbage"),
        text.replace("r_min = 0.5\n", ""),
        text.replace("r_min = 0.5\n", "r_min = 0.5\nr_min = 0.5\n"),
    ]
    for c in cases:
        assert c != text
        (tmp_path / "c.vgt").write_text(c)
        with pytest.raises(vg.FileFormatError):
            vg.Surface.load(tmp_path / "c.vgt")


def test_non_unit_normal_in_file_is_format_error(tmp_path):
    # A finite but huge normal used to pass the loader; relaxation projects
    # with it and the next step resampled without bound.
    s = vg.Surface.sphere(1.5)
    s.save(tmp_path / "s.vgt")
    lines = (tmp_path / "s.vgt").read_text().split("\n")
    at = next(k for k, line in enumerate(lines) if line.startswith("pt 5 "))
    fields = lines[at].split(" ")
    nx = 5  # pt index | position (3) | normal (3) | ...
    for length, bad in ((1e19, True), (1.01, True), (1.0005, False)):
        f = list(fields)
        f[nx], f[nx + 1], f[nx + 2] = repr(length), "0", "0"
        lines[at] = " ".join(f)
        (tmp_path / "c.vgt").write_text("\n".join(lines))
        if bad:
            with pytest.raises(vg.FileFormatError, match="point 5 has a normal of length"):
                vg.Surface.load(tmp_path / "c.vgt")
        else:
            assert vg.Surface.load(tmp_path / "c.vgt").normals[5][0] == pytest.approx(length)


def test_not_a_surface_file(tmp_path):
    (tmp_path / "x.vgs").write_text("hello world\n")
    with pytest.raises(vg.FileFormatError):
        vg.Surface.load(tmp_path / "x.vgs")
    (tmp_path / "empty.vgt").write_bytes(b"")
    with pytest.raises(vg.FileFormatError):
        vg.Surface.load(tmp_path / "empty.vgt")


def test_missing_file_is_file_io_error(tmp_path):
    p = tmp_path / "does-not-exist.vgs"
    with pytest.raises(vg.FileIOError) as ei:
        vg.Surface.load(p)
    assert isinstance(ei.value, OSError)
    assert isinstance(ei.value, vg.VelogrowError)
    assert "does-not-exist.vgs" in str(ei.value)
    with pytest.raises(OSError):
        vg.Surface.load(str(p))


def test_loading_a_directory_is_file_io_error(tmp_path):
    with pytest.raises(vg.FileIOError):
        vg.Surface.load(tmp_path)


def test_save_to_missing_directory_is_file_io_error(tmp_path, state):
    p = tmp_path / "no" / "such" / "dir" / "s.vgs"
    with pytest.raises(vg.FileIOError) as ei:
        state.save(p)
    assert isinstance(ei.value, OSError)
    assert "s.vgs" in str(ei.value)
    assert not p.parent.exists()


def test_failed_save_keeps_previous_file(tmp_path, state):
    p = tmp_path / "keep.vgs"
    old = vg.Surface.sphere(2.0)
    old.save(p)
    before = p.read_bytes()
    # block the temporary file the save writes to: the save must fail
    (tmp_path / "keep.vgs.tmp").mkdir()
    with pytest.raises(vg.FileIOError):
        state.save(p)
    assert p.read_bytes() == before
    assert_same_state(old, vg.Surface.load(p))
    # once unblocked, a save replaces the file
    if (tmp_path / "keep.vgs.tmp").exists():
        (tmp_path / "keep.vgs.tmp").rmdir()
    state.save(p)
    assert_same_state(state, vg.Surface.load(p))


def test_failed_save_does_not_delete_what_it_did_not_create(tmp_path, state):
    # the save could not create its temporary file because a directory of that
    # name exists; cleaning up after the failure must not remove that directory
    p = tmp_path / "s.vgs"
    blocker = tmp_path / "s.vgs.tmp"
    blocker.mkdir()
    with pytest.raises(vg.FileIOError):
        state.save(p)
    assert blocker.is_dir()
    assert not p.exists()


def test_failed_text_save_keeps_previous_file(tmp_path, state):
    p = tmp_path / "keep.vgt"
    vg.Surface.disc(2.0).save(p)
    before = p.read_bytes()
    blocker = tmp_path / "keep.vgt.tmp"
    blocker.mkdir()
    (blocker / "inner").write_text("x")  # non-empty: cannot be removed by the save
    with pytest.raises(vg.FileIOError):
        state.save(p)
    assert p.read_bytes() == before
    assert (blocker / "inner").read_text() == "x"


def test_save_over_existing_file_replaces_it(tmp_path, state):
    p = tmp_path / "s.vgs"
    vg.Surface.disc(2.0).save(p)
    state.save(p)
    assert_same_state(state, vg.Surface.load(p))
    assert sorted(os.listdir(tmp_path)) == ["s.vgs"]


def test_save_to_directory_path_is_file_io_error(tmp_path, state):
    d = tmp_path / "adir.vgs"
    d.mkdir()
    with pytest.raises(vg.FileIOError):
        state.save(d)
    assert d.is_dir()


def test_pickle_round_trip_is_bit_exact():
    import pickle

    s = vg.Surface.sphere(3.0)
    s.velocities = s.normals * 1.5
    s.step(3)
    s.set_channel("label", np.arange(s.num_points, dtype=np.int32) % 5)
    t = pickle.loads(pickle.dumps(s))
    assert t.num_points == s.num_points and t.time == s.time
    assert np.array_equal(t.positions, s.positions)
    assert np.array_equal(t.edges, s.edges)
    assert np.array_equal(t.channel("label"), s.channel("label"))
    t.step(2)
    s.step(2)
    assert np.array_equal(t.positions, s.positions)


# --- active operators ------------------------------------------------------------


def grow_with_operators(kinds):
    """A small inflating sphere with the chosen active operators attached, run
    for 4 steps: the finite durations are partly elapsed."""
    s = vg.Surface.sphere(5.0)
    vg.ops.inflate(s, 2.0)
    if "thorn" in kinds:
        vg.ops.thorn(s, (0, 0, 5.0), radius=3.0, trend=(1, 0, 1), duration=0.85)
    if "thorn_forever" in kinds:
        vg.ops.thorn(s, (0, 0, -5.0), radius=2.5)
    if "gravity" in kinds:
        vg.ops.gravity(s, strength=0.12, axis_origin=(0.2, 0, 0), duration=0.75,
                       mask=s.positions[:, 0] > 0)
    if "twist" in kinds:
        vg.ops.twist(s, pivot=(0, 0.5, 0), angular_speed=-0.6, angle=0.5)
    s.step(4)
    return s


@pytest.mark.parametrize(
    "kinds",
    [("thorn",), ("thorn_forever",), ("gravity",), ("twist",),
     ("thorn", "thorn_forever", "gravity", "twist")],
)
def test_active_operators_survive_save_and_load(tmp_path, kinds):
    s = grow_with_operators(kinds)
    names = vg.ops.active(s)
    assert len(names) == len(kinds)
    s.save(tmp_path / "s.vgs")
    s.save(tmp_path / "s.vgt")
    import pickle

    copies = [
        vg.Surface.from_bytes(s.to_bytes()),
        vg.Surface.load(tmp_path / "s.vgs"),
        vg.Surface.load(tmp_path / "s.vgt"),
        pickle.loads(pickle.dumps(s)),
    ]
    for c in copies:
        assert vg.ops.active(c) == names
        assert c.to_bytes() == s.to_bytes()
    s.step(6)  # the finite durations end on the way
    for c in copies:
        c.step(6)
        assert vg.ops.active(c) == vg.ops.active(s)
        assert c.to_bytes() == s.to_bytes()


def test_loaded_thorn_keeps_growing():
    """The reported case: a surface saved mid-thorn continues bit for bit."""
    s = vg.Surface.sphere(6.67)
    vg.ops.inflate(s, 2.0)
    vg.ops.thorn(s, (0, 0, 6.67), radius=3.0)
    s.step(4)
    s2 = vg.Surface.from_bytes(s.to_bytes())
    s.step(6)
    s2.step(6)
    assert s.to_bytes() == s2.to_bytes()
    vg.ops.detach(s2, "thorn1")
    assert vg.ops.active(s2) == []


def test_broken_active_operator_record_is_format_error(tmp_path):
    s = grow_with_operators(("gravity",))
    s.save(tmp_path / "s.vgt")
    text = (tmp_path / "s.vgt").read_text()
    line = next(l for l in text.splitlines() if l.startswith("active gravity gravity1 "))
    cases = {
        line.replace("active gravity", "active blob"): "unknown active operator kind 'blob'",
        line.rsplit(" ", 1)[0]: "state has 9 values, expected 10",
        line + " 7": "state has 11 values, expected 10",
        line.replace(" 0.75 ", " -0.75 ", 1): "duration -0.75",
    }
    for bad, words in cases.items():
        assert bad != line
        (tmp_path / "c.vgt").write_text(text.replace(line, bad))
        with pytest.raises(vg.FileFormatError, match="active operator 0") as e:
            vg.Surface.load(tmp_path / "c.vgt")
        assert words in str(e.value)


def test_old_files_without_operators_load(tmp_path):
    s = vg.Surface.sphere(2.0)
    s.step(2)
    s.save(tmp_path / "s.vgt")
    text = (tmp_path / "s.vgt").read_text()
    old_text = text.replace("velogrow-surface-text 2", "velogrow-surface-text 1", 1)
    (tmp_path / "v1.vgt").write_text(old_text)
    old = vg.Surface.load(tmp_path / "v1.vgt")
    assert vg.ops.active(old) == []
    assert old.to_bytes() == s.to_bytes()


def test_bytes_that_are_not_utf8_in_a_damaged_file_are_shown_escaped(tmp_path):
    # The message quotes the bad token; its 0xff byte used to turn the error
    # into a UnicodeDecodeError (not a VelogrowError).
    s = vg.Surface.sphere(1.0)
    s.save(tmp_path / "s.vgt")
    text = (tmp_path / "s.vgt").read_bytes()
    assert b"r_min = 0.5" in text
    (tmp_path / "bad.vgt").write_bytes(text.replace(b"r_min = 0.5", b"r_min = 0.5\xff", 1))
    with pytest.raises(vg.FileFormatError, match=r"0\.5\\xff"):
        vg.Surface.load(tmp_path / "bad.vgt")


@pytest.mark.parametrize("suffix", [".vgt", ".vgs"])
def test_a_channel_name_that_is_not_utf8_is_a_format_error(tmp_path, suffix):
    # Python could not show such a name (s.channels raised UnicodeDecodeError).
    s = vg.Surface.sphere(1.0)
    s.set_channel("ab", np.zeros(s.num_points, np.float32))
    data = s.to_bytes() if suffix == ".vgs" else None
    if suffix == ".vgt":
        s.save(tmp_path / "s.vgt")
        text = (tmp_path / "s.vgt").read_bytes()
        assert text.count(b" ab ") == 1
        data = text.replace(b" ab ", b" %FF%FE ")
    else:
        # the binary name is stored as its length and bytes, under a checksum
        # that from_bytes checks: rewrite the name, then the checksum
        at = data.index(b"ab")
        data = data[:at] + b"\xff\xfe" + data[at + 2:]
        data = _with_fixed_checksum(data)
    (tmp_path / ("bad" + suffix)).write_bytes(data)
    with pytest.raises(vg.FileFormatError, match="not UTF-8"):
        vg.Surface.load(tmp_path / ("bad" + suffix))


def _with_fixed_checksum(data):
    """data with its trailing FNV-1a 64 checksum (binary_format.hpp) recomputed."""
    h = 0xCBF29CE484222325
    for b in data[:-8]:
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return data[:-8] + h.to_bytes(8, "little")


@pytest.mark.parametrize("what", ["save", "load", "mesh"])
def test_a_path_with_a_nul_character_is_refused_and_writes_nothing(tmp_path, what):
    # The OS would cut the name at the NUL and write to "victim" instead.
    victim = tmp_path / "victim"
    victim.write_text("important")
    s = vg.Surface.sphere(1.0)
    with pytest.raises(vg.InvalidInputError, match="NUL"):
        if what == "save":
            s.save(str(victim) + "\0.vgt")
        elif what == "load":
            vg.Surface.load(str(victim) + "\0.vgt")
        else:
            s.to_mesh().save(str(victim) + "\0.obj")
    assert victim.read_text() == "important"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["victim"]


def test_loading_a_device_is_refused_rather_than_read_forever():
    with pytest.raises(vg.FileIOError, match="not a regular file"):
        vg.Surface.load("/dev/zero")


@pytest.mark.parametrize("steps, ok", [(2 ** 53, True), (2 ** 53 + 1, False), (2 ** 63 - 1, False)])
def test_a_step_count_past_two_to_the_53_is_a_format_error(steps, ok):
    # 2^63 - 1 loaded, and the next step overflowed the counter (UBSan).
    s = vg.Surface.sphere(1.0)
    data = bytearray(s.to_bytes())
    data[57:65] = steps.to_bytes(8, "little")  # i64 steps_done (binary_format.hpp)
    data = _with_fixed_checksum(bytes(data))
    if ok:
        assert vg.Surface.from_bytes(data).steps_done == steps
    else:
        with pytest.raises(vg.FileFormatError, match="steps_done"):
            vg.Surface.from_bytes(data)


def test_live_thorns_add_only_their_points_to_the_state():
    # Each live thorn keeps seven channels (membership, velocity share,
    # origin); off the thorn they hold zeros and the positions, so the state
    # stores 8 bytes per channel and thorn point, not 4 per channel and point.
    s = vg.Surface.sphere(radius=10.0)
    s.velocities = s.normals
    for c in [(0, 0, 10), (10, 0, 0), (0, 10, 0)]:
        vg.ops.thorn(s, center=c, radius=2.0)
    s.step(3)
    members = sum(int(np.count_nonzero(s.channel(f"thorn{k}"))) for k in (1, 2, 3))
    assert 0 < members < s.num_points / 10
    bare = s.copy()
    vg.ops.detach(bare)
    assert vg.ops.active(bare) == [] and not bare.channels
    extra = len(s.to_bytes()) - len(bare.to_bytes())
    names = sum(len(n) for n in s.channels)
    records = 3 * (7 * 10 + 70)  # channel headers, operator records
    assert extra <= 7 * 8 * members + names + records, (extra, members, s.num_points)
    loaded = vg.Surface.from_bytes(s.to_bytes())
    for name in s.channels:
        assert np.array_equal(bits(loaded.channel(name)), bits(s.channel(name))), name


@pytest.mark.parametrize("protocol", range(pickle.HIGHEST_PROTOCOL + 1))
def test_native_objects_pickle_whole_at_every_protocol(protocol):
    # Protocols 0 and 1 aborted the interpreter for a Mesh, Params, StepStats and CheckReport;
    # a pickle cut between the empty instance and its state loaded a Mesh that crashed on use.
    s = vg.Surface.sphere(2.0)
    m = s.to_mesh()
    for obj in (m, s.params, s.params.copy()):
        data = pickle.dumps(obj, protocol)
        back = pickle.loads(data)
        if isinstance(obj, vg.Mesh):
            np.testing.assert_array_equal(back.vertices, m.vertices)
            assert back.stats == m.stats
        else:
            assert isinstance(back, vg.Params) and back == s.params.copy()
        for cut in range(len(data)):
            try:
                part = pickle.loads(data[:cut] + pickle.STOP)
            except Exception:
                continue
            if isinstance(part, vg.Mesh):  # only ever whole
                np.testing.assert_array_equal(part.vertices, m.vertices)
    for obj, hint in ((s.step(1), "as_dict"), (s.check(), "Surface")):
        with pytest.raises(TypeError, match=rf"cannot pickle velogrow\.\w+; .*{hint}"):
            pickle.dumps(obj, protocol)
    loader, (cls, state) = m.__reduce__()
    with pytest.raises(TypeError, match="as a velogrow Mesh or Params"):
        loader(vg.Surface, state)  # a pickle naming another class
    with pytest.raises(vg.InvalidInputError, match="not a pickled velogrow.Mesh"):
        loader(cls, (99,) + tuple(state[1:]))
