"""Bad input, odd object states and the add-on's own life cycle: each is a
report (or a clean stop) that leaves the session and the stored state as
they were, never a traceback or lost growth."""

import sys

import bpy
import numpy as np
import pytest

from conftest import growth


def positions(sess):
    return np.array(sess.surface.positions, copy=True)


def stored(addon, obj):
    return addon.bridge.stored_state(obj), obj.get(addon.bridge.PROGRAM_KEY)


# --- Erase Velocities -------------------------------------------------------------------


@pytest.mark.parametrize("active", ["gravity", "twist", "branch"])
def test_nothing_moves_after_erase_velocities(clean_scene, addon, active):
    obj, sess = growth(addon, "SPHERE", size=2.0, spacing=0.2)
    if active == "gravity":
        assert bpy.ops.velogrow.gravity(strength=0.1) == {'FINISHED'}
    elif active == "twist":
        assert bpy.ops.velogrow.twist(angular_speed=0.3) == {'FINISHED'}
    else:
        assert bpy.ops.velogrow.branch_net(location=(1.0, 0.0, 0.0)) == {'FINISHED'}
    assert bpy.ops.velogrow.step(count=2) == {'FINISHED'}
    assert bpy.ops.velogrow.erase() == {'FINISHED'}
    before = positions(sess)
    assert not np.any(sess.surface.velocities)
    assert bpy.ops.velogrow.step(count=3) == {'FINISHED'}
    np.testing.assert_array_equal(positions(sess), before)
    assert not addon.native.vg.ops.active(sess.surface)
