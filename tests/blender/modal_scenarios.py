"""Odd things happening to a modal Grow in a real Blender window (run by
test_modal.py under Xvfb, one scenario per Blender): the object renamed,
switched to Edit Mode, the add-on disabled, Grow pressed again within one
timer interval; and a long Step stopped with Esc. Writes what it saw to $VELOGROW_MODAL_RESULT as JSON.

    blender --factory-startup --python modal_scenarios.py  (VELOGROW_MODAL_SCENARIO=rename)
"""

import json
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import conftest  # noqa: E402

addon = conftest._install(conftest.ZIP)
MODULE = addon.__name__
out = os.environ["VELOGROW_MODAL_RESULT"]
scenario = os.environ["VELOGROW_MODAL_SCENARIO"]
result = {"ok": False, "scenario": scenario}


def finish(code):
    with open(out, "w") as f:
        json.dump(result, f)
    os._exit(code)


def override():
    win = bpy.context.window_manager.windows[0]
    area = next(a for a in win.screen.areas if a.type == 'VIEW_3D')
    region = next(r for r in area.regions if r.type == 'WINDOW')
    return bpy.context.temp_override(window=win, area=area, region=region)


def grow():
    with override():
        return sorted(bpy.ops.velogrow.grow('INVOKE_DEFAULT'))


def stored_steps(obj):
    vg = addon.native.vg
    return vg.Surface.from_bytes(addon.bridge.stored_state(obj)).steps_done


bpy.ops.velogrow.new_growth(seed='SPHERE', size=2.0, spacing=0.1)
obj = bpy.context.active_object
bpy.ops.velogrow.inflate(speed=1.0)
if scenario not in ("step", "esc_all"):  # those start from a timer, once the window is up
    result["invoke"] = grow()
uid = obj.velogrow.uid
ops_mod = sys.modules[MODULE + ".operators_growth"]
steps = []  # (seconds after the previous, function): run one after the other


def then(delay):
    def deco(fn):
        steps.append((delay, fn))
        return fn
    return deco


def live_steps():
    sess = addon.bridge._sessions.get(uid)
    if sess is None:
        return None
    sess.wait()  # the batch in flight lands (the next tick starts another)
    return sess.surface.steps_done


# Which modal Grow instances run: each records itself on every call.
modal_instances = set()
_modal = ops_mod.VELOGROW_OT_grow.modal


def counting_modal(self, context, event):
    modal_instances.add(id(self))
    return _modal(self, context, event)


ops_mod.VELOGROW_OT_grow.modal = counting_modal


if scenario == "rename":
    @then(1.5)
    def rename():
        result["steps_before"] = stored_steps(obj)
        obj.name = "Renamed Growth"

    @then(1.5)
    def pause():
        o = bpy.data.objects["Renamed Growth"]
        result["running_after_rename"] = o.velogrow.running
        result["live_after_rename"] = live_steps()
        o.velogrow.running = False  # the panel's Pause

    @then(1.0)
    def check():
        o = bpy.data.objects["Renamed Growth"]
        result["running"] = o.velogrow.running
        result["status"] = o.velogrow.status
        result["stored_steps"] = stored_steps(o)
        result["runs"] = len(ops_mod._modal_runs)

elif scenario == "edit":
    @then(1.5)
    def edit():
        result["steps_before"] = stored_steps(obj)
        with override():
            result["mode_set"] = sorted(bpy.ops.object.mode_set(mode='EDIT'))

    @then(1.0)
    def check():
        result["mode"] = obj.mode
        result["running"] = obj.velogrow.running
        result["status"] = obj.velogrow.status
        result["stored_steps"] = stored_steps(obj)
        result["live_steps"] = live_steps()
        result["runs"] = len(ops_mod._modal_runs)
        with override():
            bpy.ops.object.mode_set(mode='OBJECT')
        result["step_after"] = sorted(bpy.ops.velogrow.step())

elif scenario == "disable":
    @then(1.5)
    def disable():
        result["steps_before"] = stored_steps(obj)
        sess = addon.bridge._sessions[uid]
        sess.wait()
        result["live_at_disable"] = sess.surface.steps_done
        bpy.ops.preferences.addon_disable(module=MODULE)

    @then(0.5)
    def enable():
        bpy.ops.preferences.addon_enable(module=MODULE)

    @then(0.5)
    def check():
        o = bpy.data.objects[obj.name]
        result["running"] = o.velogrow.running
        result["stored_steps"] = stored_steps(o)
        result["runs"] = len(ops_mod._modal_runs)
        bpy.context.view_layer.objects.active = o
        result["invoke_again"] = grow()

    @then(1.0)
    def check_again():
        o = bpy.data.objects[obj.name]
        result["running_again"] = o.velogrow.running
        o.velogrow.running = False

    @then(0.5)
    def paused():
        o = bpy.data.objects[obj.name]
        result["status"] = o.velogrow.status
        result["stored_steps_again"] = stored_steps(o)

elif scenario == "twice":
    @then(1.0)
    def press_three_times():
        # Grow (already running), Pause, Grow within one timer interval.
        result["pause"] = grow()
        result["grow_again"] = grow()
        result["runs_now"] = len(ops_mod._modal_runs)
        result["running_now"] = obj.velogrow.running
        result["steps_now"] = live_steps()

    @then(1.5)
    def still_running():
        result["running_later"] = obj.velogrow.running
        result["steps_later"] = live_steps()
        result["runs_later"] = len(ops_mod._modal_runs)
        result["modal_instances"] = len(modal_instances)
        obj.velogrow.running = False

    @then(1.0)
    def check():
        result["running"] = obj.velogrow.running
        result["status"] = obj.velogrow.status
        result["runs"] = len(ops_mod._modal_runs)
        # Were two modal runs going, a second timer would still be stepping.
        result["steps_paused"] = live_steps()

    @then(1.0)
    def check_still():
        result["steps_paused_later"] = live_steps()

elif scenario == "step":
    # Needs --enable-event-simulate (the Esc key). Started after the splash
    # screen opened: a modal started before it gets no Esc press (the splash
    # takes it, as it would a user's).
    @then(0.5)
    def step():
        with override():
            result["invoke"] = sorted(bpy.ops.velogrow.step('INVOKE_DEFAULT', count=100000))

    @then(1.5)
    def stepping():
        result["runs_stepping"] = [r.kind for r in ops_mod._modal_runs.values()]
        try:
            result["grow_while_stepping"] = grow()
        except RuntimeError as exc:  # the operator's error report
            result["grow_while_stepping"] = str(exc)

    @then(0.3)
    def esc():
        win = bpy.context.window_manager.windows[0]
        win.event_simulate(type='MOUSEMOVE', value='NOTHING', x=400, y=400)  # into the window
        win.event_simulate(type='ESC', value='PRESS')
        win.event_simulate(type='ESC', value='RELEASE')

    @then(1.0)
    def check():
        result["runs"] = len(ops_mod._modal_runs)
        result["status"] = obj.velogrow.status
        result["live_steps"] = live_steps()
        result["stored_steps"] = stored_steps(obj)
        result["streamed"] = len(obj.data.vertices) == addon.bridge.session_for(obj).surface.num_points

    @then(1.0)
    def still():
        result["live_steps_later"] = live_steps()

elif scenario == "esc_all":
    # Needs --enable-event-simulate. Esc reached the modal added last only: with three runs
    # it took three presses.
    second = []

    @then(0.5)
    def start_both():
        result["invoke"] = grow()
        bpy.ops.velogrow.new_growth(seed='SPHERE', size=2.0, spacing=0.1)
        bpy.ops.velogrow.inflate(speed=1.0)
        second.append(bpy.context.active_object.name)
        result["invoke_second"] = grow()
        bpy.ops.velogrow.new_growth(seed='SPHERE', size=2.0, spacing=0.1)
        bpy.ops.velogrow.inflate(speed=1.0)
        second.append(bpy.context.active_object.name)
        with override():
            result["step_third"] = sorted(bpy.ops.velogrow.step('INVOKE_DEFAULT', count=100000))

    @then(1.5)
    def esc():
        result["runs_before"] = sorted(r.kind for r in ops_mod._modal_runs.values())
        win = bpy.context.window_manager.windows[0]
        win.event_simulate(type='MOUSEMOVE', value='NOTHING', x=400, y=400)
        win.event_simulate(type='ESC', value='PRESS')
        win.event_simulate(type='ESC', value='RELEASE')

    @then(1.0)
    def check():
        result["runs"] = len(ops_mod._modal_runs)
        objs = [obj] + [bpy.data.objects[name] for name in second]
        result["running"] = [o.velogrow.running for o in objs]
        result["statuses"] = [o.velogrow.status for o in objs]
        result["stored_steps"] = [stored_steps(o) for o in objs]

else:
    result["error"] = f"unknown scenario {scenario!r}"
    finish(3)


def run_steps(i=[0]):
    try:
        if i[0] >= len(steps):
            result["ok"] = True
            finish(0)
        fn = steps[i[0]][1]
        i[0] += 1
        fn()
        return steps[i[0]][0] if i[0] < len(steps) else 0.1
    except Exception as exc:  # reported through the JSON
        import traceback
        result["error"] = traceback.format_exc()
        finish(1)


bpy.app.timers.register(run_steps, first_interval=steps[0][0], persistent=True)
bpy.app.timers.register(lambda: finish(2), first_interval=100.0, persistent=True)
