"""Operators that set velocities (thesis chapter 5) on the active growth object.

Locations are in world space (converted into the object's space); lengths
(radius, sigma, distance) are in point spacings, the surface's own units.
Each applied operator is one undo step: its result is stored in the object.
"""

import math

import bpy
import numpy as np
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty,
                       IntProperty, StringProperty)

from . import bridge, native
from .operators_growth import MAX_SPEED, _Guarded, active_growth
from .properties import LIMITS
from .session import SessionError

BLENDS = [('SET', "Set", "Replace the velocities"), ('ADD', "Add", "Add to the velocities"),
          ('MAX', "Max", "Keep the faster of the two")]


class _ShapeOperator(_Guarded):
    bl_options = {'REGISTER', 'UNDO'}

    limit: EnumProperty(name="Limit", items=LIMITS + [('PANEL', "Panel", "The panel's setting")],
                        default='PANEL')
    vertex_group: StringProperty(name="Vertex Group", default="")
    channel: StringProperty(name="Channel", default="")
    channel_label: IntProperty(name="Label", default=-1,
                               description="Label of an int channel; -1: the panel's")

    def run(self, context):
        obj = active_growth(context, self)
        sess = bridge.session_for(obj)
        sess.wait()  # a running growth: apply between two steps
        s = sess.surface
        st = context.scene.velogrow
        limit = st.limit if self.limit == 'PANEL' else self.limit
        group = self.vertex_group or st.vertex_group
        channel = self.channel or st.channel
        label = self.channel_label if self.channel_label >= 0 else st.channel_label
        mask = bridge.limit_mask(obj, s, limit, group, channel, label)
        restore = sess.checkpoint()
        try:
            text = self.apply(context, obj, s, mask)
            if sess.program.kind == "recipe":
                sess.touched = True
            bridge.stream(obj, sess)
            bridge.save_state(obj, sess)
        except BaseException:
            # Failed half-way: the session goes back to what the object stores.
            if restore is not None:
                restore()
                try:
                    bridge.stream(obj, sess)
                except Exception:
                    pass
            else:
                bridge.forget_session(obj)
            raise
        self.report({'INFO'}, text or self.bl_label)
        return {'FINISHED'}

    def apply(self, context, obj, s, mask):
        raise NotImplementedError


def _blend(self):
    return self.blend.lower()


class VELOGROW_OT_inflate(_ShapeOperator, bpy.types.Operator):
    """Velocity along the normals (inflation; negative shrinks)"""
    bl_idname = "velogrow.inflate"
    bl_label = "Inflate"
    speed: FloatProperty(name="Speed", default=1.0, soft_min=-5, soft_max=5)
    blend: EnumProperty(name="Blend", items=BLENDS, default='SET')

    def apply(self, context, obj, s, mask):
        native.vg.ops.inflate(s, self.speed, mask=mask, blend=_blend(self))
        return f"inflate {self.speed:g}"


class VELOGROW_OT_pull(_ShapeOperator, bpy.types.Operator):
    """Velocity along one direction: an axis, the view, or towards an object"""
    bl_idname = "velogrow.pull"
    bl_label = "Pull"
    speed: FloatProperty(name="Speed", default=1.0, soft_min=-5, soft_max=5)
    direction_mode: EnumProperty(name="Direction", items=[
        ('AXIS', "Axis", ""), ('VIEW', "View", ""), ('EMPTY', "Object", "")], default='AXIS')
    direction: FloatVectorProperty(name="Axis", default=(0.0, 0.0, 1.0), size=3)
    target: StringProperty(name="Target Object", default="")
    blend: EnumProperty(name="Blend", items=BLENDS, default='SET')

    def apply(self, context, obj, s, mask):
        from mathutils import Vector
        if self.direction_mode == 'AXIS':
            d = Vector(self.direction)
        elif self.direction_mode == 'VIEW':
            d = Vector(_view_dir(context))
        else:
            tgt = bpy.data.objects.get(self.target) or context.scene.velogrow.target
            if tgt is None:
                raise SessionError("choose a target object to pull towards")
            d = tgt.matrix_world.translation - obj.matrix_world.translation
        native.vg.ops.pull(s, bridge.direction_to_local(obj, d), self.speed, mask=mask,
                           blend=_blend(self))
        return f"pull {self.speed:g}"


def _view_dir(context):
    from mathutils import Vector
    rv3d = getattr(context, "region_data", None)
    if rv3d is None and context.screen is not None:
        for area in context.screen.areas:
            if area.type == 'VIEW_3D':
                rv3d = area.spaces.active.region_3d
                break
    if rv3d is None:
        raise SessionError("no 3D view to take the direction from; use Axis")
    return tuple(rv3d.view_rotation @ Vector((0.0, 0.0, -1.0)))


class _Located:
    location: FloatVectorProperty(name="Location", size=3, subtype='XYZ', unit='LENGTH',
                                  description="World-space point; the nearest surface point "
                                  "is the centre")

    def centre(self, obj, s):
        return bridge.world_to_local(obj, self.location)


class VELOGROW_OT_gaussian(_Located, _ShapeOperator, bpy.types.Operator):
    """A Gaussian bump (positive scale) or dent (negative) around a point"""
    bl_idname = "velogrow.gaussian"
    bl_label = "Gaussian"
    sigma: FloatProperty(name="Sigma", default=2.25, min=0.01)
    distance: FloatProperty(name="Distance", default=8.0, min=0.0)
    scale: FloatProperty(name="Scale", default=1.0, soft_min=-5, soft_max=5)
    blend: EnumProperty(name="Blend", items=BLENDS, default='SET')

    def apply(self, context, obj, s, mask):
        pts = native.vg.ops.gaussian(s, self.centre(obj, s), sigma=self.sigma,
                                     distance=self.distance, scale=self.scale, mask=mask,
                                     blend=_blend(self))
        return f"gaussian on {len(pts)} points"


def check_axis_speed(what, rate, s, axis, mask):
    """Gravity and twist move a point at rate x its distance from an axis through the
    object's origin: refuses a rate that starts the farthest point faster than MAX_SPEED.
    (The values' own bound let gravity 100 move a 10-spacing sphere at 1,000 spacings/s:
    a step took a minute and the surface failed its invariants.)"""
    p = np.asarray(s.positions, dtype=np.float64)
    if mask is not None:
        p = p[mask]
    if len(p) == 0:
        return
    a = np.asarray(axis, dtype=np.float64)
    far = float(np.max(np.linalg.norm(p - np.outer(p @ a, a), axis=1)))
    fastest = abs(rate) * far
    # Float rounding of `far` (10.00000045 for 10) must not refuse the value suggested.
    if fastest > MAX_SPEED * (1.0 + 1e-5):
        x = MAX_SPEED / far
        unit = 10.0 ** (math.floor(math.log10(x)) - 2)  # three digits, rounded down
        most = math.floor(x * (1.0 + 1e-5) / unit) * unit
        raise SessionError(
            f"{what} {rate:g} would move the points farthest from the axis ({far:.3g} "
            f"spacings out) at {fastest:.3g} spacings/s, more than {MAX_SPEED:g}; use at most "
            f"{most:g} here")


class VELOGROW_OT_gravity(_ShapeOperator, bpy.types.Operator):
    """Active: pull down in proportion to the distance from the vertical axis"""
    bl_idname = "velogrow.gravity"
    bl_label = "Gravity"
    strength: FloatProperty(name="Strength", default=0.1, soft_min=0, soft_max=1)
    duration: FloatProperty(name="Duration", default=0.0, min=0.0, description="0: until erased")

    def apply(self, context, obj, s, mask):
        axis = bridge.direction_to_local(obj, (0, 0, 1))
        check_axis_speed("Strength", self.strength, s, axis, mask)
        native.vg.ops.gravity(s, self.strength, axis_origin=(0, 0, 0), axis=axis,
                              direction=bridge.direction_to_local(obj, (0, 0, -1)),
                              duration=self.duration, mask=mask)
        return f"gravity {self.strength:g}"


class VELOGROW_OT_twist(_ShapeOperator, bpy.types.Operator):
    """Active: rotate around the object's vertical axis"""
    bl_idname = "velogrow.twist"
    bl_label = "Twist"
    angular_speed: FloatProperty(name="Angular Speed", default=0.2, subtype='ANGLE')
    angle: FloatProperty(name="Angle", default=0.0, min=0.0, subtype='ANGLE',
                         description="Stop after this angle; 0: until erased")
    axis: FloatVectorProperty(name="Axis", default=(0.0, 0.0, 1.0), size=3)

    def apply(self, context, obj, s, mask):
        axis = bridge.direction_to_local(obj, self.axis)
        check_axis_speed("Angular Speed (rad/s)", self.angular_speed, s, axis, mask)
        native.vg.ops.twist(s, pivot=(0, 0, 0), axis=axis, angular_speed=self.angular_speed,
                            angle=self.angle, mask=mask)
        return f"twist {math.degrees(self.angular_speed):.0f} deg/s"


class VELOGROW_OT_roughen(_ShapeOperator, bpy.types.Operator):
    """Roughening: cosine bumps over Voronoi regions at several octaves"""
    bl_idname = "velogrow.roughen"
    bl_label = "Roughen"
    regions: IntProperty(name="Regions", default=10, min=1, max=10000)
    multiplier: IntProperty(name="Multiplier", default=2, min=2, max=8)
    height: FloatProperty(name="Height", default=1.0)
    octaves: IntProperty(name="Octaves", default=3, min=1, max=8)
    seed: IntProperty(name="Seed", default=0, min=0)

    def apply(self, context, obj, s, mask):
        native.vg.ops.roughen(s, self.regions, self.multiplier, self.height, self.octaves,
                              seed=self.seed, mask=mask)
        return f"roughen {self.regions} regions"


class VELOGROW_OT_store_channel(_ShapeOperator, bpy.types.Operator):
    """Store the limited points (the selection, a vertex group) as an int channel of the
    surface (1 inside, 0 outside): unlike a vertex group, it follows the points as the
    surface grows and resamples, and is saved with the growth"""
    bl_idname = "velogrow.store_channel"
    bl_label = "Store as Channel"
    name: StringProperty(name="Name", default="region_mark")

    def apply(self, context, obj, s, mask):
        name = self.name.strip()
        if not name:
            raise SessionError("give the channel a name")
        kinds = s.channels
        if kinds.get(name, "int32") != "int32":
            raise SessionError(f"'{name}' is a float channel; pick another name")
        values = np.zeros(s.num_points, dtype=np.int32)
        values[np.ones(s.num_points, dtype=bool) if mask is None else mask] = 1
        s.set_channel(name, values)
        st = context.scene.velogrow
        st.channel, st.channel_label = name, 1
        return f"channel '{name}': {int(values.sum()):,} points"


class VELOGROW_OT_voronoi(_ShapeOperator, bpy.types.Operator):
    """Label Voronoi regions (int channel 'region'), e.g. to limit later operators"""
    bl_idname = "velogrow.voronoi"
    bl_label = "Voronoi Regions"
    regions: IntProperty(name="Regions", default=17, min=1, max=100000)
    iterations: IntProperty(name="Iterations", default=6, min=1, max=100)
    seed: IntProperty(name="Seed", default=0, min=0)

    def apply(self, context, obj, s, mask):
        labels = native.vg.ops.voronoi_regions(s, self.regions, self.iterations, seed=self.seed,
                                               mask=mask)
        s.colors = _label_colors(np.asarray(labels))
        obj.velogrow.color_mode = 'SURFACE'
        return f"{self.regions} regions"


def _label_colors(labels):
    rng = np.random.default_rng(12345)
    table = rng.uniform(0.2, 0.95, size=(int(labels.max(initial=0)) + 1, 3)).astype(np.float32)
    table[0] = 0.5
    return table[np.clip(labels, 0, None)]


class VELOGROW_OT_erase(_ShapeOperator, bpy.types.Operator):
    """Set the velocities to zero and stop the active operators"""
    bl_idname = "velogrow.erase"
    bl_label = "Erase Velocities"

    def apply(self, context, obj, s, mask):
        # Detach first: detaching an active operator (gravity, twist) takes its
        # contribution off the velocities, which would leave minus it behind
        # on velocities already zeroed.
        if mask is None:
            for name in native.vg.ops.active(s):
                native.vg.ops.detach(s, name)
            sess = bridge.session_for(obj)
            if isinstance(sess.program, BranchGrowth):  # the branch nets stop too
                sess.program = sess.program.inner
        native.vg.ops.erase(s, mask=mask)
        return "velocities erased"


class VELOGROW_OT_paint(_ShapeOperator, bpy.types.Operator):
    """Paint the surface color of the points (shown with Colors: Surface, baked)"""
    bl_idname = "velogrow.paint"
    bl_label = "Paint"
    color: FloatVectorProperty(name="Color", subtype='COLOR', default=(0.8, 0.2, 0.1), min=0.0,
                               max=1.0, size=3)

    def apply(self, context, obj, s, mask):
        native.vg.ops.paint_color(s, tuple(self.color), mask=mask)
        obj.velogrow.color_mode = 'SURFACE'
        return "painted"


class VELOGROW_OT_thorn(_Located, _ShapeOperator, bpy.types.Operator):
    """Thorn: a spike growing out of the surface at a point"""
    bl_idname = "velogrow.thorn"
    bl_label = "Thorn"
    radius: FloatProperty(name="Radius", default=6.0, min=0.1)
    thinness: FloatProperty(name="Thinness", default=2.0, min=0.0, max=8.0)
    scale: FloatProperty(name="Scale", default=1.0, min=0.0, soft_max=5)
    trend: EnumProperty(name="Trend", items=[
        ('NORMAL', "Normal", "Along the surface normal at the point"),
        ('VIEW', "View", "Towards the viewer"),
        ('VECTOR', "Vector", "Along Trend Vector (world space)")], default='NORMAL')
    trend_vector: FloatVectorProperty(name="Trend Vector", default=(0.0, 0.0, 1.0), size=3)
    duration: FloatProperty(name="Duration", default=0.0, min=0.0, description="0: until erased")

    def apply(self, context, obj, s, mask):
        if self.trend == 'NORMAL':
            trend = "normal"
        elif self.trend == 'VIEW':
            from mathutils import Vector
            trend = bridge.direction_to_local(obj, -Vector(_view_dir(context)))
        else:
            trend = bridge.direction_to_local(obj, self.trend_vector)
        r = native.vg.ops.thorn(s, self.centre(obj, s), radius=self.radius,
                                thinness=self.thinness, scale=self.scale, trend=trend,
                                duration=self.duration, mask=mask)
        return f"thorn on {len(r.base)} points"


class VELOGROW_OT_crater(_Located, _ShapeOperator, bpy.types.Operator):
    """Crater: a depression ringed by random peaks"""
    bl_idname = "velogrow.crater"
    bl_label = "Crater"
    radius: FloatProperty(name="Radius", default=4.0, min=0.1)
    depth: FloatProperty(name="Depth", default=1.0)
    peaks: IntProperty(name="Peaks", default=16, min=1, max=256)
    peak_height: FloatProperty(name="Peak Height", default=1.0)
    seed: IntProperty(name="Seed", default=0, min=0)

    def apply(self, context, obj, s, mask):
        r = native.vg.ops.crater(s, self.centre(obj, s), radius=self.radius, peaks=self.peaks,
                                 peak_height=self.peak_height, depth=self.depth, seed=self.seed,
                                 mask=mask)
        return f"crater on {len(r.points)} points"


class VELOGROW_OT_crack(_Located, _ShapeOperator, bpy.types.Operator):
    """Crack: a sinking tree of edges around a point"""
    bl_idname = "velogrow.crack"
    bl_label = "Crack"
    radius: FloatProperty(name="Radius", default=20.0, min=0.5)
    threshold: FloatProperty(name="Threshold", default=0.55, min=0.0, max=1.0)
    max_width: IntProperty(name="Max Width", default=5, min=1, max=50)
    speed: FloatProperty(name="Speed", default=1.0)
    seed: IntProperty(name="Seed", default=0, min=0)

    def apply(self, context, obj, s, mask):
        r = native.vg.ops.crack(s, self.centre(obj, s), threshold=self.threshold,
                                radius=self.radius, max_width=self.max_width, speed=self.speed,
                                seed=self.seed, mask=mask)
        return f"crack over {int(np.count_nonzero(r.selected))} points"


class BranchGrowth:
    """A session's program with branch nets (thesis 7.3, figure 7.28) placed by hand.

    Wraps the free growth: before every step each branch's moving ball sets
    the velocities of the points inside it (blended with theirs over its
    shell), its Petri net steps with the surface, and a finished branch's
    points come to rest. Vectorised numpy per step; runs in the session's
    worker thread like FreeGrowth.
    """

    kind = "free"
    finished = False

    def __init__(self, inner):
        self.inner = inner
        self.branches = []

    @property
    def surface(self):
        return self.inner.surface

    @surface.setter
    def surface(self, s):
        self.inner.surface = s

    @property
    def over_budget(self):
        return getattr(self.inner, "over_budget", False)

    @property
    def too_fast(self):
        return getattr(self.inner, "too_fast", False)

    def add(self, branch):
        self.branches.append(branch)

    @property
    def live(self):
        return [b for b in self.branches if b.state != "finished"]

    def _one_step(self, s):
        live = self.live
        if live:
            p = s.positions.astype(np.float64)
            v = s.velocities.astype(np.float64)
            add = np.zeros_like(p)
            weight = np.zeros(len(p))
            for b in live:
                speed = b.speed * (0.6 if b.state == "grow_half_sphere" else 1.0)
                vb = b.velocity(p, s.params.dt)
                if vb is None or speed <= 0.0:
                    continue
                add += vb
                weight += np.sqrt(np.einsum("ij,ij->i", vb, vb)) / speed
            w = np.clip(weight, 0.0, 1.0)[:, None]
            s.velocities = np.ascontiguousarray(v * (1.0 - w) + add, dtype=np.float32)
            for b in live:
                b.net.before_step(s)
        s.step()
        for b in live:
            b.net.advance(s)
            st = b.state
            if st != b.vg_place:
                b.vg_place, b.vg_steps_in = st, 0
            else:
                b.vg_steps_in += 1
            if st == "finished":  # its points come to rest
                p = s.positions.astype(np.float64)
                d = np.linalg.norm(p - b.centre, axis=1)
                w = 1.0 - np.clip((d - b.radius) / max(b.shell, 1e-6), 0.0, 1.0)
                s.velocities = np.ascontiguousarray(s.velocities * (1.0 - w)[:, None],
                                                    dtype=np.float32)

    def advance(self, n, budget_s, stop, max_points=None):
        return self.inner.advance(n, budget_s, stop, max_points, step=self._one_step)

    def describe(self):
        """The inner program's description plus every branch's state, from
        which restore_branches() continues them after undo or reopening."""
        d = self.inner.describe()
        d["branches"] = [branch_state(b) for b in self.branches]
        return d

    def close(self):
        self.inner.close()


def new_branch(s, k, seed_point, out, radius, speed, grow_steps, out_steps, angle,
               angular_speed, up_steps):
    branching = native.vg.recipes.branching
    b = branching.Branch(k, s, seed_point, out, radius, speed, grow_steps=grow_steps,
                         out_steps=out_steps, angle=angle, angular_speed=angular_speed,
                         up_steps=up_steps)
    b.vg_params = dict(seed=[float(x) for x in seed_point], grow_steps=int(grow_steps),
                       out_steps=int(out_steps), up_steps=int(up_steps))
    b.vg_place, b.vg_steps_in = b.state, 0
    return b


def branch_state(b):
    return dict(b.vg_params, k=b.k, out=[float(x) for x in b.out], radius=b.radius,
                shell=b.shell, speed=b.speed, angle=b.angle, angular_speed=b.angular_speed,
                theta=b.theta, centre=[float(x) for x in b.centre], place=b.state,
                steps_in=b.vg_steps_in)


def _remaining_net(d, dt):
    """The branch net from the place it was in, with the time already spent
    there taken off its way out (the entered place's operators already ran)."""
    branching = native.vg.recipes.branching
    spec = branching.branch_net(d["k"], d["seed"], d["grow_steps"], d["out_steps"],
                                d["angle"], d["angular_speed"], d["up_steps"])
    names = [p["name"] for p in spec["places"]]
    place = d["place"] if d["place"] in names else names[0]
    keep = names[names.index(place):]
    spec["places"] = [{"name": place, "initial": True}] + [
        p for p in spec["places"] if p["name"] in keep[1:]]
    spec["transitions"] = [tr for tr in spec["transitions"] if tr["from"] in keep]
    for tr in spec["transitions"]:
        if tr["from"] != place:
            continue
        if tr["kind"] == "timed":
            tr["steps"] = max(1, int(tr["steps"]) - int(d["steps_in"]))
        elif tr["kind"] == "conditional" and tr.get("query") == "elapsed_time":
            left = (d["angle"] - d["theta"]) / max(d["angular_speed"], 1e-9)
            tr["threshold"] = max(0.5 * dt, left)
    return native.vg.petri.PetriNet(spec)


def _finite_numbers(d):
    def ok(x):
        if isinstance(x, (list, tuple)):
            return all(ok(y) for y in x)
        return not isinstance(x, float) or math.isfinite(x)
    return all(ok(v) for v in d.values())


def restore_branches(obj, sess, program_json):
    """Continues the stored branch nets of a reloaded session (undo, reopen)."""
    from .session import parse_program
    try:
        prog = parse_program(program_json)
    except SessionError:
        return 0  # session_for reports it
    branches = prog.get("branches", ())
    if not isinstance(branches, list):
        return 0
    # A branch stored with a NaN or infinite number (older versions accepted
    # them) would poison every step: it is left out.
    branches = [d for d in branches if isinstance(d, dict) and _finite_numbers(d)]
    states = [d for d in branches if d.get("place") != "finished"]
    if not states or isinstance(sess.program, BranchGrowth) or sess.program.kind != "free":
        return 0
    s = sess.surface
    branching = native.vg.recipes.branching
    wrapper = BranchGrowth(sess.program)
    for d in branches:
        b = branching.Branch.__new__(branching.Branch)
        b.k = int(d["k"])
        b.out = np.asarray(d["out"], dtype=float)
        b.radius, b.shell, b.speed = float(d["radius"]), float(d["shell"]), float(d["speed"])
        b.angle, b.angular_speed = float(d["angle"]), float(d["angular_speed"])
        b.theta = float(d["theta"])
        b.centre = np.asarray(d["centre"], dtype=float)
        b.path = [b.centre.copy()]
        b.vg_params = {k: d[k] for k in ("seed", "grow_steps", "out_steps", "up_steps")}
        b.net = _remaining_net(d, float(s.params.dt))
        b.net.start(s)
        b.vg_place, b.vg_steps_in = b.state, int(d["steps_in"])
        wrapper.add(b)
    sess.program = wrapper
    return len(states)


class VELOGROW_OT_branch_net(_Located, _ShapeOperator, bpy.types.Operator):
    """Branch: a Petri net (thesis figure 7.28) grows a branch out of the surface at a point"""
    bl_idname = "velogrow.branch_net"
    bl_label = "Branch Net"
    radius: FloatProperty(name="Radius", default=2.2, min=0.5, soft_max=6.0,
                          description="Radius of the branch, in point spacings")
    speed: FloatProperty(name="Speed", default=1.0, min=0.05, soft_max=3.0)
    grow_steps: IntProperty(name="Bud Steps", default=12, min=1, max=10000,
                            description="Steps growing the half sphere (the bud)")
    out_steps: IntProperty(name="Out Steps", default=25, min=1, max=10000,
                           description="Steps growing the branch straight out")
    angle: FloatProperty(name="Turn Up", default=1.1, min=0.0, max=math.pi / 2,
                         subtype='ANGLE', description="How far the branch turns upwards")
    angular_speed: FloatProperty(name="Turn Speed", default=0.5, min=0.01, subtype='ANGLE')
    up_steps: IntProperty(name="Up Steps", default=50, min=0, max=10000,
                          description="Steps growing upwards after the turn")

    def apply(self, context, obj, s, mask):
        from .session import FreeGrowth
        sess = bridge.session_for(obj)
        prog = sess.program
        if prog.kind == "recipe" and not prog.finished:
            raise SessionError("a branch net needs free growth: let the recipe finish first")
        if not isinstance(prog, BranchGrowth):
            inner = prog if prog.kind == "free" else FreeGrowth(s)
            inner.surface = s
            prog = BranchGrowth(inner)
            sess.program = prog
        centre = self.centre(obj, s)
        p = s.positions
        if mask is not None:
            idx = np.flatnonzero(np.asarray(mask, dtype=bool))
            if len(idx) == 0:
                raise SessionError("the limit holds no points")
        else:
            idx = np.arange(len(p))
        best = int(idx[np.argmin(np.einsum("ij,ij->i", p[idx] - centre, p[idx] - centre))])
        out = np.asarray(s.normals[best], dtype=np.float64)
        if not np.all(np.isfinite(out)) or np.linalg.norm(out) < 1e-9:
            raise SessionError("no surface normal at that point")
        k = 0
        while f"branch{k}" in s.channels:
            k += 1
        prog.add(new_branch(s, k, p[best].astype(np.float64), out, self.radius, self.speed,
                            self.grow_steps, self.out_steps, self.angle, self.angular_speed,
                            self.up_steps))
        return f"branch net {k} at point {best}"


CLASSES = (VELOGROW_OT_inflate, VELOGROW_OT_pull, VELOGROW_OT_gaussian, VELOGROW_OT_gravity,
           VELOGROW_OT_twist, VELOGROW_OT_roughen, VELOGROW_OT_voronoi, VELOGROW_OT_store_channel,
           VELOGROW_OT_erase,
           VELOGROW_OT_paint, VELOGROW_OT_thorn, VELOGROW_OT_crater, VELOGROW_OT_crack,
           VELOGROW_OT_branch_net)
