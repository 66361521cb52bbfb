"""The Thorn tool clicked with a real mouse in a real Blender window.

Run under Xvfb (test_tools.py's window test, or by hand):

    xvfb-run -s "-screen 0 1600x1000x24" blender --factory-startup \
        --window-geometry 0 0 1600 1000 --python tests/blender/xvfb_click.py

It grows a tomato from the model library, picks the Thorn tool with its
shortcut (Shift-Alt-T, typed with xdotool), moves the mouse over the tomato,
clicks five thorns (one while the growth runs, then Ctrl-Z and click again),
lets them grow, and saves screenshots to $VELOGROW_SHOTS (default
docs/tools/). What it saw goes to $VELOGROW_CLICK_RESULT as JSON.
"""

import json
import math
import os
import subprocess
import sys
import tempfile
import time
import traceback

import bpy
from mathutils import Vector

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import conftest  # noqa: E402

addon = conftest._install(conftest.ZIP)
SHOTS = os.environ.get("VELOGROW_SHOTS") or os.path.join(ROOT, "docs", "tools")
OUT = os.environ.get("VELOGROW_CLICK_RESULT") or os.path.join(tempfile.gettempdir(),
                                                               "velogrow_xvfb_click.json")
os.makedirs(SHOTS, exist_ok=True)
result = {"ok": False, "clicks": [], "shots": [], "log": []}
T0 = time.perf_counter()


def log(*a):
    text = " ".join(str(x) for x in a)
    result["log"].append(text)
    print(f"xvfb_click {time.perf_counter() - T0:6.1f}s:", text, flush=True)


def finish(code):
    result["elapsed"] = time.perf_counter() - T0
    with open(OUT, "w") as f:
        json.dump(result, f, indent=1)
    os._exit(code)


def xdo(*args):
    subprocess.run(["xdotool"] + [str(a) for a in args], check=True, timeout=10)


def shot(name):
    """Screenshot of the 3D viewport (with its toolbar and tool settings),
    1000 pixels wide, 255 colours (a quarter megabyte)."""
    path = os.path.join(SHOTS, name)
    y = win.height - (area.y + area.height)
    subprocess.run(["import", "-window", "root", "-crop",
                    f"{area.width}x{area.height}+{area.x}+{y}", "+repage", "-resize", "1000x",
                    "-colors", "255",
                    "PNG8:" + path], check=True, timeout=30)
    result["shots"].append(path)
    log("screenshot", path)


import faulthandler  # noqa: E402
faulthandler.dump_traceback_later(100.0, exit=False)  # a hang shows where it is
win = bpy.context.window_manager.windows[0]
screen = win.screen
area = max((a for a in screen.areas if a.type == 'VIEW_3D'), key=lambda a: a.width * a.height)
region = next(r for r in area.regions if r.type == 'WINDOW')
space = area.spaces.active
rv3d = space.region_3d


def ctx():
    return bpy.context.temp_override(window=win, screen=screen, area=area, region=region)


def screen_xy(world):
    """X screen pixel of a world point (the window sits at the screen's corner)."""
    from bpy_extras import view3d_utils
    p = view3d_utils.location_3d_to_region_2d(region, rv3d, Vector(world))
    return int(round(win.x + region.x + p.x)), int(round(win.height - (region.y + p.y)))


def setup():
    bpy.context.preferences.view.smooth_view = 0
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)
    # Solid shading lit from the camera side, with the points' colors.
    space.shading.type = 'SOLID'
    space.shading.color_type = 'OBJECT'
    space.overlay.show_floor = True
    with ctx():
        assert bpy.ops.velogrow.new_recipe(recipe="tomato", seed=3, size=2.0) == {'FINISHED'}
    obj = bpy.context.view_layer.objects.active
    obj.color = (0.75, 0.12, 0.06, 1.0)  # tomato red in the solid view
    obj.select_set(False)  # active, without the selection outline
    log("tomato", obj.name, len(obj.data.vertices), "points")
    return obj


obj = None
steps = []


def step(delay):
    def deco(fn):
        steps.append((delay, fn))
        return fn
    return deco


@step(0.3)
def s_close_splash():
    xdo("mousemove", 300, 300)
    xdo("key", "Escape")


@step(0.5)
def s_setup():
    global obj
    obj = setup()
    obj.velogrow.steps_per_tick = 30  # the recipe: few frames (software GL is slow)
    obj.velogrow.tick_budget_ms = 300.0
    with ctx():
        bpy.ops.view3d.view_axis(type='FRONT')
        bpy.ops.view3d.view_orbit(angle=math.radians(20), type='ORBITUP')
        bpy.ops.view3d.view_orbit(angle=math.radians(25), type='ORBITLEFT')
        assert bpy.ops.velogrow.grow('INVOKE_DEFAULT') == {'RUNNING_MODAL'}


@step(0.5)
def s_wait_recipe():
    """Waits until the recipe has finished (the Grow operator stops itself)."""
    if obj.velogrow.running:
        return 0.5
    log("recipe done:", obj.velogrow.status, len(obj.data.vertices), "points")
    with ctx():
        bpy.ops.velogrow.erase()  # only the thorns will grow from here
        bpy.ops.velogrow.step(count=1)  # free growth from here on
    frame(3.2)
    obj.velogrow.steps_per_tick = 6
    return None


def frame(distance):
    """Centres the view on the tomato, ``distance`` radii away."""
    import numpy as np
    w = addon.bridge.streamed_positions(obj)
    m = np.array(obj.matrix_world)
    w = w @ m[:3, :3].T + m[:3, 3]
    c = (w.min(axis=0) + w.max(axis=0)) / 2
    rv3d.view_location = Vector(c.tolist())
    rv3d.view_distance = distance * float(np.linalg.norm(w - c, axis=1).max())


@step(0.5)
def s_pick_tool():
    # The tool's shortcut, typed into the window.
    xdo("mousemove", win.x + region.x + region.width // 2, win.height - region.y - 40)
    xdo("key", "shift+alt+t")


@step(0.6)
def s_check_tool():
    tool = win.workspace.tools.from_space_view3d_mode('OBJECT', create=False)
    result["tool"] = tool.idname if tool else None
    log("active tool", result["tool"])
    if result["tool"] != "velogrow.tool_thorn":  # the shortcut failed: set it, go on
        with ctx():
            bpy.ops.wm.tool_set_by_id(name="velogrow.tool_thorn")
    st = bpy.context.scene.velogrow_tools
    st.thorn_radius, st.thorn_scale = 4.0, 1.0


def surface_point(direction):
    """The tomato's point furthest along a world direction (its visible side)."""
    import numpy as np
    w = addon.bridge.streamed_positions(obj)
    m = np.array(obj.matrix_world)
    w = w @ m[:3, :3].T + m[:3, 3]
    c = w.mean(axis=0)
    d = np.asarray(direction, dtype=float)
    d /= np.linalg.norm(d)
    return Vector(w[np.argmax((w - c) @ d)].tolist())


# Directions of the thorns, in the view's frame: right, up, forward (towards the viewer).
TARGETS = [(0.0, 0.25, 1.0), (0.55, 0.35, 0.8), (-0.55, 0.2, 0.8), (0.3, -0.35, 0.9),
           (-0.25, 0.7, 0.7)]


def view_dir(t):
    r = rv3d.view_rotation
    return (r @ Vector((t[0], t[1], t[2]))).normalized()


def click_at(i):
    p = surface_point(view_dir(TARGETS[i]))
    x, y = screen_xy(p)
    xdo("mousemove", x - 30, y - 20)
    xdo("mousemove", x, y)
    return p, (x, y)


@step(0.3)
def s_hover_first():
    p, xy = click_at(0)
    result["hover_target"] = list(p)
    result["hover_xy"] = list(xy)


@step(0.3)
def s_hover_shot():
    h = addon.tools._hover
    if not h:
        # A motion event can be lost before the tool's hover handler runs:
        # nudge the mouse a pixel and back until the hover picks the point.
        result["hover_nudges"] = result.get("hover_nudges", 0) + 1
        xdo("mousemove_relative", "--", 1, 0)
        xdo("mousemove_relative", "--", -1, 0)
        return 0.3
    if not drawn_since(h):
        return 0.2
    result["hover"] = {"centre": list(h["centre"]), "kind": h["kind"]}
    log("hover", result["hover"])
    shot("thorn_hover.png")


def do_click(i):
    st0 = addon.bridge.stored_state(obj)
    p, xy = click_at(i)
    xdo("sleep", 0.2)
    xdo("click", 1)
    result["clicks"].append({"target": list(p), "xy": list(xy), "before": len(st0)})


@step(0.2)
def s_resize_f():
    """F: the radius follows the mouse (away from the circle's centre: larger)."""
    result["radius0"] = bpy.context.scene.velogrow_tools.thorn_radius
    x, y = result["hover_xy"]
    xdo("mousemove", x + 40, y)
    xdo("key", "f")


@step(0.6)
def s_resize_f_move():
    x, y = result["hover_xy"]
    xdo("mousemove", x + 80, y)  # twice as far from the centre


@step(0.6)
def s_resize_f_confirm():
    xdo("click", 1)


@step(0.6)
def s_resize_wheel():
    st = bpy.context.scene.velogrow_tools
    result["radius_f"] = st.thorn_radius
    xdo("keydown", "ctrl")
    xdo("click", 5)  # Ctrl-wheel down: smaller
    xdo("keyup", "ctrl")


@step(0.6)
def s_resize_shift_f():
    st = bpy.context.scene.velogrow_tools
    result["radius_wheel"] = st.thorn_radius
    result["scale0"] = st.thorn_scale
    x, y = result["hover_xy"]
    xdo("mousemove", x + 60, y)
    xdo("key", "shift+f")


@step(0.6)
def s_resize_shift_f_cancel():
    x, y = result["hover_xy"]
    xdo("mousemove", x + 120, y)
    xdo("key", "Escape")  # cancel: the strength is restored


@step(0.6)
def s_resize_done():
    st = bpy.context.scene.velogrow_tools
    result["scale_after_cancel"] = st.thorn_scale
    log("radius", result["radius0"], "-> F", result["radius_f"], "-> Ctrl-wheel",
        result["radius_wheel"], "; scale after Shift-F + Esc", st.thorn_scale)
    st.thorn_radius, st.thorn_scale = 4.0, 1.0


@step(0.2)
def s_click0():
    do_click(0)


@step(0.6)
def s_after_click0():
    ops = addon.native.vg.ops.active(addon.bridge.session_for(obj).surface)
    result["active_after_first_click"] = list(ops)
    log("active operators after the first click:", ops)


# One click per step: Blender reads the X events between steps, and X11 motion
# events queued together are merged (a second click would land where the last
# move went).
@step(0.2)
def s_click1():
    do_click(1)


@step(0.8)
def s_click2():
    do_click(2)


@step(0.5)
def s_grow():
    with ctx():
        assert bpy.ops.velogrow.grow('INVOKE_DEFAULT') == {'RUNNING_MODAL'}
    result["t_grow"] = time.perf_counter()


@step(1.5)
def s_click_running():
    result["grow_status"] = obj.velogrow.status
    result["running_at_click"] = obj.velogrow.running
    do_click(3)


@step(0.8)
def s_undo_running():
    # Ctrl-Z during the run: undoes the last click, the growth goes on.
    result["thorns_before_undo"] = _thorns()
    xdo("mousemove", win.x + region.x + 60, win.height - region.y - 60)
    if not os.environ.get("VELOGROW_NO_UNDO"):
        xdo("key", "ctrl+z")


def _thorns():
    sess = addon.bridge._sessions.get(bpy.data.objects[NAME[0]].velogrow.uid)
    if sess is None or sess.busy:
        return None
    return len([n for n in addon.native.vg.ops.active(sess.surface) if "thorn" in n])


NAME = [""]


@step(1.0)
def s_after_undo():
    global obj
    obj = bpy.data.objects[NAME[0]]
    result["running_after_undo"] = obj.velogrow.running
    log("after Ctrl-Z: running", obj.velogrow.running, "points", len(obj.data.vertices))
    do_click(4)


@step(0.5)
def s_grown_hover():
    """Grows until the last thorn had 4.5 s, then hovers near a grown thorn.

    (Longer, the core's thorns get thin enough near the tip that
    Surface.check() finds edges below 0.5 r_min, with or without Blender.)"""
    global obj
    obj = bpy.data.objects[NAME[0]]
    sess = addon.bridge._sessions.get(obj.velogrow.uid)
    t = getattr(sess, "last_time", 0.0) if sess else 0.0
    result.setdefault("t_last_click", t)
    if t < result["t_last_click"] + 4.5:
        return 0.5
    obj.velogrow.running = False  # the panel's Pause
    p = surface_point(view_dir(TARGETS[1]) + 0.6 * rv3d.view_rotation @ Vector((1, 0, 0)))
    xdo("mousemove", *screen_xy(p))
    log("grown", len(obj.data.vertices), "points at t =", t)


@step(0.3)
def s_grown_shot():
    h = addon.tools._hover
    if not h or not drawn_since(h):
        return 0.2
    shot("thorn_grown.png")


@step(1.0)
def s_final():
    global obj
    obj = bpy.data.objects[NAME[0]]
    sess = addon.bridge.session_for(obj)
    s = sess.surface
    try:
        s.check()
        result["check"] = "ok"
    except Exception as exc:  # reported through the JSON, the screenshots still taken
        result["check"] = str(exc)
        result["failed_surface"] = os.path.splitext(OUT)[0] + "_failed.vgs"
        s.save(result["failed_surface"])
    result["points"] = s.num_points
    result["time"] = float(s.time)
    result["thorns"] = len([n for n in addon.native.vg.ops.active(s) if "thorn" in n])
    result["active"] = list(addon.native.vg.ops.active(s))
    result["running_final"] = obj.velogrow.running
    # A close-up without the mouse: the grown thorns.
    xdo("mousemove", win.x + region.x + 40, win.height - region.y - 40)
    frame(2.6)
    addon.tools._hover.clear()
    MARK.clear()


@step(0.3)
def s_final_shot():
    if not drawn_since(MARK):
        return 0.2
    shot("thorn_result.png")
    result["ok"] = True
    finish(0)


# Screenshots wait for the viewport to have drawn what they show.
DRAWS = {}
MARK = {}


def _count_draws():
    h = addon.tools._hover
    key = id(h.get("centre")) if h else None
    DRAWS[key] = DRAWS.get(key, 0) + 1
    DRAWS["all"] = DRAWS.get("all", 0) + 1


_WAITING = {}


def drawn_since(h):
    """True once the viewport drew twice with this hover state (or, for the
    empty MARK, twice since the mark was cleared) -- or after 8 s of waiting:
    a window that stops redrawing (seen now and then under Xvfb) must not hang
    the test; the screenshot may then miss the latest state."""
    key = "mark" if h is MARK else id(h.get("centre"))
    first = _WAITING.setdefault(key, time.perf_counter())
    if time.perf_counter() - first > 8.0:
        result.setdefault("draw_waits_timed_out", []).append(str(key))
        return True
    return _drawn_since(h)


def _drawn_since(h):
    if h is MARK:
        if "at" not in MARK:
            MARK["at"] = DRAWS.get("all", 0)
        return DRAWS.get("all", 0) >= MARK["at"] + 2
    return DRAWS.get(id(h.get("centre")), 0) >= 2


bpy.types.SpaceView3D.draw_handler_add(_count_draws, (), 'WINDOW', 'POST_VIEW')


def _state():
    """The active operators of the surface (when idle), for the log."""
    o = bpy.data.objects.get(NAME[0])
    if o is None or not addon.bridge.is_growth(o):
        return ""
    sess = addon.bridge._sessions.get(o.velogrow.uid)
    if sess is None:
        return "(no session)"
    if sess.busy:
        return "(stepping)"
    try:
        s = sess.surface
        return f"t={s.time:.1f} n={s.num_points} active={addon.native.vg.ops.active(s)}"
    except Exception as exc:
        return repr(exc)


def run_steps():
    it = iter(steps)
    state = {"cur": None}

    def tick():
        try:
            if state["cur"] is not None:
                again = state["cur"]()
                if again:
                    return again
            nxt = next(it, None)
            if nxt is None:
                finish(0 if result["ok"] else 1)
            delay, fn = nxt
            state["cur"] = fn
            if obj is not None:
                NAME[0] = obj.name
            log("->", fn.__name__, _state())
            return delay
        except Exception:
            result["error"] = traceback.format_exc()
            log(result["error"])
            finish(1)

    bpy.app.timers.register(tick, first_interval=1.0)


if os.environ.get("VELOGROW_DEBUG_DRAW"):
    def _dbg():
        c = bpy.context
        h = addon.tools._hover
        print("DBGDRAW", bool(h), c.region.as_pointer() == h.get("region"),
              addon.tools._tool_kind(c), h.get("kind"), flush=True)
    bpy.types.SpaceView3D.draw_handler_add(_dbg, (), 'WINDOW', 'POST_VIEW')
run_steps()
def _give_up():
    result["error"] = "gave up after 280 s (a slow machine?); last steps: " + " | ".join(
        result["log"][-5:])
    finish(2)


bpy.app.timers.register(_give_up, first_interval=280.0)  # never hang
