"""Add-on preferences: which native module loaded, from where, or why not."""

import bpy

from . import native


class VELOGROW_AP_preferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    def draw(self, context):
        layout = self.layout
        vg = native.load()
        if vg is None:
            box = layout.box()
            box.label(text="The native module could not be loaded", icon='ERROR')
            # Wrap the message over several labels.
            words, line = native.error.split(), ""
            for w in words:
                if len(line) + len(w) > 90:
                    box.label(text=line)
                    line = ""
                line += w + " "
            if line:
                box.label(text=line)
            return
        layout.label(text=f"velogrow {native.version()}", icon='CHECKMARK')
        layout.label(text=f"Loaded from: {native.origin}")


CLASSES = (VELOGROW_AP_preferences,)
