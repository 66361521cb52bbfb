"""Installs the zip as a legacy add-on (bl_info) in Blender 4.2+ and checks
it works; run by test_addon.py in a fresh process."""

import sys

import bpy

zip_path = sys.argv[-1]
bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
bpy.ops.preferences.addon_enable(module="velogrow_addon")
mod = sys.modules["velogrow_addon"]
assert mod.native.vg is not None, mod.native.error
assert bpy.ops.velogrow.new_growth(seed='SPHERE', size=2.0, spacing=0.2) == {'FINISHED'}
obj = bpy.context.active_object
assert len(obj.data.vertices) == mod.bridge.session_for(obj).surface.num_points
print("LEGACY-OK", bpy.app.version_string)
