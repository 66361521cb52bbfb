"""Properties: per growth object (obj.velogrow) and the Grow panel's settings
(scene.velogrow). Lengths of operators are in surface units (point spacings)."""

import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty,
                       FloatVectorProperty, IntProperty, PointerProperty, StringProperty)

from . import bridge, native

LIMITS = [('ALL', "All Points", "Apply to every point"),
          ('SELECTION', "Selection", "Apply to the points selected in Edit Mode"),
          ('GROUP', "Vertex Group", "Apply to the points of a vertex group (lost when the "
           "growth rebuilds the mesh: new points, edges or surface shown; Store as Channel "
           "keeps it through growth)"),
          ('CHANNEL', "Surface Channel", "Apply to the points a channel of the surface marks: "
           "an int channel equal to the label (Voronoi regions, recipe labels, Store as "
           "Channel), a float channel above 0.5. Channels follow the points as they grow")]


def _display_changed(self, context):
    obj = self.id_data
    if bridge.is_growth(obj):
        bridge.update_display(obj)
        try:
            sess = bridge.session_for(obj)
            if not sess.busy:
                bridge.stream(obj, sess)
        except Exception:  # display settings never raise into the UI
            pass


class VELOGROW_PG_object(bpy.types.PropertyGroup):
    is_growth: BoolProperty(name="Growth Object", default=False)
    uid: StringProperty(name="Session", default="")
    revision: IntProperty(name="Revision", default=0,
                          description="Which stored state the object holds (undo compares it)")
    point_radius: FloatProperty(name="Point Radius", default=0.35, min=0.01, soft_max=2.0,
                                description="Radius of the rendered points, in point spacings",
                                update=_display_changed)
    display: EnumProperty(name="Display", items=[
        ('POINTS', "Points", "Spheres at the points (their colors show in Cycles renders)"),
        ('SURFACE', "Surface", "The surface's triangles as a shaded mesh: colors show in Solid "
         "mode (Viewport Shading > Color > Attribute), Material Preview and renders. Rebuilds "
         "the faces every tick (about 1 ms per 1,000 points)")],
        default='POINTS', update=_display_changed)
    show_edges: BoolProperty(name="Show Edges", default=False,
                             description="Show the volatile edges as a wireframe (costs a "
                             "full mesh rebuild every tick)", update=_display_changed)
    color_mode: EnumProperty(name="Colors", items=[
        ('VELOCITY', "Velocity", "Color by speed, as the thesis renders growth"),
        ('SURFACE', "Surface", "The surface's own colors (painted by operators and recipes)")],
        default='VELOCITY', update=_display_changed)
    color_max_speed: FloatProperty(name="Max Speed", default=0.0, min=0.0,
                                   description="Speed shown brightest; 0 uses the fastest point",
                                   update=_display_changed)
    # 10, bounded by the tick budget: at 1, a window whose redraw is slow (software GL) grew
    # one step per redraw (the tomato recipe took 139 s under Xvfb), however small the growth.
    steps_per_tick: IntProperty(name="Steps per Tick", default=10, min=1, max=100,
                                description="Steps a tick runs at most; it stops early past "
                                "the tick budget, so a large growth still steps once a tick")
    tick_budget_ms: FloatProperty(name="Tick Budget (ms)", default=60.0, min=1.0, max=10000.0,
                                  description="A tick stops stepping after this long "
                                  "(at least one step)")
    stop_time: FloatProperty(name="Stop at Time", default=0.0, min=0.0,
                             description="Stop the run at this simulated time (s); 0: never")
    max_points: IntProperty(name="Point Budget", default=2_000_000, min=10,
                            description="Stop the run before the surface exceeds this many points")
    running: BoolProperty(name="Running", default=False, options={'SKIP_SAVE'})
    status: StringProperty(name="Status", default="", options={'SKIP_SAVE'})
    recipe: StringProperty(name="Recipe", default="")


#: The Model menu's items, made once: Blender keeps pointers to the strings an items
#: callback returns, so a list rebuilt on every call may show garbage or crash (bpy.props
#: EnumProperty docs).
_RECIPE_ITEMS = []
_NOT_LOADED = [('NONE', "(velogrow not loaded)", "")]


def _recipe_items(self, context):
    if not _RECIPE_ITEMS:
        vg = native.load()
        if vg is None:
            return _NOT_LOADED
        _RECIPE_ITEMS.extend((n, n.replace("_", " ").title(), vg.recipes.describe(n)["summary"])
                             for n in vg.recipes.list())
    return _RECIPE_ITEMS


#: Surface.to_mesh's method and normals.
BAKE_METHODS = [('TRIANGULATION', "Triangulation", "The surface's own triangles"),
                ('OUTERMOST', "Outermost", "The thesis' outermost triangles, repaired where they "
                 "leave holes")]
BAKE_NORMALS = [('POINTS', "Points", "The points' normals (smooth)"),
                ('FACES', "Faces", "Recomputed from the faces")]


class VELOGROW_PG_recipe_param(bpy.types.PropertyGroup):
    value: FloatProperty(name="Value")
    ivalue: IntProperty(name="Value")  # shown and used for integer parameters
    low: FloatProperty()
    high: FloatProperty()
    integer: BoolProperty()
    doc: StringProperty()


def _recipe_changed(self, context):
    fill_recipe_params(self)


def fill_recipe_params(settings):
    """Rebuilds the parameter list of the chosen recipe from its description."""
    vg = native.load()
    settings.recipe_params.clear()
    if vg is None or settings.recipe in ("", "NONE"):
        return
    for name, p in vg.recipes.describe(settings.recipe)["params"].items():
        item = settings.recipe_params.add()
        item.name = name
        item.value = p["default"]
        item.ivalue = int(p["default"])
        item.low, item.high = p["range"]
        item.integer = p["type"] == "int"
        item.doc = p["doc"]


def ensure_recipe_params(settings):
    """Fills the parameter list when it is not the chosen recipe's. The list was filled only
    when the choice changed, so the first model (chosen by default) showed none."""
    vg = native.load()
    if vg is None or settings.recipe in ("", "NONE"):
        return
    want = list(vg.recipes.describe(settings.recipe)["params"])
    if [p.name for p in settings.recipe_params] != want:
        fill_recipe_params(settings)


def seed_spacing(settings, context):
    """The spacing the Create panel's settings give (scene units), or None for
    the selected mesh at a fraction of its size when no mesh is selected."""
    if settings.spacing > 0.0:
        return settings.spacing
    size = settings.seed_size
    if settings.seed_kind == 'SELECTED':
        obj = context.active_object
        if obj is None or obj.type != 'MESH' or max(obj.dimensions) <= 0.0:
            return None
        size = max(obj.dimensions)
    return size * settings.spacing_fraction


def _get_spacing_mode(self):
    return 1 if self.spacing > 0.0 else 0


def _set_spacing_mode(self, value):
    if value == 1 and self.spacing <= 0.0:
        # Start from the spacing the fraction gives now, so the seed is
        # unchanged until the user edits it.
        self.spacing = seed_spacing(self, bpy.context) or self.seed_size * self.spacing_fraction
    elif value == 0:
        self.spacing = 0.0


class VELOGROW_PG_settings(bpy.types.PropertyGroup):
    seed_kind: EnumProperty(name="Seed", items=[
        ('SPHERE', "Sphere", "A closed sphere"),
        ('DISC', "Disc", "An open disc (one boundary loop)"),
        ('PLANE', "Plane", "An open square"),
        ('SELECTED', "Selected Mesh", "The selected mesh object, in its place")],
        default='SPHERE')
    seed_size: FloatProperty(name="Size", default=2.0, min=0.001, unit='LENGTH',
                             description="Diameter of the seed (Blender's default objects are 2 m)")
    spacing_fraction: FloatProperty(name="Spacing", default=1.0 / 40.0, min=1e-4, max=0.5,
                                    description="Point spacing as a fraction of the seed's size",
                                    precision=4)
    spacing: FloatProperty(name="Point Spacing", default=0.0, min=0.0, unit='LENGTH',
                           description="Absolute point spacing; 0 uses the fraction of the size")
    # Which of the two the seed uses: not stored, it reads `spacing` (> 0 is
    # absolute), so older files and the operator's "0: a fraction" agree.
    spacing_mode: EnumProperty(name="Spacing", items=[
        ('RELATIVE', "Of Size", "Point spacing as a fraction of the seed's size"),
        ('ABSOLUTE', "Absolute", "A fixed point spacing, in scene units")],
        get=_get_spacing_mode, set=_set_spacing_mode)
    recipe: EnumProperty(name="Model", items=_recipe_items, update=_recipe_changed)
    recipe_seed: IntProperty(name="Seed", default=0, min=0)
    recipe_size: FloatProperty(name="Size", default=2.0, min=0.001, unit='LENGTH',
                               description="About how large the grown model will be")
    recipe_params: CollectionProperty(type=VELOGROW_PG_recipe_param)
    # operator settings shared by the panel's buttons (remembered per scene)
    limit: EnumProperty(name="Limit", items=LIMITS, default='ALL')
    vertex_group: StringProperty(name="Vertex Group", default="")
    channel: StringProperty(name="Channel", default="",
                            description="A channel of the surface (Limit: Surface Channel)")
    channel_label: IntProperty(name="Label", default=1,
                               description="The value an int channel must have")
    speed: FloatProperty(name="Speed", default=1.0, soft_min=-5.0, soft_max=5.0)
    direction_mode: EnumProperty(name="Direction", items=[
        ('AXIS', "Axis", "A fixed direction"), ('VIEW', "View", "Away from the viewer"),
        ('EMPTY', "Empty", "Towards the chosen object")], default='AXIS')
    direction: FloatVectorProperty(name="Axis", default=(0.0, 0.0, 1.0), size=3)
    target: PointerProperty(name="Target", type=bpy.types.Object)
    paint_color: FloatVectorProperty(name="Color", subtype='COLOR', default=(0.8, 0.2, 0.1),
                                     min=0.0, max=1.0, size=3)
    bake_decimate: IntProperty(name="Decimate to Faces", default=0, min=0,
                               description="Target face count of the baked mesh; 0 keeps all")
    bake_method: EnumProperty(name="Faces", items=BAKE_METHODS, default='TRIANGULATION')
    bake_normals: EnumProperty(name="Normals", items=BAKE_NORMALS, default='POINTS')
    bake_every: IntProperty(name="Every k Steps", default=5, min=1)
    bake_count: IntProperty(name="Frames", default=10, min=1, max=1000)


CLASSES = (VELOGROW_PG_object, VELOGROW_PG_recipe_param, VELOGROW_PG_settings)


def register():
    for c in CLASSES:
        if not c.is_registered:
            bpy.utils.register_class(c)
    bpy.types.Object.velogrow = PointerProperty(type=VELOGROW_PG_object)
    bpy.types.Scene.velogrow = PointerProperty(type=VELOGROW_PG_settings)


def unregister():
    for owner in (bpy.types.Scene, bpy.types.Object):
        if hasattr(owner, "velogrow"):
            del owner.velogrow
    for c in reversed(CLASSES):
        if c.is_registered:
            bpy.utils.unregister_class(c)
