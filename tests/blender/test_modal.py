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


def scenario(tmp_path, name, *flags):
    out = tmp_path / f"{name}.json"
    env = dict(os.environ, VELOGROW_MODAL_RESULT=str(out), VELOGROW_MODAL_SCENARIO=name)
    proc = subprocess.run([sys.executable if "blender" in sys.executable else "blender",
                           "--factory-startup", *flags, "--python",
                           os.path.join(HERE, "modal_scenarios.py")],
                          env=env, capture_output=True, text=True, timeout=180)
    assert out.exists(), proc.stdout[-2000:] + proc.stderr[-2000:]
    r = json.loads(out.read_text())
    assert r["ok"], r
    assert r["invoke"] == ["RUNNING_MODAL"], r
    assert "Traceback" not in proc.stderr, proc.stderr[-3000:]
    return r


@pytest.mark.window
def test_a_run_follows_its_object_through_a_rename(tmp_path):
    r = scenario(tmp_path, "rename")
    assert r["running_after_rename"]
    assert r["live_after_rename"] > r["steps_before"]
    assert not r["running"] and r["status"] == "paused", r
    assert r["stored_steps"] >= r["live_after_rename"]  # the run's growth is stored
    assert r["runs"] == 0


@pytest.mark.window
def test_a_run_whose_object_enters_edit_mode_stops_and_stores_its_growth(tmp_path):
    r = scenario(tmp_path, "edit")
    assert r["mode_set"] == ["FINISHED"] and r["mode"] == 'EDIT'
    assert not r["running"] and "Edit Mode" in r["status"], r
    assert r["stored_steps"] == r["live_steps"] > r["steps_before"], r
    assert r["runs"] == 0
    assert r["step_after"] == ["FINISHED"]


@pytest.mark.window
def test_disabling_the_add_on_during_a_run_stores_its_growth(tmp_path):
    r = scenario(tmp_path, "disable")
    assert r["live_at_disable"] > r["steps_before"]
    assert r["stored_steps"] >= r["live_at_disable"], r
    assert not r["running"] and r["runs"] == 0, r
    # Enabled again, Grow starts a new run (not a stale "Pause").
    assert r["invoke_again"] == ["RUNNING_MODAL"] and r["running_again"], r
    assert r["status"] == "paused" and r["stored_steps_again"] > r["stored_steps"], r


@pytest.mark.window
def test_grow_pause_grow_within_one_interval_is_one_run(tmp_path):
    r = scenario(tmp_path, "twice")
    assert r["pause"] == ["CANCELLED"] and r["grow_again"] == ["CANCELLED"], r
    assert r["running_now"] and r["runs_now"] == 1
    assert r["running_later"] and r["steps_later"] > r["steps_now"]
    assert r["modal_instances"] == 1, r
    assert not r["running"] and r["status"] == "paused" and r["runs"] == 0, r
    assert r["steps_paused_later"] == r["steps_paused"]  # nothing steps after the pause


@pytest.mark.window
def test_a_long_step_runs_in_the_background_and_esc_stops_it(tmp_path):
    r = scenario(tmp_path, "step", "--enable-event-simulate")
    assert r["runs_stepping"] == ["STEP"], r  # the timers above ran during the Step
    assert "is stepping; wait for the Step or press Esc" in r["grow_while_stepping"], r
    assert r["runs"] == 0 and "stopped after" in r["status"], r
    assert 0 < r["live_steps"] < 100000
    assert r["stored_steps"] == r["live_steps"] == r["live_steps_later"], r
    assert r["streamed"]


@pytest.mark.window
def test_one_esc_stops_every_run(tmp_path):
    r = scenario(tmp_path, "esc_all", "--enable-event-simulate")
    assert r["invoke_second"] == ["RUNNING_MODAL"] and r["step_third"] == ["RUNNING_MODAL"]
    assert r["runs_before"] == ["GROW", "GROW", "STEP"], r
    assert r["runs"] == 0, r
    assert r["running"] == [False, False, False]
    assert r["statuses"][:2] == ["stopped", "stopped"], r
    assert min(r["stored_steps"]) > 0  # each run's growth is stored
