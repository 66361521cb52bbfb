"""Data transfer between velogrow surfaces and Blender data.

Everything here moves whole arrays (foreach_get / foreach_set with float32 or
int32 buffers); there is no per-point Python loop on a tick. A growth object
is a vertex mesh (one vertex per surface point, in point order) with a
Geometry Nodes "Mesh to Points" modifier, so it draws and renders as spheres;
or, displayed as a surface, the same vertices with the surface's triangles,
so its colors show in Solid (Attribute color), Material Preview and renders.
Its surface lives in object space in units of the point spacing (r_max = 1,
the thesis' units); the object's scale holds the real spacing, so recipes and
operator parameters look the same at any size.
"""

import base64
import math
import re
import uuid

import bpy
import numpy as np
from mathutils import Matrix, Vector

from . import native
from .session import Session, SessionError

STATE_KEY = "velogrow_state"
PROGRAM_KEY = "velogrow_program"
STATE_PREFIX = "velogrow-b64:"
COLOR_ATTR = "velogrow_color"
GROUP_PREFIX = "velogrow points"

#: uid -> Session; rebuilt lazily from the .blend (after load or undo).
_sessions = {}


# --- sessions -------------------------------------------------------------------


def is_growth(obj):
    return obj is not None and obj.type == 'MESH' and obj.velogrow.is_growth


def linked(obj):
    """Whether obj, or its mesh, comes from another file (linked or overridden)."""
    override = getattr(obj, "override_library", None)
    return (obj.library is not None or getattr(obj.data, "library", None) is not None
            or (override is not None and override.reference is not None))


def require_local(obj):
    """Raises SessionError when obj's growth cannot be kept: Blender saves no
    change to data linked from another file, and a library override cannot
    override the stored growth (a custom property), so growing either looked
    fine until the file was saved and reopened at the library's state."""
    make_local = "make it local (Object > Relations > Make Local) to grow it"
    if obj.library is not None:
        raise SessionError(f"'{obj.name}' is linked from {obj.library.filepath}, and Blender "
                           f"does not save changes to linked data; {make_local}")
    override = getattr(obj, "override_library", None)
    if override is not None and override.reference is not None:
        lib = override.reference.library
        where = f" of {lib.filepath}" if lib is not None else ""
        raise SessionError(f"'{obj.name}' is a library override{where}; its growth cannot "
                           f"be overridden, so changes would be lost at save: {make_local}")
    lib = getattr(obj.data, "library", None)
    if lib is not None:
        raise SessionError(f"the mesh of '{obj.name}' is linked from {lib.filepath}, and "
                           "Blender does not save changes to linked data; make it local "
                           "(Object > Relations > Make Local > Selected Objects and Data) "
                           "to grow it")


def session_for(obj):
    """The live session of a growth object, restored from its stored state."""
    if not is_growth(obj):
        raise SessionError(f"'{getattr(obj, 'name', obj)}' is not a growth object")
    props = obj.velogrow
    sess = _sessions.get(props.uid)
    if sess is not None and getattr(sess, "owner", None) not in (None, obj.name):
        # A duplicate (Shift-D) carries the same uid: give it its own session. The owner
        # may have been renamed and its old name given to another object: that is no copy.
        other = bpy.data.objects.get(sess.owner)
        if other is not None and is_growth(other) and other.velogrow.uid == props.uid:
            props.uid = uuid.uuid4().hex
            sess = None
    if sess is None:
        drop_orphan_sessions()  # deleted objects' sessions go when another opens
        if STATE_KEY not in obj:
            raise SessionError(f"'{obj.name}' has no stored growth state")
        program = obj.get(PROGRAM_KEY, "")
        sess = Session.from_state(stored_state(obj), program)
        sess.revision = props.revision
        _sessions[props.uid] = sess
        if '"branches"' in program:
            # Its branch nets go on (they were restored only after undo or a file load: after
            # the add-on was re-enabled, or in a copy, they were dropped at the next save).
            from .operators_shape import restore_branches  # it imports this module
            try:
                restore_branches(obj, sess, program)
            except Exception as exc:  # as after undo: the growth itself still opens
                print(f"velogrow: could not continue the branch nets of {obj.name}: {exc}")
    sess.owner = obj.name
    return sess


def separate_duplicates():
    """Gives every copy of a growth object (Shift-D, Alt-D, copy-paste) its own
    uid, session and points node group. A copy carries the original's uid, so
    a save wrote the original's live growth into the copy too, and they shared
    the node group, so the copy's point radius or display changed the
    original's. A copy made of the original as it is now (its stored state is
    the original's: Shift-D, Alt-D) gets the original's growth as the viewport
    shows it (a batch in flight lands first); one that stores another state
    (pasted after the original grew on, or from another file) keeps its own.
    Returns the objects given a new uid."""
    from . import tick  # tick imports this module
    by_uid = {}
    for o in bpy.data.objects:
        if is_growth(o) and o.library is None:  # linked from another file: read-only
            by_uid.setdefault(o.velogrow.uid, []).append(o)
    moved = []
    for uid, objs in by_uid.items():
        if len(objs) < 2:
            continue
        sess = _sessions.get(uid)
        owner = getattr(sess, "owner", None)
        keep = next((o for o in objs if o.name == owner), objs[0])
        stored = (keep.get(STATE_KEY), keep.get(PROGRAM_KEY))
        state = None
        for o in objs:
            if o is keep:
                continue
            if sess is not None and (o.get(STATE_KEY), o.get(PROGRAM_KEY)) == stored and \
                    _separated(o, keep, sess):
                release_part(o, keep)
                continue
            o.velogrow.uid = uuid.uuid4().hex
            o.velogrow.running = False  # a run goes on with the original only
            moved.append(o)
            if sess is None or (o.get(STATE_KEY), o.get(PROGRAM_KEY)) != stored:
                continue  # no live growth, or a copy of another state: its own stands
            if state is None:
                tick.settle(keep, sess)
                state = sess.to_state()
            _store(o, *state)  # its session is made from it when first used
    groups = {}
    for o in bpy.data.objects:
        ng = points_group(o) if is_growth(o) and o.library is None else None
        if ng is not None:
            groups.setdefault(ng.name, []).append(o)
    for objs in groups.values():
        for o in objs[1:]:
            mod = o.modifiers.get(GROUP_PREFIX)
            mod.node_group = mod.node_group.copy()
            update_display(o)
    return moved


def _separated(obj, source, sess):
    """Whether obj is a part split off source (Separate, P), not a copy: each
    holds only some of the points source last showed."""
    shown = getattr(sess, "last_points", None)
    return (shown is not None and obj.data is not source.data
            and _vertex_count(obj) < shown and _vertex_count(source) < shown)


def _vertex_count(obj):
    if obj.mode == 'EDIT':  # Separate runs in Edit Mode: the mesh updates on leaving it
        import bmesh
        return len(bmesh.from_edit_mesh(obj.data).verts)
    return len(obj.data.vertices)


def release_part(obj, source):
    """Makes a part separated from a growth object (Separate, P) a plain mesh.
    It carried the whole growth, so its first step replaced the part with a
    copy of all of it."""
    obj.velogrow.is_growth = False
    obj.velogrow.uid = ""
    obj.velogrow.running = False
    for key in (STATE_KEY, PROGRAM_KEY):
        if key in obj:
            del obj[key]
    mod = obj.modifiers.get(GROUP_PREFIX)
    if mod is not None and mod.node_group is not None:
        mod.node_group = mod.node_group.copy()  # its radius is no longer the growth's
    print(f"velogrow: '{obj.name}', separated from the growth '{source.name}', is a plain mesh; "
          "a growth cannot be split (bake it, then separate the baked mesh)")


def mesh_change(obj, sess):
    """A warning when obj's mesh no longer has a vertex per point of its growth
    (a Join, a Separate, vertices added or deleted in Edit Mode): the next
    stream replaces it; "" when it has."""
    expected = getattr(sess, "last_points", None)
    if expected is None:
        expected = sess.surface.num_points
    have = len(obj.data.vertices)
    if have == expected:
        return ""
    return (f"'{obj.name}' has {have:,} vertices but its growth {expected:,} points: its mesh "
            "was changed (Join, Separate, Edit Mode) and the growth replaces it now; Ctrl-Z "
            "brings the change back. Bake the growth (Bake Mesh) to join or split it")


def make_mesh_single_user(obj):
    """Gives obj a copy of its mesh when other objects use it too (a linked
    duplicate, Alt-D): each growth object streams its own surface into its
    mesh. Returns the names of the objects it shared the mesh with."""
    me = obj.data
    if me.users <= 1 + int(me.use_fake_user):
        return []
    others = [o.name for o in bpy.data.objects if o.data == me and o != obj]
    if others:
        obj.data = me.copy()
    return others


def stored_state(obj):
    """The surface bytes stored in the object."""
    raw = obj[STATE_KEY]
    if isinstance(raw, str) and raw.startswith(STATE_PREFIX):
        try:
            return base64.b64decode(raw[len(STATE_PREFIX):], validate=True)
        except ValueError as exc:
            raise SessionError(f"the stored growth state is unreadable: {exc}") from exc
    return raw.encode("latin-1") if isinstance(raw, str) else bytes(raw)


def register_session(obj, sess):
    obj.velogrow.uid = uuid.uuid4().hex
    sess.owner = obj.name
    _sessions[obj.velogrow.uid] = sess


def _store(obj, data, prog):
    # Base64: Blender 4.x truncates byte strings at a NUL when it writes them.
    obj[STATE_KEY] = STATE_PREFIX + base64.b64encode(data).decode("ascii")
    obj[PROGRAM_KEY] = prog


def save_state(obj, sess):
    """Writes the idle session into the object (the .blend and undo hold it)."""
    _store(obj, *sess.to_state())
    sess.revision = max(sess.revision, obj.velogrow.revision) + 1
    obj.velogrow.revision = sess.revision


def drop_stale_sessions():
    """After undo/redo: a session whose object now holds another revision is
    reloaded from the object's state when next used."""
    live = {}
    for obj in bpy.data.objects:
        if obj.type == 'MESH' and obj.velogrow.is_growth:
            live[obj.velogrow.uid] = obj
    for uid in list(_sessions):
        obj = live.get(uid)
        sess = _sessions[uid]
        if obj is None or obj.velogrow.revision != sess.revision:
            sess.close()
            del _sessions[uid]
    return len(live)


def object_for_uid(uid, name=""):
    """The growth object holding session ``uid`` (the one named ``name`` if a
    duplicate still shares the uid), or None."""
    if not uid:
        return None
    obj = bpy.data.objects.get(name) if name else None
    if is_growth(obj) and obj.velogrow.uid == uid:
        return obj
    return next((o for o in bpy.data.objects if is_growth(o) and o.velogrow.uid == uid), None)


def forget_session(obj):
    """Closes obj's session; the next use reloads it from the stored state."""
    sess = _sessions.pop(obj.velogrow.uid, None)
    if sess is not None:
        sess.close()


def drop_orphan_sessions():
    """Closes the sessions whose object was deleted. Returns how many."""
    if not _sessions:
        return 0
    live = {o.velogrow.uid for o in bpy.data.objects if is_growth(o)}
    gone = [uid for uid in _sessions if uid not in live]
    for uid in gone:
        _sessions.pop(uid).close()
    return len(gone)


def save_all():
    """Stops every session's worker and stores its growth in its object (the
    add-on being disabled: nothing grown is lost). Returns the objects saved."""
    saved = []
    for uid, sess in list(_sessions.items()):
        obj = object_for_uid(uid, getattr(sess, "owner", ""))
        try:
            sess.stop()
        except Exception as exc:  # a failed batch: the state before it is kept
            print(f"velogrow: {exc}")
        if obj is None:
            continue
        try:
            save_state(obj, sess)
            saved.append(obj.name)
            if obj.mode == 'OBJECT':
                stream(obj, sess)
        except Exception as exc:  # never block disabling
            print(f"velogrow: could not store {obj.name}: {exc}")
    return saved


def close_all():
    for sess in _sessions.values():
        sess.close()
    _sessions.clear()


# --- units ----------------------------------------------------------------------


def world_inverse(obj):
    """obj.matrix_world inverted; SessionError naming the object when it has none."""
    try:
        return obj.matrix_world.inverted()
    except ValueError:  # "Matrix.invert(ed): matrix does not have an inverse"
        scale = ", ".join(f"{v:g}" for v in obj.matrix_world.to_scale())
        raise SessionError(f"'{obj.name}' is flattened (world scale {scale}), so a point or "
                           "direction cannot be placed on it: give its scale (and its parents') "
                           "non-zero values") from None


def world_to_local(obj, location):
    return np.asarray(world_inverse(obj) @ Vector(location), dtype=np.float32)


def local_to_world(obj, location):
    return np.asarray(obj.matrix_world @ Vector(location), dtype=np.float32)


def direction_to_local(obj, direction):
    d = world_inverse(obj).to_3x3() @ Vector(direction)
    if d.length < 1e-12:
        raise SessionError("the direction has zero length")
    d.normalize()
    return np.asarray(d, dtype=np.float32)


def unit_length(obj):
    """World length of one surface unit (the point spacing)."""
    s = obj.matrix_world.to_scale()
    return (abs(s.x) + abs(s.y) + abs(s.z)) / 3.0


# --- the point-cloud object ---------------------------------------------------------


def color_material(name, attribute):
    """The material `name` (made once; a user's edits to it stay): a Principled BSDF whose
    base colour is the point attribute `attribute`."""
    mat = bpy.data.materials.get(name)
    if mat is not None:
        return mat
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nt = mat.node_tree
    bsdf = next(n for n in nt.nodes if n.type == 'BSDF_PRINCIPLED')
    attr = nt.nodes.new("ShaderNodeAttribute")
    attr.attribute_name = attribute
    attr.location = (-300, 200)
    nt.links.new(attr.outputs["Color"], bsdf.inputs["Base Color"])
    rough = bsdf.inputs.get("Roughness")
    if rough is not None:
        rough.default_value = 0.5
    return mat


def _new_socket(ng, name, in_out, kind):
    if hasattr(ng, "interface"):  # Blender 4.0+
        ng.interface.new_socket(name, in_out=in_out, socket_type=kind)
    elif in_out == 'INPUT':
        ng.inputs.new(kind, name)
    else:
        ng.outputs.new(kind, name)


def _points_group(obj):
    ng = bpy.data.node_groups.new(GROUP_PREFIX, 'GeometryNodeTree')
    _new_socket(ng, "Geometry", 'INPUT', 'NodeSocketGeometry')
    _new_socket(ng, "Geometry", 'OUTPUT', 'NodeSocketGeometry')
    nodes, links = ng.nodes, ng.links
    gin = nodes.new('NodeGroupInput')
    gin.location = (-500, 0)
    gout = nodes.new('NodeGroupOutput')
    gout.location = (500, 0)
    m2p = nodes.new('GeometryNodeMeshToPoints')
    m2p.name = "Mesh to Points"
    m2p.location = (-250, 0)
    setmat = nodes.new('GeometryNodeSetMaterial')
    setmat.name = "Set Material"
    setmat.location = (0, 0)
    setmat.inputs["Material"].default_value = color_material("velogrow points", COLOR_ATTR)
    join = nodes.new('GeometryNodeJoinGeometry')
    join.name = "Join"
    join.location = (250, 0)
    links.new(gin.outputs[0], m2p.inputs["Mesh"])
    links.new(m2p.outputs["Points"], setmat.inputs["Geometry"])
    links.new(setmat.outputs["Geometry"], join.inputs[0])
    links.new(join.outputs[0], gout.inputs[0])
    return ng


def points_group(obj):
    mod = obj.modifiers.get(GROUP_PREFIX)
    return mod.node_group if mod is not None else None


def _node(ng, name, kind):
    node = ng.nodes.get(name)
    return node if node is not None else next((n for n in ng.nodes if n.type == kind), None)


def update_display(obj):
    """Applies point radius, the display mode and the wireframe toggle to the modifier."""
    ng = points_group(obj)
    if ng is None:
        return
    m2p = _node(ng, "Mesh to Points", 'MESH_TO_POINTS')
    if m2p is not None:
        # Radius is in object space (surface units), like the spacing.
        m2p.inputs["Radius"].default_value = obj.velogrow.point_radius
    join = _node(ng, "Join", 'JOIN_GEOMETRY')
    setmat = _node(ng, "Set Material", 'SET_MATERIAL')
    gin = next((n for n in ng.nodes if n.type == 'GROUP_INPUT'), None)
    if join is None or gin is None or setmat is None or m2p is None:
        return
    surface = obj.velogrow.display == 'SURFACE'
    # Points: input -> Mesh to Points -> Set Material; surface: the mesh itself.
    feed = [lk for lk in ng.links if lk.to_node == setmat]
    want = gin if surface else m2p
    if not feed or feed[0].from_node != want:
        for lk in feed:
            ng.links.remove(lk)
        ng.links.new(want.outputs[0], setmat.inputs["Geometry"])
    wire = [lk for lk in ng.links if lk.from_node == gin and lk.to_node == join]
    edges = obj.velogrow.show_edges and not surface
    if edges and not wire:
        ng.links.new(gin.outputs[0], join.inputs[0])
    elif not edges:
        for lk in wire:
            ng.links.remove(lk)


def create_growth_object(context, surface, name, matrix, program=None):
    """A new growth object holding ``surface`` (object space, spacing units)."""
    me = bpy.data.meshes.new(name)
    obj = bpy.data.objects.new(name, me)
    context.collection.objects.link(obj)
    obj.matrix_world = matrix
    obj.velogrow.is_growth = True
    mod = obj.modifiers.new(GROUP_PREFIX, 'NODES')
    mod.node_group = _points_group(obj)
    sess = Session(surface, program)
    register_session(obj, sess)
    update_display(obj)
    stream(obj, sess)
    save_state(obj, sess)
    for o in context.selected_objects:
        o.select_set(False)
    obj.select_set(True)
    context.view_layer.objects.active = obj
    return obj, sess


def _speed_ramp(k=256):
    """(k, 4) RGBA ramp: blue (still) -> red -> yellow (fastest)."""
    x = np.linspace(0.0, 1.0, k, dtype=np.float32)[:, None]
    still = np.array([0.12, 0.16, 0.45], dtype=np.float32)
    mid = np.array([0.85, 0.25, 0.15], dtype=np.float32)
    fast = np.array([1.0, 0.9, 0.35], dtype=np.float32)
    lo = np.clip(2.0 * x, 0.0, 1.0)
    hi = np.clip(2.0 * x - 1.0, 0.0, 1.0)
    ramp = np.ones((k, 4), dtype=np.float32)
    ramp[:, :3] = (still * (1 - lo) + mid * lo) * (1 - hi) + fast * hi
    return ramp


SPEED_RAMP = _speed_ramp()


def display_colors(obj, s):
    """(N, 4) float32 RGBA: velocity colored (thesis renders) or the surface colors."""
    n = s.num_points
    if obj.velogrow.color_mode == 'SURFACE':
        rgba = np.ones((n, 4), dtype=np.float32)
        rgba[:, :3] = s.colors
        return rgba
    # float64: a float32 speed squared overflows above ~1e19; a NaN or infinite
    # speed shows as the fastest colour, a NaN or infinite top as "the fastest point".
    v = np.asarray(s.velocities, dtype=np.float64)
    speed = np.sqrt(np.einsum("ij,ij->i", v, v))
    speed = np.nan_to_num(speed, nan=np.inf, posinf=np.inf)
    top = float(obj.velogrow.color_max_speed)
    if not (0.0 < top < np.inf):
        finite = speed[np.isfinite(speed)]
        top = float(finite.max()) if len(finite) else 1.0
    # A 256-entry ramp looked up by speed: one gather instead of (N, 3) blends.
    with np.errstate(over='ignore', invalid='ignore'):
        idx = speed / max(top, 1e-9) * (len(SPEED_RAMP) - 1)  # the top: the last entry
    idx = np.clip(np.nan_to_num(idx, nan=len(SPEED_RAMP) - 1), 0, len(SPEED_RAMP) - 1)
    return np.take(SPEED_RAMP, idx.astype(np.intp), axis=0)


def stream(obj, sess, surface=None):
    """Copies the surface's points (and edges or triangles if shown) into the object's mesh.

    Returns the number of points. The vertex array is rebuilt only when the
    point count changed, or when edges or triangles are shown (their topology
    changes every step).
    """
    if obj.mode == 'EDIT':  # an edit-mode mesh cannot be rebuilt; nothing is touched
        raise SessionError(f"'{obj.name}' is in Edit Mode; switch it to Object Mode (Tab)")
    s = surface if surface is not None else sess.surface
    me = obj.data
    n = s.num_points
    surface_display = obj.velogrow.display == 'SURFACE'
    show_edges = obj.velogrow.show_edges and not surface_display
    if len(me.vertices) != n or show_edges or surface_display or len(me.edges):
        me.clear_geometry()
        me.vertices.add(n)
        if surface_display:
            _add_triangles(me, np.ascontiguousarray(s.triangles, dtype=np.int32))
        elif show_edges:
            e = s.edges
            me.edges.add(len(e))
            me.edges.foreach_set("vertices", np.ascontiguousarray(e, dtype=np.int32).ravel())
    me.vertices.foreach_set("co", np.ascontiguousarray(s.positions, dtype=np.float32).ravel())
    attr = me.attributes.get(COLOR_ATTR)
    if attr is None or attr.domain != 'POINT' or attr.data_type != 'FLOAT_COLOR':
        if attr is not None:
            me.attributes.remove(attr)
        attr = me.attributes.new(COLOR_ATTR, 'FLOAT_COLOR', 'POINT')
    attr.data.foreach_set("color", display_colors(obj, s).ravel())
    _make_active_color(me)
    me.update(calc_edges=surface_display)
    if surface_display and len(me.polygons):
        me.polygons.foreach_set("use_smooth", np.ones(len(me.polygons), dtype=bool))
    if sess is not None:
        sess.last_time, sess.last_points = float(s.time), n
    if sess is not None and n > 0:
        idx = np.unique(np.array([0, n // 3, (2 * n) // 3, n - 1], dtype=np.int64))
        sess.shown = (obj.matrix_world.copy(), idx, np.array(s.positions[idx], dtype=np.float32))
    return n


def keep_transform(obj):
    """Puts back the object matrix a growth was last seen with when Apply Transform (Ctrl-A)
    or Set Origin moved it into the mesh. Those keep the world shape by rewriting the mesh,
    but the surface lives in object space in spacing units (the scale holds the spacing), so
    the next stream made the growth jump: 10x larger at a 0.1 spacing, or off by the origin's
    move. Called on every depsgraph update of the object, so a move (G, R, S) since the last
    stream is the matrix put back. Any other change of the mesh (it no longer shows the same
    world points) is left to the next stream. Returns True when the matrix was put back."""
    sess = _sessions.get(obj.velogrow.uid)
    shown = getattr(sess, "shown", None)
    if shown is None or obj.mode != 'OBJECT':
        return False
    matrix, idx, co = shown
    me = obj.data
    if len(me.vertices) != sess.last_points:
        return False
    now = np.array([me.vertices[int(i)].co[:] for i in idx], dtype=np.float32)
    if np.array_equal(now, co):
        # The mesh is as streamed: the object may have moved (G, R, S), which is its own.
        sess.shown = (obj.matrix_world.copy(), idx, co)
        return False
    w_new, w_old = np.array(obj.matrix_world), np.array(matrix)
    world_new = now @ w_new[:3, :3].T + w_new[:3, 3]
    world_old = co @ w_old[:3, :3].T + w_old[:3, 3]
    if not np.allclose(world_new, world_old, rtol=1e-4, atol=1e-4 * unit_length(obj)):
        return False
    from . import tick  # tick imports this module
    obj.matrix_world = matrix
    if sess.busy:
        tick.settle(obj, sess)  # streams the batch in flight
    else:
        stream(obj, sess)
    obj.velogrow.status = ("the point spacing lives in the object's scale, so Apply "
                           "Transform and Set Origin were undone (bake to a mesh to apply them)")
    print(f"velogrow: '{obj.name}': {obj.velogrow.status}")
    return True


def _add_triangles(me, tris):
    """Adds (F, 3) triangles to a mesh whose vertices exist (edges: me.update(calc_edges=True))."""
    nf = len(tris)
    me.loops.add(3 * nf)
    me.loops.foreach_set("vertex_index", tris.ravel())
    me.polygons.add(nf)
    me.polygons.foreach_set("loop_start", np.arange(0, 3 * nf, 3, dtype=np.int32))
    try:
        me.polygons.foreach_set("loop_total", np.full(nf, 3, dtype=np.int32))
    except (AttributeError, TypeError, RuntimeError):
        pass  # read-only in Blender 4.x: sizes follow from loop_start


def _make_active_color(me):
    """Solid mode's Attribute color and the Color Attribute node show the active color."""
    cols = getattr(me, "color_attributes", None)
    if cols is None:
        return
    attr = cols.get(COLOR_ATTR)
    if attr is not None and cols.active_color_name != COLOR_ATTR:
        cols.active_color = attr
        if hasattr(cols, "render_color_index"):
            cols.render_color_index = cols.active_color_index


def streamed_positions(obj):
    me = obj.data
    out = np.empty(len(me.vertices) * 3, dtype=np.float32)
    me.vertices.foreach_get("co", out)
    return out.reshape(-1, 3)


# --- limiting an operator --------------------------------------------------------------


def channel_mask(s, name, label=1):
    """Points a surface channel marks: an int channel equal to label, a float one above 0.5."""
    kinds = s.channels
    if name not in kinds:
        have = ", ".join(sorted(kinds)) or "none yet (Voronoi, recipes and Store as Channel make them)"
        raise SessionError(f"the surface has no channel '{name}'; its channels: {have}")
    values = np.asarray(s.channel(name))
    mask = values == label if kinds[name] == "int32" else values > 0.5
    if not mask.any():
        what = f"= {label}" if kinds[name] == "int32" else "above 0.5"
        raise SessionError(f"no point has channel '{name}' {what}")
    return mask


def limit_mask(obj, s, limit, group="", channel="", label=1):
    """None (all points) or a bool mask from the selection or a vertex group.

    The vertex mesh has one vertex per point in point order while the counts
    agree (they do right after a stream)."""
    if limit == 'ALL':
        return None
    me = obj.data
    if obj.mode == 'EDIT':
        obj.update_from_editmode()
    n = s.num_points
    if len(me.vertices) != n:
        raise SessionError("the mesh and the surface disagree on the point count; "
                           "step once and try again")
    if limit == 'CHANNEL':
        return channel_mask(s, channel, label)
    if limit == 'SELECTION':
        sel = np.zeros(n, dtype=bool)
        me.vertices.foreach_get("select", sel)
        if not sel.any():
            raise SessionError("no points are selected (select points in Edit Mode)")
        return sel
    vg = obj.vertex_groups.get(group)
    if vg is None:
        raise SessionError(f"'{obj.name}' has no vertex group '{group}'")
    gi = vg.index
    mask = np.zeros(n, dtype=bool)
    # Vertex-group weights have no bulk accessor; this runs once per applied
    # operator (never on a tick).
    for v in me.vertices:
        for g in v.groups:
            if g.group == gi and g.weight > 0.0:
                mask[v.index] = True
    if not mask.any():
        raise SessionError(f"vertex group '{group}' holds no points")
    return mask


# --- seeds ---------------------------------------------------------------------------------


def mesh_arrays(context, src):
    """World-space vertices (V, 3) and triangles (F, 3) of an object's evaluated mesh."""
    deps = context.evaluated_depsgraph_get()
    ev = src.evaluated_get(deps)
    me = ev.to_mesh()
    try:
        me.calc_loop_triangles()
        v = np.empty(len(me.vertices) * 3, dtype=np.float32)
        me.vertices.foreach_get("co", v)
        f = np.empty(len(me.loop_triangles) * 3, dtype=np.int32)
        me.loop_triangles.foreach_get("vertices", f)
    finally:
        ev.to_mesh_clear()
    v = v.reshape(-1, 3)
    m = np.array(src.matrix_world, dtype=np.float64)
    v = (v @ m[:3, :3].T + m[:3, 3]).astype(np.float32)
    f = f.reshape(-1, 3)
    if np.linalg.det(m[:3, :3]) < 0.0:
        # A mirroring transform reverses the winding in world space; Blender still shows the
        # normals it had, so the triangles are turned back (an open mesh with scale x = -1
        # grew against its normal; closed ones are turned outwards anyway).
        f = f[:, ::-1]
    return v, np.ascontiguousarray(f)


#: Per seed kind: area in (size)^2, and area per point in spacings squared, measured on the
#: seeds at 20-80 spacings across (a 2 m sphere at 5 cm holds 10,892 points; the disc's
#: constructor samples more finely).
SEED_AREA = {'SPHERE': (np.pi, 0.46), 'DISC': (np.pi / 4.0, 0.35), 'PLANE': (1.0, 0.47)}


def estimate_points(kind, size, spacing):
    """About how many points a seed of this kind, size and spacing starts with (None: unknown)."""
    if kind not in SEED_AREA or not (spacing > 0.0) or not (size > 0.0):
        return None
    shape, per_point = SEED_AREA[kind]
    return shape * (size / spacing) ** 2 / per_point


#: Area per point, in spacings squared, of a surface made from a mesh
#: (Surface.from_mesh): measured on Blender's plane, cube, monkey, torus,
#: cylinder, UV and ico spheres at 20-160 spacings across, mostly 0.36-0.46,
#: all within 0.30-0.54 (the remeshing halves long edges, so the count steps).
MESH_AREA_PER_POINT = 0.40
#: The most points a new seed may have: the default point budget of a growth
#: object (a seed this large takes seconds to make; from a mesh, about a minute).
MAX_SEED_POINTS = 2_000_000


def mesh_area(v, f):
    """Total area of the triangles (F, 3) over the vertices (V, 3)."""
    v = np.asarray(v, dtype=np.float64)
    a = v[f[:, 1]] - v[f[:, 0]]
    b = v[f[:, 2]] - v[f[:, 0]]
    return 0.5 * float(np.linalg.norm(np.cross(a, b), axis=1).sum())


def estimate_mesh_points(area, spacing):
    return area / (MESH_AREA_PER_POINT * spacing * spacing)


def check_seed_points(estimate, spacing, what):
    """Raises SessionError if a seed of about ``estimate`` points is too large."""
    if estimate is None or estimate <= MAX_SEED_POINTS:
        return
    need = spacing * math.sqrt(estimate / MAX_SEED_POINTS)
    digits = 2 - math.floor(math.log10(need))  # three significant digits, rounded up
    need = math.ceil(need * 10 ** digits) / 10 ** digits
    raise SessionError(f"a spacing of {spacing:g} on {what} makes about {estimate:,.0f} points, "
                       f"more than a seed may have ({MAX_SEED_POINTS:,}); raise the spacing "
                       f"to at least {need:g}")


_AT_POINT = re.compile(r" at \(([-+.\de]+), ([-+.\de]+), ([-+.\de]+)\)")


def _source_coordinates(text, source, centre, spacing):
    """from_mesh's message with each " at (x, y, z)" in the source object's own coordinates
    (what Edit Mode shows), not the spacings from the mesh's centre it was given: "vertex 0
    at (0, -10, -10)" was the user's (-1, -1, -1) at a 0.1 spacing."""
    to_local = world_inverse(source)
    # The message gives six digits of spacings: below this its rounding shows (-7.5e-09 for 0).
    scale = max(min(abs(c) for c in source.matrix_world.to_scale()), 1e-30)
    noise = 1e-4 * spacing / scale

    def convert(m):
        p = np.array([float(x) for x in m.groups()]) * spacing + centre
        q = to_local @ Vector(p.tolist())
        return " at (" + ", ".join(f"{c if abs(c) > noise else 0.0:.4g}" for c in q) + ")"

    return _AT_POINT.sub(convert, text)


def seed_surface(kind, size, spacing, context=None, source=None):
    """(surface, matrix_world) of a new seed; size and spacing in world units."""
    vg = native.load()
    if not (spacing > 0.0) or not np.isfinite(spacing):
        raise SessionError(f"the point spacing must be positive, got {spacing}")
    loc = Vector(context.scene.cursor.location) if context is not None else Vector()
    if kind == 'SELECTED':
        if source is None or source.type not in {'MESH', 'CURVE', 'SURFACE', 'META', 'FONT'}:
            raise SessionError("select a mesh object to grow from")
        v, f = mesh_arrays(context, source)
        if len(f) == 0:
            raise SessionError(f"'{source.name}' has no faces to grow from")
        area = mesh_area(v, f)
        if not (area > 0.0) or not math.isfinite(area):
            raise SessionError(f"'{source.name}' has no area to grow from")
        check_seed_points(estimate_mesh_points(area, spacing), spacing, f"'{source.name}'")
        centre = (v.min(axis=0) + v.max(axis=0)) / 2.0
        local = (v - centre) / spacing
        try:
            s = vg.Surface.from_mesh(local, f)
        except vg.InvalidInputError as exc:
            raise SessionError(f"'{source.name}': "
                               + _source_coordinates(str(exc), source, centre, spacing)) from exc
        return s, Matrix.Translation(Vector(centre.tolist())) @ Matrix.Scale(spacing, 4)
    if not (size > 0.0) or not np.isfinite(size):
        raise SessionError(f"the seed size must be positive, got {size}")
    check_seed_points(estimate_points(kind, size, spacing), spacing,
                      f"a {size:g} {kind.lower()}")
    n_across = size / spacing
    if kind == 'SPHERE':
        s = vg.Surface.sphere(0.5 * n_across)
    elif kind == 'DISC':
        s = vg.Surface.disc(0.5 * n_across)
    elif kind == 'PLANE':
        s = vg.Surface.plane(n_across, n_across)
    else:
        raise SessionError(f"unknown seed '{kind}'")
    return s, Matrix.Translation(loc) @ Matrix.Scale(spacing, 4)


# --- bake -------------------------------------------------------------------------------


def _set_custom_normals(me, normals):
    if hasattr(me, "use_auto_smooth"):  # Blender < 4.1
        me.use_auto_smooth = True
    me.normals_split_custom_set_from_vertices(normals)


def mesh_from_baked(name, m, s, progress=None):
    """A bpy mesh from a velogrow.Mesh: faces, normals, colors, UVs, channels."""
    verts = np.ascontiguousarray(m.vertices, dtype=np.float32)
    faces = np.ascontiguousarray(m.faces, dtype=np.int32)
    nv, nf = len(verts), len(faces)
    me = bpy.data.meshes.new(name)
    me.vertices.add(nv)
    me.vertices.foreach_set("co", verts.ravel())
    _add_triangles(me, faces)
    if progress:
        progress(0.3)
    me.update(calc_edges=True)
    me.polygons.foreach_set("use_smooth", np.ones(nf, dtype=bool))
    _set_custom_normals(me, np.ascontiguousarray(m.normals, dtype=np.float32))
    if progress:
        progress(0.5)
    rgba = np.ones((nv, 4), dtype=np.float32)
    rgba[:, :3] = m.colors
    col = me.color_attributes.new("Color", 'FLOAT_COLOR', 'POINT')
    col.data.foreach_set("color", rgba.ravel())
    # Renders in the surface's colours (they rendered grey: the mesh had no material).
    me.materials.append(color_material("velogrow baked", "Color"))
    uv = me.uv_layers.new(name="UVMap")
    uv.data.foreach_set("uv", np.ascontiguousarray(m.uvs[faces.ravel()], dtype=np.float32).ravel())
    if progress:
        progress(0.7)
    idx = np.asarray(m.point_indices)
    for ch, dtype in s.channels.items():
        values = np.asarray(s.channel(ch))[idx]
        name_ = ch if ch not in me.attributes else "velogrow_" + ch
        if dtype == "int32":
            a = me.attributes.new(name_, 'INT', 'POINT')
            a.data.foreach_set("value", values.astype(np.int32))
        else:
            a = me.attributes.new(name_, 'FLOAT', 'POINT')
            a.data.foreach_set("value", values.astype(np.float32))
    if progress:
        progress(1.0)
    return me
