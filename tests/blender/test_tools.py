"""The viewport tools, headless: the workspace tools are registered, the pick
finds the point under a ray, every tool's operator applied at an explicit
location on a growing surface shapes it there, and each click is one undo
step (also while a batch is in flight)."""

import math

import bpy
import numpy as np
import pytest
from mathutils import Vector

from conftest import growth, world_positions

KINDS = ('THORN', 'CRATER', 'GAUSSIAN', 'CRACK', 'BRANCH')


def angle_to(w, direction):
    """Angle (radians) between each point's direction from the origin and ``direction``."""
    d = np.asarray(direction, dtype=np.float64)
    d = d / np.linalg.norm(d)
    r = np.linalg.norm(w, axis=1)
    return np.arccos(np.clip((w @ d) / np.maximum(r, 1e-12), -1.0, 1.0))


def growing_sphere(addon, spacing=0.1):
    """A 2 m sphere (10 spacings radius) inflating slowly for a few ticks."""
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=spacing)
    assert bpy.ops.velogrow.inflate(speed=0.2) == {'FINISHED'}
    obj.velogrow.steps_per_tick = 5
    addon.tick.tick(obj, wait=True)
    return obj, bridge_session(addon, obj)


def bridge_session(addon, obj):
    return addon.bridge.session_for(obj)


def ticks(addon, obj, n):
    for _ in range(n):
        addon.tick.tick(obj, wait=True)


def surface_bytes(addon, obj):
    return addon.bridge.session_for(obj).surface.to_bytes()


# --- registration -------------------------------------------------------------------------


def test_every_tool_is_in_the_object_mode_toolbar(addon):
    from bl_ui.space_toolsystem_common import ToolSelectPanelHelper
    cls = ToolSelectPanelHelper._tool_class_from_space_type('VIEW_3D')
    ids = set()
    for item in cls._tools['OBJECT']:
        group = (item,) if hasattr(item, "idname") else (item or ())
        for t in group if isinstance(group, tuple) else ():
            if hasattr(t, "idname"):
                ids.add(t.idname)
    want = {f"velogrow.tool_{k.lower()}" for k in KINDS}
    assert want <= ids
    st = bpy.context.scene.velogrow_tools
    assert st.thorn_radius > 0 and st.thorn_trend == 'NORMAL'


def test_tool_settings_are_remembered_in_the_file(clean_scene, addon, tmp_path):
    st = bpy.context.scene.velogrow_tools
    st.thorn_radius, st.crater_peaks = 3.5, 9
    path = str(tmp_path / "tools.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    st.thorn_radius = 6.0
    bpy.ops.wm.open_mainfile(filepath=path)
    st = bpy.context.scene.velogrow_tools
    assert st.thorn_radius == pytest.approx(3.5) and st.crater_peaks == 9


# --- picking ----------------------------------------------------------------------------


def test_the_pick_takes_the_front_point_under_the_ray(addon):
    rng = np.random.default_rng(1)
    p = rng.normal(size=(5000, 3))
    p = 10.0 * p / np.linalg.norm(p, axis=1, keepdims=True)  # a sphere of radius 10
    i = addon.tools.nearest_on_ray(p, (0.0, 0.0, 50.0), (0.0, 0.0, -1.0), 1.0)
    assert p[i, 2] > 9.5  # the near (top) side, not the far one
    assert np.hypot(p[i, 0], p[i, 1]) < 1.0
    assert addon.tools.nearest_on_ray(p, (30.0, 0.0, 50.0), (0.0, 0.0, -1.0), 1.0) is None
    assert addon.tools.nearest_on_ray(p[:0], (0.0, 0.0, 50.0), (0.0, 0.0, -1.0), 1.0) is None
    n = addon.tools.surface_normal(p, i, np.array([0.0, 0.0, -1.0]))
    assert n[2] > 0.95  # outward, facing the ray's origin


def test_a_ray_hits_the_streamed_points_of_a_scaled_object(clean_scene, addon):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.1)
    obj.location = (3.0, 0.0, 0.0)
    bpy.context.view_layer.update()
    tools = addon.tools
    hit = tools.ray_hit(bpy.context, Vector((3.0, -10.0, 0.2)), Vector((0.0, 1.0, 0.0)))
    assert hit is not None and hit.obj == obj
    assert (hit.world - Vector((3.0, -1.0, 0.2))).length < 0.15
    assert hit.normal.dot(Vector((0.0, -1.0, 0.0))) > 0.9
    assert tools.ray_hit(bpy.context, Vector((0.0, -10.0, 3.0)), Vector((0.0, 1.0, 0.0))) is None


def test_a_ray_stops_at_an_object_in_front_of_the_growth(clean_scene, addon):
    # Only growth objects were looked at: a click on a cube in front put a thorn on the
    # sphere hidden behind it.
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.1)
    tools = addon.tools
    ray = (Vector((0.0, -10.0, 0.2)), Vector((0.0, 1.0, 0.0)))
    assert tools.ray_hit(bpy.context, *ray) is not None
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0.0, -4.0, 0.0))
    cube = bpy.context.active_object
    bpy.context.view_layer.update()
    assert tools.nearest_other_hit(bpy.context, *ray) == pytest.approx(5.5, abs=1e-4)
    assert tools.ray_hit(bpy.context, *ray) is None
    cube.hide_set(True)  # hidden (as a mesh grown from is): looked through
    bpy.context.view_layer.update()
    assert tools.ray_hit(bpy.context, *ray).obj == obj
    cube.hide_set(False)
    cube.location = (0.0, 4.0, 0.0)  # behind the growth
    bpy.context.view_layer.update()
    assert tools.ray_hit(bpy.context, *ray).obj == obj


# --- every tool shapes the surface where it is applied -----------------------------------


@pytest.mark.parametrize("kind", KINDS)
def test_each_tool_shapes_the_surface_at_its_location(clean_scene, addon, kind):
    obj, sess = growing_sphere(addon)
    tools = addon.tools
    st = bpy.context.scene.velogrow_tools
    st.branch_out_steps, st.branch_up_steps = 15, 10
    here = Vector((0.6, -0.64, 0.48)).normalized()  # on the sphere, not on an axis
    before = world_positions(obj)
    r0 = float(np.median(np.linalg.norm(before, axis=1)))
    assert tools.apply_kind(bpy.context, kind, here * r0, undo=False) == {'FINISHED'}
    ticks(addon, obj, 8)  # 40 steps of 0.1 s
    w = world_positions(obj)
    r = np.linalg.norm(w, axis=1)
    a = angle_to(w, here)
    rad = tools.radius_of(st, kind) * 0.1  # the tool radius in metres
    near = a * r0 < 0.5 * rad
    far = a > math.pi / 2  # the other side
    base = float(np.median(r[far]))
    assert near.any() and far.any()
    if kind == 'THORN':
        assert r[near].max() > base + 0.25  # a spike out of the surface
        assert r[far].max() < base + 0.05
    elif kind == 'BRANCH':
        assert r[a * r0 < 2 * rad].max() > base + 0.25  # the branch grew out
        assert r[far].max() < base + 0.05
    elif kind == 'GAUSSIAN':
        assert r[a * r0 < 0.2 * rad].mean() > base + 0.15  # a bump
    elif kind == 'CRATER':
        centre = a * r0 < 0.25 * rad
        ring = (a * r0 > 0.8 * rad) & (a * r0 < 1.6 * rad)
        assert r[centre].mean() < base - 0.05  # a depression...
        assert r[ring].max() > r[centre].mean() + 0.1  # ...inside a ring of peaks
    elif kind == 'CRACK':
        assert r[a * r0 < rad].min() < base - 0.1  # the crack sinks
    sess.surface.check()


def test_a_dent_is_a_negative_gaussian(clean_scene, addon):
    obj, sess = growing_sphere(addon)
    st = bpy.context.scene.velogrow_tools
    st.gaussian_scale = -1.0
    here = Vector((0.0, 0.0, 1.0))
    r0 = float(np.median(np.linalg.norm(world_positions(obj), axis=1)))
    assert addon.tools.apply_kind(bpy.context, 'GAUSSIAN', here * r0, undo=False) == {'FINISHED'}
    ticks(addon, obj, 6)
    w = world_positions(obj)
    r, a = np.linalg.norm(w, axis=1), angle_to(w, here)
    assert r[a * r0 < 0.15].mean() < float(np.median(r[a > math.pi / 2])) - 0.1


def test_a_thorn_can_follow_a_drag_direction(clean_scene, addon):
    obj, sess = growing_sphere(addon)
    here = Vector((1.0, 0.0, 0.0))
    r0 = float(np.median(np.linalg.norm(world_positions(obj), axis=1)))
    trend = Vector((1.0, 0.0, 1.0)).normalized()  # tilted 45 degrees up
    assert addon.tools.apply_kind(bpy.context, 'THORN', here * r0, trend=trend,
                                  undo=False) == {'FINISHED'}
    ticks(addon, obj, 8)
    w = world_positions(obj)
    base = np.asarray(here * r0)
    near = np.linalg.norm(w - base, axis=1) < 1.0
    r = np.linalg.norm(w, axis=1)
    body = near & (r > float(np.median(r)) + 0.1)  # the thorn, standing out
    assert body.sum() > 10
    c = w[body].mean(axis=0) - base
    tip = w[near][np.argmax(r[near])] - base
    # It leans from the normal (+x) towards the drag (a normal thorn has z ~ 0;
    # the thorn bends towards its trend as it grows: about 15 degrees by now).
    assert c[2] > 0.15 * np.linalg.norm(c) and tip[2] > 0.15 * np.linalg.norm(tip)


def test_craters_get_a_new_seed_per_click(clean_scene, addon):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.1)
    st = bpy.context.scene.velogrow_tools
    seed = st.crater_seed
    addon.tools.apply_kind(bpy.context, 'CRATER', (0.0, 0.0, 1.0), undo=False)
    assert st.crater_seed == seed + 1


def test_a_click_without_a_growth_object_is_reported(clean_scene, addon):
    growth(addon, "SPHERE", size=2.0, spacing=0.1)
    with pytest.raises(RuntimeError, match="(?i)growth object"):
        bpy.ops.object.select_all(action='DESELECT')
        bpy.context.view_layer.objects.active = None
        addon.tools.apply_kind(bpy.context, 'THORN', (0.0, 0.0, 1.0), undo=False)


def test_branch_nets_need_free_growth(clean_scene, addon):
    assert bpy.ops.velogrow.new_recipe(recipe="tomato", seed=1) == {'FINISHED'}
    with pytest.raises(RuntimeError, match="(?i)free growth"):
        bpy.ops.velogrow.branch_net(location=bpy.context.active_object.location)


# --- undo -------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", KINDS)
def test_a_click_is_one_undo_step(clean_scene, addon, kind):
    obj, sess = growing_sphere(addon)
    name = obj.name
    bpy.ops.velogrow.step(count=2)  # stores the grown state
    bpy.ops.ed.undo_push(message="before the click")
    pre = surface_bytes(addon, obj)
    assert addon.tools.apply_kind(bpy.context, kind, (0.0, 0.0, 1.0)) == {'FINISHED'}
    assert surface_bytes(addon, obj) != pre or kind == 'BRANCH'
    after = addon.bridge.stored_state(obj)
    assert bpy.ops.ed.undo() == {'FINISHED'}
    obj = bpy.data.objects[name]
    assert surface_bytes(addon, obj) == pre
    assert bpy.ops.ed.redo() == {'FINISHED'}
    obj = bpy.data.objects[name]
    assert addon.bridge.stored_state(obj) == after
    if kind == 'THORN':  # the thorn keeps growing after the round trip
        s = addon.bridge.session_for(obj).surface
        assert any(n.startswith("thorn") for n in addon.native.vg.ops.active(s))


def test_undo_of_a_click_during_a_run_keeps_the_growth_before_it(clean_scene, addon):
    import time
    import types
    obj, sess = growing_sphere(addon)
    name = obj.name
    bpy.ops.ed.undo_push(message="start")
    # As the modal Grow operator sets them: the flag, and its run (undo clears a flag without
    # a live run).
    obj.velogrow.running = True
    runs = addon.operators_growth._modal_runs
    runs[obj.velogrow.uid] = types.SimpleNamespace(seen=time.perf_counter(), kind="GROW",
                                                   end=lambda: None)
    try:
        ticks(addon, obj, 3)  # grown, not stored: the run has not stopped
        pre = surface_bytes(addon, obj)
        assert addon.tools.apply_kind(bpy.context, 'THORN', (0.0, 0.0, 1.0)) == {'FINISHED'}
        assert bpy.ops.ed.undo() == {'FINISHED'}
        obj = bpy.data.objects[name]
        assert surface_bytes(addon, obj) == pre  # the surface as it was clicked
        assert obj.velogrow.running
        ticks(addon, obj, 2)  # and the run goes on
        addon.bridge.session_for(obj).surface.check()
    finally:
        runs.clear()


def test_undo_while_a_batch_is_in_flight_does_not_corrupt(clean_scene, addon):
    obj, sess = growing_sphere(addon)
    name = obj.name
    bpy.ops.ed.undo_push(message="start")
    addon.tools.apply_kind(bpy.context, 'THORN', (0.0, 0.0, 1.0))
    stored = addon.bridge.stored_state(obj)
    sess = addon.bridge.session_for(obj)
    sess.start(20)  # the worker is stepping while Ctrl-Z arrives
    assert bpy.ops.ed.undo() == {'FINISHED'}
    obj = bpy.data.objects[name]
    assert addon.bridge.stored_state(obj) != stored
    s = addon.bridge.session_for(obj).surface
    s.check()
    ticks(addon, obj, 2)
    addon.bridge.session_for(obj).surface.check()
    np.testing.assert_array_equal(addon.bridge.streamed_positions(obj),
                                  addon.bridge.session_for(obj).surface.positions)


def test_branch_nets_continue_after_an_unrelated_undo(clean_scene, addon):
    obj, sess = growing_sphere(addon)
    name = obj.name
    st = bpy.context.scene.velogrow_tools
    st.branch_out_steps, st.branch_up_steps = 20, 10
    here = Vector((0.0, -1.0, 0.0))
    r0 = float(np.median(np.linalg.norm(world_positions(obj), axis=1)))
    addon.tools.apply_kind(bpy.context, 'BRANCH', here * r0)
    bpy.ops.velogrow.step(count=10)
    bpy.ops.ed.undo_push(message="grown a little")
    addon.tools.apply_kind(bpy.context, 'CRATER', (0.0, 0.0, 1.0))
    assert bpy.ops.ed.undo() == {'FINISHED'}  # undoes the crater only
    obj = bpy.data.objects[name]
    sess = addon.bridge.session_for(obj)
    assert type(sess.program).__name__ == "BranchGrowth"
    assert sess.program.live  # the branch is still growing
    w0 = world_positions(obj)
    ticks(addon, obj, 4)
    w = world_positions(obj)
    a = angle_to(w, here)
    assert np.linalg.norm(w, axis=1)[a < 0.3].max() > np.linalg.norm(w0, axis=1)[
        angle_to(w0, here) < 0.3].max() + 0.05


# --- a real window: the mouse clicks through the tool ---------------------------------------


@pytest.mark.window
def test_the_thorn_tool_clicked_with_the_mouse_in_a_window(tmp_path):
    """xvfb_click.py in a second Blender window: the shortcut picks the tool,
    the hover finds the point under the mouse, clicks (paused and while the
    growth runs) add thorns, Ctrl-Z during the run undoes only the last one,
    and the thorns grow. Screenshots go to $VELOGROW_SCREENSHOT_DIR/../tools
    (docs/tools with ./dev) or the test's temporary folder."""
    import json
    import os
    import shutil
    import subprocess
    import sys
    for tool in ("xdotool", "import", "xvfb-run"):
        assert shutil.which(tool), f"{tool} is missing: ./dev setup installs it"
    here = os.path.dirname(os.path.abspath(__file__))
    shots = os.environ.get("VELOGROW_TOOL_SHOTS") or str(tmp_path)
    out = tmp_path / "click.json"
    env = dict(os.environ, VELOGROW_SHOTS=shots, VELOGROW_CLICK_RESULT=str(out))
    blender = sys.executable if "blender" in os.path.basename(sys.executable) else "blender"
    # Its own X server: on the test run's display the parent Blender's window
    # may lie on top and take the xdotool events.
    proc = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1600x1000x24", blender,
                           "--factory-startup", "--window-geometry", "0", "0", "1600",
                           "1000", "--python", os.path.join(here, "xvfb_click.py")],
                          env=env, capture_output=True, text=True, timeout=400)
    assert out.exists(), proc.stdout[-3000:] + proc.stderr[-3000:]
    r = json.loads(out.read_text())
    assert r["ok"], r.get("error") or r["log"][-10:]
    assert r["tool"] == "velogrow.tool_thorn"  # Shift-Alt-T picked it
    assert r["hover"] and r["hover"]["kind"] == 'THORN'
    assert (Vector(r["hover"]["centre"]) - Vector(r["hover_target"])).length < 0.15
    # F grew the radius (the mouse moved 40 px out from the circle's rim),
    # Ctrl-wheel shrank it a step, Shift-F then Esc left the strength as it was.
    assert r["radius0"] * 1.2 < r["radius_f"] < r["radius0"] * 4
    assert r["radius_wheel"] == pytest.approx(r["radius_f"] / 1.1, rel=1e-3)
    assert r["scale_after_cancel"] == pytest.approx(r["scale0"])
    assert r["active_after_first_click"] == ["thorn1"]
    assert r["running_at_click"] and r["running_after_undo"] and not r["running_final"]
    # Thorns 1-3 (paused) and the one clicked after Ctrl-Z undid the click during the run.
    assert r["thorns"] == 4, r["active"]
    assert r["points"] > 6100  # they grew
    assert r["check"] == "ok"
    for name in ("thorn_hover.png", "thorn_grown.png", "thorn_result.png"):
        assert os.path.getsize(os.path.join(shots, name)) > 10000


def test_branch_nets_continue_after_reopening_the_file(clean_scene, addon, tmp_path):
    obj, sess = growing_sphere(addon)
    name = obj.name
    bpy.context.scene.velogrow_tools.branch_out_steps = 30
    addon.tools.apply_kind(bpy.context, 'BRANCH', (0.0, -1.0, 0.0), undo=False)
    bpy.ops.velogrow.step(count=8)
    state = addon.bridge.session_for(obj).program.describe()["branches"][0]
    path = str(tmp_path / "branch.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    obj = bpy.data.objects[name]
    prog = addon.bridge.session_for(obj).program
    assert type(prog).__name__ == "BranchGrowth" and prog.live
    b = prog.branches[0]
    assert b.state == state["place"]
    np.testing.assert_allclose(b.centre, state["centre"])
    c0 = b.centre.copy()
    bpy.ops.velogrow.step(count=5)
    assert np.linalg.norm(b.centre - c0) > 0.1  # the ball moves on
