"""Operators that create, run, step and bake growth objects."""

import math
import time

import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty
from mathutils import Matrix, Vector

from . import bridge, native, properties, tick as tick_mod
from .errors import message, user_errors
from .session import RecipeProgram, SessionError


def active_growth(context, op=None, prepare=True, read_only=False):
    """The active growth object, ready to be stepped and streamed into
    (``prepare``: in Object Mode, its mesh its own; ``op`` reports what
    changed); raises SessionError. ``read_only``: the operator only reads the
    growth (Bake), so a linked one will do."""
    obj = context.active_object
    if not bridge.is_growth(obj):
        raise SessionError("select a growth object (create one under Grow > Create)")
    if read_only and bridge.linked(obj):
        return obj  # linked data is in Object Mode and stays as it is
    if prepare:
        prepare_growth(context, obj, op)
    return obj


def prepare_growth(context, obj, op=None):
    """Before an operator touches the session: the object leaves Edit Mode (or
    a paint mode), whose mesh cannot be rebuilt, keeping its selection for
    Limit: Selection; a mesh shared with another object (a linked duplicate,
    Alt-D) is made the object's own, or each would overwrite the other's. A
    growth linked from another file, or overridden, is refused (its changes
    would be lost at save)."""
    bridge.require_local(obj)
    if obj.mode != 'OBJECT':
        if obj.mode == 'EDIT':
            obj.update_from_editmode()  # the edit-mode selection, for Limit: Selection
        try:
            if context.view_layer.objects.active != obj:
                raise RuntimeError("not the active object")
            bpy.ops.object.mode_set(mode='OBJECT')
        except RuntimeError as exc:
            raise SessionError(f"'{obj.name}' is in {obj.mode.replace('_', ' ').title()} "
                               "Mode; switch it to Object Mode (Tab) and try again") from exc
        if obj.mode != 'OBJECT':
            raise SessionError(f"'{obj.name}' could not leave {obj.mode.title()} Mode; "
                               "switch it to Object Mode (Tab) and try again")
    if op is not None:
        warning = bridge.mesh_change(obj, bridge.session_for(obj))
        if warning:
            op.report({'WARNING'}, warning)
    others = bridge.make_mesh_single_user(obj)
    if others and op is not None:
        op.report({'INFO'}, f"'{obj.name}' shared its mesh with {', '.join(others)} (a linked "
                  "duplicate); it now has its own, so the growths no longer overwrite each other")


#: The largest magnitude an operator's float setting may have, unless the
#: operator's _max_values says otherwise: lengths in point spacings, durations.
MAX_VALUE = 1e4
#: Settings that become velocities (spacings per second, or per second per
#: spacing): at 100 a step (dt = 0.1 s) moves points 10 spacings, already
#: multiplying a small seed's points eightfold; at 1e4 one step asks for
#: hundreds of millions of points.
MAX_SPEED = 100.0
SPEEDS = ("speed", "scale", "strength", "angular_speed", "depth", "peak_height", "height")
#: World-space settings (locations, in scene units) may be larger.
MAX_WORLD = 1e9


def check_inputs(op):
    """Raises SessionError for a NaN, infinite or absurdly large float setting
    (Blender's min/max let NaN through, and a script may pass anything),
    before an operator touches a session."""
    limits = getattr(op, "_max_values", {})
    for prop in op.properties.bl_rna.properties:
        if prop.type != 'FLOAT':
            continue
        value = getattr(op, prop.identifier)
        values = list(value) if getattr(prop, "array_length", 0) > 0 else [value]
        shown = ", ".join(f"{v:g}" for v in values)
        if not all(math.isfinite(v) for v in values):
            kind = "a positive finite" if prop.hard_min > 0.0 else "a finite"
            raise SessionError(f"{prop.name} must be {kind} number, got {shown}")
        bound = limits.get(prop.identifier)
        if bound is None:
            world = prop.unit == 'LENGTH' or prop.subtype in {'XYZ', 'XYZ_LENGTH', 'TRANSLATION'}
            bound = (MAX_WORLD if world else
                     MAX_SPEED if prop.identifier in SPEEDS else MAX_VALUE)
        if max(abs(v) for v in values) > bound:
            allowed = (f"at most {bound:g}" if prop.hard_min >= 0.0 else
                       f"between {-bound:g} and {bound:g}")
            raise SessionError(f"{prop.name} {shown} is too large; use a value {allowed}")


class _Guarded:
    """execute() runs self.run(context); user errors become reports."""

    def execute(self, context):
        if native.load() is None:
            self.report({'ERROR'}, native.error)
            return {'CANCELLED'}
        try:
            check_inputs(self)
            return self.run(context)
        except user_errors() as exc:
            self.report({'ERROR'}, message(exc))
            return {'CANCELLED'}


class VELOGROW_OT_new_growth(_Guarded, bpy.types.Operator):
    """Create a growth object from a seed shape or the selected mesh"""
    bl_idname = "velogrow.new_growth"
    bl_label = "New Growth Object"
    bl_options = {'REGISTER', 'UNDO'}

    seed: EnumProperty(name="Seed", items=[
        ('SPHERE', "Sphere", ""), ('DISC', "Disc", ""), ('PLANE', "Plane", ""),
        ('SELECTED', "Selected Mesh", "")], default='SPHERE')
    size: FloatProperty(name="Size", default=2.0, min=0.001, unit='LENGTH')
    spacing: FloatProperty(name="Point Spacing", default=0.0, min=0.0, unit='LENGTH',
                           description="0: the Create panel's fraction of the size")
    _max_values = {"size": MAX_WORLD, "spacing": MAX_WORLD}

    def invoke(self, context, event):
        st = context.scene.velogrow
        self.seed, self.size = st.seed_kind, st.seed_size
        self.spacing = st.spacing if st.spacing > 0 else 0.0
        return self.execute(context)

    def run(self, context):
        frac = context.scene.velogrow.spacing_fraction
        source = context.active_object if self.seed == 'SELECTED' else None
        size = self.size
        if source is not None:
            if bridge.is_growth(source):
                raise SessionError("the selected object is already a growth object")
            if source.mode != 'OBJECT' and context.mode != 'OBJECT':
                # Its edits are taken either way; left in Edit Mode (and hidden) the source
                # kept the mode the new growth object, now active, is not in.
                bpy.ops.object.mode_set(mode='OBJECT')
            size = max(source.dimensions) or 1.0
        spacing = self.spacing if self.spacing > 0 else size * frac
        s, matrix = bridge.seed_surface(self.seed, size, spacing, context, source)
        name = f"Growth {source.name}" if source is not None else f"Growth {self.seed.title()}"
        obj, sess = bridge.create_growth_object(context, s, name, matrix)
        if source is not None:
            source.hide_set(True)
        self.report({'INFO'}, f"{obj.name}: {s.num_points:,} points at a {spacing:.3g} spacing")
        crossing = s.measure(crossings=True).crossing_pairs if source is not None else 0
        if crossing > 0:
            # Suzanne's eyes pass through her head: growth keeps separate parts from meeting,
            # so where they already cross they stay stuck (held), and keep crossing.
            self.report({'WARNING'}, f"'{source.name}' passes through itself ({crossing:,} pairs "
                        "of triangles cross): where its parts cross they will stay stuck and "
                        "crossing; join them first (Boolean Union) or grow the parts apart")
        return {'FINISHED'}


class VELOGROW_OT_new_recipe(_Guarded, bpy.types.Operator):
    """Create a growth object that grows a model of the library"""
    bl_idname = "velogrow.new_recipe"
    bl_label = "New Model"
    bl_options = {'REGISTER', 'UNDO'}

    recipe: StringProperty(name="Model", default="")
    seed: IntProperty(name="Seed", default=-1, min=-1, description="-1: the panel's seed")
    size: FloatProperty(name="Size", default=0.0, min=0.0, unit='LENGTH')
    _max_values = {"size": MAX_WORLD}

    def run(self, context):
        st = context.scene.velogrow
        name = self.recipe or st.recipe
        seed = self.seed if self.seed >= 0 else st.recipe_seed
        size = self.size if self.size > 0 else st.recipe_size
        params = {}
        if name == st.recipe:
            for p in st.recipe_params:
                params[p.name] = int(p.ivalue) if p.integer else float(p.value)
        program = RecipeProgram(name, seed, params)
        program.wait_ready()  # the first step: a surface to show
        s = program.surface
        if s is None:
            raise SessionError(f"recipe '{name}' produced no surface")
        # Recipes grow at the thesis' scale (about 20 spacings across).
        spacing = size / 20.0
        matrix = Matrix.Translation(context.scene.cursor.location) @ Matrix.Scale(spacing, 4)
        obj, sess = bridge.create_growth_object(context, s, name.replace("_", " ").title(),
                                                matrix, program)
        obj.velogrow.recipe = name
        obj.velogrow.color_mode = 'SURFACE' if name != "" else 'VELOCITY'
        self.report({'INFO'}, f"{obj.name}: recipe '{name}' seed {seed}; press Grow")
        return {'FINISHED'}


def _status(context, obj, text=None):
    if context.workspace is None:
        return
    if text is None:
        sess = bridge.session_for(obj)
        el, rate = tick_mod.run_rate(obj)
        n = len(obj.data.vertices)
        text = (f"velogrow  {obj.name}: t = {getattr(sess, 'last_time', 0.0):.1f} s, "
                f"{n:,} points, {rate:.1f} steps/s, {el:.0f} s  |  Esc / right-click: stop")
    context.workspace.status_text_set(text)


def budget_message(obj, s, too_fast=False):
    return tick_mod.budget_text(s.num_points, obj.velogrow.max_points, too_fast)


class _ModalRun:
    """One object's modal Grow or Step: its timer, and when its modal last ran."""

    def __init__(self, wm, timer, workspace, kind="GROW"):
        self.wm, self.timer, self.workspace = wm, timer, workspace
        self.kind = kind
        self.seen = time.perf_counter()
        self.stop_text = ""  # set when another run's Esc stops this one too

    def end(self):
        """Removes the timer and the status text (the modal may be gone)."""
        try:
            self.wm.event_timer_remove(self.timer)
        except (ReferenceError, RuntimeError, ValueError):
            pass
        try:
            if self.workspace is not None:
                self.workspace.status_text_set(None)
        except (ReferenceError, RuntimeError, AttributeError):
            pass


#: uid -> the _ModalRun of the object's one modal Grow (or Step). A press of
#: Grow while one is registered pauses it or takes the pause back; it never
#: starts a second run on the object.
_modal_runs = {}


def live_run(uid):
    """The object's modal run, if its modal is alive (it runs at least every
    timer interval; one that has not for a long while was dropped by Blender,
    e.g. with the window it ran in)."""
    run = _modal_runs.get(uid)
    if run is not None and time.perf_counter() - run.seen > 30.0:
        _modal_runs.pop(uid, None)
        run.end()
        run = None
    return run


def stop_other_runs(me, text, kinds=("GROW", "STEP")):
    """Esc (or right-click) reaches the modal handler added last only, which
    takes it: the other runs stop at their next event, so one press stops every
    run, as the status bar's "Esc: stop" says."""
    for run in _modal_runs.values():
        if run is not me and run.kind in kinds:
            run.stop_text = text


def end_all_runs():
    """Ends every modal run's timer (file load, add-on disabled): their
    modal handlers do not outlive it. Returns the uids that were running."""
    uids = list(_modal_runs)
    for run in _modal_runs.values():
        run.end()
    _modal_runs.clear()
    return uids


class VELOGROW_OT_grow(_Guarded, bpy.types.Operator):
    """Grow the active growth object live (Esc or right-click stops)"""
    bl_idname = "velogrow.grow"
    bl_label = "Grow"
    bl_options = {'REGISTER', 'UNDO'}

    interval: FloatProperty(name="Timer Interval", default=1.0 / 60.0, min=0.001)

    _run = None
    _uid = ""
    _obj_name = ""

    def run(self, context):
        # Background mode has no modal operators: run one batch.
        obj = active_growth(context, self)
        tick_mod.begin_run(obj)
        rep = tick_mod.tick(obj, wait=True)
        tick_mod.end_run(obj)
        bridge.save_state(obj, bridge.session_for(obj))
        self.report({'INFO'}, f"{rep.steps} steps, {rep.points:,} points" +
                    (f"; {rep.message}" if rep.state == 'STOPPED' else ""))
        return {'FINISHED'}

    def invoke(self, context, event):
        if native.load() is None:
            self.report({'ERROR'}, native.error)
            return {'CANCELLED'}
        try:
            check_inputs(self)
            obj = active_growth(context, self)
            bridge.session_for(obj)  # a duplicate gets its own uid here
        except user_errors() as exc:
            self.report({'ERROR'}, message(exc))
            return {'CANCELLED'}
        props = obj.velogrow
        run = live_run(props.uid)
        if run is not None and run.kind == "STEP":
            self.report({'ERROR'}, f"'{obj.name}' is stepping; wait for the Step or press Esc")
            return {'CANCELLED'}
        if run is not None:
            # The button toggles: a press pauses the run, a press before the
            # run took the pause (within one timer interval) keeps it going.
            props.running = not props.running
            return {'CANCELLED'}
        if props.running:  # left over (a file saved during a run): nothing runs
            props.running = False
            return {'CANCELLED'}
        try:
            tick_mod.begin_run(obj)
        except user_errors() as exc:
            self.report({'ERROR'}, message(exc))
            return {'CANCELLED'}
        props.running = True
        props.status = ""
        self._uid, self._obj_name = props.uid, obj.name
        wm = context.window_manager
        self._run = _ModalRun(wm, wm.event_timer_add(self.interval, window=context.window),
                              context.workspace)
        _modal_runs[self._uid] = self._run
        wm.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def _object(self):
        """The run's object, followed by its uid (a rename keeps the run)."""
        obj = bridge.object_for_uid(self._uid, self._obj_name)
        if obj is not None:
            self._obj_name = obj.name
        return obj

    def _finish(self, context, obj, text=""):
        if _modal_runs.get(self._uid) is self._run:
            del _modal_runs[self._uid]
        self._run.end()
        if obj is None:
            bridge.drop_orphan_sessions()  # the object was deleted: its session goes
            return {'CANCELLED'}
        obj.velogrow.running = False
        tick_mod.end_run(obj)
        try:
            sess = bridge.session_for(obj)
            sess.stop()
            bridge.save_state(obj, sess)  # the stopped run is one undo step
            if obj.mode == 'OBJECT':  # Edit Mode shows its own mesh; the next stream updates
                bridge.stream(obj, sess)
        except user_errors() as exc:
            text = message(exc)
            self.report({'ERROR'}, text)
        if text:
            obj.velogrow.status = text
            self.report({'INFO'}, text)
        for area in context.screen.areas if context.screen else ():
            area.tag_redraw()
        return {'FINISHED'}

    def modal(self, context, event):
        if _modal_runs.get(self._uid) is not self._run:
            # The run was ended from outside (file load, the add-on disabled).
            self._run.end()
            return {'CANCELLED'}
        self._run.seen = time.perf_counter()
        obj = self._object()
        if obj is None:
            return self._finish(context, None)
        if event.type in {'ESC', 'RIGHTMOUSE'} and event.value == 'PRESS':
            stop_other_runs(self._run, "stopped",
                            ("GROW", "STEP") if event.type == 'ESC' else ("GROW",))
            return self._finish(context, obj, "stopped")
        if self._run.stop_text:
            return self._finish(context, obj, self._run.stop_text)
        if not obj.velogrow.running:
            return self._finish(context, obj, "paused")
        if obj.mode != 'OBJECT':
            return self._finish(context, obj, f"stopped: '{obj.name}' entered "
                                f"{obj.mode.replace('_', ' ').title()} Mode")
        if event.type != 'TIMER':
            return {'PASS_THROUGH'}
        try:
            rep = tick_mod.tick(obj)
        except Exception as exc:  # a run never ends in a traceback
            self.report({'ERROR'}, message(exc))
            return self._finish(context, obj, message(exc))
        if rep.state == 'STOPPED':
            return self._finish(context, obj, rep.message)
        if rep.state == 'STEPPED':
            _status(context, obj)
        return {'PASS_THROUGH'}


class VELOGROW_OT_step(_Guarded, bpy.types.Operator):
    """Advance the active growth object by a number of steps (Esc stops a long Step)"""
    bl_idname = "velogrow.step"
    bl_label = "Step"
    bl_options = {'REGISTER', 'UNDO'}

    count: IntProperty(name="Steps", default=1, min=1, max=100000)

    #: Seconds of stepping between two looks at the UI (Esc, a redraw).
    BATCH_S = 0.1

    _run = None
    _uid = ""
    _obj_name = ""
    _steps0 = 0

    def invoke(self, context, event):
        # From the UI, several steps run in the worker in short batches while
        # Blender stays responsive; Esc stops them, keeping what was grown.
        if self.count <= 1 or context.window is None:
            return self.execute(context)
        if native.load() is None:
            self.report({'ERROR'}, native.error)
            return {'CANCELLED'}
        try:
            check_inputs(self)
            obj = active_growth(context, self)
            sess = bridge.session_for(obj)
            if live_run(obj.velogrow.uid) is not None:
                raise SessionError(f"'{obj.name}' is growing; pause it first")
            sess.wait()
            self._steps0 = sess.surface.steps_done
            sess.start(self.count, self.BATCH_S, obj.velogrow.max_points)
        except user_errors() as exc:
            self.report({'ERROR'}, message(exc))
            return {'CANCELLED'}
        self._uid, self._obj_name = obj.velogrow.uid, obj.name
        self._t0 = time.perf_counter()
        wm = context.window_manager
        self._run = _ModalRun(wm, wm.event_timer_add(1.0 / 30.0, window=context.window),
                              context.workspace, kind="STEP")
        _modal_runs[self._uid] = self._run
        wm.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def _end(self, context, obj, why=""):
        if _modal_runs.get(self._uid) is self._run:
            del _modal_runs[self._uid]
        self._run.end()
        if obj is None:
            bridge.drop_orphan_sessions()
            return {'CANCELLED'}
        try:
            sess = bridge.session_for(obj)
            sess.stop()
            s = sess.surface
            bridge.save_state(obj, sess)
            if obj.mode == 'OBJECT':
                bridge.stream(obj, sess)
        except user_errors() as exc:
            self.report({'ERROR'}, message(exc))
            return {'FINISHED'}  # what was stored before the failed batch stays
        done = s.steps_done - self._steps0
        if sess.over_budget:
            why = budget_message(obj, s, sess.too_fast)
        text = (f"{done} steps in {time.perf_counter() - self._t0:.2f} s; "
                f"{s.num_points:,} points, t = {s.time:.1f} s")
        if why:
            text = f"stopped after {done} of {self.count} steps: {why}; {text}"
        obj.velogrow.status = text if why else ""
        self.report({'INFO'}, text)
        return {'FINISHED'}

    def modal(self, context, event):
        if _modal_runs.get(self._uid) is not self._run:
            self._run.end()  # ended from outside (file load, the add-on disabled)
            return {'CANCELLED'}
        self._run.seen = time.perf_counter()
        obj = bridge.object_for_uid(self._uid, self._obj_name)
        if obj is None:
            return self._end(context, None)
        self._obj_name = obj.name
        if event.type == 'ESC' and event.value == 'PRESS':
            stop_other_runs(self._run, "stopped")
            return self._end(context, obj, "Esc pressed")
        if self._run.stop_text:
            return self._end(context, obj, "Esc pressed")
        if obj.mode != 'OBJECT':
            return self._end(context, obj, f"'{obj.name}' entered "
                             f"{obj.mode.replace('_', ' ').title()} Mode")
        if event.type != 'TIMER':
            return {'PASS_THROUGH'}
        try:
            sess = bridge.session_for(obj)
            if sess.busy:
                return {'PASS_THROUGH'}
            sess.collect()
            s = sess.surface
            done = s.steps_done - self._steps0
            if done >= self.count or sess.over_budget or sess.recipe_finished:
                return self._end(context, obj)
            bridge.stream(obj, sess)
            sess.start(self.count - done, self.BATCH_S, obj.velogrow.max_points)
        except Exception as exc:  # a Step never ends in a traceback
            return self._end(context, obj, message(exc))
        if context.workspace is not None:
            context.workspace.status_text_set(
                f"velogrow  {obj.name}: step {done:,} of {self.count:,}, {s.num_points:,} "
                "points  |  Esc: stop")
        return {'PASS_THROUGH'}

    def run(self, context):
        obj = active_growth(context, self)
        sess = bridge.session_for(obj)
        t0 = time.perf_counter()
        done, _ = sess.step(self.count, max_points=obj.velogrow.max_points)
        bridge.stream(obj, sess)
        bridge.save_state(obj, sess)
        s = sess.surface
        text = (f"{done} steps in {time.perf_counter() - t0:.2f} s; "
                f"{s.num_points:,} points, t = {s.time:.1f} s")
        if sess.over_budget:
            text = (f"stopped after {done} of {self.count} steps: "
                    + budget_message(obj, s, sess.too_fast))
        self.report({'INFO'}, text)
        return {'FINISHED'}


_PANEL = [('PANEL', "Panel", "The Bake panel's setting")]


def bake_options(context, method='PANEL', normals='PANEL'):
    """Surface.to_mesh's method and normals: the operator's, or the Bake panel's."""
    st = context.scene.velogrow
    method = st.bake_method if method == 'PANEL' else method
    normals = st.bake_normals if normals == 'PANEL' else normals
    return {"method": method.lower(), "normals": normals.lower()}


class VELOGROW_OT_bake(_Guarded, bpy.types.Operator):
    """Bake the active growth object into a mesh object"""
    bl_idname = "velogrow.bake"
    bl_label = "Bake Mesh"
    bl_options = {'REGISTER', 'UNDO'}

    decimate: IntProperty(name="Decimate to Faces", default=-1, min=-1,
                          description="Target face count; 0 keeps all; -1: the panel's value")
    method: EnumProperty(name="Faces", items=properties.BAKE_METHODS + _PANEL, default='PANEL')
    normals: EnumProperty(name="Normals", items=properties.BAKE_NORMALS + _PANEL, default='PANEL')
    name: StringProperty(name="Name", default="")

    def run(self, context):
        obj = active_growth(context, self, read_only=True)
        sess = bridge.session_for(obj)
        sess.wait()
        s = sess.surface
        dec = self.decimate if self.decimate >= 0 else context.scene.velogrow.bake_decimate
        wm = context.window_manager
        wm.progress_begin(0.0, 1.0)
        try:
            wm.progress_update(0.05)
            m = s.to_mesh(decimate=dec if dec > 0 else None,
                          **bake_options(context, self.method, self.normals))
            wm.progress_update(0.4)
            name = self.name or f"{obj.name} Baked"
            me = bridge.mesh_from_baked(name, m, s,
                                        progress=lambda f: wm.progress_update(0.4 + 0.6 * f))
        finally:
            wm.progress_end()
        baked = bpy.data.objects.new(name, me)
        context.collection.objects.link(baked)
        baked.matrix_world = obj.matrix_world.copy()
        baked["velogrow_source"] = obj.name
        baked["velogrow_time"] = float(s.time)
        self.report({'INFO'}, f"{baked.name}: {len(me.polygons):,} faces")
        return {'FINISHED'}


def _key_hidden(obj, frame, hidden, shown=(False, False)):
    """Keys obj's viewport and render visibility at frame: hidden, or (None)
    the flags ``shown``."""
    obj.hide_viewport, obj.hide_render = (hidden, hidden) if hidden is not None else shown
    obj.keyframe_insert("hide_viewport", frame=frame)
    obj.keyframe_insert("hide_render", frame=frame)


class VELOGROW_OT_bake_sequence(_Guarded, bpy.types.Operator):
    """Grow and bake a mesh every k steps, one object per frame (a growth animation)"""
    bl_idname = "velogrow.bake_sequence"
    bl_label = "Bake Sequence"
    bl_options = {'REGISTER', 'UNDO'}

    every: IntProperty(name="Every k Steps", default=-1, min=-1)
    count: IntProperty(name="Frames", default=-1, min=-1)
    hide_growth: BoolProperty(
        name="Hide Growth Object", default=True,
        description="Key the growth object hidden in viewports and renders on the sequence's "
        "frames (it shows the last frame's growth), so each frame shows its own mesh alone")

    def run(self, context):
        obj = active_growth(context, self)
        st = context.scene.velogrow
        every = self.every if self.every > 0 else st.bake_every
        count = self.count if self.count > 0 else st.bake_count
        sess = bridge.session_for(obj)
        sess.wait()  # a running growth: bake between two steps, as Bake does
        coll = bpy.data.collections.new(f"{obj.name} Sequence")
        context.scene.collection.children.link(coll)
        frame0 = context.scene.frame_current
        wm = context.window_manager
        wm.progress_begin(0, count)
        made, budget = 0, ""
        try:
            for k in range(count):
                if k:
                    sess.step(every, max_points=obj.velogrow.max_points)
                s = sess.surface
                if k and sess.over_budget:
                    # The growth stopped short of this frame's steps: no more frames.
                    budget = budget_message(obj, s, sess.too_fast)
                    break
                me = bridge.mesh_from_baked(f"{obj.name} {k:03d}",
                                            s.to_mesh(**bake_options(context)), s)
                o = bpy.data.objects.new(me.name, me)
                coll.objects.link(o)
                o.matrix_world = obj.matrix_world.copy()
                # Visible on its own frame only (the first mesh showed on every frame before
                # the sequence).
                for f, hidden in ((frame0 + k - 1, True), (frame0 + k, False),
                                  (frame0 + k + 1, True)):
                    _key_hidden(o, f, hidden)
                wm.progress_update(k + 1)
                made += 1
        except BaseException:
            if made == 0:  # nothing baked: no empty collection is left behind
                bpy.data.collections.remove(coll)
            raise
        finally:
            wm.progress_end()
        if self.hide_growth and made:
            # It stood in front of every frame's mesh, showing the last frame's growth.
            shown = (obj.hide_viewport, obj.hide_render)
            for f, hidden in ((frame0 - 1, None), (frame0, True), (frame0 + made - 1, True),
                              (frame0 + made, None)):
                _key_hidden(obj, f, hidden, shown)
        # The keys show one mesh per frame, but each object's own flags are those of its last
        # key (hidden): nothing showed at the current frame until the frame changed.
        context.scene.frame_set(frame0)
        bridge.stream(obj, sess)
        bridge.save_state(obj, sess)
        context.scene.frame_end = max(context.scene.frame_end, frame0 + made - 1)
        text = f"{made} meshes in '{coll.name}', frames {frame0}-{frame0 + made - 1}"
        if self.hide_growth and made:
            text += f"; '{obj.name}' is hidden on those frames"
        if budget:
            text = f"stopped after {made} of {count} frames: {budget}; {text}"
        self.report({'INFO'}, text)
        return {'FINISHED'}


CLASSES = (VELOGROW_OT_new_growth, VELOGROW_OT_new_recipe, VELOGROW_OT_grow, VELOGROW_OT_step,
           VELOGROW_OT_bake, VELOGROW_OT_bake_sequence)
