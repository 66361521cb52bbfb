"""The recipe registry, the parameter checks and the grower shared by every family."""

from __future__ import annotations

import builtins
import math
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from .. import _core, ops

__all__ = ["Param", "Recipe", "RECIPES", "EXPERIMENTAL", "recipe", "list", "describe", "build",
           "validate", "variants"]


@dataclass(frozen=True)
class Param:
    default: float
    low: float
    high: float
    doc: str
    integer: bool = False


@dataclass(frozen=True)
class Recipe:
    name: str
    summary: str
    section: str
    params: dict = field(default_factory=dict)
    fn: Optional[Callable] = None
    #: Named parameter sets: the thesis' variants (tables 7.1-7.5), name -> params.
    variants: dict = field(default_factory=dict)


RECIPES: dict = {}

#: Recipes whose result still fails Surface.check(); they build, but the
#: result is not a valid surface yet. Empty since every chapter 7 model was
#: reworked to grow under smooth velocity fields (see the family modules).
EXPERIMENTAL: frozenset = frozenset()


def recipe(name: str, summary: str, section: str, variants: Optional[dict] = None,
           **params: Param):
    """Registers ``fn(grower, **params) -> Surface`` as a recipe."""
    def deco(fn):
        if name in RECIPES:
            raise ValueError(f"recipe '{name}' registered twice")
        for vname, vp in (variants or {}).items():
            for k in vp:
                if k not in params:
                    raise ValueError(f"variant '{vname}' of '{name}' sets unknown '{k}'")
        RECIPES[name] = Recipe(name, summary, section, dict(params), fn, dict(variants or {}))
        return fn
    return deco


def list() -> builtins.list:  # noqa: A001 - the issue's API name
    """Names of every recipe, sorted."""
    return sorted(RECIPES)


def _get(name: str) -> Recipe:
    if name not in RECIPES:
        raise _core.InvalidInputError(f"unknown recipe '{name}' (known: {', '.join(list())})")
    return RECIPES[name]


def describe(name: str) -> dict:
    """The recipe's summary, thesis section, parameters (default, range, doc) and variants."""
    r = _get(name)
    return {
        "name": r.name,
        "summary": r.summary,
        "section": r.section,
        "status": ("experimental: the result fails Surface.check() (see issue 5)"
                   if r.name in EXPERIMENTAL else "ok"),
        "params": {k: {"default": p.default, "range": (p.low, p.high), "doc": p.doc,
                       "type": "int" if p.integer else "float"}
                   for k, p in r.params.items()},
        "variants": {k: dict(v) for k, v in r.variants.items()},
    }


def variants(name: str) -> dict:
    """The recipe's named parameter sets (the thesis' table rows): ``build(name,
    **variants(name)["fig7.12-upper"])``."""
    return {k: dict(v) for k, v in _get(name).variants.items()}


def build(name: str, seed: int = 0, progress: Optional[Callable] = None, **params) -> _core.Surface:
    """Grows the recipe and returns its surface. Unknown or out-of-range
    parameters raise InvalidInputError.

    ``progress(surface)`` is called after every step with the surface being
    grown (the CLI's progress bar, the Blender add-on's redraw). An exception
    raised by ``progress`` aborts the build: no further step runs and the
    exception propagates to the caller unchanged."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise _core.InvalidInputError(f"seed must be a non-negative integer, got {seed!r}")
    if progress is not None and not callable(progress):
        raise _core.InvalidTypeError(f"progress must be callable, got {progress!r}")
    values = validate(name, **params)
    g = Grower(int(seed), progress)
    return _get(name).fn(g, **values)


def validate(name: str, **params) -> dict:
    """Checks a recipe's name and parameters (InvalidInputError /
    InvalidTypeError naming the fault) and returns every parameter's value."""
    r = _get(name)
    values = {}
    for k, v in params.items():
        if k not in r.params:
            raise _core.InvalidInputError(
                f"recipe '{name}' has no parameter '{k}' (parameters: {', '.join(r.params)})")
        p = r.params[k]
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise _core.InvalidTypeError(f"parameter '{k}' of '{name}' must be a number, got {v!r}")
        if not math.isfinite(v):  # int(inf) raised OverflowError, int(nan) ValueError
            raise _core.InvalidInputError(
                f"parameter '{k}' of '{name}' = {v} is not a finite number (range [{p.low}, "
                f"{p.high}])")
        if p.integer and float(v) != int(v):
            raise _core.InvalidTypeError(f"parameter '{k}' of '{name}' must be an integer, got {v!r}")
        if not (p.low <= v <= p.high):
            raise _core.InvalidInputError(
                f"parameter '{k}' of '{name}' = {v} is outside [{p.low}, {p.high}]")
        values[k] = int(v) if p.integer else float(v)
    for k, p in r.params.items():
        values.setdefault(k, int(p.default) if p.integer else float(p.default))
    return values


def defaults(name: str) -> dict:
    """The default parameter values of a recipe (for recipes built on another)."""
    return {k: (int(p.default) if p.integer else p.default) for k, p in _get(name).params.items()}


class Grower:
    """Runs stages with a seeded generator and the progress callback.

    A stage is ``grow(s, seconds)``: with ``field`` the velocities are set to
    ``field(s)`` before every step (an Eulerian field: a smooth function of
    the current positions, so the surface follows a smooth flow that never
    tears or folds); without it the points keep the velocities the operators
    gave them (the thesis' rule, spawned points averaging theirs). ``nets``
    are Petri nets advanced after every step. ``on_step(s, k)`` runs before
    step ``k`` (placing nets at random times)."""

    def __init__(self, seed: int, progress):
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.progress = progress
        self.steps = 0

    def sub_seed(self) -> int:
        return int(self.rng.integers(0, 2**31 - 1))

    def step(self, s, field: Optional[Callable] = None, nets=()) -> None:
        if field is not None:
            v = np.ascontiguousarray(field(s), dtype=np.float32)
            s.velocities = v
        for n in nets:
            n.before_step(s)
        s.step()
        for n in nets:
            n.advance(s)
        self.steps += 1
        if self.progress is not None:
            self.progress(s)

    def grow(self, s, seconds: float, field: Optional[Callable] = None, nets=(),
             on_step: Optional[Callable] = None) -> None:
        steps = max(0, int(round(seconds / s.params.dt)))
        for k in range(steps):
            if on_step is not None:
                on_step(s, k)
            self.step(s, field, nets)


# --- shared geometry ---------------------------------------------------------------


def top(s) -> int:
    return int(np.argmax(s.positions[:, 2]))


def bottom(s) -> int:
    return int(np.argmin(s.positions[:, 2]))


def upper(s):
    return ops.select_half_space(s, (0, 0, 0), (0, 0, 1))


def lower(s):
    return ops.select_half_space(s, (0, 0, 0), (0, 0, -1))


def on_sphere(radius: float, azimuth: float, elevation: float) -> tuple:
    return (radius * math.cos(elevation) * math.cos(azimuth),
            radius * math.cos(elevation) * math.sin(azimuth), radius * math.sin(elevation))


def max_radius(s) -> float:
    return float(np.max(np.linalg.norm(s.positions, axis=1)))


def smoothstep(x):
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def radial_dir(p, axis_xy=(0.0, 0.0), core: float = 1.5):
    """Unit horizontal direction away from a vertical axis, faded to zero
    within ``core`` of it (so the field stays smooth on the axis)."""
    xy = p[:, :2] - np.asarray(axis_xy, dtype=p.dtype)
    r = np.linalg.norm(xy, axis=1)
    d = np.zeros_like(p)
    d[:, :2] = xy / np.maximum(r, 1e-6)[:, None] * smoothstep(r / core)[:, None]
    return d, r


def azimuth(p, axis_xy=(0.0, 0.0)):
    return np.arctan2(p[:, 1] - axis_xy[1], p[:, 0] - axis_xy[0])


def lift_upper(g: Grower, s, cut: float, speed: float, seconds: float, channel: str = "cap"):
    """The thesis' stem (mushrooms 7.4.1, branching 7.3): the points above
    ``cut`` move up together; the band between them and the resting lower
    part stretches into a cylinder."""
    ops.erase(s)
    ops.select_half_space(s, (0, 0, cut), (0, 0, 1), channel=channel)
    ops.pull(s, (0, 0, 1), speed, mask=channel)
    g.grow(s, seconds)
    ops.erase(s)


def pick_spaced(g: Grower, positions, candidates, count: int, min_dist: float,
                avoid=()) -> list:
    """Up to ``count`` random point indices from ``candidates``, each at least
    ``min_dist`` from the others and ``min_dist / 2`` from the ``avoid`` positions. Recipes
    keep their sites apart so that each thorn or crater keeps its own shape (overlapping
    thorns no longer feed on each other's speed: ops/active.hpp)."""
    cand = np.asarray(candidates)
    avoid = np.asarray(avoid, float).reshape(-1, 3)
    if len(avoid) and len(cand):
        # Candidates at least min_dist / 2 from every avoided position.
        keep = np.ones(len(cand), bool)
        for a in avoid:
            keep &= np.linalg.norm(positions[cand] - a, axis=1) >= 0.5 * min_dist
        cand = cand[keep]
    taken = []
    out = []
    for i in g.rng.permutation(cand):
        q = positions[int(i)]
        if all(np.linalg.norm(q - t) >= min_dist for t in taken):
            out.append(int(i))
            taken.append(np.asarray(q, float))
            if len(out) == count:
                break
    return out
