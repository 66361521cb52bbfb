"""The modal Grow operator in a real Blender window (run by
test_modal.py under Xvfb): grows for a few seconds, pauses through the
panel's toggle, and writes what it saw to $VELOGROW_MODAL_RESULT as JSON."""

import json
import os
import sys
import time

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import conftest  # noqa: E402

addon = conftest._install(conftest.ZIP)
out = os.environ["VELOGROW_MODAL_RESULT"]
result = {"ok": False, "busy_seen": 0, "idle_seen": 0}


def finish(code):
    with open(out, "w") as f:
        json.dump(result, f)
    os._exit(code)


bpy.ops.velogrow.new_growth(seed='SPHERE', size=2.0, spacing=0.02)
obj = bpy.context.active_object
bpy.ops.velogrow.inflate(speed=2.0)
result["points0"] = len(obj.data.vertices)
rev0 = obj.velogrow.revision
win = bpy.context.window_manager.windows[0]
area = next(a for a in win.screen.areas if a.type == 'VIEW_3D')
region = next(r for r in area.regions if r.type == 'WINDOW')
with bpy.context.temp_override(window=win, area=area, region=region):
    result["invoke"] = list(bpy.ops.velogrow.grow('INVOKE_DEFAULT'))
t_start = time.perf_counter()
last = [t_start]


def watch():
    # A 50 ms timer on the main thread: it keeps running while a step is in
    # flight in the worker (busy), which is what keeps the UI responsive.
    sess = addon.bridge._sessions.get(obj.velogrow.uid)
    if sess is not None and sess.busy:
        result["busy_seen"] += 1
    else:
        result["idle_seen"] += 1
    t = getattr(sess, "last_time", 0.0) if sess is not None else 0.0
    if (t < 0.5 or result["busy_seen"] == 0) and time.perf_counter() - t_start < 60.0:
        return 0.05
    result["running_before_pause"] = obj.velogrow.running
    result["points_running"] = len(obj.data.vertices)
    obj.velogrow.running = False  # the panel's Pause
    bpy.app.timers.register(after_pause, first_interval=1.0)
    return None


def after_pause():
    try:
        sess = addon.bridge.session_for(obj)
        s = sess.surface
        result["running_after_pause"] = obj.velogrow.running
        result["status"] = obj.velogrow.status
        result["steps"] = s.steps_done
        result["points"] = s.num_points
        result["revision_saved"] = obj.velogrow.revision > rev0
        streamed = addon.bridge.streamed_positions(obj)
        result["streamed_equal"] = bool(streamed.shape == s.positions.shape and
                                        (streamed == s.positions).all())
        result["ok"] = True
        finish(0)
    except Exception as exc:  # reported through the JSON
        result["error"] = repr(exc)
        finish(1)


bpy.app.timers.register(watch, first_interval=0.05)
bpy.app.timers.register(lambda: finish(2), first_interval=100.0)  # never hang
