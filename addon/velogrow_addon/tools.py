"""Viewport tools: point at a growth object, click, watch it grow.

One workspace tool per point operator (Thorn, Crater, Gaussian, Crack, Branch
Net) in the 3D viewport's toolbar (Object Mode). Hovering draws a brush circle
on the surface at the point under the mouse, oriented by the surface normal
and sized by the tool's radius; F (radius) and Shift-F (strength) resize it
interactively, Ctrl-wheel and [ / ] in steps. A click applies the operator at
the hit through bpy.ops (velogrow.thorn, ...), so each click is one undo step
and the Adjust Last Operation panel works; a Thorn's trend can follow the
click-drag. The settings live in scene.velogrow_tools and are remembered.

The hit is found on the streamed vertex positions (the surface as it is at
this tick): the points within a tolerance of the mouse ray, vectorised numpy,
nearest to the viewer. Nothing here touches the surface itself, so a running
growth keeps running while you hover; the operators wait for the step.
"""

import math

import bpy
import numpy as np
from bpy.app.handlers import persistent
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty
from mathutils import Vector

from . import bridge, native
from .errors import message, user_errors

KINDS = [('THORN', "Thorn", "A spike growing out of the surface"),
         ('CRATER', "Crater", "A depression ringed by peaks"),
         ('GAUSSIAN', "Gaussian", "A Gaussian bump (positive scale) or dent (negative)"),
         ('CRACK', "Crack", "A sinking tree of edges"),
         ('BRANCH', "Branch Net", "A Petri net grows a branch out of the surface")]

#: kind -> (radius property, strength property, operator idname)
_KIND = {
    'THORN': ("thorn_radius", "thorn_scale", "thorn"),
    'CRATER': ("crater_radius", "crater_depth", "crater"),
    'GAUSSIAN': ("gaussian_radius", "gaussian_scale", "gaussian"),
    'CRACK': ("crack_radius", "crack_speed", "crack"),
    'BRANCH': ("branch_radius", "branch_speed", "branch_net"),
}

_COLORS = {'THORN': (1.0, 0.85, 0.3, 0.95), 'CRATER': (0.45, 0.8, 1.0, 0.95),
           'GAUSSIAN': (0.6, 1.0, 0.55, 0.95), 'CRACK': (1.0, 0.5, 0.4, 0.95),
           'BRANCH': (0.85, 0.6, 1.0, 0.95)}


class VELOGROW_PG_tools(bpy.types.PropertyGroup):
    """The viewport tools' settings (scene.velogrow_tools); lengths in point spacings."""

    tolerance: FloatProperty(name="Pick Tolerance", default=1.5, min=0.1, soft_max=10.0,
                             description="How close to the mouse ray a point must be, in "
                             "point spacings")
    new_seed: BoolProperty(name="New Seed per Click", default=True,
                           description="Craters and cracks differ from click to click")
    thorn_radius: FloatProperty(name="Radius", default=6.0, min=0.1, soft_max=40.0)
    thorn_thinness: FloatProperty(name="Thinness", default=2.0, min=0.0, max=8.0)
    thorn_scale: FloatProperty(name="Scale", default=1.0, min=0.0, soft_max=5.0)
    thorn_trend: EnumProperty(name="Trend", items=[
        ('NORMAL', "Normal", "Along the surface normal at the point"),
        ('VIEW', "View", "Towards the viewer"),
        ('DRAG', "Drag", "Along the click-drag (a plain click uses the normal)")],
        default='NORMAL')
    thorn_duration: FloatProperty(name="Duration", default=0.0, min=0.0,
                                  description="Seconds the thorn grows; 0: until erased")
    crater_radius: FloatProperty(name="Radius", default=4.0, min=0.1, soft_max=40.0)
    crater_depth: FloatProperty(name="Depth", default=1.0, soft_min=-5.0, soft_max=5.0)
    crater_peaks: IntProperty(name="Peaks", default=16, min=1, max=256)
    crater_peak_height: FloatProperty(name="Peak Height", default=1.0, soft_max=5.0)
    crater_seed: IntProperty(name="Seed", default=0, min=0)
    gaussian_radius: FloatProperty(name="Radius", default=8.0, min=0.1, soft_max=60.0,
                                   description="Cut-off distance of the bump")
    gaussian_sigma: FloatProperty(name="Sigma", default=2.25, min=0.01, soft_max=20.0)
    gaussian_scale: FloatProperty(name="Scale", default=1.0, soft_min=-5.0, soft_max=5.0,
                                  description="Positive: a bump; negative: a dent")
    crack_radius: FloatProperty(name="Radius", default=20.0, min=0.5, soft_max=100.0)
    crack_threshold: FloatProperty(name="Threshold", default=0.55, min=0.0, max=1.0)
    crack_max_width: IntProperty(name="Max Width", default=5, min=1, max=50)
    crack_speed: FloatProperty(name="Speed", default=1.0, soft_min=-5.0, soft_max=5.0)
    crack_seed: IntProperty(name="Seed", default=0, min=0)
    branch_radius: FloatProperty(name="Radius", default=2.2, min=0.5, soft_max=6.0)
    branch_speed: FloatProperty(name="Speed", default=1.0, min=0.05, soft_max=3.0)
    branch_out_steps: IntProperty(name="Out Steps", default=25, min=1, max=10000)
    branch_angle: FloatProperty(name="Turn Up", default=1.1, min=0.0, max=math.pi / 2,
                                subtype='ANGLE')
    branch_up_steps: IntProperty(name="Up Steps", default=50, min=0, max=10000)


def settings(context):
    return context.scene.velogrow_tools


def radius_of(st, kind):
    return getattr(st, _KIND[kind][0])


# --- picking --------------------------------------------------------------------------


def _ray_frame(direction):
    """(3, 3) float32 columns u, v, d: the ray's direction d and two axes across it."""
    d = np.asarray(direction, dtype=np.float64)
    d = d / max(np.linalg.norm(d), 1e-30)
    a = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(d, a)
    u /= np.linalg.norm(u)
    v = np.cross(d, u)
    return np.stack([u, v, d], axis=1)


def nearest_on_ray(points, origin, direction, tolerance):
    """Index of the point nearest the viewer among those within ``tolerance``
    of the ray (origin + t direction, t > 0), or None. Vectorised numpy.

    The front-most points inside the pick cylinder are found first (a closed
    surface also crosses the cylinder on its far side); among those within a
    few tolerances of the nearest, the one closest to the ray wins. One
    float32 matrix product per call (about 10 ms for a million points)."""
    p = np.asarray(points).reshape(-1, 3)
    if len(p) == 0:
        return None
    frame = _ray_frame(direction)
    o = np.asarray(origin, dtype=np.float64) @ frame
    q = p.astype(np.float32, copy=False) @ frame.astype(np.float32)
    a = q[:, 0] - np.float32(o[0])
    b = q[:, 1] - np.float32(o[1])
    perp2 = a * a + b * b
    t = q[:, 2] - np.float32(o[2])
    idx = np.flatnonzero((perp2 <= tolerance * tolerance) & (t > 0.0))
    if len(idx) == 0:
        return None
    front = t[idx].min()
    near = idx[t[idx] <= front + 2.0 * tolerance]
    return int(near[np.argmin(perp2[near])])


def surface_normal(points, i, towards, reach=2.5):
    """Unit normal at point i from its neighbours within ``reach`` (the least
    principal direction of their spread), turned to face against ``towards``."""
    p = np.asarray(points).reshape(-1, 3)
    c = p[i].astype(np.float32)
    slab = np.flatnonzero(np.abs(p[:, 0] - c[0]) <= reach)  # a cheap pre-selection
    rel = p[slab].astype(np.float64) - c
    near = rel[np.einsum("ij,ij->i", rel, rel) <= reach * reach]
    n = None
    if len(near) >= 4:
        q = near - near.mean(axis=0)
        w, v = np.linalg.eigh(q.T @ q)
        n = v[:, 0]
    if n is None or not np.all(np.isfinite(n)):
        n = -np.asarray(towards, dtype=np.float64)
    n = n / max(np.linalg.norm(n), 1e-30)
    if n @ np.asarray(towards, dtype=np.float64) > 0.0:
        n = -n
    return n


class Hit:
    """Where the mouse ray meets a growth object's points (world and local)."""

    def __init__(self, obj, index, local, world, normal, distance):
        self.obj, self.index = obj, index
        self.local, self.world, self.normal = local, world, normal  # world Vectors
        self.distance = distance


def candidates(context):
    """The visible growth objects, the active one first."""
    act = context.active_object
    objs = [o for o in context.visible_objects if bridge.is_growth(o)]
    objs.sort(key=lambda o: o != act)
    return objs


def ray_hit(context, origin, direction, objects=None):
    """The nearest Hit of a world-space ray on the growth objects' points, or None."""
    tol = settings(context).tolerance
    best = None
    for obj in objects if objects is not None else candidates(context):
        mw = obj.matrix_world
        try:
            inv = bridge.world_inverse(obj)
        except bridge.SessionError:
            continue  # flattened to zero scale: no point of it can be hit
        o = inv @ Vector(origin)
        d = (inv.to_3x3() @ Vector(direction))
        if d.length < 1e-12:
            continue
        d.normalize()
        pts = bridge.streamed_positions(obj)
        i = nearest_on_ray(pts, o, d, tol)
        if i is None:
            continue
        local = Vector(pts[i].tolist())
        world = mw @ local
        dist = (world - Vector(origin)).length
        if best is not None and dist >= best.distance:
            continue
        n_local = surface_normal(pts, i, np.asarray(d))
        n = (inv.to_3x3().transposed() @ Vector(n_local.tolist())).normalized()
        best = Hit(obj, i, local, world, n, dist)
    if best is not None and objects is None and nearest_other_hit(context, origin, direction) < (
            best.distance * (1.0 - 1e-6)):
        return None  # behind another object: a click on a cube put a thorn on the hidden growth
    return best


def nearest_other_hit(context, origin, direction, casts=16):
    """World distance along the ray to the nearest visible object that is not a growth object
    (inf if none): growth objects and hidden ones are looked through."""
    deps = context.evaluated_depsgraph_get()
    start = Vector(origin)
    d = Vector(direction).normalized()
    o = start.copy()
    for _ in range(casts):
        hit, loc, _n, _i, ob, _m = context.scene.ray_cast(deps, o, d)
        if not hit:
            return math.inf
        ob = getattr(ob, "original", ob)
        if ob is not None and not bridge.is_growth(ob) and ob.visible_get():
            return (loc - start).length
        o = loc + d * (1e-5 * max(1.0, loc.length))  # past this hit, and on
    return math.inf


def mouse_ray(context, coord, region=None, rv3d=None):
    from bpy_extras import view3d_utils
    region = region or context.region
    rv3d = rv3d or context.region_data
    origin = view3d_utils.region_2d_to_origin_3d(region, rv3d, coord)
    direction = view3d_utils.region_2d_to_vector_3d(region, rv3d, coord)
    return origin, direction


def _view_vector(rv3d):
    return (rv3d.view_rotation @ Vector((0.0, 0.0, -1.0))).normalized()


# --- applying ---------------------------------------------------------------------------


def keep_growth(obj):
    """During a run the object holds the state of the last stop or operator;
    store the growth since then as its own undo step, so undoing a click
    returns to the surface as it was when clicked (not to the last stop)."""
    sess = bridge.session_for(obj)
    sess.wait()  # the batch in flight lands first
    bridge.stream(obj, sess)
    bridge.save_state(obj, sess)
    bpy.ops.ed.undo_push(message="Growth")


def apply_kind(context, kind, location, trend=None, undo=True):
    """Runs the kind's operator at a world location through bpy.ops (one undo
    step when ``undo``). ``trend`` is a world direction for a Thorn, or None
    (the settings' Normal / View). Returns the operator's result set."""
    st = settings(context)
    loc = tuple(location)
    obj = context.active_object
    if undo and bridge.is_growth(obj) and obj.velogrow.running:
        keep_growth(obj)
    if kind == 'THORN':
        kw = dict(radius=st.thorn_radius, thinness=st.thorn_thinness, scale=st.thorn_scale,
                  duration=st.thorn_duration)
        if trend is not None:
            kw.update(trend='VECTOR', trend_vector=tuple(trend))
        elif st.thorn_trend == 'VIEW':
            kw.update(trend='VIEW')
        else:
            kw.update(trend='NORMAL')
        op = bpy.ops.velogrow.thorn
    elif kind == 'CRATER':
        kw = dict(radius=st.crater_radius, depth=st.crater_depth, peaks=st.crater_peaks,
                  peak_height=st.crater_peak_height, seed=st.crater_seed)
        op = bpy.ops.velogrow.crater
    elif kind == 'GAUSSIAN':
        kw = dict(distance=st.gaussian_radius, sigma=st.gaussian_sigma,
                  scale=st.gaussian_scale, blend='ADD')
        op = bpy.ops.velogrow.gaussian
    elif kind == 'CRACK':
        kw = dict(radius=st.crack_radius, threshold=st.crack_threshold,
                  max_width=st.crack_max_width, speed=st.crack_speed, seed=st.crack_seed)
        op = bpy.ops.velogrow.crack
    elif kind == 'BRANCH':
        kw = dict(radius=st.branch_radius, speed=st.branch_speed,
                  out_steps=st.branch_out_steps, angle=st.branch_angle,
                  up_steps=st.branch_up_steps)
        op = bpy.ops.velogrow.branch_net
    else:
        raise ValueError(f"unknown tool kind {kind!r}")
    ret = op('EXEC_DEFAULT', undo, location=loc, **kw)
    if 'FINISHED' in ret and st.new_seed:
        if kind == 'CRATER':
            st.crater_seed += 1
        elif kind == 'CRACK':
            st.crack_seed += 1
    return ret


# --- hover state and drawing -------------------------------------------------------------

#: what the draw callback shows: {"region", "kind", "centre", "normal", "radius", "drag"}
_hover = {}
_draw_handle = None


def _set_hover(context, kind, hit, drag=None):
    region = context.region
    if hit is None:
        _hover.clear()
    else:
        try:
            unit, name = bridge.unit_length(hit.obj), hit.obj.name
        except ReferenceError:  # reloaded by an undo: keep the last size
            unit, name = _hover.get("unit", 1.0), _hover.get("obj", "")
        _hover.update(region=region.as_pointer() if region else 0, kind=kind,
                      centre=hit.world.copy(), normal=hit.normal.copy(), unit=unit, obj=name,
                      drag=drag)
    if context.area is not None:
        context.area.tag_redraw()


def _tool_kind(context):
    ws = context.workspace
    if ws is None or context.mode != 'OBJECT':
        return None
    try:
        tool = ws.tools.from_space_view3d_mode('OBJECT', create=False)
    except (TypeError, RuntimeError):
        return None
    if tool is None:
        return None
    return _TOOL_KINDS.get(tool.idname)


def circle_points(centre, normal, radius, segments=64):
    """(segments + 1, 3) points of a closed circle around ``normal``."""
    n = Vector(normal).normalized()
    u = n.orthogonal().normalized()
    v = n.cross(u)
    a = np.linspace(0.0, 2.0 * math.pi, segments + 1)
    c = np.asarray(centre, dtype=np.float64)
    pts = (c + radius * (np.cos(a)[:, None] * np.asarray(u) + np.sin(a)[:, None] *
                         np.asarray(v)))
    return pts.astype(np.float32)


def _draw():
    context = bpy.context
    h = _hover
    if not h or context.region is None or context.region.as_pointer() != h.get("region"):
        return
    kind = _tool_kind(context)
    if kind is None or kind != h.get("kind"):
        return
    import gpu
    from gpu_extras.batch import batch_for_shader
    st = settings(context)
    radius = radius_of(st, kind) * h["unit"]
    centre, normal = h["centre"], h["normal"]
    # Lift the ring off the points so it is not hidden by their spheres.
    lift = normal * (0.5 * h["unit"])
    ring = circle_points(centre + lift, normal, radius)
    inner = circle_points(centre + lift, normal, radius * 0.5, 32)
    shader = gpu.shader.from_builtin('UNIFORM_COLOR')
    gpu.state.blend_set('ALPHA')
    gpu.state.depth_test_set('NONE')
    gpu.state.line_width_set(2.0)
    shader.bind()
    shader.uniform_float("color", _COLORS[kind])
    batch_for_shader(shader, 'LINE_STRIP', {"pos": ring.tolist()}).draw(shader)
    shader.uniform_float("color", _COLORS[kind][:3] + (0.45,))
    batch_for_shader(shader, 'LINE_STRIP', {"pos": inner.tolist()}).draw(shader)
    tip = normal * radius
    if kind == 'THORN' and h.get("drag") is not None:
        tip = h["drag"] * radius
    elif kind == 'THORN' and st.thorn_trend == 'VIEW' and context.region_data is not None:
        tip = -_view_vector(context.region_data) * radius
    elif kind in ('CRATER', 'CRACK') or (kind == 'GAUSSIAN' and st.gaussian_scale < 0):
        tip = -tip * 0.5
    line = [tuple(centre + lift), tuple(centre + lift + tip)]
    shader.uniform_float("color", _COLORS[kind])
    batch_for_shader(shader, 'LINES', {"pos": line}).draw(shader)
    gpu.state.line_width_set(1.0)
    gpu.state.depth_test_set('LESS_EQUAL')
    gpu.state.blend_set('NONE')


# --- operators ---------------------------------------------------------------------------


class _ToolOp:
    kind: EnumProperty(name="Tool", items=KINDS, default='THORN', options={'SKIP_SAVE'})

    @classmethod
    def poll(cls, context):
        return (context.area is not None and context.area.type == 'VIEW_3D'
                and context.region_data is not None)


class VELOGROW_OT_tool_hover(_ToolOp, bpy.types.Operator):
    """Track the surface point under the mouse for the brush circle"""
    bl_idname = "velogrow.tool_hover"
    bl_label = "Growth Tool Hover"
    bl_options = {'INTERNAL'}

    def invoke(self, context, event):
        if native.load() is None:
            return {'PASS_THROUGH'}
        try:
            o, d = mouse_ray(context, (event.mouse_region_x, event.mouse_region_y))
            _set_hover(context, self.kind, ray_hit(context, o, d))
        except Exception:  # hovering never raises into the UI (e.g. mid-undo)
            _hover.clear()
        return {'PASS_THROUGH'}


class VELOGROW_OT_tool_apply(_ToolOp, bpy.types.Operator):
    """Apply the tool's operator where the mouse points at a growth object
    (a Thorn with Trend: Drag grows along the click-drag)"""
    bl_idname = "velogrow.tool_apply"
    bl_label = "Apply Growth Tool"
    bl_options = {'INTERNAL'}

    _hit = None
    _obj_name = ""
    _press = (0, 0)
    _trend = None

    def invoke(self, context, event):
        if native.load() is None:
            self.report({'ERROR'}, native.error)
            return {'CANCELLED'}
        coord = (event.mouse_region_x, event.mouse_region_y)
        try:
            o, d = mouse_ray(context, coord)
            hit = ray_hit(context, o, d)
        except user_errors() as exc:
            self.report({'ERROR'}, message(exc))
            return {'CANCELLED'}
        if hit is None:
            self.report({'INFO'}, "Point at a growth object's points to apply "
                        f"{self.kind.title()}")
            return {'CANCELLED'}
        self._hit, self._press, self._trend = hit, coord, None
        self._obj_name = hit.obj.name  # the object may be reloaded by an undo meanwhile
        _set_hover(context, self.kind, hit)
        context.window_manager.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def _drag_direction(self, context, coord):
        """World direction from the hit towards the mouse, in the view plane
        through the hit, or None for a short drag."""
        dx, dy = coord[0] - self._press[0], coord[1] - self._press[1]
        if dx * dx + dy * dy < 12 * 12:
            return None
        from bpy_extras import view3d_utils
        p = view3d_utils.region_2d_to_location_3d(context.region, context.region_data, coord,
                                                  self._hit.world)
        v = p - self._hit.world
        return v.normalized() if v.length > 1e-9 else None

    def modal(self, context, event):
        coord = (event.mouse_region_x, event.mouse_region_y)
        if event.type in {'ESC', 'RIGHTMOUSE'}:
            _set_hover(context, self.kind, self._hit)
            return {'CANCELLED'}
        if event.type == 'MOUSEMOVE':
            if self.kind == 'THORN' and settings(context).thorn_trend == 'DRAG':
                self._trend = self._drag_direction(context, coord)
                _set_hover(context, self.kind, self._hit, drag=self._trend)
            return {'RUNNING_MODAL'}
        if event.type == 'LEFTMOUSE' and event.value == 'RELEASE':
            return self._apply(context)
        return {'RUNNING_MODAL'}

    def _apply(self, context):
        hit = self._hit
        obj = bpy.data.objects.get(self._obj_name)
        if obj is None or not bridge.is_growth(obj):
            self.report({'ERROR'}, "the growth object is gone")
            return {'CANCELLED'}
        if context.view_layer.objects.active != obj:
            for o in context.selected_objects:
                o.select_set(False)
            obj.select_set(True)
            context.view_layer.objects.active = obj
        trend = None
        if self.kind == 'THORN' and settings(context).thorn_trend == 'DRAG':
            trend = self._trend  # None: a plain click grows along the normal
        try:
            ret = apply_kind(context, self.kind, hit.world, trend=trend)
        except user_errors() as exc:
            self.report({'ERROR'}, message(exc))
            return {'CANCELLED'}
        _set_hover(context, self.kind, hit)
        return {'FINISHED'} if 'FINISHED' in ret else {'CANCELLED'}


class VELOGROW_OT_tool_resize(_ToolOp, bpy.types.Operator):
    """Resize the brush: move the mouse, click or Enter to confirm, Esc to cancel;
    with a factor, scale it in one step (Ctrl-wheel, [ and ])"""
    bl_idname = "velogrow.tool_resize"
    bl_label = "Resize Growth Tool"
    bl_options = {'INTERNAL'}

    mode: EnumProperty(name="Mode", items=[('RADIUS', "Radius", ""),
                                           ('STRENGTH', "Strength", "")], default='RADIUS',
                       options={'SKIP_SAVE'})
    factor: FloatProperty(name="Factor", default=0.0, options={'SKIP_SAVE'},
                          description="Scale by this factor at once; 0: interactively")

    _start = 0.0
    _ref = 1.0
    _centre2d = None

    def _prop(self):
        return _KIND[self.kind][0 if self.mode == 'RADIUS' else 1]

    def invoke(self, context, event):
        st = settings(context)
        name = self._prop()
        if self.factor > 0.0:
            prop = st.bl_rna.properties[name]
            value = getattr(st, name) * self.factor
            hard_max = getattr(prop, "hard_max", value)
            setattr(st, name, min(max(value, prop.hard_min), hard_max))
            if context.area is not None:
                context.area.tag_redraw()
            return {'FINISHED'}
        self._start = getattr(st, name)
        mouse = Vector((event.mouse_region_x, event.mouse_region_y))
        # As sculpt mode's F: the mouse starts on the brush circle's rim and the
        # value follows its distance from the centre (to the left of the mouse).
        self._ref = self._radius_px(context) if self.mode == 'RADIUS' else 100.0
        self._centre2d = mouse - Vector((self._ref, 0.0))
        context.window_manager.modal_handler_add(self)
        self._status(context)
        return {'RUNNING_MODAL'}

    def _radius_px(self, context):
        """The brush circle's radius on screen, in pixels (100 off the surface)."""
        from bpy_extras import view3d_utils
        rv3d = context.region_data
        if not _hover or _hover.get("kind") != self.kind or rv3d is None:
            return 100.0
        c = _hover["centre"]
        right = rv3d.view_rotation @ Vector((1.0, 0.0, 0.0))
        r = radius_of(settings(context), self.kind) * _hover["unit"]
        a = view3d_utils.location_3d_to_region_2d(context.region, rv3d, c)
        b = view3d_utils.location_3d_to_region_2d(context.region, rv3d, c + right * r)
        if a is None or b is None:
            return 100.0
        return min(max((b - a).length, 5.0), 2000.0)

    def _status(self, context, text=None):
        if context.workspace is not None:
            if text is None:
                st = settings(context)
                text = (f"{self.kind.title()} {self.mode.lower()}: "
                        f"{getattr(st, self._prop()):.3g}  |  click / Enter: confirm, "
                        "Esc / right-click: cancel")
            context.workspace.status_text_set(text or None)

    def modal(self, context, event):
        st = settings(context)
        name = self._prop()
        if event.type == 'MOUSEMOVE':
            mouse = Vector((event.mouse_region_x, event.mouse_region_y))
            f = max((mouse - self._centre2d).length, 1.0) / self._ref
            prop = st.bl_rna.properties[name]
            value = self._start * f
            setattr(st, name, min(max(value, prop.hard_min), prop.hard_max))
            self._status(context)
            if context.area is not None:
                context.area.tag_redraw()
            return {'RUNNING_MODAL'}
        if event.type in {'LEFTMOUSE', 'RET', 'NUMPAD_ENTER'} and event.value == 'PRESS':
            self._status(context, "")
            return {'FINISHED'}
        if event.type in {'ESC', 'RIGHTMOUSE'} and event.value == 'PRESS':
            setattr(st, name, self._start)
            self._status(context, "")
            if context.area is not None:
                context.area.tag_redraw()
            return {'CANCELLED'}
        return {'RUNNING_MODAL'}


# --- workspace tools ----------------------------------------------------------------------


def _tool_keymap(kind):
    k = [("kind", kind)]
    return (
        ("velogrow.tool_apply", {"type": 'LEFTMOUSE', "value": 'PRESS'}, {"properties": k}),
        ("velogrow.tool_hover", {"type": 'MOUSEMOVE', "value": 'ANY'}, {"properties": k}),
        ("velogrow.tool_resize", {"type": 'F', "value": 'PRESS'},
         {"properties": k + [("mode", 'RADIUS')]}),
        ("velogrow.tool_resize", {"type": 'F', "value": 'PRESS', "shift": True},
         {"properties": k + [("mode", 'STRENGTH')]}),
        ("velogrow.tool_resize", {"type": 'WHEELUPMOUSE', "value": 'PRESS', "ctrl": True},
         {"properties": k + [("factor", 1.1)]}),
        ("velogrow.tool_resize", {"type": 'WHEELDOWNMOUSE', "value": 'PRESS', "ctrl": True},
         {"properties": k + [("factor", 1.0 / 1.1)]}),
        ("velogrow.tool_resize", {"type": 'RIGHT_BRACKET', "value": 'PRESS'},
         {"properties": k + [("factor", 1.1)]}),
        ("velogrow.tool_resize", {"type": 'LEFT_BRACKET', "value": 'PRESS'},
         {"properties": k + [("factor", 1.0 / 1.1)]}),
    )


#: kind -> the settings drawn in the tool header / sidebar
_SETTINGS = {
    'THORN': ("thorn_radius", "thorn_thinness", "thorn_scale", "thorn_trend",
              "thorn_duration"),
    'CRATER': ("crater_radius", "crater_depth", "crater_peaks", "crater_peak_height",
               "crater_seed", "new_seed"),
    'GAUSSIAN': ("gaussian_radius", "gaussian_sigma", "gaussian_scale"),
    'CRACK': ("crack_radius", "crack_threshold", "crack_max_width", "crack_speed",
              "crack_seed", "new_seed"),
    'BRANCH': ("branch_radius", "branch_speed", "branch_out_steps", "branch_angle",
               "branch_up_steps"),
}


def _make_tool(kind, label, icon, doc):
    def draw_settings(context, layout, tool):
        st = settings(context)
        for name in _SETTINGS[kind]:
            layout.prop(st, name)
        layout.prop(st, "tolerance")

    return type(f"VELOGROW_WT_{kind.lower()}", (bpy.types.WorkSpaceTool,), {
        "__doc__": doc,
        "bl_space_type": 'VIEW_3D',
        "bl_context_mode": 'OBJECT',
        "bl_idname": f"velogrow.tool_{kind.lower()}",
        "bl_label": label,
        "bl_description": doc + ". Click on a growth object; F / Shift-F: radius / strength",
        "bl_icon": icon,
        "bl_widget": None,
        "bl_keymap": _tool_keymap(kind),
        "draw_settings": staticmethod(draw_settings),
    })


TOOLS = (
    _make_tool('THORN', "Thorn", "ops.curves.sculpt_add", "Grow a thorn where you click"),
    _make_tool('CRATER', "Crater", "ops.mesh.inset", "Sink a crater where you click"),
    _make_tool('GAUSSIAN', "Gaussian", "ops.transform.push_pull",
               "Raise a Gaussian bump (or dent) where you click"),
    _make_tool('CRACK', "Crack", "ops.mesh.knife_tool", "Open a crack where you click"),
    _make_tool('BRANCH', "Branch Net", "ops.curve.draw",
               "Start a branch (a Petri net) where you click"),
)
_TOOL_KINDS = {t.bl_idname: k for t, k in zip(TOOLS, _KIND)}

#: Object Mode shortcuts that pick the tools (Shift-Alt + a letter; all free in 3.4-4.5).
SHORTCUTS = {'THORN': 'T', 'CRATER': 'C', 'GAUSSIAN': 'G', 'CRACK': 'K', 'BRANCH': 'B'}
_keymaps = []

CLASSES = (VELOGROW_PG_tools, VELOGROW_OT_tool_hover, VELOGROW_OT_tool_apply,
           VELOGROW_OT_tool_resize)


@persistent
def _continue_branches(*_args):
    """After undo, redo or opening a file: reloaded sessions continue their
    branch nets (the program JSON of the object holds their state)."""
    from .operators_shape import restore_branches
    bridge.drop_stale_sessions()
    for obj in bpy.data.objects:
        if not bridge.is_growth(obj) or '"branches"' not in obj.get(bridge.PROGRAM_KEY, ""):
            continue
        try:
            restore_branches(obj, bridge.session_for(obj), obj.get(bridge.PROGRAM_KEY, ""))
        except Exception as exc:  # never break undo or loading
            print(f"velogrow: could not continue the branch nets of {obj.name}: {exc}")


_HANDLERS = ("undo_post", "redo_post", "load_post")


def register_tools():
    global _draw_handle
    if _keymaps or any(hasattr(tool, "_bl_tool") for tool in TOOLS):
        unregister_tools()  # idempotent: a second register replaces the first
    for name in _HANDLERS:
        lst = getattr(bpy.app.handlers, name)
        for h in [h for h in lst if getattr(h, "__name__", "") == _continue_branches.__name__
                  and getattr(h, "__module__", "") == __name__]:
            lst.remove(h)
        lst.append(_continue_branches)
    bpy.types.Scene.velogrow_tools = PointerProperty(type=VELOGROW_PG_tools)
    first = True
    for tool in TOOLS:
        bpy.utils.register_tool(tool, after=None if first else {TOOLS[0].bl_idname},
                                separator=first, group=False)
        first = False
    kc = bpy.context.window_manager.keyconfigs.addon
    if kc is not None:
        km = kc.keymaps.new(name="Object Mode", space_type='EMPTY')
        for tool, kind in zip(TOOLS, _KIND):
            kmi = km.keymap_items.new("wm.tool_set_by_id", SHORTCUTS[kind], 'PRESS',
                                      shift=True, alt=True)
            kmi.properties.name = tool.bl_idname
            _keymaps.append((km, kmi))
    if not bpy.app.background and _draw_handle is None:
        _draw_handle = bpy.types.SpaceView3D.draw_handler_add(_draw, (), 'WINDOW', 'POST_VIEW')


def unregister_tools():
    global _draw_handle
    for name in _HANDLERS:
        lst = getattr(bpy.app.handlers, name)
        for h in [h for h in lst if getattr(h, "__name__", "") == _continue_branches.__name__
                  and getattr(h, "__module__", "") == __name__]:
            lst.remove(h)
    if _draw_handle is not None:
        bpy.types.SpaceView3D.draw_handler_remove(_draw_handle, 'WINDOW')
        _draw_handle = None
    for km, kmi in _keymaps:
        try:
            km.keymap_items.remove(kmi)
        except (ReferenceError, RuntimeError):
            pass
    _keymaps.clear()
    for tool in reversed(TOOLS):
        if not hasattr(tool, "_bl_tool"):
            continue  # not registered (unregister runs twice when re-enabling)
        try:
            bpy.utils.unregister_tool(tool)
        except Exception:  # bpy.utils raises plain Exception: "Unable to remove"
            if hasattr(tool, "_bl_tool"):
                del tool._bl_tool
    _hover.clear()
    if hasattr(bpy.types.Scene, "velogrow_tools"):
        del bpy.types.Scene.velogrow_tools
