"""A screenshot of the sidebar tab "Grow" in a real Blender window (under Xvfb).

The window test run (``./dev test-blender``) is itself a Blender whose
pytest runs before the event loop, so switching the sidebar's tab (an event)
happens in a second Blender window driven by panel_screenshot.py. The picture
goes to a temporary folder; with $VELOGROW_SCREENSHOT_DIR set (``./dev
examples`` sets it to docs/blender) it is copied there as panel.png.
"""

import json
import os
import shutil
import subprocess

import bpy
import numpy as np
import pytest

from conftest import ZIP

HERE = os.path.dirname(os.path.abspath(__file__))


@pytest.mark.window
def test_grow_tab_screenshot_shows_the_panels(addon, tmp_path):
    blender = bpy.app.binary_path
    if not os.environ.get("DISPLAY") or not os.path.basename(blender).startswith("blender"):
        pytest.skip("needs the Blender binary and an X display (run under xvfb-run)")
    out = tmp_path / "panel.png"
    user = tmp_path / "user"
    env = dict(os.environ, BLENDER_USER_SCRIPTS=str(user / "scripts"),
               BLENDER_USER_CONFIG=str(user / "config"),
               BLENDER_USER_EXTENSIONS=str(user / "extensions"))
    proc = subprocess.run(
        [blender, "--factory-startup", "--enable-event-simulate", "--python-exit-code", "1",
         "--python", os.path.join(HERE, "panel_screenshot.py"), "--", str(out), ZIP],
        env=env, capture_output=True, text=True, timeout=300)
    info_path = out.with_suffix(".json")
    assert info_path.exists(), proc.stdout[-2000:] + proc.stderr[-2000:]
    info = json.loads(info_path.read_text())
    assert info.get("ok") and info["grow_drawn"], info.get("error", info)
    assert {"VELOGROW_PT_create", "VELOGROW_PT_run"} <= set(info["drawn"])
    # The Model Library shows the default model's parameters (it showed none until another
    # model was chosen).
    want = list(addon.native.vg.recipes.describe(info["model"])["params"])
    assert want and info["model_params"] == want

    img = bpy.data.images.load(str(out))
    try:
        w, h = img.size
        assert [w, h] == info["window"]
        px = np.empty(w * h * 4, dtype=np.float32)
        img.pixels.foreach_get(px)
    finally:
        bpy.data.images.remove(img)
    px = px.reshape(h, w, 4)  # rows bottom-up, like window coordinates
    x, y, rw, rh = info["sidebar"]
    panel = px[y:y + rh, x:x + rw, :3]
    lum = panel @ np.array([0.2126, 0.7152, 0.0722], dtype=np.float32)
    # Drawn widgets and text: light and dark pixels, many distinct shades.
    assert lum.std() > 0.03, lum.std()
    assert len(np.unique(np.round(lum, 2))) > 20
    assert (lum > 0.6).mean() > 0.005  # text
    docs = os.environ.get("VELOGROW_SCREENSHOT_DIR")
    if docs:
        os.makedirs(docs, exist_ok=True)
        shutil.copyfile(out, os.path.join(docs, "panel.png"))
