"""The 3D viewport sidebar tab "Grow"."""

import bpy

from . import bridge, handlers, native, properties


def spacing_text(context, spacing, est):
    """The Create panel's line under the spacing: the length, and the points it gives."""
    units = context.scene.unit_settings
    # Scaled like Blender's own length fields (Unit Scale 0.001: 2 BU show as 2 mm).
    length = bpy.utils.units.to_string(units.system, 'LENGTH', spacing * units.scale_length,
                                       precision=3)
    if est is None:
        return f"{length} between points"
    return f"{length}, ≈ {_round_count(est)} points"


class _GrowPanel:
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Grow"


def _growth(context):
    obj = context.active_object
    return obj if bridge.is_growth(obj) else None


def _round_count(n):
    """3 significant figures, grouped: 10,900."""
    if n < 1000:
        return f"{n:.0f}"
    digits = len(str(int(n))) - 3
    return f"{round(n, -digits):,.0f}"


class VELOGROW_PT_create(_GrowPanel, bpy.types.Panel):
    bl_label = "Create"
    bl_idname = "VELOGROW_PT_create"

    def draw(self, context):
        layout = self.layout
        if native.load() is None:
            layout.label(text="velogrow could not load:", icon='ERROR')
            layout.label(text="see Preferences > Add-ons > velogrow")
            return
        st = context.scene.velogrow
        col = layout.column(align=True)
        col.prop(st, "seed_kind")
        if st.seed_kind != 'SELECTED':
            col.prop(st, "seed_size")
        col.separator()
        col.row(align=True).prop(st, "spacing_mode", expand=True)
        if st.spacing_mode == 'ABSOLUTE':
            col.prop(st, "spacing", text="Spacing")
        else:
            col.prop(st, "spacing_fraction", text="Fraction of Size")
        spacing = properties.seed_spacing(st, context)
        est = bridge.estimate_points(st.seed_kind, st.seed_size, spacing or 0.0)
        if spacing is not None:
            col.label(text=spacing_text(context, spacing, est),
                      icon='ERROR' if est is not None and est > 2e6 else 'NONE')
        else:
            col.label(text=f"spacing {st.spacing_fraction:.4g} of the mesh's size")
        op = layout.operator("velogrow.new_growth", icon='ADD')
        op.seed, op.size = st.seed_kind, st.seed_size
        op.spacing = st.spacing
        box = layout.box()
        box.label(text="Model Library")
        box.prop(st, "recipe", text="")
        row = box.row(align=True)
        row.prop(st, "recipe_seed")
        row.prop(st, "recipe_size")
        if st.recipe not in ("", "NONE"):
            if not st.recipe_params and not bpy.app.timers.is_registered(
                    handlers.fill_model_parameters):
                # A scene made after loading: a panel may not write while it draws.
                bpy.app.timers.register(handlers.fill_model_parameters, first_interval=0.0)
            for p in st.recipe_params:
                r = box.row()
                r.prop(p, "ivalue" if p.integer else "value", text=p.name.replace("_", " "))
        box.operator("velogrow.new_recipe", icon='OUTLINER_OB_POINTCLOUD')


class VELOGROW_PT_run(_GrowPanel, bpy.types.Panel):
    bl_label = "Run"
    bl_idname = "VELOGROW_PT_run"

    @classmethod
    def poll(cls, context):
        return _growth(context) is not None

    def draw(self, context):
        obj = _growth(context)
        props = obj.velogrow
        layout = self.layout
        if bridge.linked(obj):
            col = layout.column(align=True)
            col.label(text="Linked from another file: Bake only", icon='LIBRARY_DATA_DIRECT')
            col.label(text="Object > Relations > Make Local to grow it")
        row = layout.row(align=True)
        row.scale_y = 1.4
        row.enabled = not bridge.linked(obj)
        if props.running:
            row.operator("velogrow.grow", text="Pause", icon='PAUSE')
        else:
            row.operator("velogrow.grow", text="Grow", icon='PLAY')
        row.operator("velogrow.step", text="Step", icon='FRAME_NEXT')
        col = layout.column(align=True)
        col.prop(props, "steps_per_tick")
        col.prop(props, "tick_budget_ms")
        col.prop(props, "stop_time")
        col.prop(props, "max_points")
        sess = bridge._sessions.get(props.uid)
        n = len(obj.data.vertices)
        t = getattr(sess, "last_time", None) if sess else None
        info = f"{n:,} points" + (f", t = {t:.1f} s" if t is not None else "")
        layout.label(text=info, icon='INFO')
        if props.recipe:
            layout.label(text=f"Recipe: {props.recipe}")
        if props.status:
            layout.label(text=props.status)


class VELOGROW_PT_display(_GrowPanel, bpy.types.Panel):
    bl_label = "Display"
    bl_idname = "VELOGROW_PT_display"
    bl_options = {'DEFAULT_CLOSED'}

    @classmethod
    def poll(cls, context):
        return _growth(context) is not None

    def draw(self, context):
        props = _growth(context).velogrow
        col = self.layout.column()
        col.prop(props, "display", expand=True)
        if props.display == 'POINTS':
            col.prop(props, "point_radius")
            col.prop(props, "show_edges")
        else:
            shading = getattr(context.space_data, "shading", None)
            if shading is not None and shading.type == 'SOLID' and shading.color_type != 'VERTEX':
                col.prop(shading, "color_type", text="Solid Colors")
        col.prop(props, "color_mode")
        if props.color_mode == 'VELOCITY':
            col.prop(props, "color_max_speed")


class VELOGROW_PT_operators(_GrowPanel, bpy.types.Panel):
    bl_label = "Operators"
    bl_idname = "VELOGROW_PT_operators"

    @classmethod
    def poll(cls, context):
        return _growth(context) is not None

    def draw(self, context):
        st = context.scene.velogrow
        obj = _growth(context)
        layout = self.layout
        col = layout.column(align=True)
        col.prop(st, "limit")
        if st.limit == 'GROUP':
            col.prop_search(st, "vertex_group", obj, "vertex_groups", text="Group")
        elif st.limit == 'CHANNEL':
            row = col.row(align=True)
            row.prop(st, "channel", text="")
            row.prop(st, "channel_label")
            try:
                # Dotted names are operators' own state (thorn1.dvx ...).
                names = sorted(n for n in bridge.session_for(obj).surface.channels
                               if "." not in n)
            except Exception:  # a panel never raises
                names = []
            col.label(text="Channels: " + (", ".join(names) if names else "none yet"))
        if st.limit in ('SELECTION', 'GROUP'):
            col.operator("velogrow.store_channel")
        col = layout.column(align=True)
        col.prop(st, "speed")
        row = col.row(align=True)
        row.operator("velogrow.inflate").speed = st.speed
        op = row.operator("velogrow.pull")
        op.speed, op.direction_mode, op.direction = st.speed, st.direction_mode, st.direction
        if st.target is not None:
            op.target = st.target.name
        col.prop(st, "direction_mode")
        if st.direction_mode == 'AXIS':
            col.prop(st, "direction", text="")
        elif st.direction_mode == 'EMPTY':
            col.prop(st, "target")
        grid = layout.grid_flow(columns=2, align=True)
        grid.operator("velogrow.gravity")
        grid.operator("velogrow.twist")
        grid.operator("velogrow.roughen")
        grid.operator("velogrow.voronoi")
        op = grid.operator("velogrow.gaussian")
        op.location = context.scene.cursor.location
        op = grid.operator("velogrow.thorn")
        op.location = context.scene.cursor.location
        op = grid.operator("velogrow.crater")
        op.location = context.scene.cursor.location
        op = grid.operator("velogrow.crack")
        op.location = context.scene.cursor.location
        row = layout.row(align=True)
        row.prop(st, "paint_color", text="")
        row.operator("velogrow.paint").color = st.paint_color
        layout.operator("velogrow.erase", icon='X')
        layout.label(text="Point operators act at the 3D cursor", icon='PIVOT_CURSOR')


class VELOGROW_PT_bake(_GrowPanel, bpy.types.Panel):
    bl_label = "Bake"
    bl_idname = "VELOGROW_PT_bake"

    @classmethod
    def poll(cls, context):
        return _growth(context) is not None

    def draw(self, context):
        st = context.scene.velogrow
        layout = self.layout
        col = layout.column(align=True)
        col.prop(st, "bake_method")
        col.prop(st, "bake_normals")
        col.prop(st, "bake_decimate")
        layout.operator("velogrow.bake", icon='MESH_DATA')
        col = layout.column(align=True)
        row = col.row(align=True)
        row.prop(st, "bake_every")
        row.prop(st, "bake_count")
        col.operator("velogrow.bake_sequence", icon='RENDER_ANIMATION')


CLASSES = (VELOGROW_PT_create, VELOGROW_PT_run, VELOGROW_PT_display, VELOGROW_PT_operators,
           VELOGROW_PT_bake)
