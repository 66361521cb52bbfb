"""The add-on in a real Blender: install, seeds, ticks, operators, bake,
save/reopen, recipes, undo, and errors reported instead of raised."""

import os

import bpy
import numpy as np
import pytest
from mathutils import Vector

from conftest import ROOT, growth, project_version, world_positions


def assert_streamed(addon, obj):
    sess = addon.bridge.session_for(obj)
    s = sess.surface
    np.testing.assert_array_equal(addon.bridge.streamed_positions(obj), s.positions)


# --- install ----------------------------------------------------------------------


def test_installed_add_on_loads_its_bundled_native_module(addon):
    vg = addon.native.vg
    assert vg is not None, addon.native.error
    assert vg.__version__ == project_version()
    installed = os.path.dirname(addon.__file__)
    assert addon.native.origin.startswith(installed), addon.native.origin
    assert not addon.native.origin.startswith(ROOT)
    assert hasattr(bpy.ops.velogrow, "grow") and hasattr(bpy.ops.velogrow, "thorn")


def test_missing_native_module_is_a_report_not_a_traceback(clean_scene, addon, monkeypatch):
    monkeypatch.setattr(addon.native, "load", lambda: None)
    monkeypatch.setattr(addon.native, "error", "velogrow could not be loaded. (test)")
    with pytest.raises(RuntimeError, match="(?i)could not be loaded"):
        bpy.ops.velogrow.new_growth(seed='SPHERE')
    assert not bpy.data.objects


# --- seeds --------------------------------------------------------------------------


@pytest.mark.parametrize("seed", ["SPHERE", "DISC", "PLANE"])
def test_seed_objects_stream_every_point(clean_scene, addon, seed):
    bpy.context.scene.cursor.location = (1.0, -2.0, 0.5)
    obj, sess = growth(addon, seed, size=2.0)
    s = sess.surface
    assert len(obj.data.vertices) == s.num_points > 500
    assert_streamed(addon, obj)
    # The Create panel's estimate of the point count.
    est = addon.bridge.estimate_points(seed, 2.0, 0.05)
    assert est == pytest.approx(s.num_points, rel=0.15)
    # A 2 m seed grows at a 5 cm spacing (a fortieth of its size).
    assert obj.scale[0] == pytest.approx(0.05)
    w = world_positions(obj)
    centre = (w.min(axis=0) + w.max(axis=0)) / 2
    np.testing.assert_allclose(centre, (1.0, -2.0, 0.5), atol=0.06)
    assert w.max(axis=0)[0] - w.min(axis=0)[0] == pytest.approx(2.0, abs=0.12)
    mod = obj.modifiers["velogrow points"]
    assert mod.type == 'NODES' and mod.node_group is not None
    # The evaluated object is a point cloud (Mesh to Points), one point per point.
    ev = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    assert ev.type == 'MESH'
    assert addon.bridge.COLOR_ATTR in obj.data.attributes


def test_growth_from_a_transformed_monkey_keeps_its_place(clean_scene, addon):
    bpy.ops.mesh.primitive_monkey_add(location=(3.0, 1.0, 2.0), rotation=(0.3, 0.0, 1.0))
    monkey = bpy.context.active_object
    monkey.scale = (1.5, 1.5, 1.5)
    bpy.context.view_layer.update()
    mw = np.array([list(monkey.matrix_world @ Vector(v.co)) for v in monkey.data.vertices])
    obj, sess = growth(addon, "SELECTED")
    assert obj is not monkey and not monkey.visible_get()
    s = sess.surface
    s.check()
    spacing = obj.scale[0]
    assert spacing == pytest.approx(max(monkey.dimensions) / 40.0, rel=1e-4)
    w = world_positions(obj)
    np.testing.assert_allclose(w.min(axis=0), mw.min(axis=0), atol=2 * spacing)
    np.testing.assert_allclose(w.max(axis=0), mw.max(axis=0), atol=2 * spacing)


def test_spacing_mode_switches_between_the_fraction_and_an_absolute_spacing(clean_scene, addon):
    st = bpy.context.scene.velogrow
    st.seed_kind, st.seed_size, st.spacing_fraction, st.spacing = 'SPHERE', 3.0, 0.05, 0.0
    assert st.spacing_mode == 'RELATIVE'
    assert addon.properties.seed_spacing(st, bpy.context) == pytest.approx(0.15)
    # Switching to absolute starts from the spacing the fraction gave ...
    st.spacing_mode = 'ABSOLUTE'
    assert st.spacing == pytest.approx(0.15)
    st.spacing = 0.25
    assert addon.properties.seed_spacing(st, bpy.context) == pytest.approx(0.25)
    # ... and back to the fraction forgets it (the operator's 0 means "fraction").
    st.spacing_mode = 'RELATIVE'
    assert st.spacing == 0.0
    assert addon.properties.seed_spacing(st, bpy.context) == pytest.approx(0.15)
    # An absolute spacing stored by an older version reads as absolute.
    st.spacing = 0.3
    assert st.spacing_mode == 'ABSOLUTE'
    # The selected mesh: a fraction of its size, unknown without one.
    st.seed_kind, st.spacing = 'SELECTED', 0.0
    assert addon.properties.seed_spacing(st, bpy.context) is None
    bpy.ops.mesh.primitive_cube_add(size=4.0)
    assert addon.properties.seed_spacing(st, bpy.context) == pytest.approx(0.2)


def test_too_fine_a_spacing_is_reported(clean_scene, addon):
    with pytest.raises(RuntimeError, match="(?i)raise the spacing"):
        bpy.ops.velogrow.new_growth(seed='PLANE', size=100.0, spacing=0.01)
    with pytest.raises(RuntimeError, match="(?i)select a mesh"):
        bpy.ops.velogrow.new_growth(seed='SELECTED')
    assert not bpy.data.objects


# --- ticks ----------------------------------------------------------------------------


def test_ticks_grow_and_stream_positions_and_velocity_colors(clean_scene, addon):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    n0 = sess.surface.num_points
    assert bpy.ops.velogrow.inflate(speed=3.0) == {'FINISHED'}
    obj.velogrow.steps_per_tick = 3
    steps = 0
    for _ in range(8):
        rep = addon.tick.tick(obj, wait=True)
        assert rep.state == 'STEPPED'
        steps += rep.steps
        assert rep.points == len(obj.data.vertices)
    s = sess.surface
    assert steps == 24 and s.steps_done == 24
    assert s.num_points > 1.5 * n0
    assert_streamed(addon, obj)
    s.check()
    col = np.empty(len(obj.data.vertices) * 4, dtype=np.float32)
    obj.data.attributes[addon.bridge.COLOR_ATTR].data.foreach_get("color", col)
    np.testing.assert_allclose(col.reshape(-1, 4)[:, :3],
                               addon.bridge.display_colors(obj, s)[:, :3], atol=1e-6)
    # Still points are blue, moving ones are not.
    addon.bridge.stream(obj, sess)
    assert bpy.ops.velogrow.erase() == {'FINISHED'}
    obj.data.attributes[addon.bridge.COLOR_ATTR].data.foreach_get("color", col)
    np.testing.assert_allclose(col.reshape(-1, 4)[:, :3],
                               np.tile([0.12, 0.16, 0.45], (s.num_points, 1)), atol=1e-6)


def test_the_point_budget_stops_the_run_with_a_message(clean_scene, addon):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    bpy.ops.velogrow.inflate(speed=3.0)
    obj.velogrow.max_points = int(sess.surface.num_points * 1.3)
    for _ in range(100):
        rep = addon.tick.tick(obj, wait=True)
        if rep.state == 'STOPPED':
            break
    assert rep.state == 'STOPPED' and "point budget" in rep.message
    assert sess.surface.num_points <= obj.velogrow.max_points


def test_wireframe_toggle_streams_the_volatile_edges(clean_scene, addon):
    obj, sess = growth(addon, "DISC", size=2.0, spacing=0.1)
    obj.velogrow.show_edges = True
    e = np.empty(len(obj.data.edges) * 2, dtype=np.int32)
    obj.data.edges.foreach_get("vertices", e)
    got = np.sort(np.sort(e.reshape(-1, 2), axis=1), axis=0)
    np.testing.assert_array_equal(got, np.sort(sess.surface.edges, axis=0))
    obj.velogrow.show_edges = False
    assert len(obj.data.edges) == 0


def evaluated_counts(obj):
    """(vertices, faces) of the evaluated object's mesh part (a point cloud has none)."""
    ev = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    m = ev.to_mesh()
    try:
        return len(m.vertices), len(m.polygons)
    finally:
        ev.to_mesh_clear()


def test_surface_display_streams_the_triangles_as_a_shaded_mesh(clean_scene, addon):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    assert evaluated_counts(obj) == (0, 0)  # points: a point cloud, no mesh
    obj.velogrow.display = 'SURFACE'
    assert bpy.ops.velogrow.inflate(speed=3.0) == {'FINISHED'}
    for _ in range(3):
        assert addon.tick.tick(obj, wait=True).state == 'STEPPED'
    s, me = sess.surface, obj.data
    tris = s.triangles
    loops = np.empty(len(me.loops), dtype=np.int32)
    me.loops.foreach_get("vertex_index", loops)
    np.testing.assert_array_equal(loops.reshape(-1, 3), tris)
    # The triangles' edges are exactly the volatile edges.
    e = np.empty(len(me.edges) * 2, dtype=np.int32)
    me.edges.foreach_get("vertices", e)
    np.testing.assert_array_equal(np.unique(np.sort(e.reshape(-1, 2), axis=1), axis=0),
                                  np.unique(np.sort(s.edges, axis=1), axis=0))
    assert_streamed(addon, obj)
    assert me.color_attributes.active_color_name == addon.bridge.COLOR_ATTR
    assert evaluated_counts(obj) == (s.num_points, len(tris))
    ev = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
    assert [m.name for m in ev.materials if m] == ["velogrow points"]
    obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh_clear()
    obj.velogrow.display = 'POINTS'
    assert len(me.polygons) == 0 and len(me.edges) == 0
    assert evaluated_counts(obj) == (0, 0)


# --- operators --------------------------------------------------------------------------


def test_global_operators_set_the_velocities_they_promise(clean_scene, addon):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.1)
    s = sess.surface
    bpy.ops.velogrow.inflate(speed=2.0)
    np.testing.assert_allclose(s.velocities, 2.0 * s.normals, atol=1e-5)
    bpy.ops.velogrow.pull(speed=1.5, direction_mode='AXIS', direction=(1.0, 0.0, 0.0))
    np.testing.assert_allclose(s.velocities, np.tile([1.5, 0, 0], (s.num_points, 1)), atol=1e-5)
    bpy.ops.velogrow.erase()
    assert not np.any(s.velocities)
    top = Vector(obj.matrix_world @ Vector((0, 0, s.positions[:, 2].max())))
    assert bpy.ops.velogrow.gaussian(location=top, sigma=2.0, distance=6.0) == {'FINISHED'}
    speed = np.linalg.norm(s.velocities, axis=1)
    assert speed.argmax() == s.positions[:, 2].argmax()
    assert np.count_nonzero(speed) < s.num_points / 4
    bpy.ops.velogrow.paint(color=(0.1, 0.7, 0.2))
    np.testing.assert_allclose(s.colors, np.tile([0.1, 0.7, 0.2], (s.num_points, 1)), atol=1e-6)
    assert obj.velogrow.color_mode == 'SURFACE'
    for op, kw in ((bpy.ops.velogrow.gravity, {"strength": 0.2}),
                   (bpy.ops.velogrow.twist, {"angular_speed": 0.3}),
                   (bpy.ops.velogrow.roughen, {"regions": 6, "octaves": 2}),
                   (bpy.ops.velogrow.voronoi, {"regions": 5})):
        assert op(**kw) == {'FINISHED'}
    assert len(addon.native.vg.ops.active(s)) == 2  # gravity and twist
    assert set(np.unique(s.channel("region"))) == {1, 2, 3, 4, 5}
    addon.tick.tick(obj, wait=True)
    s.check()


def test_operators_limited_to_the_selection_or_a_vertex_group(clean_scene, addon):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.1)
    s = sess.surface
    upper = s.positions[:, 2] > 0
    obj.data.vertices.foreach_set("select", upper)
    bpy.ops.velogrow.inflate(speed=1.0, limit='SELECTION')
    moving = np.linalg.norm(s.velocities, axis=1) > 0
    np.testing.assert_array_equal(moving, upper)
    vg = obj.vertex_groups.new(name="band")
    band = np.flatnonzero(np.abs(s.positions[:, 2]) < 3)
    vg.add(band.tolist(), 1.0, 'REPLACE')
    bpy.ops.velogrow.erase()
    bpy.ops.velogrow.inflate(speed=1.0, limit='GROUP', vertex_group="band")
    moving = np.flatnonzero(np.linalg.norm(s.velocities, axis=1) > 0)
    np.testing.assert_array_equal(moving, band)
    with pytest.raises(RuntimeError, match="(?i)no vertex group 'nope'"):
        bpy.ops.velogrow.inflate(limit='GROUP', vertex_group="nope")
    obj.data.vertices.foreach_set("select", np.zeros(s.num_points, dtype=bool))
    with pytest.raises(RuntimeError, match="(?i)no points are selected"):
        bpy.ops.velogrow.inflate(limit='SELECTION')


def test_a_stored_channel_follows_the_growth_and_limits_operators(clean_scene, addon):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.1)
    s = sess.surface
    cap = s.positions[:, 2] > 0.6 * s.positions[:, 2].max()
    obj.data.vertices.foreach_set("select", cap)
    assert bpy.ops.velogrow.store_channel(name="cap", limit='SELECTION') == {'FINISHED'}
    assert s.channels["cap"] == "int32" and int(s.channel("cap").sum()) == cap.sum()
    n_cap = int(cap.sum())
    bpy.ops.velogrow.inflate(speed=3.0, limit='ALL')
    obj.velogrow.steps_per_tick = 3
    n0 = s.num_points
    for _ in range(4):
        assert addon.tick.tick(obj, wait=True).state == 'STEPPED'
    s = sess.surface
    assert s.num_points > 1.3 * n0
    marked = s.channel("cap") == 1
    assert marked.sum() > 1.3 * n_cap  # spawned points inherit the mark: the region grows
    # Still the top of the sphere: every marked point is above every unmarked one's median.
    assert s.positions[marked, 2].min() > np.median(s.positions[~marked, 2])
    bpy.ops.velogrow.erase()
    assert bpy.ops.velogrow.inflate(speed=1.0, limit='CHANNEL', channel="cap",
                                    channel_label=1) == {'FINISHED'}
    moving = np.linalg.norm(s.velocities, axis=1) > 0
    np.testing.assert_array_equal(moving, marked)
    # Voronoi labels select one region.
    bpy.ops.velogrow.voronoi(regions=4, limit='ALL')
    bpy.ops.velogrow.erase()
    bpy.ops.velogrow.inflate(speed=1.0, limit='CHANNEL', channel="region", channel_label=3)
    moving = np.linalg.norm(s.velocities, axis=1) > 0
    np.testing.assert_array_equal(moving, s.channel("region") == 3)
    # The channel is saved with the growth.
    addon.bridge.save_state(obj, sess)
    assert "cap" in addon.native.vg.Surface.from_bytes(addon.bridge.stored_state(obj)).channels
    # Unknown channels and empty labels are reports naming what exists.
    with pytest.raises(RuntimeError, match="no channel 'nope'.*cap, region"):
        bpy.ops.velogrow.inflate(limit='CHANNEL', channel="nope")
    with pytest.raises(RuntimeError, match="(?i)no point has channel 'region' = 99"):
        bpy.ops.velogrow.inflate(limit='CHANNEL', channel="region", channel_label=99)


def test_operators_need_a_growth_object(clean_scene, addon):
    bpy.ops.mesh.primitive_cube_add()
    with pytest.raises(RuntimeError, match="(?i)select a growth object"):
        bpy.ops.velogrow.inflate()
    with pytest.raises(RuntimeError, match="(?i)select a growth object"):
        bpy.ops.velogrow.bake()


def test_thorn_at_a_world_location_grows_there(clean_scene, addon):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.1)
    side = Vector((1.0, 0.0, 0.0))  # world: the sphere's +x side, radius 1 m
    assert bpy.ops.velogrow.thorn(location=side, radius=4.0, thinness=2.0) == {'FINISHED'}
    obj.velogrow.steps_per_tick = 10
    for _ in range(3):
        addon.tick.tick(obj, wait=True)
    w = world_positions(obj)
    far = w[np.argmax(np.linalg.norm(w, axis=1))]
    # 30 steps of 0.1 s at 1 spacing/s: the tip is about 0.3 m out.
    assert np.linalg.norm(far) > 1.25  # a spike sticks out...
    assert far[0] > 0.9 * np.linalg.norm(far)  # ...along +x
    sess.surface.check()


# --- bake -------------------------------------------------------------------------------


def edge_face_counts(me):
    loops = np.empty(len(me.loops), dtype=np.int32)
    me.loops.foreach_get("edge_index", loops)
    return np.bincount(loops, minlength=len(me.edges))


def test_bake_makes_a_closed_mesh_with_normals_colors_uvs_and_labels(clean_scene, addon):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.1)
    bpy.ops.velogrow.voronoi(regions=4)
    bpy.ops.velogrow.inflate(speed=1.0)
    bpy.ops.velogrow.step(count=5)
    assert bpy.ops.velogrow.bake(decimate=0) == {'FINISHED'}
    baked = bpy.data.objects[f"{obj.name} Baked"]
    me = baked.data
    s = sess.surface
    assert len(me.vertices) == s.num_points
    assert len(me.polygons) == 2 * s.num_points - 4  # closed genus-0 triangulation
    assert np.all(edge_face_counts(me) == 2)  # watertight, manifold
    assert "Color" in me.color_attributes and "UVMap" in me.uv_layers
    reg = np.empty(len(me.vertices), dtype=np.int32)
    me.attributes["region"].data.foreach_get("value", reg)
    np.testing.assert_array_equal(reg, s.channel("region"))
    if hasattr(me, "calc_normals_split"):
        me.calc_normals_split()
    n = np.empty(len(me.loops) * 3, dtype=np.float32)
    me.loops.foreach_get("normal", n)
    vi = np.empty(len(me.loops), dtype=np.int32)
    me.loops.foreach_get("vertex_index", vi)
    np.testing.assert_allclose(n.reshape(-1, 3), s.normals[vi], atol=2e-3)
    # Outward: the faces' normals point away from the centre.
    fn = np.empty(len(me.polygons) * 3, dtype=np.float32)
    me.polygons.foreach_get("normal", fn)
    fc = np.empty(len(me.polygons) * 3, dtype=np.float32)
    me.polygons.foreach_get("center", fc)
    assert np.mean(np.einsum("ij,ij->i", fn.reshape(-1, 3), fc.reshape(-1, 3)) > 0) > 0.99
    assert baked.matrix_world == obj.matrix_world
    assert bpy.ops.velogrow.bake(decimate=400, name="small") == {'FINISHED'}
    small = bpy.data.objects["small"].data
    assert len(small.polygons) <= 420 and np.all(edge_face_counts(small) == 2)


@pytest.mark.parametrize("method,normals", [("OUTERMOST", "FACES"), ("TRIANGULATION", "POINTS")])
def test_bake_takes_the_method_and_normals_and_renders_in_colour(clean_scene, addon, method,
                                                                  normals):
    # The add-on offered decimation only, and its meshes had no material (they rendered grey).
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    s = sess.surface
    # Points that keep their own normals while the sphere is sheared: the two kinds differ.
    s.params.face_normals = False
    p = np.asarray(s.positions)
    s.velocities = np.where(p[:, 2:] > 0.0, [[2.0, 0.0, 0.0]], [[0.0, 0.0, 0.0]]).astype(
        np.float32)
    sess.step(3)
    addon.bridge.stream(obj, sess)
    a, b = (np.asarray(sess.surface.to_mesh(normals=n).normals) for n in ("points", "faces"))
    assert np.abs(a - b).max() > 0.1
    st = bpy.context.scene.velogrow
    st.bake_method, st.bake_normals = method, normals
    assert addon.operators_growth.bake_options(bpy.context) == {"method": method.lower(),
                                                                "normals": normals.lower()}
    assert bpy.ops.velogrow.bake(name="b") == {'FINISHED'}
    me = bpy.data.objects["b"].data
    m = sess.surface.to_mesh(method=method.lower(), normals=normals.lower())
    assert len(me.polygons) == len(m.faces)
    split = np.empty(len(me.loops) * 3, dtype=np.float32)
    if hasattr(me, "calc_normals_split"):  # Blender < 4.1
        me.calc_normals_split()
        me.loops.foreach_get("normal", split)
    else:
        me.corner_normals.foreach_get("vector", split)
    loops = np.empty(len(me.loops), dtype=np.int32)
    me.loops.foreach_get("vertex_index", loops)
    # Custom normals are stored packed (to about 1e-4).
    np.testing.assert_allclose(split.reshape(-1, 3), np.asarray(m.normals)[loops], atol=2e-3)
    mat = me.materials[0]
    attr = next(n for n in mat.node_tree.nodes if n.type == 'ATTRIBUTE')
    assert attr.attribute_name == "Color" and attr.outputs["Color"].is_linked
    assert attr.attribute_name in me.color_attributes
    # The operator's own choice wins over the panel's.
    other = "FACES" if normals == "POINTS" else "POINTS"
    assert bpy.ops.velogrow.bake(name="c", normals=other) == {'FINISHED'}
    assert bpy.data.objects["c"].data.materials[0] == mat  # one material, made once


def test_bake_sequence_keys_one_mesh_per_frame(clean_scene, addon):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    bpy.ops.velogrow.inflate(speed=2.0)
    assert bpy.ops.velogrow.bake_sequence(every=3, count=4) == {'FINISHED'}
    coll = bpy.data.collections[f"{obj.name} Sequence"]
    objs = sorted(coll.objects, key=lambda o: o.name)
    assert len(objs) == 4 and sess.surface.steps_done == 9
    sizes = [len(o.data.vertices) for o in objs]
    assert sizes == sorted(sizes) and sizes[-1] > sizes[0]
    scene = bpy.context.scene
    f0 = scene.frame_current
    for k in range(4):
        scene.frame_set(f0 + k)
        visible = [o for o in objs if not o.hide_render]
        assert visible == [objs[k]]
        # The growth object (at the last frame's growth) stood in front of every frame's mesh.
        assert obj.hide_render and obj.hide_viewport
    for f in (f0 - 3, f0 - 1, f0 + 4, f0 + 9):
        scene.frame_set(f)
        # Before and after the sequence: the growth object alone (the first mesh showed on
        # every frame before it).
        assert [o for o in objs if not o.hide_render] == []
        assert not obj.hide_render and not obj.hide_viewport
    scene.frame_set(f0)


def test_bake_sequence_can_leave_the_growth_object_unkeyed(clean_scene, addon):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    bpy.ops.velogrow.inflate(speed=2.0)
    assert bpy.ops.velogrow.bake_sequence(every=1, count=2, hide_growth=False) == {'FINISHED'}
    assert obj.animation_data is None and not obj.hide_render


# --- state in the .blend ----------------------------------------------------------------


def test_save_reopen_and_continue_exactly(clean_scene, addon, tmp_path):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.15)
    bpy.ops.velogrow.inflate(speed=2.0)
    bpy.ops.velogrow.thorn(location=(0.0, 0.0, 1.0), radius=3.0)
    sess.step(4)
    addon.bridge.stream(obj, sess)
    path = str(tmp_path / "growth.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    name = obj.name
    sess.step(6)
    expected = sess.surface.to_bytes()
    bpy.ops.wm.open_mainfile(filepath=path)
    obj = bpy.data.objects[name]
    sess = addon.bridge.session_for(obj)
    assert sess.surface.steps_done == 4
    assert_streamed(addon, obj)
    sess.step(6)
    assert sess.surface.to_bytes() == expected


def test_the_spacing_label_follows_the_unit_scale(clean_scene, addon):
    # It showed "5 cm" for a 0.05 spacing at any Unit Scale, beside a Size field in mm.
    units = bpy.context.scene.unit_settings
    old = units.system, units.scale_length
    try:
        units.system = 'METRIC'
        for scale, unit in ((1.0, "cm"), (0.001, "µm"), (100.0, " m")):
            units.scale_length = scale
            text = addon.panels.spacing_text(bpy.context, 0.05, 1234.0)
            assert unit in text and text.endswith("≈ 1,230 points"), (scale, text)
    finally:
        units.system, units.scale_length = old


def test_the_default_model_shows_its_parameters(clean_scene, addon):
    # The list was filled only when the choice changed: the first model showed none.
    st = bpy.context.scene.velogrow
    st.recipe_params.clear()
    addon.handlers.fill_model_parameters()  # after loading a file, and once after registering
    want = list(addon.native.vg.recipes.describe(st.recipe)["params"])
    assert want and [p.name for p in st.recipe_params] == want
    st.recipe_params[0].value = 1.25
    addon.handlers.fill_model_parameters()
    assert st.recipe_params[0].value == 1.25  # a filled list is left as the user set it
    items = addon.properties._recipe_items(st, bpy.context)
    assert items is addon.properties._recipe_items(st, bpy.context)  # kept, not rebuilt


def test_recipe_grows_live_and_resumes_after_reopening(clean_scene, addon, tmp_path):
    st = bpy.context.scene.velogrow
    st.recipe = "tomato"
    for p in st.recipe_params:
        if p.name in ("stage1", "stage2"):
            p.value = 1.0
    assert bpy.ops.velogrow.new_recipe(seed=2) == {'FINISHED'}
    obj = bpy.context.active_object
    assert obj.velogrow.recipe == "tomato"
    obj.velogrow.steps_per_tick = 1  # saved mid-recipe: 6 steps of its few dozen
    for _ in range(6):
        addon.tick.tick(obj, wait=True)
    path = str(tmp_path / "recipe.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    name = obj.name
    sess = addon.bridge.session_for(obj)
    while not sess.recipe_finished:
        rep = addon.tick.tick(obj, wait=True)
        assert rep.state != 'STOPPED' or "recipe finished" in rep.message
        if rep.state == 'STOPPED':
            break
    expected = sess.surface.to_bytes()
    params = {p.name: (p.ivalue if p.integer else p.value) for p in st.recipe_params}
    assert params["bumps"] == 6 and isinstance(params["bumps"], int)
    reference = addon.native.vg.recipes.build("tomato", 2, **params)
    assert reference.to_bytes() == expected  # live growth == the library's build
    bpy.ops.wm.open_mainfile(filepath=path)
    obj = bpy.data.objects[name]
    sess = addon.bridge.session_for(obj)
    while True:
        rep = addon.tick.tick(obj, wait=True)
        if rep.state == 'STOPPED':
            break
    assert "recipe finished" in rep.message
    assert sess.surface.to_bytes() == expected
    # Growing on after the recipe finished is free growth with its velocities.
    steps = sess.surface.steps_done
    assert bpy.ops.velogrow.grow() == {'FINISHED'}
    assert sess.surface.steps_done == steps + obj.velogrow.steps_per_tick


def test_a_broken_stored_state_is_reported(clean_scene, addon):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    obj[addon.bridge.STATE_KEY] = b"not a surface"
    addon.bridge.close_all()
    with pytest.raises(RuntimeError, match="(?i)stored growth state is unreadable"):
        bpy.ops.velogrow.step()


# --- undo -------------------------------------------------------------------------------


def undo(kind="undo"):
    """ed.undo / ed.redo (a window is needed: background mode has no undo)."""
    assert bpy.context.window is not None
    assert getattr(bpy.ops.ed, kind)() == {'FINISHED'}


@pytest.mark.window
def test_each_operator_is_one_undo_step_and_undo_restores_the_surface(clean_scene, addon):
    # bpy.ops(..., 'EXEC_DEFAULT', True) pushes an undo step as a click does.
    run = lambda op, **kw: op('EXEC_DEFAULT', True, **kw)  # noqa: E731
    run(bpy.ops.velogrow.new_growth, seed='SPHERE', size=2.0, spacing=0.15)
    name = bpy.context.active_object.name
    run(bpy.ops.velogrow.inflate, speed=1.0)
    before = addon.bridge.session_for(bpy.data.objects[name]).surface.to_bytes()
    run(bpy.ops.velogrow.thorn, location=(0.0, 0.0, 1.0), radius=3.0)
    run(bpy.ops.velogrow.step, count=3)
    after = addon.bridge.session_for(bpy.data.objects[name]).surface.to_bytes()
    assert after != before
    undo()  # the 3 steps
    undo()  # the thorn
    obj = bpy.data.objects[name]
    assert addon.bridge.session_for(obj).surface.to_bytes() == before
    assert_streamed(addon, obj)
    undo("redo")
    undo("redo")
    assert addon.bridge.session_for(bpy.data.objects[name]).surface.to_bytes() == after


@pytest.mark.skipif(bpy.app.version < (4, 2, 0),
                    reason="Blender < 4.2 has only legacy add-ons: the main install path")
def test_the_same_zip_installs_as_a_legacy_add_on_in_blender_4(tmp_path):
    import subprocess
    import sys

    from conftest import ZIP
    env = dict(os.environ, BLENDER_USER_SCRIPTS=str(tmp_path / "s"),
               BLENDER_USER_CONFIG=str(tmp_path / "c"),
               BLENDER_USER_EXTENSIONS=str(tmp_path / "e"))
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "legacy_install.py")
    proc = subprocess.run([sys.executable, script, ZIP], env=env, capture_output=True,
                          text=True, timeout=120)
    assert "LEGACY-OK" in proc.stdout, proc.stdout[-2000:] + proc.stderr[-2000:]


def test_a_tick_runs_several_steps_of_a_small_growth_by_default(clean_scene, addon):
    # One step a tick made a window with a slow redraw (software GL) grow one step per redraw:
    # the tomato recipe took 139 s under Xvfb. The tick budget still bounds a large growth.
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    bpy.ops.velogrow.inflate(speed=0.5)
    assert obj.velogrow.steps_per_tick == 10
    addon.tick.begin_run(obj)
    rep = addon.tick.tick(obj, wait=True)
    addon.tick.end_run(obj)
    assert rep.steps == 10
