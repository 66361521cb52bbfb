"""Fruit (thesis 7.1, variants of 7.2.1): tomato, pear, strawberry, banana, apple."""

from __future__ import annotations

import math

import numpy as np

from .. import _core, ops
from ._base import (Param, Grower, bottom, lower, max_radius, on_sphere, recipe, smoothstep,
                    top)


def concave_top(s, sigma: float, depth: float, speed: float = 1.0) -> None:
    """Uniform growth with the top held back by a Gaussian (figure 7.1.a)."""
    ops.inflate(s, speed)
    ops.gaussian(s, top(s), sigma=sigma, distance=4.0 * sigma + 2.0, scale=-depth * speed,
                 blend="add")


def tomato_base(g: Grower, sigma: float, depth: float, bumps: int, bump_height: float,
                stage1: float, stage2: float):
    s = _core.Surface.sphere(6.0)
    concave_top(s, sigma, depth)
    g.grow(s, stage1)
    # Stage 2: soft protuberances on the upper half, around the dimple.
    ops.erase(s)
    r = max_radius(s)
    phase = g.rng.uniform(0, 2 * math.pi)
    for k in range(bumps):
        az = phase + 2 * math.pi * k / bumps + g.rng.normal(0, 0.15)
        el = math.radians(g.rng.uniform(30, 50))
        ops.gaussian(s, on_sphere(r, az, el), sigma=2.0, distance=6.0,
                     scale=bump_height * g.rng.uniform(0.7, 1.0), blend="max")
    g.grow(s, stage2)
    return s


TOMATO = dict(
    sigma=Param(2.25, 0.3, 6.0, "std. dev. of the Gaussian holding the top back (table 7.1)"),
    depth=Param(0.9, 0.0, 1.0, "how much the top is held back (1: not at all growing)"),
    bumps=Param(6, 0, 12, "number of upper bumps", integer=True),
    bump_height=Param(0.6, 0.0, 2.0, "speed of the bump Gaussians"),
    stage1=Param(10.0, 1.0, 20.0, "seconds of the first stage"),
    stage2=Param(5.0, 0.0, 20.0, "seconds of the bump stage"),
)


@recipe("tomato", "sphere grown with a held-back top, then upper bumps", "7.1.1",
        variants={"fig7.12-upper": {"sigma": 0.5}, "fig7.12-lower": {"sigma": 2.25}}, **TOMATO)
def tomato(g, **p):
    return tomato_base(g, **p)


PEAR = dict(
    sigma=Param(3.0, 1.0, 6.0, "width of the top's hold-back, the 1 - Gaussian (table 7.2)"),
    bend=Param(0.3, 0.0, 1.0, "horizontal speed bending the top"),
    stage1=Param(10.0, 1.0, 20.0, "seconds of the shaping stage"),
    stage2=Param(4.0, 0.0, 20.0, "seconds of the bending stage"),
)


def pear_base(g, sigma, bend, stage1, stage2):
    """The lower half inflates at full speed; the upper half's inflation is
    held back by a 1 - Gaussian profile (least at the neck, a little more in
    the head above it) while it is lifted, so a narrower top sits on a waist
    above the bulb (figure 7.4). The weights are the points' own (float
    channels, interpolated by resampling); the directions are the current
    normals, re-read every step. Assigned once along the initial normals, as
    the thesis did, the upper half grows pleats and no waist."""
    s = _core.Surface.sphere(6.0)
    z0 = s.positions[:, 2].astype(np.float64)
    head = 0.45 * g.rng.uniform(0.9, 1.1)
    w = 1.0 - 0.85 * smoothstep((z0 + 3.0) / 5.0) + head * smoothstep((z0 - 2.0) / (sigma + 1.0))
    s.set_channel("pear_inflate", w.astype(np.float32))
    s.set_channel("pear_lift", smoothstep((z0 + 6.0) / 10.0).astype(np.float32))
    lift = 1.5

    def shape(s):
        v = s.normals.astype(np.float64) * s.channel("pear_inflate")[:, None]
        v[:, 2] += lift * s.channel("pear_lift")
        return v
    g.grow(s, stage1, field=shape)
    # Bend the upper half sideways so it does not look too symmetric (figure 7.4.c).
    ang = g.rng.uniform(0, 2 * math.pi)
    d = np.array([math.cos(ang), math.sin(ang), 0.0]) * bend * g.rng.uniform(0.7, 1.3)
    p = s.positions
    zmid = float(np.median(p[:, 2]))
    z1 = float(p[:, 2].max())

    def bend_top(s):
        z = s.positions[:, 2].astype(np.float64)
        return np.outer(smoothstep((z - zmid) / max(z1 - zmid, 1.0)), d)
    g.grow(s, stage2, field=bend_top)
    return s


@recipe("pear", "inflated lower half, held-back lifted upper half, bent top", "7.1.2",
        variants={"fig7.13-upper": {"sigma": 5.0}, "fig7.13-lower": {"sigma": 2.0}}, **PEAR)
def pear(g, **p):
    return pear_base(g, **p)


STRAWBERRY = dict(
    sigma=Param(2.25, 0.5, 6.0, "std. dev. of the top Gaussian (table 7.3)"),
    pull=Param(1.0, 0.0, 2.0, "downward pulling speed at the axis"),
    stage1=Param(5.0, 1.0, 20.0, "seconds of the top stage"),
    stage2=Param(5.0, 0.0, 20.0, "seconds of the pulling stage"),
)


def strawberry_base(g, sigma, pull, stage1, stage2, between=None):
    s = _core.Surface.sphere(6.0)
    concave_top(s, sigma, 0.9 * g.rng.uniform(0.9, 1.0))
    g.grow(s, stage1)
    if between is not None:  # an operator stage between the two (7.2.2 cracked strawberry)
        between(s)
    ops.erase(s)
    r = float(np.max(np.linalg.norm(s.positions[:, :2], axis=1)))
    ops.pull(s, (0, 0, -1), pull, falloff="smooth", origin=(0, 0, 0), axis=(0, 0, 1),
             radius=r * g.rng.uniform(0.95, 1.1), mask=lower(s))
    g.grow(s, stage2)
    return s


@recipe("strawberry", "concave top, lower half pulled down", "7.1.3",
        variants={"fig7.14-upper": {"sigma": 1.0}, "fig7.14-lower": {"sigma": 4.0}},
        **STRAWBERRY)
def strawberry(g, **p):
    return strawberry_base(g, **p)


BANANA = dict(
    curve=Param(0.6, 0.0, 1.5, "sideways pull at the ends (the curve, table 7.4 H)"),
    stretch=Param(1.0, 0.2, 2.0, "up/down stretching speed of the two halves"),
    stage1=Param(3.0, 0.0, 10.0, "seconds of the stripe stage"),
    stage2=Param(12.0, 1.0, 20.0, "seconds of the stretching stage"),
)


def banana_base(g, curve, stretch, stage1, stage2):
    s = _core.Surface.sphere(4.0)
    ops.erase(s)
    for k in range(6):
        az = 2 * math.pi * k / 6
        for el in (-0.6, 0.0, 0.6):
            ops.gaussian(s, on_sphere(4.0, az, el), sigma=1.5, distance=4.0, scale=0.6,
                         blend="max")
    g.grow(s, stage1)
    R = float(np.max(np.abs(s.positions[:, 2])))
    ang = g.rng.uniform(0, 2 * math.pi)
    side = np.array([math.cos(ang), math.sin(ang), 0.0])
    c = curve * g.rng.uniform(0.85, 1.15)

    # Both halves stretched apart along z and pulled sideways by a smooth field
    # of the current positions (re-evaluated every step): the sideways pull
    # grows with (z / R)^2, so the long axis bends into an arc. (Velocities
    # assigned once, growing with |z|, kinked the axis into a V at the middle.)
    def field(s):
        z = s.positions[:, 2].astype(np.float64)
        v = np.outer(c * (z / R) ** 2 / (1.0 + (z / R) ** 2), side)
        v[:, 2] = stretch * np.tanh(z / 2.0)
        return v
    g.grow(s, stage2, field=field)
    return s


# Table 7.4 gives a "curve parameter" pair (H, L); only H maps onto this
# recipe's parameters (the sideways pull), L has no stated meaning.
@recipe("banana", "hexagonal stripes, then both halves stretched and curved", "7.1.4",
        variants={"fig7.15-upper": {"curve": 1.0}, "fig7.15-lower": {"curve": 0.0}}, **BANANA)
def banana(g, **p):
    return banana_base(g, **p)


APPLE = dict(
    sigma=Param(2.25, 1.0, 6.0, "std. dev. of the top Gaussian (table 7.5)"),
    crown=Param(0.5, 0.0, 1.5, "speed of the four lower bumps"),
    stage1=Param(5.0, 1.0, 20.0, "seconds of the first stage"),
    stage2=Param(4.0, 0.0, 20.0, "seconds of the top-protrusion stage"),
)


def apple_base(g, sigma, crown, stage1, stage2):
    s = _core.Surface.sphere(6.0)
    concave_top(s, sigma, 0.9)
    phase = g.rng.uniform(0, 2 * math.pi)
    for k in range(4):
        ops.gaussian(s, on_sphere(6.0, phase + k * math.pi / 2, -0.9), sigma=1.5, distance=5.0,
                     scale=crown, blend="add")
    ops.gaussian(s, bottom(s), sigma=1.5, distance=4.0, scale=-1.5, blend="add")
    g.grow(s, stage1)
    ops.erase(s)
    r = max_radius(s)
    a0 = g.rng.uniform(0, 2 * math.pi)
    for k, scale in enumerate((0.8, 0.5)):
        ops.gaussian(s, on_sphere(r, a0 + k * math.pi * g.rng.uniform(0.7, 1.0), 0.9),
                     sigma=2.0, distance=6.0, scale=scale, blend="max")
    g.grow(s, stage2)
    return s


@recipe("apple", "strawberry top, crown of bumps below, two top protrusions", "7.1.5",
        variants={"fig7.16-upper": {"sigma": 1.0}, "fig7.16-lower": {"sigma": 6.0}}, **APPLE)
def apple(g, **p):
    return apple_base(g, **p)
