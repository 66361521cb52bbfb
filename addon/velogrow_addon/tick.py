"""The tick: one timer event of a run, as a plain function.

The modal Grow operator calls tick(obj) on every timer event; background
mode and the tests call tick(obj, wait=True), which does one whole batch and
streams it, so both exercise the same code.
"""

import math
import time
from dataclasses import dataclass

from . import bridge


@dataclass
class TickReport:
    state: str  # 'STEPPING' (batch in flight), 'STEPPED' (batch streamed), 'STOPPED'
    steps: int = 0
    sim_s: float = 0.0  # worker time of the batch
    transfer_s: float = 0.0  # streaming into Blender
    points: int = 0
    message: str = ""


#: uid -> (wall-clock start of the run, steps in the run)
_runs = {}


def begin_run(obj):
    """A new run: a model whose recipe has finished grows on freely."""
    bridge.session_for(obj).continue_freely()
    _runs[obj.velogrow.uid] = [time.perf_counter(), 0]


def end_run(obj):
    return _runs.pop(obj.velogrow.uid, None)


def run_rate(obj):
    r = _runs.get(obj.velogrow.uid)
    if not r:
        return 0.0, 0.0
    el = time.perf_counter() - r[0]
    return el, (r[1] / el if el > 0 else 0.0)


def _stop_reason(obj, sess):
    props = obj.velogrow
    s = sess.surface
    if sess.recipe_finished:
        return f"the recipe finished at t = {s.time:.1f} s"
    if props.stop_time > 0.0 and s.time >= props.stop_time - 1e-6:
        return f"stop time {props.stop_time:g} s reached"
    # Stop before the budget is exceeded, predicting the next batch from the
    # growth of the last one (and at least 5%).
    growth = max(getattr(sess, "batch_growth", 1.0), 1.05)
    if getattr(sess.program, "over_budget", False) or s.num_points * growth > props.max_points:
        return budget_text(s.num_points, props.max_points,
                           getattr(sess.program, "too_fast", False))
    return ""


def budget_text(points, budget, too_fast=False):
    """Why a run stopped at the point budget: reached, or (too_fast) refused a
    step that alone would pass it."""
    if too_fast:
        return (f"the next step alone would grow the surface from {points:,} points past "
                f"the point budget ({budget:,}): lower the speeds, or raise the budget under Run")
    return (f"point budget reached: {points:,} points (budget {budget:,}); raise it under Run "
            "to continue")


def _stream(obj, sess, report):
    """Streams the batch into the object; times it and notes the growth."""
    t0 = time.perf_counter()
    before = getattr(sess, "last_points", 0)
    report.points = bridge.stream(obj, sess)
    if before:
        sess.batch_growth = report.points / before
    report.transfer_s = time.perf_counter() - t0


def settle(obj, sess):
    """Waits for the batch in flight, if any, and streams it like a tick: a
    save during a run then stores what the viewport shows. (It stored the
    growth from the run's start, since a batch is almost always in flight.)"""
    if not sess.busy:
        return
    report = TickReport('STEPPED')
    result = sess.wait()
    if result is None:
        return
    report.steps, report.sim_s = result
    if obj.mode == 'OBJECT':  # Edit Mode shows its own mesh; the next tick streams
        _stream(obj, sess, report)
    r = _runs.get(obj.velogrow.uid)
    if r:
        r[1] += report.steps


def batch_steps(props, s):
    """Steps per tick, but no more than reach Stop at Time (a batch of 20 overshot a stop of
    0.55 s to 2.0 s)."""
    n = props.steps_per_tick
    if props.stop_time > 0.0:
        left = math.ceil((props.stop_time - s.time) / s.params.dt - 1e-6)
        n = max(1, min(n, left))
    return n


def tick(obj, wait=False):
    """Advances the growth object one batch; returns a TickReport.

    Not waiting: collects a finished batch (streams it) and starts the next;
    returns 'STEPPING' while a batch is in flight, so the UI stays free.
    Raises SessionError for problems to report (a failed step).
    """
    props = obj.velogrow
    sess = bridge.session_for(obj)
    if sess.busy and not wait:
        return TickReport('STEPPING')
    report = TickReport('STEPPED')
    result = sess.wait() if wait else sess.collect()
    if result is not None:
        report.steps, report.sim_s = result
        _stream(obj, sess, report)
        r = _runs.get(props.uid)
        if r:
            r[1] += report.steps
    reason = _stop_reason(obj, sess)
    if reason:
        report.state, report.message = 'STOPPED', reason
        return report
    sess.start(batch_steps(props, sess.surface), props.tick_budget_ms / 1000.0,
               props.max_points)
    if wait:
        report.steps, report.sim_s = sess.wait()
        _stream(obj, sess, report)
    elif result is None:
        report.state = 'STEPPING'
    return report
