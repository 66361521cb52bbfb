"""Fruit deformed by operators (thesis 7.2.2, tables 7.6-7.7) and the
operator-built artistic models: sick apple (7.4.3) and asteroid (7.4.2)."""

from __future__ import annotations

import math

import numpy as np

from .. import _core, ops
from ._base import Param, defaults, max_radius, pick_spaced, recipe
from .fruit import apple_base, banana_base, pear_base, strawberry_base, tomato_base

ROT = (0.12, 0.08, 0.05)  # the colour of rotten, sunk regions


def _tomato(g):
    return tomato_base(g, **defaults("tomato"))


def _crack(g, s, center, threshold, radius, max_width, speed=1.0, paint=True):
    res = ops.crack(s, center, threshold=threshold, radius=radius, max_width=max_width,
                    speed=speed, seed=g.sub_seed(), blend="max", channel="crack")
    if paint:
        ops.paint_color(s, ROT, mask="crack")
    return res


@recipe("thorned_tomato", "tomato with two thorns trending sideways", "7.2.2 (fig. 7.17)",
        thorn_radius=Param(6.0, 2.0, 8.0, "Thorn radius"),
        thinness=Param(2.0, 0.5, 4.0, "Thorn thinness"),
        stage3=Param(6.0, 1.0, 20.0, "seconds of thorn growth"))
def thorned_tomato(g, thorn_radius, thinness, stage3):
    s = _tomato(g)
    ops.erase(s)
    r = max_radius(s)
    for sign in (-1.0, 1.0):
        el = g.rng.uniform(-0.2, 0.2)
        c = (sign * r, g.rng.uniform(-1, 1), r * math.sin(el))
        ops.thorn(s, c, radius=thorn_radius, thinness=thinness, scale=1.0,
                  trend=(sign, 0.0, 0.0), duration=stage3)
    g.grow(s, stage3)
    return s


@recipe("deformed_tomato", "tomato with two craters and random thorns", "7.2.2 (fig. 7.18)",
        thorns=Param(5, 0, 12, "number of thorns", integer=True),
        craters=Param(2, 0, 4, "number of craters", integer=True),
        stage3=Param(6.0, 1.0, 20.0, "seconds of deformation"))
def deformed_tomato(g, thorns, craters, stage3):
    s = _tomato(g)
    ops.erase(s)
    p = s.positions
    # Random sites, kept apart (each keeps its own shape) and off
    # the dimple, where the normals converge and thin tips fold.
    body = np.flatnonzero(p[:, 2] < p[:, 2].max() - 4.0)
    sites = pick_spaced(g, p, body, craters + thorns, 9.0)
    for c in sites[:craters]:
        ops.crater(s, c, radius=4.0, radius_variation=30.0, base_segments=8,
                   peaks=16, peak_height=1.0, peak_asymmetry=2.0, peak_radius=1.8,
                   seed=g.sub_seed(), blend="add")
    for c in sites[craters:]:
        ops.thorn(s, c, radius=4.0, thinness=2.0, scale=0.8, trend="normal", duration=stage3)
    g.grow(s, stage3)
    return s


@recipe("roughened_tomato", "tomato roughened with Voronoi bumps", "7.2.2 (fig. 7.19)",
        regions=Param(10, 2, 40, "initial regions", integer=True),
        multiplier=Param(2, 2, 4, "regions multiplier per octave", integer=True),
        height=Param(1.0, 0.1, 3.0, "bump height"),
        stage3=Param(4.0, 1.0, 20.0, "seconds of roughening"))
def roughened_tomato(g, regions, multiplier, height, stage3):
    s = _tomato(g)
    ops.roughen(s, regions=regions, multiplier=multiplier, height=height, octaves=2,
                seed=g.sub_seed())
    g.grow(s, stage3)
    return s


# Table 7.6: the four cracks (threshold, operator radius, max width).
TABLE_7_6 = ((0.55, 20.0, 5), (0.35, 20.0, 4), (0.25, 20.0, 3), (0.15, 20.0, 2))


@recipe("cracked_tomato", "tomato with four cracks sinking in (partially rotten)",
        "7.2.2 (fig. 7.20, table 7.6)",
        cracks=Param(4, 1, 4, "number of cracks (rows of table 7.6)", integer=True),
        sink=Param(0.8, 0.1, 1.0, "sinking speed of the cracks"),
        stage3=Param(4.0, 1.0, 20.0, "seconds of sinking"))
def cracked_tomato(g, cracks, sink, stage3):
    s = _tomato(g)
    ops.erase(s)
    n = s.num_points
    for thr, rad, width in TABLE_7_6[:cracks]:
        _crack(g, s, int(g.rng.integers(n)), thr, rad, width, speed=sink)
    g.grow(s, stage3)
    return s


# Table 7.7: radius 4, thinness 1.5, scale 1 and these trends, around the lower half.
TABLE_7_7 = ((-1, -0.25, 1), (-1, -0.25, 1), (-1, -0.25, -1), (-1, -0.75, 0))


@recipe("thorned_pear", "pear with four thorns on its lower half trending one way",
        "7.2.2 (fig. 7.22, table 7.7)",
        thinness=Param(1.5, 0.5, 4.0, "Thorn thinness (table 7.7: 1.5)"),
        stage3=Param(6.0, 1.0, 20.0, "seconds of thorn growth"))
def thorned_pear(g, thinness, stage3):
    s = pear_base(g, **defaults("pear"))
    ops.erase(s)
    p = s.positions
    z0, z1 = float(p[:, 2].min()), float(p[:, 2].max())
    band = np.flatnonzero((p[:, 2] > z0 + 0.15 * (z1 - z0)) & (p[:, 2] < z0 + 0.4 * (z1 - z0)))
    # Around the side the trends lean to (all of table 7.7's have x = -1).
    phase = math.pi + g.rng.uniform(-0.2, 0.2)
    az = np.arctan2(p[band, 1], p[band, 0])
    for k, trend in enumerate(TABLE_7_7):
        a = phase + (k - 1.5) * 0.75 + g.rng.normal(0, 0.1)
        c = int(band[np.argmin(np.abs(np.angle(np.exp(1j * (az - a)))))])
        ops.thorn(s, c, radius=4.0, thinness=thinness, scale=1.0, trend=trend,
                  duration=0.8 * stage3)
    g.grow(s, stage3)
    return s


def _roughened_pear(g, regions, height, stage3):
    s = pear_base(g, **defaults("pear"))
    ops.roughen(s, regions=regions, multiplier=2, height=height, octaves=2, seed=g.sub_seed())
    g.grow(s, stage3)
    return s


@recipe("roughened_pear", "pear roughened with Voronoi bumps", "7.2.2 (fig. 7.23)",
        regions=Param(10, 2, 40, "initial regions", integer=True),
        height=Param(1.0, 0.1, 3.0, "bump height"),
        stage3=Param(4.0, 1.0, 20.0, "seconds of roughening (thesis: 15)"))
def roughened_pear(g, regions, height, stage3):
    return _roughened_pear(g, regions, height, stage3)


@recipe("cracked_roughened_pear", "roughened pear, then one crack", "7.2.2 (fig. 7.24)",
        threshold=Param(0.65, 0.1, 0.9, "cracking threshold (thesis: 0.65)"),
        radius=Param(10.0, 4.0, 20.0, "operator radius (thesis: 10)"),
        width=Param(4, 1, 6, "max crack width (thesis: 4)", integer=True),
        stage4=Param(4.0, 1.0, 20.0, "seconds of sinking"))
def cracked_roughened_pear(g, threshold, radius, width, stage4):
    s = _roughened_pear(g, 10, 1.0, 4.0)
    ops.erase(s)
    p = s.positions
    # On the body's side, where there is room for the crack.
    zm = float(np.percentile(p[:, 2], 35))
    side = np.flatnonzero(np.abs(p[:, 2] - zm) < 1.0)
    _crack(g, s, int(g.rng.choice(side)), threshold, radius, width, speed=0.8)
    g.grow(s, stage4)
    return s


@recipe("cracked_roughened_strawberry", "strawberry cracked first, then roughened",
        "7.2.2 (fig. 7.25)",
        threshold=Param(0.55, 0.1, 0.9, "cracking threshold"),
        height=Param(0.8, 0.1, 3.0, "roughening bump height"),
        stage3=Param(4.0, 1.0, 20.0, "seconds of roughening"))
def cracked_roughened_strawberry(g, threshold, height, stage3):
    def crack_stage(s):
        ops.erase(s)
        p = s.positions
        side = np.flatnonzero(np.abs(p[:, 2]) < 1.0)
        _crack(g, s, int(g.rng.choice(side)), threshold, 12.0, 3, speed=0.8)
        g.grow(s, 3.0)
    s = strawberry_base(g, **defaults("strawberry"), between=crack_stage)
    ops.roughen(s, regions=10, multiplier=2, height=height, octaves=2, seed=g.sub_seed())
    g.grow(s, stage3)
    return s


@recipe("thorned_banana", "banana with thorns along it", "7.2.2 (figs. 7.26-7.27)",
        thorns=Param(6, 1, 12, "number of thorns", integer=True),
        stage3=Param(4.0, 1.0, 20.0, "seconds of thorn growth"))
def thorned_banana(g, thorns, stage3):
    s = banana_base(g, **defaults("banana"))
    ops.erase(s)
    p = s.positions
    z0, z1 = float(p[:, 2].min()), float(p[:, 2].max())
    body = np.flatnonzero((p[:, 2] > z0 + 0.15 * (z1 - z0)) & (p[:, 2] < z1 - 0.15 * (z1 - z0)))
    for c in pick_spaced(g, p, body, thorns, 6.5):
        ops.thorn(s, c, radius=3.0, thinness=2.0, scale=0.8, trend="normal", duration=stage3)
    g.grow(s, stage3)
    return s


@recipe("sick_apple", "apple with huge collapsed black cracks and thorns on its lower half",
        "7.4.3 (fig. 7.41)",
        cracks=Param(2, 1, 4, "number of cracks (rows of table 7.6)", integer=True),
        thorns=Param(5, 0, 10, "thorns on the lower half", integer=True),
        stage3=Param(5.0, 1.0, 20.0, "seconds of deformation"))
def sick_apple(g, cracks, thorns, stage3):
    s = apple_base(g, **defaults("apple"))
    ops.erase(s)
    p = s.positions
    z0, z1 = float(p[:, 2].min()), float(p[:, 2].max())
    zm = 0.5 * (z0 + z1)
    upper_side = np.flatnonzero(np.abs(p[:, 2] - (zm + 0.15 * (z1 - z0))) < 1.0)
    for thr, rad, width in TABLE_7_6[:cracks]:
        _crack(g, s, int(g.rng.choice(upper_side)), thr, 9.0, width, speed=0.7)
    rxy = np.linalg.norm(p[:, :2] - p[:, :2].mean(0), axis=1)
    # On the side, not in the dimple under the apple.
    lower_side = np.flatnonzero((np.abs(p[:, 2] - (zm - 0.2 * (z1 - z0))) < 1.0)
                                & (rxy > 0.6 * rxy.max()))
    crack = ops.as_mask(s, "crack")
    # Thorns clear of the sinking cracks (where they meet, the two fold together).
    lower_side = lower_side[~crack[lower_side]]
    for c in pick_spaced(g, p, lower_side, thorns, 6.5, avoid=p[crack]):
        ops.thorn(s, c, radius=3.0, thinness=1.5, scale=0.8, trend="normal", duration=stage3)
    g.grow(s, stage3)
    return s


@recipe("asteroid", "sphere stretched into an ellipsoid, roughened and cratered",
        "7.4.2 (fig. 7.40)",
        radius=Param(10.0, 4.0, 20.0, "radius of the initial sphere (thesis: 13314 points, ~22)"),
        elongation=Param(1.0, 0.2, 2.0, "speed stretching each half apart"),
        regions=Param(10, 2, 40, "roughening regions", integer=True),
        height=Param(0.35, 0.05, 2.0, "roughening bump height"),
        craters=Param(5, 0, 12, "craters (the thesis' asteroid has none)", integer=True),
        stage1=Param(6.0, 1.0, 20.0, "seconds of stretching"),
        stage2=Param(4.0, 1.0, 20.0, "seconds of roughening and cratering"))
def asteroid(g, radius, elongation, regions, height, craters, stage1, stage2):
    s = _core.Surface.sphere(radius)
    # Each half moves away from the other along a random long axis (smoothly:
    # the speed grows with the distance from the mid plane).
    axis = g.rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    squash = g.rng.uniform(0.2, 0.5)
    other = np.cross(axis, g.rng.normal(size=3))
    other /= np.linalg.norm(other)

    def stretch(s):
        p = s.positions.astype(np.float64)
        h = p @ axis
        w = p @ other
        v = np.outer(elongation * np.tanh(h / 3.0), axis)
        v -= np.outer(squash * elongation * np.tanh(w / 3.0), other)
        return v
    g.grow(s, stage1, field=stretch)
    ops.erase(s)
    ops.roughen(s, regions=regions, multiplier=2, height=height, octaves=2, seed=g.sub_seed())
    n = s.num_points
    # Craters far enough apart not to overlap.
    p = s.positions
    centres = []
    for _ in range(craters):
        for _try in range(20):
            c = int(g.rng.integers(n))
            if all(np.linalg.norm(p[c] - p[o]) > 9.0 for o in centres):
                break
        centres.append(c)
    labels = np.zeros(n, np.int32)
    for k, c in enumerate(centres):
        res = ops.crater(s, c, radius=g.rng.uniform(3.0, 4.5), radius_variation=30.0,
                         base_segments=8, peaks=16, peak_height=0.25, peak_asymmetry=2.0,
                         peak_radius=1.8, depth=0.8, seed=g.sub_seed(), blend="add")
        labels[res.points] = k + 1
    s.set_channel("crater", labels)
    s.set_channel("crater_centre", np.isin(np.arange(n), centres).astype(np.float32))
    g.grow(s, stage2)
    return s
