"""Bad input, odd object states and the add-on's own life cycle: each is a
report (or a clean stop) that leaves the session and the stored state as
they were, never a traceback or lost growth."""

import re
import sys

import bpy
import numpy as np
import pytest

from conftest import growth, world_positions


def positions(sess):
    return np.array(sess.surface.positions, copy=True)


def stored(addon, obj):
    return addon.bridge.stored_state(obj), obj.get(addon.bridge.PROGRAM_KEY)


# --- Erase Velocities -------------------------------------------------------------------


@pytest.mark.parametrize("active", ["gravity", "twist", "branch"])
def test_nothing_moves_after_erase_velocities(clean_scene, addon, active):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    if active == "gravity":
        assert bpy.ops.velogrow.gravity(strength=0.1) == {'FINISHED'}
    elif active == "twist":
        assert bpy.ops.velogrow.twist(angular_speed=0.3) == {'FINISHED'}
    else:
        assert bpy.ops.velogrow.branch_net(location=(1.0, 0.0, 0.0)) == {'FINISHED'}
    assert bpy.ops.velogrow.step(count=2) == {'FINISHED'}
    assert bpy.ops.velogrow.erase() == {'FINISHED'}
    before = positions(sess)
    assert not np.any(sess.surface.velocities)
    assert bpy.ops.velogrow.step(count=3) == {'FINISHED'}
    np.testing.assert_array_equal(positions(sess), before)
    assert not addon.native.vg.ops.active(sess.surface)


# --- seeds too large ----------------------------------------------------------------------


def test_a_too_fine_primitive_seed_is_refused_with_the_spacing_to_use(clean_scene, addon):
    # 2 m plane at 1.8 mm: about 2.6 million points (the old guard let up to 2000 across).
    with pytest.raises(RuntimeError, match=r"raise the spacing to at least ([0-9.e-]+)") as e:
        bpy.ops.velogrow.new_growth(seed='PLANE', size=2.0, spacing=0.0018)
    assert not bpy.data.objects
    need = float(str(e.value).rsplit(" ", 1)[-1].strip())
    br = addon.bridge
    # The spacing it names is the smallest one accepted (to its three digits).
    assert br.estimate_points('PLANE', 2.0, need) <= br.MAX_SEED_POINTS
    assert br.estimate_points('PLANE', 2.0, need * 0.99) > br.MAX_SEED_POINTS
    # The sphere's estimate is its area, not (size / spacing)^2: 2 m at 1 mm is ~27 M.
    with pytest.raises(RuntimeError, match=r"about 2[67],[0-9]{3},[0-9]{3} points"):
        bpy.ops.velogrow.new_growth(seed='SPHERE', size=2.0, spacing=0.001)
    assert not bpy.data.objects


def test_a_too_fine_seed_from_a_mesh_is_refused_before_it_is_built(clean_scene, addon):
    import time
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=3)
    ico = bpy.context.active_object
    t0 = time.perf_counter()
    with pytest.raises(RuntimeError, match=r"(?i)'Icosphere' makes about .* raise the spacing "
                       r"to at least"):
        bpy.ops.velogrow.new_growth(seed='SELECTED', spacing=0.001)
    assert time.perf_counter() - t0 < 5.0
    assert list(bpy.data.objects) == [ico] and ico.visible_get()


@pytest.mark.parametrize("add", ["ico", "monkey", "cube"])
def test_the_mesh_seed_estimate_matches_what_the_core_makes(clean_scene, addon, add):
    {"ico": lambda: bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=3),
     "monkey": bpy.ops.mesh.primitive_monkey_add,
     "cube": bpy.ops.mesh.primitive_cube_add}[add]()
    src = bpy.context.active_object
    v, f = addon.bridge.mesh_arrays(bpy.context, src)
    est = addon.bridge.estimate_mesh_points(addon.bridge.mesh_area(v, f), 0.04)
    obj, sess = growth(addon, "SELECTED", spacing=0.04)
    assert est == pytest.approx(sess.surface.num_points, rel=0.3)


@pytest.mark.parametrize("scale", [(1, 1, 1), (-1, 1, 1), (1, 1, -1), (-1, -1, 1)])
def test_an_open_mesh_grows_along_the_normal_blender_shows(clean_scene, addon, scale):
    # A mirroring scale reverses the winding in world space: a plane with scale x = -1
    # (Blender's normal +Z) grew towards -Z.
    bpy.ops.mesh.primitive_plane_add(size=2.0)
    src = bpy.context.active_object
    src.scale = scale
    bpy.context.view_layer.update()
    shown = src.matrix_world.to_3x3().inverted().transposed() @ src.data.polygons[0].normal
    obj, sess = growth(addon, "SELECTED", spacing=0.1)
    n_world = np.asarray(sess.surface.normals).mean(axis=0) @ np.array(obj.matrix_world)[:3, :3].T
    assert np.sign(n_world[2]) == np.sign(shown.z) != 0
    assert abs(n_world[2]) > 0.9 * np.linalg.norm(n_world)


def test_a_mesh_whose_parts_pass_through_each_other_is_grown_with_a_warning(clean_scene, addon,
                                                                           capfd):
    # Suzanne's eyes cross her head: growth holds the points where they cross, for good.
    bpy.ops.mesh.primitive_monkey_add()
    obj, sess = growth(addon, "SELECTED", spacing=0.1)
    out = capfd.readouterr().out
    assert re.search(r"'Suzanne' passes through itself \([\d,]+ pairs of triangles cross\)", out)
    assert sess.surface.measure(crossings=True).crossing_pairs > 0
    bpy.ops.mesh.primitive_cube_add(size=2.0, location=(5.0, 0.0, 0.0))
    growth(addon, "SELECTED", spacing=0.1)
    assert "passes through itself" not in capfd.readouterr().out


def test_a_non_manifold_mesh_is_refused_in_its_own_coordinates(clean_scene, addon):
    # Three faces on one edge: the message placed vertex 0 at (0, -10, -10), in spacings from
    # the mesh's centre, for the user's (0, 0, 0).
    me = bpy.data.meshes.new("fin")
    me.from_pydata([(0, 0, 0), (0, 0, 1), (1, 0, 0), (-1, 0, 0), (0, 1, 0)], [],
                   [(0, 1, 2), (0, 1, 3), (0, 1, 4)])
    fin = bpy.data.objects.new("Fin", me)
    bpy.context.scene.collection.objects.link(fin)
    fin.location, fin.scale = (5.0, 0.0, 0.0), (2.0, 2.0, 2.0)
    bpy.context.view_layer.objects.active = fin
    bpy.context.view_layer.update()
    with pytest.raises(RuntimeError, match=r"'Fin': the mesh is not manifold: the edge between "
                       r"vertices 0 at \(0, 0, 0\) and 1 at \(0, 0, 1\) is shared by more "
                       r"than two polygons"):
        bpy.ops.velogrow.new_growth(seed='SELECTED', spacing=0.1)
    assert not any(o.velogrow.is_growth for o in bpy.data.objects)


# --- the point budget -------------------------------------------------------------------


def test_step_stops_at_the_point_budget_and_keeps_the_growth(clean_scene, addon, capfd):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    budget = 3 * sess.surface.num_points
    obj.velogrow.max_points = budget
    assert bpy.ops.velogrow.inflate(speed=2.0) == {'FINISHED'}
    assert bpy.ops.velogrow.step(count=100000) == {'FINISHED'}
    s = sess.surface
    assert 0 < s.steps_done < 1000
    assert budget / 2 < s.num_points <= budget
    assert "point budget reached" in capfd.readouterr().out
    # What was grown is stored and streamed.
    assert addon.bridge.stored_state(obj) == s.to_bytes()
    assert len(obj.data.vertices) == s.num_points
    # A raised budget lets it go on.
    steps = s.steps_done
    obj.velogrow.max_points = 2 * budget
    assert bpy.ops.velogrow.step(count=2) == {'FINISHED'}
    assert sess.surface.steps_done == steps + 2


def test_bake_sequence_stops_at_the_point_budget(clean_scene, addon, capfd):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    budget = 3 * sess.surface.num_points
    obj.velogrow.max_points = budget
    bpy.ops.velogrow.inflate(speed=2.0)
    f0 = bpy.context.scene.frame_current
    assert bpy.ops.velogrow.bake_sequence(every=4, count=1000) == {'FINISHED'}
    coll = bpy.data.collections[f"{obj.name} Sequence"]
    frames = len(coll.objects)
    assert 1 < frames < 20
    assert all(len(o.data.vertices) <= budget for o in coll.objects)
    assert bpy.context.scene.frame_end == max(250, f0 + frames - 1)
    assert "point budget reached" in capfd.readouterr().out
    assert addon.bridge.stored_state(obj) == sess.surface.to_bytes()


# --- bad numbers --------------------------------------------------------------------------


@pytest.mark.parametrize("op, kw, pattern", [
    ("inflate", {"speed": -1e30}, "Speed .* too large; use a value between -100 and 100"),
    # Blender 3.4 clamps an infinite float to FLT_MAX, 4.5 keeps it.
    ("inflate", {"speed": float("inf")}, "Speed (must be a finite number|.* too large)"),
    ("inflate", {"speed": float("nan")}, "Speed must be a finite number"),
    ("pull", {"speed": 1.0, "direction": (float("nan"), 0.0, 1.0)}, "Axis must be a finite"),
    ("pull", {"speed": 1.0, "direction": (1e30, 0.0, 1.0)}, "Axis .* too large"),
    ("gravity", {"strength": float("inf")}, "Strength (must be a finite number|.* too large)"),
    ("thorn", {"location": (1.0, 0.0, 0.0), "scale": 1e30}, "Scale .* too large; use a value "
     "at most 100$"),
    ("gaussian", {"location": (float("nan"), 0.0, 0.0)}, "Location must be a finite"),
    ("branch_net", {"location": (1.0, 0.0, 0.0), "radius": float("nan")},
     "Radius must be a positive finite number"),
    ("branch_net", {"location": (1.0, 0.0, 0.0), "speed": float("inf")},
     "Speed (must be a positive finite number|.* too large)"),
    ("branch_net", {"location": (float("nan"), 0.0, 0.0)}, "Location must be a finite"),
])
def test_non_finite_or_absurd_values_are_refused_before_touching_the_session(
        clean_scene, addon, op, kw, pattern):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    bpy.ops.velogrow.inflate(speed=1.0)
    before = sess.surface.to_bytes()
    state = stored(addon, obj)
    with pytest.raises(RuntimeError, match=pattern):
        getattr(bpy.ops.velogrow, op)(**kw)
    assert sess.surface.to_bytes() == before and stored(addon, obj) == state
    assert type(sess.program).__name__ == "FreeGrowth"
    assert bpy.ops.velogrow.step(count=2) == {'FINISHED'}
    assert np.all(np.isfinite(sess.surface.positions))


def test_gravity_and_twist_may_not_start_points_past_the_speed_bound(clean_scene, addon):
    # Speed is the value x the distance from the axis: gravity 100 on a sphere 5 spacings
    # across moved its rim at 500 spacings/s (a step ran for a minute, then failed check()).
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)  # radius 5 spacings
    before = sess.surface.to_bytes()
    with pytest.raises(RuntimeError, match=r"Strength 100 would move .* \(5(\.\d+)? spacings "
                       r"out\) at 5\d\d spacings/s, more than 100; use at most "
                       r"(19\.\d|20(\.\d)?) here$") as e:
        bpy.ops.velogrow.gravity(strength=100.0)
    most = float(str(e.value).split("use at most ")[1].split()[0])
    with pytest.raises(RuntimeError, match=r"Angular Speed \(rad/s\) -50 would move"):
        bpy.ops.velogrow.twist(angular_speed=-50.0)
    assert sess.surface.to_bytes() == before and not addon.native.vg.ops.active(sess.surface)
    assert bpy.ops.velogrow.gravity(strength=most) == {'FINISHED'}  # the value it suggests
    assert bpy.ops.velogrow.twist(angular_speed=15.0) == {'FINISHED'}
    assert len(addon.native.vg.ops.active(sess.surface)) == 2


def test_world_locations_may_be_far_but_not_absurd(clean_scene, addon):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    obj.location = (5e4, 0.0, 0.0)  # a large scene: 50 km out
    bpy.context.view_layer.update()
    assert bpy.ops.velogrow.gaussian(location=(5e4 + 1.0, 0.0, 0.0)) == {'FINISHED'}
    with pytest.raises(RuntimeError, match="Location .* too large"):
        bpy.ops.velogrow.gaussian(location=(1e30, 0.0, 0.0))


def test_a_flattened_growth_object_names_its_scale(clean_scene, addon):
    # Scale 0 on an axis has no inverse: the report was Blender's "Matrix.invert(ed): matrix
    # does not have an inverse".
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    before, scale = sess.surface.to_bytes(), tuple(obj.scale)
    obj.scale = (scale[0], scale[1], 0.0)
    bpy.context.view_layer.update()
    with pytest.raises(RuntimeError, match=r"is flattened \(world scale 0\.2, 0\.2, 0\).*non-zero"):
        bpy.ops.velogrow.gaussian(location=(0.0, 0.0, 1.0))
    with pytest.raises(RuntimeError, match="is flattened"):
        bpy.ops.velogrow.pull(direction_mode='AXIS', direction=(0.0, 0.0, 1.0))
    assert sess.surface.to_bytes() == before
    obj.scale = scale
    bpy.context.view_layer.update()
    assert bpy.ops.velogrow.gaussian(location=(0.0, 0.0, 1.0)) == {'FINISHED'}


def test_speed_colours_survive_huge_and_non_finite_speeds(clean_scene, addon):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    s = sess.surface
    v = np.zeros((s.num_points, 3), dtype=np.float32)
    v[0] = 3e38  # their squares overflow float32 (the core refuses NaN and inf)
    v[1] = -1e30
    v[2] = (2e19, 0.0, 0.0)
    v[3] = (1.0, 0.0, 0.0)
    s.velocities = v
    ramp = addon.bridge.SPEED_RAMP
    for top in (0.0, float("nan"), float("inf"), 2.0):
        obj.velogrow.color_max_speed = top
        col = addon.bridge.display_colors(obj, s)
        assert col.shape == (s.num_points, 4) and np.all(np.isfinite(col))
        np.testing.assert_array_equal(col[4:], np.tile(ramp[0], (s.num_points - 4, 1)))
        if top == 2.0:
            np.testing.assert_array_equal(col[:3], np.tile(ramp[-1], (3, 1)))  # clamped
            np.testing.assert_array_equal(col[3], ramp[127])  # 1 of 2: half way
        else:  # the fastest point is the top
            np.testing.assert_array_equal(col[0], ramp[-1])
    s.velocities = np.zeros_like(v)
    obj.velogrow.color_max_speed = float("nan")
    assert bpy.ops.velogrow.step() == {'FINISHED'}


# --- the stored program -------------------------------------------------------------------


@pytest.mark.parametrize("program", ['[1,2]', '{"kind":"recipe","name":"tomato"}', '"free"',
                                     '{"kind":"recipe","name":"no such model","seed":1}',
                                     '{"kind": ', '{"kind":"vortex"}'])
def test_a_malformed_stored_program_is_reported(clean_scene, addon, program):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    obj[addon.bridge.PROGRAM_KEY] = program
    addon.bridge.close_all()
    with pytest.raises(RuntimeError, match="(?i)stored growth state is unreadable"):
        bpy.ops.velogrow.step()
    with pytest.raises(RuntimeError, match="(?i)stored growth state is unreadable"):
        bpy.ops.velogrow.inflate()
    assert obj[addon.bridge.PROGRAM_KEY] == program



def test_a_branch_net_stored_with_a_nan_is_left_out_when_the_nets_continue(clean_scene, addon):
    import json
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    assert bpy.ops.velogrow.branch_net(location=(1.0, 0.0, 0.0)) == {'FINISHED'}
    prog = json.loads(obj[addon.bridge.PROGRAM_KEY])
    bad = dict(prog["branches"][0], k=1, radius=float("nan"))  # as older versions stored it
    prog["branches"].append(bad)
    obj[addon.bridge.PROGRAM_KEY] = json.dumps(prog)
    addon.bridge.close_all()
    sess = addon.bridge.session_for(obj)  # continues the nets it stores
    assert [b.k for b in sess.program.branches] == [0]
    assert addon.operators_shape.restore_branches(obj, sess, obj[addon.bridge.PROGRAM_KEY]) == 0
    assert bpy.ops.velogrow.step(count=3) == {'FINISHED'}
    assert np.all(np.isfinite(sess.surface.positions))


@pytest.mark.parametrize("how", ["re-enabled", "copied"])
def test_branch_nets_go_on_in_a_session_made_again_or_a_copy(clean_scene, addon, how):
    # Only undo and file loads restored them: after the add-on was disabled and enabled, or
    # in a Shift-D copy, the growth went on without its nets and the next save dropped them.
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    assert bpy.ops.velogrow.branch_net(location=(1.0, 0.0, 0.0)) == {'FINISHED'}
    assert bpy.ops.velogrow.step(count=3) == {'FINISHED'}
    if how == "re-enabled":
        addon.bridge.save_all()  # what disabling does, then the sessions close
        addon.bridge.close_all()
        target = obj
    else:
        assert bpy.ops.object.duplicate() == {'FINISHED'}
        target = bpy.context.active_object
        bpy.context.view_layer.update()
        assert target is not obj
    again = addon.bridge.session_for(target)
    assert type(again.program).__name__ == "BranchGrowth"
    assert [b.k for b in again.program.branches] == [0]
    bpy.context.view_layer.objects.active = target
    assert bpy.ops.velogrow.step(count=2) == {'FINISHED'}
    assert '"branches"' in target[addon.bridge.PROGRAM_KEY]


# --- Edit Mode ----------------------------------------------------------------------------


def test_operators_in_edit_mode_switch_to_object_mode_and_use_its_selection(clean_scene,
                                                                           addon):
    import bmesh
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    s = sess.surface
    assert bpy.ops.object.mode_set(mode='EDIT') == {'FINISHED'}
    bm = bmesh.from_edit_mesh(obj.data)
    upper = np.array([v.co.z > 0.0 for v in bm.verts])  # selected in Edit Mode
    for v, up in zip(bm.verts, upper):
        v.select_set(bool(up))
    bmesh.update_edit_mesh(obj.data)
    assert bpy.ops.velogrow.inflate(speed=1.0, limit='SELECTION') == {'FINISHED'}
    assert obj.mode == 'OBJECT'
    np.testing.assert_array_equal(np.linalg.norm(sess.surface.velocities, axis=1) > 0, upper)
    assert addon.bridge.stored_state(obj) == sess.surface.to_bytes()
    for op, kw in ((bpy.ops.velogrow.step, {"count": 2}),
                   (bpy.ops.velogrow.gravity, {"strength": 0.1}),
                   (bpy.ops.velogrow.bake_sequence, {"every": 1, "count": 2})):
        bpy.context.view_layer.objects.active = obj
        assert bpy.ops.object.mode_set(mode='EDIT') == {'FINISHED'}
        t = sess.surface.time
        assert op(**kw) == {'FINISHED'}
        assert obj.mode == 'OBJECT'
        s = sess.surface
        assert addon.bridge.stored_state(obj) == s.to_bytes()  # stored what the session did
        np.testing.assert_array_equal(addon.bridge.streamed_positions(obj), s.positions)
    assert s.time > t


def test_growing_from_a_mesh_in_edit_mode_takes_its_edits_and_leaves_edit_mode(clean_scene,
                                                                             addon):
    # The growth took the edits but left the hidden source in Edit Mode.
    bpy.ops.mesh.primitive_cube_add(size=2.0)
    cube = bpy.context.active_object
    assert bpy.ops.object.mode_set(mode='EDIT') == {'FINISHED'}
    bpy.ops.mesh.select_all(action='SELECT')
    bpy.ops.transform.resize(value=(3.0, 3.0, 3.0))  # now 6 across, in Edit Mode only
    obj, sess = growth(addon, "SELECTED", spacing=0.25)
    assert cube.mode == 'OBJECT' and obj.mode == 'OBJECT' and bpy.context.mode == 'OBJECT'
    assert cube.hide_get() and bpy.context.active_object == obj
    extent = np.ptp(world_positions(obj), axis=0)
    np.testing.assert_allclose(extent, 6.0, rtol=0.05)


def test_stream_refuses_an_edit_mode_mesh_without_touching_it(clean_scene, addon):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    n = len(obj.data.vertices)
    bpy.ops.object.mode_set(mode='EDIT')
    with pytest.raises(addon.session.SessionError, match="Edit Mode"):
        addon.bridge.stream(obj, sess)
    bpy.ops.object.mode_set(mode='OBJECT')
    assert len(obj.data.vertices) == n



def test_an_operator_failing_half_way_leaves_the_session_as_it_was(clean_scene, addon,
                                                                    monkeypatch):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    bpy.ops.velogrow.inflate(speed=1.0)
    before, state = sess.surface.to_bytes(), stored(addon, obj)
    real = addon.bridge.stream
    calls = []

    def failing_stream(o, ss, surface=None):
        calls.append(o.name)
        if len(calls) == 1:
            raise addon.session.SessionError("the mesh could not be written (test)")
        return real(o, ss, surface)

    monkeypatch.setattr(addon.bridge, "stream", failing_stream)
    with pytest.raises(RuntimeError, match="could not be written"):
        bpy.ops.velogrow.pull(speed=2.0, direction=(1.0, 0.0, 0.0))
    assert sess.surface.to_bytes() == before and stored(addon, obj) == state
    monkeypatch.setattr(addon.bridge, "stream", real)
    assert bpy.ops.velogrow.step() == {'FINISHED'}
    assert addon.bridge.stored_state(obj) == sess.surface.to_bytes()


# --- the add-on's life cycle -------------------------------------------------------------


def test_disabling_the_add_on_stores_the_growth_of_every_session(clean_scene, addon):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    bpy.ops.velogrow.inflate(speed=1.0)
    sess.step(3)  # grown but not yet stored, as during a run
    obj.velogrow.running = True
    grown = sess.surface.to_bytes()
    name, module = obj.name, addon.__name__
    assert addon.bridge.stored_state(obj) != grown
    try:
        bpy.ops.preferences.addon_disable(module=module)
        assert not addon.bridge._sessions
    finally:
        bpy.ops.preferences.addon_enable(module=module)
    obj = bpy.data.objects[name]
    assert not obj.velogrow.running
    assert addon.bridge.stored_state(obj) == grown
    assert addon.bridge.session_for(obj).surface.to_bytes() == grown


def test_register_and_unregister_are_idempotent(clean_scene, addon):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    name, module = obj.name, addon.__name__
    m = sys.modules[module]
    try:
        m.unregister()
        m.unregister()  # Blender unregisters again when re-enabling a module it thinks enabled
    finally:
        assert bpy.ops.preferences.addon_enable(module=module) == {'FINISHED'}
    assert hasattr(bpy.ops.velogrow, "thorn") and hasattr(bpy.types.Object, "velogrow")
    m.register()  # twice: replaces the first
    tools = [t for t in m.tools.TOOLS if hasattr(t, "_bl_tool")]
    assert len(tools) == len(m.tools.TOOLS)
    for hname in ("load_pre", "save_pre", "undo_post", "depsgraph_update_post"):
        ours = [h.__name__ for h in getattr(bpy.app.handlers, hname)
                if getattr(h, "__module__", "").startswith(module)]
        assert ours and len(ours) == len(set(ours)), (hname, ours)
    bpy.context.view_layer.objects.active = bpy.data.objects[name]
    assert bpy.ops.velogrow.step() == {'FINISHED'}


def test_the_session_of_a_deleted_object_is_closed(clean_scene, addon):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    keep, _ = growth(addon, "DISC", size=2.0, spacing=0.2)
    uid = obj.velogrow.uid
    assert uid in addon.bridge._sessions
    bpy.data.objects.remove(obj)
    bpy.context.view_layer.update()  # a depsgraph update follows a deletion
    assert uid not in addon.bridge._sessions
    assert keep.velogrow.uid in addon.bridge._sessions
    # Also without an update: when another session opens.
    obj2, _ = growth(addon, "PLANE", size=2.0, spacing=0.2)
    uid2 = obj2.velogrow.uid
    bpy.data.objects.remove(obj2)
    addon.bridge._sessions.pop(keep.velogrow.uid).close()
    addon.bridge.session_for(keep)
    assert uid2 not in addon.bridge._sessions


# --- linked duplicates --------------------------------------------------------------------


def test_a_linked_duplicate_gets_its_own_mesh_when_operated(clean_scene, addon, capfd):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    bpy.ops.velogrow.inflate(speed=1.0)
    assert bpy.ops.object.duplicate(linked=True) == {'FINISHED'}
    dup = bpy.context.active_object
    assert dup is not obj and dup.data == obj.data
    assert bpy.ops.velogrow.step(count=3) == {'FINISHED'}
    assert dup.data != obj.data
    assert "shared its mesh with" in capfd.readouterr().out
    dsess = addon.bridge.session_for(dup)
    assert dsess is not sess and dup.velogrow.uid != obj.velogrow.uid
    np.testing.assert_array_equal(addon.bridge.streamed_positions(dup), dsess.surface.positions)
    # The original's mesh still shows the original's surface.
    np.testing.assert_array_equal(addon.bridge.streamed_positions(obj), sess.surface.positions)
    assert sess.surface.steps_done == 0 and dsess.surface.steps_done == 3


def test_a_copy_keeps_its_own_growth_and_display(clean_scene, addon, tmp_path):
    # Shift-D copied the uid: a save wrote the original's live growth into the copy. The copy
    # also shared the points node group, so its point radius changed the original's.
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    bpy.ops.velogrow.inflate(speed=1.0)
    assert bpy.ops.velogrow.step(count=2) == {'FINISHED'}
    shown = sess.surface.to_bytes()
    obj.velogrow.running = True  # as in a modal Grow run
    assert bpy.ops.object.duplicate() == {'FINISHED'}
    dup = bpy.context.active_object
    bpy.context.view_layer.update()
    obj.velogrow.running = False
    assert dup is not obj and dup.velogrow.uid != obj.velogrow.uid
    assert not dup.velogrow.running  # the run goes on with the original only
    assert addon.bridge.stored_state(dup) == shown
    br = addon.bridge
    assert br.points_group(dup) != br.points_group(obj)
    dup.velogrow.point_radius = 1.5
    radius = br._node(br.points_group(obj), "Mesh to Points", 'MESH_TO_POINTS').inputs["Radius"]
    assert radius.default_value == pytest.approx(obj.velogrow.point_radius)
    bpy.context.view_layer.objects.active = obj
    assert bpy.ops.velogrow.step(count=10) == {'FINISHED'}
    assert bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "copy.blend"), copy=True) == {
        'FINISHED'}
    assert addon.bridge.stored_state(dup) == shown  # untouched by the original's steps
    assert addon.bridge.session_for(dup).surface.to_bytes() == shown
    assert addon.bridge.stored_state(obj) == sess.surface.to_bytes() != shown


@pytest.mark.parametrize("apply", ["scale", "all", "origin"])
def test_apply_transform_or_set_origin_does_not_make_the_growth_jump(clean_scene, addon, apply):
    # Ctrl-A Scale moved the 0.2 scale (the spacing) into the mesh; the next stream wrote the
    # surface's spacing units back with scale 1: the growth came out 5x larger.
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    obj.location = (1.0, 2.0, 3.0)
    obj.rotation_euler = (0.3, 0.0, 0.5)
    bpy.ops.velogrow.inflate(speed=1.0)
    bpy.context.view_layer.update()
    obj.location.x += 1.0  # moved since the last stream: the move is the user's to keep
    obj.rotation_euler.z += 0.4
    bpy.context.view_layer.update()
    before = world_positions(obj)
    matrix = obj.matrix_world.copy()
    for o in bpy.context.selected_objects:
        o.select_set(False)
    obj.select_set(True)
    if apply == "origin":
        bpy.context.scene.cursor.location = (4.0, 0.0, 0.0)
        assert bpy.ops.object.origin_set(type='ORIGIN_CURSOR') == {'FINISHED'}
    else:
        assert bpy.ops.object.transform_apply(location=apply == "all", rotation=apply == "all",
                                              scale=True) == {'FINISHED'}
    bpy.context.view_layer.update()
    assert "Apply Transform and Set Origin were undone" in obj.velogrow.status
    assert np.allclose(np.array(obj.matrix_world), np.array(matrix), atol=1e-6)
    np.testing.assert_allclose(world_positions(obj), before, atol=1e-5)
    assert bpy.ops.velogrow.step(count=1) == {'FINISHED'}
    after = world_positions(obj)
    assert np.abs(after - np.array(matrix.translation)).max() < 1.3 * np.abs(
        before - np.array(matrix.translation)).max()  # grew by a step, did not jump


def test_a_pasted_copy_of_an_older_growth_keeps_it(clean_scene, addon, tmp_path):
    # Ctrl-C, grow on, Ctrl-V: the paste was given the original's current growth, not the one
    # copied (a paste from another version of the file lost that version's growth).
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    bpy.ops.velogrow.inflate(speed=1.0)
    copied = sess.surface.to_bytes()
    path = str(tmp_path / "clipboard.blend")
    bpy.data.libraries.write(path, {obj})  # what Ctrl-C writes
    assert bpy.ops.velogrow.step(count=4) == {'FINISHED'}
    with bpy.data.libraries.load(path) as (src, dst):  # what Ctrl-V reads
        dst.objects = list(src.objects)
    pasted = dst.objects[0]
    bpy.context.scene.collection.objects.link(pasted)
    bpy.context.view_layer.update()
    assert pasted.velogrow.uid != obj.velogrow.uid
    assert addon.bridge.stored_state(pasted) == copied
    assert addon.bridge.session_for(pasted).surface.to_bytes() == copied
    assert sess.surface.steps_done == 4 and addon.bridge.session_for(obj) is sess


def test_a_run_stops_at_its_stop_time_whatever_its_steps_per_tick(clean_scene, addon):
    # Each batch took the full Steps per Tick: a stop at 0.55 s ended at 2.0 s with 20.
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    bpy.ops.velogrow.inflate(speed=1.0)
    obj.velogrow.steps_per_tick, obj.velogrow.stop_time = 20, 0.55
    tick = addon.tick
    tick.begin_run(obj)
    rep = tick.tick(obj, wait=True)
    while rep.state != 'STOPPED':
        rep = tick.tick(obj, wait=True)
    tick.end_run(obj)
    assert sess.surface.time == pytest.approx(0.6, abs=1e-6)
    assert "stop time 0.55 s reached" in rep.message


def test_undo_leaves_no_run_flag_without_a_run(clean_scene, addon):
    # An undo step taken during a run held running = True: the panel said Pause with nothing
    # running, and the first press of Grow only cleared it.
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    obj.velogrow.running = True  # as an undo step stored during a run brings it back
    addon.handlers._undo_post()
    assert not obj.velogrow.running


def test_bake_sequence_during_a_run_waits_and_shows_its_first_frame(clean_scene, addon):
    # It was refused with "the growth is stepping" and left an empty collection; after a bake,
    # no frame's mesh showed at the current frame until the frame changed.
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    bpy.ops.velogrow.inflate(speed=1.0)
    sess.start(30)
    assert sess.busy
    assert bpy.ops.velogrow.bake_sequence(every=2, count=3) == {'FINISHED'}
    assert sess.surface.steps_done == 34
    objs = sorted(bpy.data.collections[f"{obj.name} Sequence"].objects, key=lambda o: o.name)
    assert [not o.hide_viewport for o in objs] == [True, False, False]
    assert [not o.hide_render for o in objs] == [True, False, False]


def test_a_save_while_a_batch_is_in_flight_stores_what_it_shows(clean_scene, addon, tmp_path):
    # The save skipped a busy session, and a running Grow is busy almost always: the file held
    # the growth from the start of the run.
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    bpy.ops.velogrow.inflate(speed=1.0)
    tick = addon.tick
    tick.begin_run(obj)
    sess.start(60)
    assert sess.busy
    assert bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "run.blend"), copy=True) == {
        'FINISHED'}
    assert not sess.busy
    stored_surface = addon.native.vg.Surface.from_bytes(addon.bridge.stored_state(obj))
    assert stored_surface.steps_done == 60 == sess.surface.steps_done
    assert len(obj.data.vertices) == sess.surface.num_points  # the batch was streamed
    assert tick.end_run(obj)[1] == 60  # and counted in the run


def test_a_single_step_that_would_pass_the_budget_is_refused_before_it_runs(clean_scene, addon,
                                                                           capfd):
    # At speed 100 one step carries the sphere 10 spacings (2 m) out: about 9
    # times its area. The core refuses it before it starts. The add-on's own
    # copy-and-undo, kept only above half the budget, let this step grow 642
    # points to 5,429 past a budget of 3,210.
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    budget = 5 * sess.surface.num_points
    obj.velogrow.max_points = budget
    assert bpy.ops.velogrow.inflate(speed=100.0) == {'FINISHED'}
    before = sess.surface.to_bytes()
    assert bpy.ops.velogrow.step(count=1) == {'FINISHED'}
    assert "the next step alone would grow the surface" in capfd.readouterr().out
    assert sess.surface.steps_done == 0
    assert sess.surface.to_bytes() == before
    assert addon.bridge.stored_state(obj) == before


def test_stop_undoes_a_long_step_under_way(clean_scene, addon):
    # A step of many substeps runs on a kept copy; Stop (the session's stop
    # event, set by Esc and the Stop button) undoes it instead of waiting.
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    assert bpy.ops.velogrow.inflate(speed=100.0) == {'FINISHED'}
    s = sess.surface
    assert s.copy().step().substeps >= 8
    before = s.to_bytes()

    class StopAfter:  # is_set() turns true at its third call: after the first substep
        calls = 0

        def is_set(self):
            self.calls += 1
            return self.calls >= 3

    stop = StopAfter()
    assert sess.program.advance(1, None, stop, addon.native.vg.MAX_POINTS) == 0
    assert stop.calls == 3
    assert sess.surface.to_bytes() == before


# --- growths from other files, renames, Join and Separate ---------------------------------


@pytest.mark.parametrize("how", ["link", "override"])
def test_a_growth_from_another_file_is_refused_but_bakes(clean_scene, addon, tmp_path, how):
    # Growing a linked or overridden growth looked fine until the file was saved and reopened:
    # Blender keeps no change to linked data, and the stored growth cannot be overridden, so
    # it was back at the library's state, with no word said.
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    bpy.ops.velogrow.inflate(speed=1.0)
    assert bpy.ops.velogrow.step(count=2) == {'FINISHED'}
    path = str(tmp_path / "props.blend")
    bpy.data.libraries.write(path, {obj})
    name, state = obj.name, addon.bridge.stored_state(obj)
    bpy.data.objects.remove(obj)
    addon.bridge.close_all()
    with bpy.data.libraries.load(path, link=True) as (src, dst):
        dst.objects = [name]
    linked = dst.objects[0]
    bpy.context.scene.collection.objects.link(linked)
    target = linked if how == "link" else linked.override_create(remap_local_usages=True)
    bpy.context.view_layer.objects.active = target
    words = "is linked from" if how == "link" else "is a library override"
    for op, kw in ((bpy.ops.velogrow.step, {"count": 1}),
                   (bpy.ops.velogrow.thorn, {"location": (0.0, 0.0, 1.0)}),
                   (bpy.ops.velogrow.grow, {}),
                   (bpy.ops.velogrow.bake_sequence, {"every": 1, "count": 2})):
        with pytest.raises(RuntimeError, match=rf"{words}.*Make Local"):
            op(**kw)
    assert addon.bridge.stored_state(target) == state
    assert bpy.ops.velogrow.bake(name="from library") == {'FINISHED'}
    assert len(bpy.data.objects["from library"].data.polygons) > 100


def test_a_growing_object_renamed_and_its_name_given_to_another_keeps_its_session(
        clean_scene, addon):
    # The other object taking the old name made the growing one look like a copy: it got a new
    # session from the state stored when the run began, and the run's growth was lost.
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    bpy.ops.velogrow.inflate(speed=1.0)
    tick = addon.tick
    tick.begin_run(obj)
    tick.tick(obj, wait=True)
    grown = sess.surface.steps_done
    assert grown > 0 and addon.bridge.session_for(obj) is sess
    uid, old = obj.velogrow.uid, obj.name
    other = bpy.data.objects.new("other", bpy.data.meshes.new("other"))
    bpy.context.scene.collection.objects.link(other)
    obj.name = f"{old} old"
    other.name = old
    assert other.name == old
    assert addon.bridge.session_for(obj) is sess
    assert obj.velogrow.uid == uid and sess.surface.steps_done == grown
    tick.end_run(obj)


def test_a_joined_mesh_is_reported_before_the_growth_replaces_it(clean_scene, addon):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    n = sess.surface.num_points
    bpy.ops.mesh.primitive_cube_add(location=(5.0, 0.0, 0.0))
    cube = bpy.context.active_object.name
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    assert bpy.ops.object.join() == {'FINISHED'}
    assert cube not in bpy.data.objects and len(obj.data.vertices) == n + 8
    warnings = []
    op = type("Op", (), {"report": lambda self, kind, text: warnings.append((kind, text))})()
    addon.operators_growth.prepare_growth(bpy.context, obj, op)
    assert warnings and warnings[0][0] == {'WARNING'}
    assert f"has {n + 8:,} vertices but its growth {n:,} points" in warnings[0][1]
    assert "Ctrl-Z" in warnings[0][1]
    assert len(obj.data.vertices) == n + 8  # nothing replaced yet: undo can still take it
    addon.bridge.stream(obj, sess)
    assert len(obj.data.vertices) == n
    warnings.clear()
    addon.operators_growth.prepare_growth(bpy.context, obj, op)
    assert warnings == []


def test_a_part_separated_from_a_growth_is_a_plain_mesh(clean_scene, addon):
    # It carried the whole growth: its first step replaced the part with a copy of all of it.
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    addon.bridge.stream(obj, sess)
    n = len(obj.data.vertices)
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.mesh.select_all(action='DESELECT')
    bpy.ops.object.mode_set(mode='OBJECT')
    z = np.empty(n * 3, dtype=np.float32)
    obj.data.vertices.foreach_get("co", z)
    top = z.reshape(-1, 3)[:, 2] > 0.5 * z.reshape(-1, 3)[:, 2].max()
    obj.data.vertices.foreach_set("select", top)
    bpy.ops.object.mode_set(mode='EDIT')
    assert bpy.ops.mesh.separate(type='SELECTED') == {'FINISHED'}
    bpy.ops.object.mode_set(mode='OBJECT')
    bpy.context.view_layer.update()
    part = next(o for o in bpy.data.objects if o is not obj)
    assert len(part.data.vertices) == int(top.sum())
    assert not addon.bridge.is_growth(part)
    assert addon.bridge.STATE_KEY not in part and part.velogrow.uid == ""
    assert addon.bridge.session_for(obj) is sess
    assert bpy.ops.velogrow.step(count=1) == {'FINISHED'}
    assert len(part.data.vertices) == int(top.sum())  # still the part
    assert len(obj.data.vertices) == sess.surface.num_points  # the growth is whole again
