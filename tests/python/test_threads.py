"""One surface used from several Python threads.

step(), save() and to_mesh() release the GIL while they work; the bindings
hold a per-surface lock for every call, so calls on one surface from two
threads run one after the other. Without it the process died (corrupted
heap) or a reader saw a half-resampled surface. Each scenario runs in a
child process, so a crash fails the test instead of ending the run.
"""

import subprocess
import sys
import textwrap

import pytest

import velogrow as vg

STEPPERS_AND_READERS = """
import threading
import numpy as np
import velogrow as vg

s = vg.Surface.sphere(3.0)
errors = []
checks = [0]
done = threading.Event()

def stepper():
    try:
        for _ in range(25):
            vg.ops.inflate(s, 2.0)
            s.step(1)
    except Exception as e:
        errors.append(repr(e))

def reader():
    try:
        while not done.is_set():
            s.check()                 # raises on a half-resampled surface
            m = s.to_mesh()           # releases the GIL too
            assert len(m.faces) > 0 and m.faces.max() < len(m.vertices)
            vg.Surface.from_bytes(s.to_bytes()).check()
            vg.ops.inflate(s, 2.0)       # one call: the surface cannot change within it
            checks[0] += 1
    except Exception as e:
        errors.append(repr(e))

steppers = [threading.Thread(target=stepper) for _ in range(2)]
readers = [threading.Thread(target=reader) for _ in range(2)]
for t in steppers + readers:
    t.start()
for t in steppers:
    t.join()
done.set()
for t in readers:
    t.join()
assert not errors, errors
assert s.steps_done == 50, s.steps_done
s.check()
print("OK", s.num_points, checks[0])
"""


def run_child(code):
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                          text=True, timeout=120)


def test_two_stepping_threads_and_two_readers_share_one_surface():
    proc = run_child(STEPPERS_AND_READERS)
    assert proc.returncode == 0, (proc.returncode, proc.stdout[-2000:], proc.stderr[-2000:])
    ok, points, checks = proc.stdout.split()
    assert ok == "OK"
    start = vg.Surface.sphere(3.0).num_points
    assert int(points) > 2 * start  # the 50 steps of inflation all happened
    assert int(checks) > 0  # the readers ran while the surface grew


def test_a_waiting_thread_does_not_hold_the_gil():
    # A thread waiting for the surface lets others run Python meanwhile: a
    # counter thread keeps counting while the main thread waits on a step.
    proc = run_child("""
        import threading, time
        import velogrow as vg
        s = vg.Surface.sphere(30.0)
        ticks = [0]
        stop = threading.Event()
        def count():
            while not stop.is_set():
                ticks[0] += 1
        def step():
            vg.ops.inflate(s, 2.0)
            s.step(100)
        st = threading.Thread(target=step); st.start()
        time.sleep(0.05)
        ct = threading.Thread(target=count); ct.start()
        t0 = time.perf_counter()
        n = s.num_points             # waits for the step
        waited = time.perf_counter() - t0
        before = ticks[0]
        stop.set(); ct.join(); st.join()
        assert s.steps_done == 100 and n == s.num_points, (s.steps_done, n, s.num_points)
        print(waited, before)
    """)
    assert proc.returncode == 0, (proc.returncode, proc.stdout[-2000:], proc.stderr[-2000:])
    waited, ticks = proc.stdout.split()
    assert float(waited) > 0.1  # it did wait for the step (without a GIL release: a deadlock)
    assert int(ticks) > 1000


@pytest.mark.parametrize("call", ["s.save(path)", "s.to_mesh().save(path)"])
def test_saving_while_another_thread_steps_writes_a_whole_surface(tmp_path, call):
    suffix = ".vgs" if call == "s.save(path)" else ".ply"
    proc = run_child(f"""
        import threading
        import velogrow as vg
        s = vg.Surface.sphere(3.0)
        def step():
            for _ in range(20):
                vg.ops.inflate(s, 3.0)
                s.step(1)
        t = threading.Thread(target=step); t.start()
        for k in range(20):
            path = {str(tmp_path)!r} + "/out%d{suffix}" % k
            {call}
        t.join()
        print("OK")
    """)
    assert proc.returncode == 0, (proc.returncode, proc.stdout[-2000:], proc.stderr[-2000:])
    files = sorted(tmp_path.iterdir())
    assert len(files) == 20
    if suffix == ".vgs":
        for f in files:
            vg.Surface.load(str(f)).check()
