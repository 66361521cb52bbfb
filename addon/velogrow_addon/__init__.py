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
    # Idempotent: a register after a partial or repeated one (Blender re-runs
    # unregister and register when enabling an add-on it thinks enabled)
    # first takes down what is left.
    if any(c.is_registered for c in _CLASSES) or hasattr(bpy.types.Object, "velogrow"):
        unregister()
    properties.register()
    for c in _CLASSES:
        bpy.utils.register_class(c)
    tools.register_tools()
    handlers.register()


def unregister():
    # Idempotent: each part undoes only what is registered.
    handlers.unregister()
    tools.unregister_tools()
    for c in reversed(_CLASSES):
        if c.is_registered:
            bpy.utils.unregister_class(c)
    properties.unregister()
