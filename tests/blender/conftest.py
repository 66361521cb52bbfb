"""pytest inside Blender: installs the built add-on zip and enables it.

Run by `./dev test-blender` twice: inside the Blender binary
(`blender -b --factory-startup --python-exit-code 1 --python
tests/blender/run_in_blender.py`) and with the bpy 4.5 module from PyPI
(`.venv-bpy/bin/python -m pytest tests/blender`). The zip is
$VELOGROW_ADDON_ZIP (default dist/velogrow-<version>.zip); Blender's user
folders point into a temporary directory so nothing is installed for real.

Undo: background mode has no undo stack, so undo tests are marked
``@pytest.mark.window`` and run in a Blender window under Xvfb; there an
operator pushes an undo step only when called as a click would,
``bpy.ops.velogrow.thorn('EXEC_DEFAULT', True, ...)``.
"""

import os
import re
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
_USER = os.environ.setdefault("VELOGROW_BLENDER_USER", tempfile.mkdtemp(prefix="vg-blender-"))
for var, sub in (("BLENDER_USER_SCRIPTS", "scripts"), ("BLENDER_USER_CONFIG", "config"),
                 ("BLENDER_USER_EXTENSIONS", "extensions")):
    os.environ.setdefault(var, os.path.join(_USER, sub))
# The add-on must load its bundled native module, not the checkout's.
sys.path[:] = [p for p in sys.path if os.path.abspath(p) != os.path.join(ROOT, "python")]

import bpy  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "window: needs a real Blender window (undo is disabled in background mode); "
        "run by ./dev test-blender under Xvfb")


def project_version():
    text = open(os.path.join(ROOT, "pyproject.toml"), encoding="utf-8").read()
    return re.search(r'^version\s*=\s*"([^"]+)"', text, re.M).group(1)


ZIP = os.environ.get("VELOGROW_ADDON_ZIP") or os.path.join(
    ROOT, "dist", f"velogrow-{project_version()}.zip")


def _install(zip_path):
    if not os.path.exists(zip_path):
        pytest.exit(f"{zip_path} does not exist; build it with ./dev addon", returncode=2)
    if bpy.app.version >= (4, 2, 0):
        bpy.ops.extensions.package_install_files(filepath=zip_path, repo="user_default",
                                                 enable_on_install=True)
        name = "bl_ext.user_default.velogrow"
    else:
        bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
        bpy.ops.preferences.addon_enable(module="velogrow_addon")
        name = "velogrow_addon"
    return sys.modules[name]


@pytest.fixture(scope="session")
def addon():
    return _install(ZIP)


@pytest.fixture
def clean_scene(addon):
    """An empty scene with the add-on enabled; sessions closed."""
    addon.bridge.close_all()
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)
    for coll in (bpy.data.meshes, bpy.data.node_groups, bpy.data.materials):
        for d in list(coll):
            coll.remove(d)
    for c in list(bpy.context.scene.collection.children):
        bpy.data.collections.remove(c)
    st = bpy.context.scene.velogrow
    for k in list(st.keys()):
        del st[k]
    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    yield bpy.context
    addon.bridge.close_all()


def growth(addon, seed="SPHERE", size=2.0, spacing=0.0):
    """A new growth object and its session."""
    assert bpy.ops.velogrow.new_growth(seed=seed, size=size, spacing=spacing) == {'FINISHED'}
    obj = bpy.context.active_object
    return obj, addon.bridge.session_for(obj)


def world_positions(obj):
    """(N, 3) world-space positions of the streamed points."""
    p = np.empty(len(obj.data.vertices) * 3, dtype=np.float32)
    obj.data.vertices.foreach_get("co", p)
    m = np.array(obj.matrix_world)
    return p.reshape(-1, 3) @ m[:3, :3].T + m[:3, 3]
