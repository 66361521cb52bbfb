"""A growth object's live simulation, without bpy.

A Session owns one velogrow.Surface and the program that drives it: free
growth (step with the current velocities) or a recipe of the model library
(its stages and operators fire on their own). Steps run in a worker thread,
so the step (which releases the GIL) never freezes Blender's UI; the main
thread reads or changes the surface only while the session is idle.

The state round-trips through bytes (Session.to_state / Session.from_state),
which is how it lives in the .blend file and in undo steps. A recipe that was
interrupted resumes by replaying its first steps deterministically (same seed,
same surface) and then continuing.
"""

import json
import threading
import time

from . import native


class SessionError(RuntimeError):
    """A problem the user can act on (shown with self.report)."""


class _Abort(Exception):
    pass


class FreeGrowth:
    """Steps the surface with its current velocities."""

    kind = "free"
    finished = False
    over_budget = False  #: the last batch stopped at the point budget
    too_fast = False  #: ... because one step would have grown the surface past it

    def __init__(self, surface):
        self.surface = surface

    def advance(self, n, budget_s, stop, max_points=None, step=None):
        """Up to n steps (``step(surface)`` does one; default Surface.step)."""
        t0 = time.perf_counter()
        done = 0
        self.over_budget = self.too_fast = False  # a raised budget lets a stopped growth go on
        vg = native.load()
        while done < n and not stop.is_set():
            if step is None:
                # The core refuses a step past the budget before it starts (or
                # undoes one that passes it as it runs), and undoes a long step
                # when Stop is pressed (st.steps == 0): nothing to copy here.
                try:
                    st = self.surface.step(1, max_points=min(max_points or vg.MAX_POINTS,
                                                             vg.MAX_POINTS),
                                           stop=stop.is_set)
                except vg.PointLimitError:
                    # Refused under half the budget: that step alone was too big.
                    self.over_budget = True
                    self.too_fast = 2 * self.surface.num_points <= (max_points or vg.MAX_POINTS)
                    break
                if st.steps == 0:
                    break
            else:
                # A program's own step also changes velocities and nets before
                # Surface.step: near the budget, keep a copy to undo it all.
                backup = None
                if max_points and 2 * self.surface.num_points > max_points:
                    backup = self.surface.copy()
                step(self.surface)
                if backup is not None and self.surface.num_points > max_points:
                    self.surface = backup
                    self.over_budget = True
                    break
            done += 1
            if budget_s is not None and time.perf_counter() - t0 > budget_s:
                break
        return done

    def describe(self):
        return {"kind": "free"}

    def close(self):
        pass


class RecipeProgram:
    """Runs velogrow.recipes.build in its own thread, one step at a time.

    After every step the recipe thread blocks in the progress callback until
    the next step is allowed, so between steps the surface is quiescent and
    the main thread may read it (stream) or change it (apply an operator).
    ``skip`` steps are replayed without pausing (resume after reopening).
    """

    kind = "recipe"

    def __init__(self, name, seed, params, skip=0):
        vg = native.load()
        vg.recipes.describe(name)  # raises InvalidInputError for an unknown recipe
        self.name, self.seed, self.params = name, int(seed), dict(params)
        self.skip = int(skip)
        self.steps = 0
        self.finished = False
        self.error = None
        self.surface = None
        self._target = max(self.skip, 1)
        self._abort = False
        self._cv = threading.Condition()
        self._thread = threading.Thread(target=self._main, name="velogrow-recipe", daemon=True)
        self._thread.start()

    def _main(self):
        vg = native.load()
        try:
            s = vg.recipes.build(self.name, self.seed, progress=self._progress, **self.params)
            with self._cv:
                self.surface = s
        except _Abort:
            pass
        except Exception as exc:  # reported by advance()
            with self._cv:
                self.error = exc
        finally:
            with self._cv:
                self.finished = True
                self._cv.notify_all()

    def _progress(self, s):
        with self._cv:
            self.surface = s
            self.steps += 1
            self._cv.notify_all()
            while self.steps >= self._target and not self._abort:
                self._cv.wait()
            if self._abort:
                raise _Abort()

    def wait_ready(self):
        """Blocks until the first allowed steps (or the replay) are done."""
        with self._cv:
            while self.steps < self._target and not self.finished:
                self._cv.wait()
            if self.error is not None:
                raise SessionError(f"recipe '{self.name}' failed: {self.error}")

    over_budget = False

    def advance(self, n, budget_s, stop, max_points=None):
        self.wait_ready()
        t0 = time.perf_counter()
        done = 0
        self.over_budget = False
        while done < n and not stop.is_set() and not self.finished:
            # A recipe's step cannot be undone: it stops once at the budget.
            if max_points and self.surface is not None and self.surface.num_points >= max_points:
                self.over_budget = True
                break
            with self._cv:
                self._target = self.steps + 1
                self._cv.notify_all()
                while self.steps < self._target and not self.finished:
                    self._cv.wait()
                if self.error is not None:
                    raise SessionError(f"recipe '{self.name}' failed: {self.error}")
            if self.steps >= self._target:
                done += 1
            if budget_s is not None and time.perf_counter() - t0 > budget_s:
                break
        return done

    def describe(self):
        return {"kind": "recipe", "name": self.name, "seed": self.seed, "params": self.params,
                "steps": self.steps, "finished": self.finished}

    def close(self):
        with self._cv:
            self._abort = True
            self._cv.notify_all()
        self._thread.join(timeout=5.0)


class Session:
    """One growth object's surface, program and worker."""

    def __init__(self, surface=None, program=None):
        if program is None:
            if surface is None:
                raise SessionError("a session needs a surface or a recipe")
            program = FreeGrowth(surface)
        self.program = program
        self._surface = surface
        self.revision = 0
        self.touched = False  # an operator was applied by hand during a recipe
        self._worker = None
        self._stop = threading.Event()
        self._result = None  # (steps, seconds) of the last batch
        self._error = None
        self.last_batch = (0, 0.0)

    # -- the surface -----------------------------------------------------------
    @property
    def surface(self):
        self._require_idle()
        if self.program.kind == "free":
            self._surface = self.program.surface  # a budget rollback replaces it
        elif self.program.kind == "recipe":
            self.program.wait_ready()
            if self.program.surface is not None:
                self._surface = self.program.surface
        return self._surface

    def replace_surface(self, surface):
        """Sets a new surface (undo, reload); the recipe, if any, is dropped."""
        self.wait()
        self.program.close()
        self.program = FreeGrowth(surface)
        self._surface = surface

    # -- running ---------------------------------------------------------------
    @property
    def busy(self):
        return self._worker is not None and self._worker.is_alive()

    def _require_idle(self):
        if self.busy:
            raise SessionError("the growth is stepping; wait for the step to finish")

    def start(self, n, budget_s=None, max_points=None):
        """Starts up to n steps in the worker (stopping early past budget_s)."""
        self._require_idle()
        self.collect()
        surface = self.surface  # resolves the recipe's surface
        if self.program.finished and self.program.kind == "recipe":
            self.program = FreeGrowth(surface)
        self._stop.clear()

        def work():
            t0 = time.perf_counter()
            try:
                done = self.program.advance(int(n), budget_s, self._stop, max_points)
                self._result = (done, time.perf_counter() - t0)
            except BaseException as exc:  # handed to the main thread by collect()
                self._error = exc
                self._result = (0, time.perf_counter() - t0)

        self._worker = threading.Thread(target=work, name="velogrow-step", daemon=True)
        self._worker.start()

    def collect(self):
        """The (steps, seconds) of the finished batch, or None; re-raises its error."""
        if self.busy or self._worker is None:
            return None
        self._worker = None
        result, self._result = self._result, None
        if result is not None:
            self.last_batch = result
        err, self._error = self._error, None
        if err is not None:
            if isinstance(err, SessionError):
                raise err
            raise SessionError(f"the step failed: {err}") from err
        return result

    def wait(self):
        if self._worker is not None:
            self._worker.join()
        return self.collect()

    def stop(self):
        self._stop.set()
        return self.wait()

    def step(self, n=1, max_points=None):
        """Runs n steps now (the tick function in background mode, tests);
        with ``max_points``, fewer if the next would exceed it (over_budget)."""
        self.start(n, max_points=max_points)
        return self.wait()

    def checkpoint(self):
        """A function that puts the idle session back as it is now (an
        operator that fails half-way restores it), or None for a recipe
        (whose surface its own thread holds: reload it from the stored state)."""
        if self.program.kind != "free":
            return None
        prog, surface, touched = self.program, self.surface.copy(), self.touched
        branches = list(getattr(prog, "branches", ()))

        def restore():
            self.program = prog
            if hasattr(prog, "branches"):
                prog.branches[:] = branches
            prog.surface = surface
            self._surface = surface
            self.touched = touched
        return restore

    @property
    def over_budget(self):
        """The last batch stopped at the point budget."""
        return bool(getattr(self.program, "over_budget", False))

    @property
    def too_fast(self):
        """It stopped well below the budget: the next step alone would pass it."""
        return bool(getattr(self.program, "too_fast", False))

    def continue_freely(self):
        """After a finished recipe: further runs are free growth."""
        if self.program.kind == "recipe" and self.program.finished:
            surface = self.surface
            self.program = FreeGrowth(surface)

    @property
    def recipe_finished(self):
        return self.program.kind == "recipe" and self.program.finished

    def close(self):
        self._stop.set()
        if self._worker is not None:
            self._worker.join(timeout=10.0)
        self.program.close()

    # -- state -----------------------------------------------------------------
    def to_state(self):
        """(surface bytes, program JSON) of the idle session."""
        s = self.surface
        prog = self.program.describe()
        prog["touched"] = self.touched
        return s.to_bytes(), json.dumps(prog)

    @classmethod
    def from_state(cls, data, program_json):
        vg = native.load()
        try:
            surface = vg.Surface.from_bytes(bytes(data))
        except Exception as exc:
            raise SessionError(f"the stored growth state is unreadable: {exc}") from exc
        prog = parse_program(program_json)
        if (prog.get("kind") == "recipe" and not prog.get("finished")
                and not prog.get("touched")):
            try:
                program = RecipeProgram(prog["name"], prog["seed"], prog.get("params", {}),
                                        skip=prog.get("steps", 0))
            except Exception as exc:  # a missing key, a wrong type, an unknown recipe
                raise SessionError("the stored growth state is unreadable: its recipe "
                                   f"({_describe(exc)})") from exc
            sess = cls(surface, program)
            sess._replayed_from = surface
            return sess
        return cls(surface)


def _describe(exc):
    if isinstance(exc, KeyError):
        return f"no {exc}"
    return str(exc) or exc.__class__.__name__


def parse_program(program_json):
    """The stored program (a dict); raises SessionError when it is not one.

    No program (an empty string) is free growth, as files older than the
    program record hold."""
    if not program_json:
        return {"kind": "free"}
    try:
        prog = json.loads(program_json)
    except (TypeError, ValueError) as exc:
        raise SessionError(f"the stored growth state is unreadable: its program ({exc})") from exc
    if not isinstance(prog, dict):
        raise SessionError("the stored growth state is unreadable: its program is "
                           f"{type(prog).__name__}, not a record")
    kind = prog.get("kind", "free")
    if kind not in ("free", "recipe"):
        raise SessionError(f"the stored growth state is unreadable: unknown program {kind!r}")
    if kind == "recipe" and not prog.get("finished") and not prog.get("touched"):
        if not isinstance(prog.get("name"), str) or not isinstance(prog.get("seed"), int):
            raise SessionError("the stored growth state is unreadable: its recipe has no "
                               "name or seed")
        if not isinstance(prog.get("params", {}), dict) or not isinstance(
                prog.get("steps", 0), int):
            raise SessionError("the stored growth state is unreadable: its recipe's "
                               "parameters or steps are malformed")
    return prog
