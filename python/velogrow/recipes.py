"""The thesis' model library (chapter 7) as parameterized recipes.

    import velogrow.recipes as recipes
    recipes.list()                       # names
    recipes.describe("tomato")           # parameters, defaults, ranges
    s = recipes.build("tomato", seed=3, sigma=0.5)

A recipe is a sequence of stages (operators, then a duration in seconds) or
a Petri net. Times follow the thesis (dt = 0.1 s a step); the seed picks the
random placements and jitters (a bump's angle, a thorn's site), so two seeds
give two variants of the same model and one seed always the same surface.
"""

from __future__ import annotations

import builtins
import math
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from . import _core, ops
from .petri import PetriNet, run as run_nets

__all__ = ["Param", "Recipe", "build", "describe", "list", "RECIPES"]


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


RECIPES: dict = {}

#: Recipes whose result still fails Surface.check() (short edges where the
#: branch twist shears the surface, and under the mushroom's cap pull); they
#: build, but the result is not a valid surface yet (issue 5 is open).
EXPERIMENTAL = frozenset({"branching_sphere", "mushroom"})


def _recipe(name: str, summary: str, section: str, **params: Param):
    def deco(fn):
        RECIPES[name] = Recipe(name, summary, section, dict(params), fn)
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
    """The recipe's summary, thesis section and parameters (default, range, doc)."""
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
    }


def build(name: str, seed: int = 0, progress: Optional[Callable] = None, **params) -> _core.Surface:
    """Grows the recipe and returns its surface. Unknown or out-of-range
    parameters raise InvalidInputError. ``progress(surface)`` is called after
    every step (the CLI's progress bar)."""
    r = _get(name)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise _core.InvalidInputError(f"seed must be a non-negative integer, got {seed!r}")
    values = {}
    for k, v in params.items():
        if k not in r.params:
            raise _core.InvalidInputError(
                f"recipe '{name}' has no parameter '{k}' (parameters: {', '.join(r.params)})")
        p = r.params[k]
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise _core.InvalidTypeError(f"parameter '{k}' of '{name}' must be a number, got {v!r}")
        if p.integer and float(v) != int(v):
            raise _core.InvalidTypeError(f"parameter '{k}' of '{name}' must be an integer, got {v!r}")
        if not (p.low <= v <= p.high):
            raise _core.InvalidInputError(
                f"parameter '{k}' of '{name}' = {v} is outside [{p.low}, {p.high}]")
        values[k] = int(v) if p.integer else float(v)
    for k, p in r.params.items():
        values.setdefault(k, int(p.default) if p.integer else float(p.default))
    g = _Grower(int(seed), progress)
    return r.fn(g, **values)


class _Grower:
    """Runs stages with a seeded generator and the progress callback."""

    def __init__(self, seed: int, progress):
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.progress = progress

    def sub_seed(self) -> int:
        return int(self.rng.integers(0, 2**31 - 1))

    def grow(self, s, seconds: float) -> None:
        steps = max(0, int(round(seconds / s.params.dt)))
        for _ in range(steps):
            s.step()
            if self.progress is not None:
                self.progress(s)


# --- shared stages -------------------------------------------------------------


def _top(s) -> int:
    return int(np.argmax(s.positions[:, 2]))


def _bottom(s) -> int:
    return int(np.argmin(s.positions[:, 2]))


def _upper(s):
    return ops.select_half_space(s, (0, 0, 0), (0, 0, 1))


def _lower(s):
    return ops.select_half_space(s, (0, 0, 0), (0, 0, -1))


def _on_sphere(radius: float, azimuth: float, elevation: float) -> tuple:
    return (radius * math.cos(elevation) * math.cos(azimuth),
            radius * math.cos(elevation) * math.sin(azimuth), radius * math.sin(elevation))


def _concave_top(s, sigma: float, depth: float, speed: float = 1.0) -> None:
    # Uniform growth with the top held back by a Gaussian (figure 7.1.a).
    ops.inflate(s, speed)
    ops.gaussian(s, _top(s), sigma=sigma, distance=4.0 * sigma + 2.0, scale=-depth * speed,
                 blend="add")


def _tomato_base(g: _Grower, sigma: float, depth: float, bumps: int, bump_height: float,
                 stage1: float, stage2: float):
    s = _core.Surface.sphere(6.0)
    _concave_top(s, sigma, depth)
    g.grow(s, stage1)
    # Stage 2: soft protuberances on the upper half, around the dimple.
    ops.erase(s)
    r = float(np.max(np.linalg.norm(s.positions, axis=1)))
    phase = g.rng.uniform(0, 2 * math.pi)
    for k in range(bumps):
        az = phase + 2 * math.pi * k / bumps + g.rng.normal(0, 0.15)
        el = math.radians(g.rng.uniform(30, 50))
        ops.gaussian(s, _on_sphere(r, az, el), sigma=2.0, distance=6.0,
                     scale=bump_height * g.rng.uniform(0.7, 1.0), blend="max")
    g.grow(s, stage2)
    return s


_TOMATO = dict(
    sigma=Param(2.25, 0.3, 6.0, "std. dev. of the Gaussian holding the top back (table 7.1)"),
    depth=Param(0.9, 0.0, 1.0, "how much the top is held back (1: not at all growing)"),
    bumps=Param(6, 0, 12, "number of upper bumps", integer=True),
    bump_height=Param(0.6, 0.0, 2.0, "speed of the bump Gaussians"),
    stage1=Param(10.0, 1.0, 20.0, "seconds of the first stage"),
    stage2=Param(5.0, 0.0, 20.0, "seconds of the bump stage"),
)


@_recipe("tomato", "sphere grown with a held-back top, then upper bumps", "7.1.1", **_TOMATO)
def tomato(g, **p):
    return _tomato_base(g, **p)


@_recipe("pear", "inflated lower half, 1 - Gaussian upper half, bent top", "7.1.2",
         sigma=Param(3.0, 1.0, 6.0, "std. dev. of the 1 - Gaussian of the top (table 7.2)"),
         bend=Param(0.3, 0.0, 1.0, "horizontal speed bending the top"),
         stage1=Param(10.0, 1.0, 20.0, "seconds of the shaping stage"),
         stage2=Param(4.0, 0.0, 20.0, "seconds of the bending stage"))
def pear(g, sigma, bend, stage1, stage2):
    s = _core.Surface.sphere(6.0)
    lower, upper = _lower(s), _upper(s)
    ops.inflate(s, 1.0, mask=lower)
    ops.erase(s, mask=upper)
    # Upper half: speed 1 - Gaussian (zero at the top), pulled up so the
    # neck stretches into a narrower top above a waist.
    ops.gaussian(s, _top(s), sigma=sigma, distance=3 * sigma + 4, scale=0.4, mask=upper,
                 blend="subtract_from_unit")
    ops.pull(s, (0, 0, 1), 1.2, mask=upper, blend="add")
    g.grow(s, stage1)
    ang = g.rng.uniform(0, 2 * math.pi)
    zmid = float(np.mean(s.positions[:, 2]))
    ops.erase(s)
    ops.pull(s, (math.cos(ang), math.sin(ang), 0.0), bend * g.rng.uniform(0.7, 1.3),
             mask=ops.select_height_band(s, zmid + 3.0, 1e9))
    g.grow(s, stage2)
    return s


@_recipe("strawberry", "concave top, lower half pulled down", "7.1.3",
         sigma=Param(2.25, 0.5, 6.0, "std. dev. of the top Gaussian (table 7.3)"),
         pull=Param(1.0, 0.0, 2.0, "downward pulling speed at the axis"),
         stage1=Param(5.0, 1.0, 20.0, "seconds of the top stage"),
         stage2=Param(5.0, 0.0, 20.0, "seconds of the pulling stage"))
def strawberry(g, sigma, pull, stage1, stage2):
    s = _core.Surface.sphere(6.0)
    _concave_top(s, sigma, 0.9 * g.rng.uniform(0.9, 1.0))
    g.grow(s, stage1)
    ops.erase(s)
    r = float(np.max(np.linalg.norm(s.positions[:, :2], axis=1)))
    ops.pull(s, (0, 0, -1), pull, falloff="smooth", origin=(0, 0, 0), axis=(0, 0, 1),
             radius=r * g.rng.uniform(0.95, 1.1), mask=_lower(s))
    g.grow(s, stage2)
    return s


@_recipe("banana", "hexagonal stripes, then both halves stretched and curved", "7.1.4",
         curve=Param(0.6, 0.0, 1.5, "sideways pull at the ends (the curve, table 7.4 H)"),
         stretch=Param(1.0, 0.2, 2.0, "up/down stretching speed at the axis"),
         stage1=Param(3.0, 0.0, 10.0, "seconds of the stripe stage"),
         stage2=Param(12.0, 1.0, 20.0, "seconds of the stretching stage"))
def banana(g, curve, stretch, stage1, stage2):
    s = _core.Surface.sphere(4.0)
    ops.erase(s)
    for k in range(6):
        az = 2 * math.pi * k / 6
        for el in (-0.6, 0.0, 0.6):
            ops.gaussian(s, _on_sphere(4.0, az, el), sigma=1.5, distance=4.0, scale=0.6,
                         blend="max")
    g.grow(s, stage1)
    p = s.positions
    R = float(np.max(np.abs(p[:, 2])))
    rxy = np.linalg.norm(p[:, :2], axis=1)
    rad = float(rxy.max())
    ang = g.rng.uniform(0, 2 * math.pi)
    side = np.array([math.cos(ang), math.sin(ang), 0.0], np.float32)
    up = np.sign(p[:, 2])[:, None] * np.array([0, 0, 1], np.float32)
    v = stretch * up * np.clip(1.0 - rxy / (1.2 * rad), 0, 1)[:, None]
    v += curve * g.rng.uniform(0.85, 1.15) * (np.abs(p[:, 2]) / R)[:, None] * side
    s.velocities = v.astype(np.float32)
    g.grow(s, stage2)
    return s


@_recipe("apple", "strawberry top, crown of bumps below, two top protrusions", "7.1.5",
         sigma=Param(2.25, 1.0, 6.0, "std. dev. of the top Gaussian (table 7.5)"),
         crown=Param(0.5, 0.0, 1.5, "speed of the four lower bumps"),
         stage1=Param(5.0, 1.0, 20.0, "seconds of the first stage"),
         stage2=Param(4.0, 0.0, 20.0, "seconds of the top-protrusion stage"))
def apple(g, sigma, crown, stage1, stage2):
    s = _core.Surface.sphere(6.0)
    _concave_top(s, sigma, 0.9)
    phase = g.rng.uniform(0, 2 * math.pi)
    for k in range(4):
        ops.gaussian(s, _on_sphere(6.0, phase + k * math.pi / 2, -0.9), sigma=1.5, distance=5.0,
                     scale=crown, blend="add")
    ops.gaussian(s, _bottom(s), sigma=1.5, distance=4.0, scale=-1.5, blend="add")
    g.grow(s, stage1)
    ops.erase(s)
    r = float(np.max(np.linalg.norm(s.positions, axis=1)))
    a0 = g.rng.uniform(0, 2 * math.pi)
    for k, scale in enumerate((0.8, 0.5)):
        ops.gaussian(s, _on_sphere(r, a0 + k * math.pi * g.rng.uniform(0.7, 1.0), 0.9),
                     sigma=2.0, distance=6.0, scale=scale, blend="max")
    g.grow(s, stage2)
    return s


@_recipe("thorned_tomato", "tomato with two thorns trending sideways", "7.2.2 (fig. 7.17)",
         thorn_radius=Param(6.0, 2.0, 8.0, "Thorn radius"),
         thinness=Param(2.0, 0.5, 4.0, "Thorn thinness"),
         stage3=Param(6.0, 1.0, 20.0, "seconds of thorn growth"))
def thorned_tomato(g, thorn_radius, thinness, stage3):
    s = _tomato_base(g, **{k: (int(v.default) if v.integer else v.default)
                           for k, v in _TOMATO.items()})
    ops.erase(s)
    r = float(np.max(np.linalg.norm(s.positions, axis=1)))
    for sign in (-1.0, 1.0):
        el = g.rng.uniform(-0.2, 0.2)
        c = (sign * r, g.rng.uniform(-1, 1), r * math.sin(el))
        ops.thorn(s, c, radius=thorn_radius, thinness=thinness, scale=1.0,
                  trend=(sign, 0.0, 0.0), duration=stage3)
    g.grow(s, stage3)
    return s


@_recipe("deformed_tomato", "tomato with two craters and random thorns", "7.2.2 (fig. 7.18)",
         thorns=Param(5, 0, 12, "number of thorns", integer=True),
         craters=Param(2, 0, 4, "number of craters", integer=True),
         stage3=Param(6.0, 1.0, 20.0, "seconds of deformation"))
def deformed_tomato(g, thorns, craters, stage3):
    s = _tomato_base(g, **{k: (int(v.default) if v.integer else v.default)
                           for k, v in _TOMATO.items()})
    ops.erase(s)
    n = s.num_points
    for _ in range(craters):
        ops.crater(s, int(g.rng.integers(n)), radius=4.0, radius_variation=30.0, base_segments=8,
                   peaks=16, peak_height=1.0, peak_asymmetry=2.0, peak_radius=1.8,
                   seed=g.sub_seed(), blend="add")
    for _ in range(thorns):
        ops.thorn(s, int(g.rng.integers(n)), radius=4.0, thinness=2.0, scale=0.8,
                  trend="normal", duration=stage3)
    g.grow(s, stage3)
    return s


@_recipe("roughened_tomato", "tomato roughened with Voronoi bumps", "7.2.2 (fig. 7.19)",
         regions=Param(10, 2, 40, "initial regions", integer=True),
         multiplier=Param(2, 2, 4, "regions multiplier per octave", integer=True),
         height=Param(1.0, 0.1, 3.0, "bump height"),
         stage3=Param(4.0, 1.0, 20.0, "seconds of roughening"))
def roughened_tomato(g, regions, multiplier, height, stage3):
    s = _tomato_base(g, **{k: (int(v.default) if v.integer else v.default)
                           for k, v in _TOMATO.items()})
    ops.roughen(s, regions=regions, multiplier=multiplier, height=height, octaves=2,
                seed=g.sub_seed())
    g.grow(s, stage3)
    return s


@_recipe("mushroom", "upper half lifted into a stem, then a cap grown from its base", "7.4.1",
         lift=Param(1.0, 0.3, 2.0, "upward speed of the upper half"),
         cap=Param(1.2, 0.3, 3.0, "cap growth speed at its base"),
         stage1=Param(8.0, 2.0, 15.0, "seconds of lifting"),
         stage2=Param(7.0, 2.0, 15.0, "seconds of cap growth"))
def mushroom(g, lift, cap, stage1, stage2):
    s = _core.Surface.sphere(6.0)
    ops.erase(s)
    ops.select_half_space(s, (0, 0, 0.5), (0, 0, 1), channel="cap")
    ops.pull(s, (0, 0, 1), lift * g.rng.uniform(0.9, 1.1), mask="cap")
    g.grow(s, stage1)
    ops.erase(s)
    # The cap: normal speed falling off with the height above the cap base.
    capm = ops.as_mask(s, "cap")
    p = s.positions
    z = p[:, 2]
    base = float(np.min(z[capm])) + 2.0
    top = float(np.max(z))
    w = np.clip(1.0 - (z - base) / max(top - base, 1e-3), 0.15, 1.0) * capm
    w = np.where(z >= base - 0.5, w, 0.0)
    tilt = g.rng.uniform(-0.15, 0.15, size=2)
    n = s.normals.copy()
    n[:, 0] += tilt[0]
    n[:, 1] += tilt[1]
    s.velocities = (cap * w[:, None] * n).astype(np.float32)
    g.grow(s, stage2)
    return s


_BRANCH_PARAMS = dict(
    branches=Param(3, 1, 6, "number of branch nets", integer=True),
    stem=Param(12.0, 4.0, 20.0, "seconds of stem growth"),
)


def branch_net(k: int, center, outward, pivot, grow_steps: int, out_steps: int, angle: float,
               up_steps: int) -> dict:
    """The branch net of thesis figure 7.28 for branch ``k`` at ``center``."""
    ch = f"branch{k}"
    axis = np.cross(outward, (0.0, 0.0, 1.0))
    axis = (axis / (np.linalg.norm(axis) + 1e-12)).tolist()
    speed = 0.6
    return {
        "name": ch,
        "places": [
            {"name": "initial_seed", "initial": True,
             "on_enter": [{"op": "select_reach", "params": {
                 "center": builtins.list(center), "distance": 1.6, "channel": ch}}]},
            {"name": "grow_half_sphere",
             "on_enter": [{"op": "inflate", "params": {"speed": speed, "mask": ch}}]},
            {"name": "grow_stem",
             "on_enter": [{"op": "pull", "params": {"direction": builtins.list(outward), "speed": speed,
                                                    "mask": ch}}]},
            {"name": "twisting",
             "on_enter": [{"op": "erase", "params": {"mask": ch}},
                          {"op": "twist", "params": {"pivot": builtins.list(pivot), "axis": axis,
                                                     "angular_speed": 0.3, "angle": angle,
                                                     "mask": ch}}]},
            {"name": "grow_up",
             "on_enter": [{"op": "pull", "params": {"direction": [0, 0, 1], "speed": speed,
                                                    "mask": ch}}]},
            {"name": "finished", "on_enter": [{"op": "erase", "params": {"mask": ch}}]},
        ],
        "transitions": [
            {"name": "T1", "kind": "soft", "from": "initial_seed", "to": "grow_half_sphere"},
            {"name": "T2", "kind": "timed", "steps": grow_steps, "from": "grow_half_sphere",
             "to": "grow_stem"},
            {"name": "T3", "kind": "timed", "steps": out_steps, "from": "grow_stem",
             "to": "twisting"},
            {"name": "T4", "kind": "conditional", "query": "elapsed_time", "compare": ">=",
             "threshold": angle / 0.3, "from": "twisting", "to": "grow_up"},
            {"name": "T5", "kind": "timed", "steps": up_steps, "from": "grow_up",
             "to": "finished"},
        ],
    }


@_recipe("branching_sphere", "a stem from a sphere with Petri-net branches", "7.3 (fig. 7.33)",
         **_BRANCH_PARAMS)
def branching_sphere(g, branches, stem):
    s = _core.Surface.sphere(6.0)
    ops.erase(s)
    ops.select_half_space(s, (0, 0, 2.0), (0, 0, 1), channel="stem")
    ops.pull(s, (0, 0, 1), 1.0, mask="stem")
    dt = s.params.dt
    total = int(round(stem / dt))
    # Each branch net starts at a random step while the stem grows, on its side.
    starts = sorted(int(x) for x in g.rng.integers(int(0.3 * total), int(0.7 * total),
                                                   size=branches))
    phase = g.rng.uniform(0, 2 * math.pi)
    nets = []
    for step in range(total + 60):
        while starts and starts[0] == step:
            starts.pop(0)
            k = len(nets)
            az = phase + 2 * math.pi * k / branches + g.rng.normal(0, 0.3)
            out = np.array([math.cos(az), math.sin(az), 0.0])
            stemm = ops.as_mask(s, "stem")
            p = s.positions
            zlo, zhi = float(np.min(p[stemm, 2])), float(np.max(p[stemm, 2]))
            zc = zlo + g.rng.uniform(0.45, 0.7) * (zhi - zlo)
            band = stemm & (np.abs(p[:, 2] - zc) < 1.0)
            idx = np.flatnonzero(band)
            best = int(idx[np.argmax(p[idx, :2] @ out[:2])])
            c = p[best]
            net = PetriNet(branch_net(
                k, c.tolist(), out.tolist(), (c - 1.0 * out).tolist(),
                grow_steps=int(g.rng.integers(12, 20)), out_steps=int(g.rng.integers(15, 30)),
                angle=float(g.rng.uniform(0.6, 1.1)), up_steps=int(g.rng.integers(20, 35))))
            # The branch keeps its own velocities: take it out of the stem.
            net.start(s)
            nets.append(net)
        if step == total:
            ops.erase(s, mask=ops.as_mask(s, "stem") & ~_branch_union(s, len(nets)))
        run_nets(s, nets, 1) if nets else s.step()
        if g.progress is not None:
            g.progress(s)
        if step >= total and nets and all(n.finished for n in nets):
            break
    return s


def _branch_union(s, n: int):
    m = np.zeros(s.num_points, bool)
    for k in range(n):
        m |= ops.as_mask(s, f"branch{k}")
    return m
