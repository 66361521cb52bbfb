"""The timer-driven modal Grow operator in a real window (Xvfb)."""

import json
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))


@pytest.mark.window
def test_modal_grow_streams_keeps_the_ui_responsive_and_pauses(tmp_path):
    out = tmp_path / "modal.json"
    env = dict(os.environ, VELOGROW_MODAL_RESULT=str(out))
    proc = subprocess.run([sys.executable if "blender" in sys.executable else "blender",
                           "--factory-startup", "--python", os.path.join(HERE, "modal_run.py")],
                          env=env, capture_output=True, text=True, timeout=180)
    assert out.exists(), proc.stdout[-2000:] + proc.stderr[-2000:]
    r = json.loads(out.read_text())
    assert r["ok"], r
    assert r["invoke"] == ["RUNNING_MODAL"]
    assert r["running_before_pause"] and not r["running_after_pause"]
    assert r["status"] == "paused"
    assert r["steps"] >= 5
    assert r["streamed_equal"] and r["revision_saved"]
    # Main-thread timers ran while a step was in flight in the worker.
    assert r["busy_seen"] > 0
