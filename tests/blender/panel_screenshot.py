"""Screenshots the add-on's sidebar tab "Grow" in a real Blender window.

    blender --factory-startup --enable-event-simulate \
        --python tests/blender/panel_screenshot.py -- OUT.png ADDON.zip

Run by tests/blender/test_panel_screenshot.py (under Xvfb). A Python script
given with --python runs before Blender's event loop, so this one only sets
the scene up and then drives the window from timers: it opens the 3D view's
sidebar and presses Ctrl+Tab over it (simulated events; Blender 3.4 has no
Python setter for a region's active tab) until the Grow panels draw, then
takes a screenshot. Beside OUT.png it writes OUT.json: the window size, the
sidebar's rectangle (window pixels, origin bottom left), whether the Grow
panels drew and how many tabs were cycled; then it quits Blender.
"""

import json
import os
import sys
import traceback

import bpy

ARGS = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
OUT = os.path.abspath(ARGS[0] if ARGS else "panel.png")
ZIP = ARGS[1] if len(ARGS) > 1 else ""
INFO = {"ok": False, "grow_drawn": False, "tabs_cycled": 0,
        "blender": bpy.app.version_string}
_drawn = set()


def _mark_drawn(panel, _context):
    _drawn.add(type(panel).__name__)


def _enable_addon():
    if ZIP:
        bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
    bpy.ops.preferences.addon_enable(module="velogrow_addon")


def _view3d():
    win = bpy.context.window_manager.windows[0]
    area = max((a for a in win.screen.areas if a.type == 'VIEW_3D'),
               key=lambda a: a.width * a.height)
    regions = {r.type: r for r in area.regions}
    return win, area, regions


def _setup():
    # A first start (empty user folders) shows the splash, which would take the events.
    bpy.context.preferences.view.show_splash = False
    _enable_addon()
    cube = bpy.data.objects.get("Cube")
    if cube is not None:
        bpy.data.objects.remove(cube)
    st = bpy.context.scene.velogrow
    st.recipe = "tomato"  # shows the model library's parameters
    assert bpy.ops.velogrow.new_growth(seed='SPHERE', size=2.0) == {'FINISHED'}
    bpy.ops.velogrow.inflate(speed=1.0)
    bpy.ops.velogrow.gaussian(location=(0.0, 0.0, 1.0), sigma=4.0, scale=2.0, blend='ADD')
    bpy.ops.velogrow.step(count=6)
    # Surface display: the speed colours show in Solid mode (Attribute colours, set below).
    bpy.context.active_object.velogrow.display = 'SURFACE'
    for name in ("VELOGROW_PT_create", "VELOGROW_PT_run", "VELOGROW_PT_bake"):
        getattr(bpy.types, name).append(_mark_drawn)
    win, area, regions = _view3d()
    space = area.spaces.active
    space.show_region_ui = True
    space.shading.type = 'SOLID'
    space.shading.color_type = 'VERTEX'
    with bpy.context.temp_override(window=win, area=area, region=regions['WINDOW']):
        bpy.ops.view3d.view_selected()
        bpy.ops.screen.screen_full_area()  # Ctrl+Space: room for the sidebar's panels
    bpy.context.active_object.select_set(False)  # still active (the panels follow it)


def _finish():
    with open(os.path.splitext(OUT)[0] + ".json", "w", encoding="utf-8") as f:
        json.dump(INFO, f, indent=1)
    win = bpy.context.window_manager.windows[0]
    with bpy.context.temp_override(window=win):
        bpy.ops.wm.quit_blender()


def _tick():
    """One timer step; returns seconds to the next one (None: done)."""
    try:
        win, area, regions = _view3d()
        ui = regions['UI']
        if "VELOGROW_PT_create" in _drawn:
            INFO["grow_drawn"] = True
            with bpy.context.temp_override(window=win, area=area):
                bpy.ops.wm.redraw_timer(type='DRAW_WIN_SWAP', iterations=1)
                bpy.ops.screen.screenshot(filepath=OUT)
            INFO.update(ok=os.path.exists(OUT), window=[win.width, win.height],
                        sidebar=[ui.x, ui.y, ui.width, ui.height],
                        drawn=sorted(_drawn),
                        model=bpy.context.scene.velogrow.recipe,
                        model_params=[q.name for q in bpy.context.scene.velogrow.recipe_params])
            _finish()
            return None
        if INFO["tabs_cycled"] >= 8:  # more than the sidebar has tabs
            INFO["error"] = "the Grow tab never became active"
            _finish()
            return None
        _drawn.clear()
        # The wheel over the tab strip (the sidebar's right edge) goes to the next tab;
        # "Grow" is the last one. (Ctrl+Tab would also open the 3D view's mode pie.)
        x, y = ui.x + ui.width - 8, ui.y + ui.height - 120
        win.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
        win.event_simulate(type='WHEELDOWNMOUSE', value='PRESS', x=x, y=y)
        INFO["tabs_cycled"] += 1
        area.tag_redraw()
        return 0.4
    except Exception:
        INFO["error"] = traceback.format_exc()
        _finish()
        return None


def _first():
    # The first draw decides the sidebar's tab; if it is already Grow, no event is needed.
    for area in bpy.context.window_manager.windows[0].screen.areas:
        area.tag_redraw()
    bpy.app.timers.register(_tick, first_interval=0.4)
    return None


try:
    _setup()
except Exception:
    INFO["error"] = traceback.format_exc()
    with open(os.path.splitext(OUT)[0] + ".json", "w", encoding="utf-8") as f:
        json.dump(INFO, f, indent=1)
    sys.exit(1)
bpy.app.timers.register(_first, first_interval=0.5)
