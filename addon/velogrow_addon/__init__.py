"""velogrow for Blender: grow organic models from velocity-driven surfaces.

This module only registers; see properties, operators_*, panels, preferences,
handlers, and bridge (bpy <-> velogrow data transfer).
"""

bl_info = {
    "name": "velogrow",
    "author": "velogrow developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "3D Viewport > Sidebar > Grow",
    "description": "Grow fruit, mushrooms, thorns and craters from evolving point surfaces",
    "category": "Add Mesh",
}

import bpy  # noqa: E402

from . import native  # noqa: E402

native.load()

from . import (handlers, operators_growth, operators_shape, panels, preferences,  # noqa: E402
               properties, tools)

_CLASSES = (preferences.CLASSES + operators_growth.CLASSES + operators_shape.CLASSES +
            panels.CLASSES + tools.CLASSES)


def register():
    properties.register()
    for c in _CLASSES:
        bpy.utils.register_class(c)
    tools.register_tools()
    handlers.register()


def unregister():
    handlers.unregister()
    tools.unregister_tools()
    for c in reversed(_CLASSES):
        bpy.utils.unregister_class(c)
    properties.unregister()
