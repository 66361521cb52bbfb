"""Baking: Surface.to_mesh, the Mesh arrays and stats, decimation, saving, errors."""

import numpy as np
import pytest

import velogrow as vg


def edge_face_counts(faces):
    """Directed half-edge set and undirected edge -> face count."""
    directed = set()
    counts = {}
    for f in faces.tolist():
        for k in range(3):
            a, b = f[k], f[(k + 1) % 3]
            assert (a, b) not in directed, "inconsistent orientation"
            directed.add((a, b))
            key = (min(a, b), max(a, b))
            counts[key] = counts.get(key, 0) + 1
    return directed, counts


def assert_watertight(mesh, closed, euler):
    v, f = mesh.vertices, mesh.faces
    assert v.dtype == np.float32 and v.shape[1] == 3
    assert f.dtype == np.int32 and f.shape[1] == 3
    assert np.array_equal(np.unique(f), np.arange(len(v))), "every vertex used"
    _, counts = edge_face_counts(f)
    assert set(counts.values()) <= {1, 2}
    if closed:
        assert set(counts.values()) == {2}
        a, b, c = v[f[:, 0]].astype(np.float64), v[f[:, 1]], v[f[:, 2]]
        volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0
        assert volume > 0.0
    assert len(v) - len(counts) + len(f) == euler
    assert mesh.stats["euler_characteristic"] == euler
    assert mesh.stats["faces"] == len(f)


def canonical(faces):
    """Faces as a sorted list, each rotated to start at its smallest index."""
    return sorted(tuple(np.roll(t, -int(np.argmin(t)))) for t in faces.tolist())


def grown_sphere():
    s = vg.Surface.sphere(4.0)
    for _ in range(20):
        s.velocities = s.normals * 2.0
        s.step()
    return s


@pytest.mark.parametrize("method", ["triangulation", "outermost"])
def test_sphere_and_disc_are_watertight(method):
    s = vg.Surface.sphere(5.0)
    m = s.to_mesh(method=method)
    assert isinstance(m, vg.Mesh)
    assert_watertight(m, closed=True, euler=2)
    assert m.stats["method"] == method
    assert m.stats["boundary_loops"] == 0
    assert m.stats["non_edge_faces"] == 0
    np.testing.assert_array_equal(m.vertices, s.positions)
    d = vg.Surface.disc(4.0).to_mesh(method=method)
    assert_watertight(d, closed=False, euler=1)
    assert d.stats["boundary_loops"] == 1


def test_grown_sphere_both_methods_agree():
    s = grown_sphere()
    a = s.to_mesh()
    b = s.to_mesh(method="outermost", check_intersections=True)
    assert_watertight(a, True, 2)
    assert_watertight(b, True, 2)
    assert b.stats["self_intersections"] == 0
    assert b.stats["repairs"] == b.stats["removed_faces"] + b.stats["flipped_faces"] + b.stats[
        "filled_faces"
    ]
    assert canonical(a.faces) == canonical(b.faces)
    assert a.stats["time_ms"] >= 0.0


def test_attributes_follow_points():
    s = vg.Surface.sphere(4.0)
    colors = np.zeros((s.num_points, 3), np.float32)
    colors[:, 0] = 1.0
    colors[:, 1] = np.linspace(0.0, 1.0, s.num_points)
    s.colors = colors
    m = s.to_mesh()
    np.testing.assert_array_equal(m.normals, s.normals)
    np.testing.assert_array_equal(m.uvs, s.uvs)
    np.testing.assert_allclose(m.colors, colors, atol=0.5 / 255 + 1e-6)
    assert m.colors.dtype == np.float32
    np.testing.assert_array_equal(m.point_indices, np.arange(s.num_points))
    f = s.to_mesh(normals="faces")
    np.testing.assert_allclose(np.linalg.norm(f.normals, axis=1), 1.0, atol=1e-5)
    radial = f.vertices / np.linalg.norm(f.vertices, axis=1, keepdims=True)
    assert np.all(np.einsum("ij,ij->i", radial, f.normals) > 0.95)


def test_views_are_read_only_and_outlive_the_mesh():
    m = vg.Surface.sphere(3.0).to_mesh()
    v = m.vertices
    assert np.shares_memory(v, m.vertices)
    with pytest.raises(ValueError):
        v[0, 0] = 1.0
    expected = v.copy()
    del m
    np.testing.assert_array_equal(v, expected)


def test_decimate_to_face_count_and_error():
    s = grown_sphere()
    full = s.to_mesh()
    target = len(full.faces) // 5
    m = s.to_mesh(decimate=target, check_intersections=True)
    assert len(m.faces) <= target + 2
    assert_watertight(m, True, 2)
    assert m.stats["faces_before_decimation"] == len(full.faces)
    assert m.stats["self_intersections"] == 0
    assert not m.stats["decimation_undone"]
    # Surviving vertices are surface points.
    np.testing.assert_array_equal(m.vertices, s.positions[m.point_indices])
    flat = vg.Surface.plane(16.0, 16.0).to_mesh(decimate=1e-3)
    assert_watertight(flat, False, 1)
    assert flat.stats["boundary_loops"] == 1
    assert len(flat.faces) * 4 < flat.stats["faces_before_decimation"]


@pytest.mark.parametrize("ext", [".obj", ".ply", ".off", ".stl"])
def test_save_formats(tmp_path, ext):
    m = vg.Surface.sphere(3.0).to_mesh()
    path = tmp_path / ("mesh" + ext)
    m.save(path)
    assert path.stat().st_size > 0
    if ext == ".obj":
        text = path.read_text()
        assert text.count("\nf ") + text.startswith("f ") == len(m.faces)
        assert text.count("\nv ") == len(m.vertices)
        assert "vt " in text and "vn " in text


def test_bad_input_raises():
    with pytest.raises(vg.InvalidInputError, match="method"):
        vg.Surface.sphere(3.0).to_mesh(method="delaunay")
    with pytest.raises(vg.InvalidInputError, match="normals"):
        vg.Surface.sphere(3.0).to_mesh(normals="vertex")
    with pytest.raises(vg.InvalidInputError):
        vg.Surface.sphere(3.0).to_mesh(decimate=0)
    with pytest.raises(vg.InvalidInputError):
        vg.Surface.sphere(3.0).to_mesh(decimate=-0.5)
    with pytest.raises(vg.InvalidTypeError):
        vg.Surface.sphere(3.0).to_mesh(decimate="half")
    with pytest.raises(vg.InvalidTypeError):
        vg.Surface.sphere(3.0).to_mesh(decimate=True)
    s = vg.Surface.sphere(3.0)
    pos = s.positions.copy()
    pos[1] = pos[0]  # a zero-length edge or worse: invariants fail
    s.positions = pos
    with pytest.raises(vg.InvalidInputError, match="invariants"):
        s.to_mesh()


def test_save_errors(tmp_path):
    m = vg.Surface.sphere(3.0).to_mesh()
    with pytest.raises(vg.InvalidInputError, match=".xyz"):
        m.save(tmp_path / "mesh.xyz")
    with pytest.raises(vg.FileIOError):
        m.save(tmp_path / "missing" / "mesh.obj")
    with pytest.raises(OSError):
        m.save(tmp_path / "missing" / "mesh.ply")


def test_decimate_accepts_numpy_numbers():
    # np.int64 (e.g. from len(...) // 4 on an array shape) was a TypeError.
    s = vg.Surface.sphere(4.0)
    for n in (np.int64(100), np.int32(100), np.array(100)):
        assert len(s.to_mesh(decimate=n).faces) == len(s.to_mesh(decimate=100).faces) == 100
    np.testing.assert_array_equal(s.to_mesh(decimate=np.float32(0.25)).faces,
                                  s.to_mesh(decimate=float(np.float32(0.25))).faces)
    with pytest.raises(vg.InvalidInputError, match="out of range"):
        s.to_mesh(decimate=2 ** 63)
    with pytest.raises(TypeError, match="bool"):
        s.to_mesh(decimate=np.True_)


@pytest.mark.parametrize("suffix", [".obj", ".ply", ".off", ".stl"])
def test_saving_a_mesh_prints_nothing(tmp_path, capfd, suffix):
    # OpenMesh's writers logged "[OBJWriter] : write file" into Blender's console.
    vg.Surface.sphere(2.0).to_mesh().save(tmp_path / ("m" + suffix))
    out, err = capfd.readouterr()
    assert (out, err) == ("", "")
    assert (tmp_path / ("m" + suffix)).stat().st_size > 100


@pytest.mark.parametrize("kw", [{}, {"decimate": 200}, {"method": "outermost"}])
def test_a_mesh_pickles_and_copies_whole(kw):
    import copy
    import pickle
    s = vg.Surface.sphere(3.0)
    vg.ops.inflate(s, 1.0)
    s.step(3)
    m = s.to_mesh(**kw)
    for other in (pickle.loads(pickle.dumps(m)), copy.deepcopy(m), copy.copy(m)):
        for name in ("vertices", "normals", "uvs", "colors", "faces", "point_indices"):
            np.testing.assert_array_equal(getattr(other, name), getattr(m, name), err_msg=name)
        assert other.stats == m.stats


def test_a_tampered_mesh_pickle_is_refused_with_a_reason():
    m = vg.Surface.sphere(3.0).to_mesh()
    state = m.__getstate__()

    def load(i, value):
        st = list(state)
        st[i] = value
        return vg.Mesh.__new__(vg.Mesh).__setstate__(tuple(st))

    faces = state[5].copy()
    faces[0, 0] = 10 ** 6
    with pytest.raises(vg.InvalidInputError, match="face 0 uses vertex 1000000 of a mesh of"):
        load(5, faces)
    with pytest.raises(vg.InvalidInputError, match="does not fit a manifold"):
        load(5, np.vstack([state[5], state[5][:1]]))
    with pytest.raises(vg.InvalidInputError, match=r"vertices must be an \(n, 3\) float32"):
        load(1, state[1].astype(np.float64))
    with pytest.raises(vg.InvalidInputError, match="needs 10 normals"):
        load(1, state[1][:10])
    with pytest.raises(vg.InvalidInputError, match="wrong type"):
        load(7, dict(state[7], repairs="many"))
    with pytest.raises(vg.InvalidInputError, match="lack 'method'"):
        load(7, {k: v for k, v in state[7].items() if k != "method"})
    with pytest.raises(vg.InvalidInputError, match="not a pickled velogrow.Mesh of this version"):
        vg.Mesh.__new__(vg.Mesh).__setstate__((2,) + tuple(state[1:]))


@pytest.mark.parametrize("suffix", [".obj", ".off"])
def test_text_mesh_files_keep_every_float_exactly(tmp_path, suffix):
    # Six significant digits moved points by up to half the spacing at a fine scale, far from
    # the origin, and welded neighbours into zero-area faces.
    prm = vg.Params(r_min=0.01, r_max=0.02, cell_size=0.02)
    s = vg.Surface.sphere(0.12, prm)
    s.positions = s.positions + np.float32([300.0, -7.0, 1e-3])
    m = s.to_mesh()
    path = tmp_path / ("m" + suffix)
    m.save(path)
    lines = path.read_text().splitlines()
    if suffix == ".obj":
        rows = [ln.split()[1:4] for ln in lines if ln.startswith("v ")]
    else:
        nv = int(lines[1].split()[0])
        rows = [ln.split()[:3] for ln in lines[2:2 + nv]]
    v = np.array(rows, dtype=np.float64)
    if suffix == ".off":  # 9 significant digits: every float32 exactly
        np.testing.assert_array_equal(v.astype(np.float32), m.vertices)
    else:  # OpenMesh writes OBJ with 9 decimals: 5e-10 at most, 1e-7 of the finest spacing
        assert np.abs(v - m.vertices).max() <= 5.01e-10
