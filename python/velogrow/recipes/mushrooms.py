"""Mushrooms (thesis 7.4.1), the mushroom cloud and the elaborated mushroom (7.4.5).

Every mushroom starts as the thesis' does: the upper half of a sphere moves up
and the band between the halves stretches into a stem (figure 7.34.a). The cap
is then grown by an Eulerian field re-evaluated every step: horizontal speed
away from the stem's axis, strongest at the cap's base and fading smoothly
above and below it (the thesis' "velocity inversely proportional to the
vertical distance to the cap base", figure 7.34.b). The thesis assigned that
velocity once along the normals; kept on the points it folds the cap's rim
into a crease whose edges collapse below 0.5 r_min (why the first mushroom
recipe failed check()). A smooth field of the current positions is a smooth
flow of space, so the cap's rim widens without folding.
"""

from __future__ import annotations

import math

import numpy as np

from .. import _core, ops
from ._base import Param, azimuth, lift_upper, radial_dir, recipe, smoothstep

STEM = dict(
    lift=Param(1.0, 0.3, 2.0, "upward speed of the upper half (the stem)"),
    stage1=Param(8.0, 2.0, 15.0, "seconds of stem growth"),
)


def stem(g, lift, stage1, radius: float = 6.0):
    s = _core.Surface.sphere(radius)
    lift_upper(g, s, 0.5, lift * g.rng.uniform(0.9, 1.1), stage1)
    return s


def cap_field(s, speed: float, depth: float = 4.0, width: float = 2.5, up: float = 0.3,
              droop: float = 0.04, lobes=None, core: float = 2.0):
    """The cap field: ``speed`` away from the axis in a band ``width`` around
    the cap base (``depth`` below the top), a little lift ``up`` and a droop
    growing with the distance from the axis. ``lobes(azimuth)`` scales the
    horizontal speed by direction (asymmetric and lobed caps)."""
    zc = float(s.positions[:, 2].max()) - depth

    def f(s):
        p = s.positions.astype(np.float64)
        d, r = radial_dir(p, core=core)
        band = np.exp(-(((p[:, 2] - zc) / width) ** 2))
        a = band if lobes is None else band * lobes(azimuth(p))
        v = speed * a[:, None] * d
        v[:, 2] += band * (up - droop * r)
        return v
    return f


def cap_mask(s, depth: float):
    """The cap: points within ``depth`` of the top."""
    return s.positions[:, 2] > float(s.positions[:, 2].max()) - depth


def measure_cap_and_stem(s):
    """(cap radius, stem radius): the widest point of the top quarter, the
    median radius at 40% of the height."""
    p = s.positions
    z0, z1 = p[:, 2].min(), p[:, 2].max()
    r = np.linalg.norm(p[:, :2], axis=1)
    cap = r[p[:, 2] > z0 + 0.75 * (z1 - z0)].max()
    st = np.median(r[np.abs(p[:, 2] - (z0 + 0.4 * (z1 - z0))) < 0.7])
    return float(cap), float(st)


@recipe("mushroom", "upper half lifted into a stem, then a cap grown from its base",
        "7.4.1 (figs. 7.34-7.35)",
        cap=Param(1.2, 0.3, 3.0, "cap growth speed at its base"),
        stage2=Param(7.0, 2.0, 15.0, "seconds of cap growth"), **STEM)
def mushroom(g, lift, stage1, cap, stage2):
    s = stem(g, lift, stage1)
    g.grow(s, stage2, field=cap_field(s, cap * g.rng.uniform(0.9, 1.1)))
    return s


@recipe("mushroom_undercap", "cap spread radially and at its top, then pulled down by a "
        "gravity growing with the distance from the axis: a concave undercap",
        "7.4.1 (fig. 7.36)",
        cap=Param(1.2, 0.3, 3.0, "horizontal cap speed"),
        gravity=Param(0.2, 0.0, 0.4, "downward speed per unit distance from the axis"),
        stage2=Param(6.0, 2.0, 15.0, "seconds of cap growth"),
        stage3=Param(5.0, 0.0, 15.0, "seconds of gravity"), **STEM)
def mushroom_undercap(g, lift, stage1, cap, gravity, stage2, stage3):
    s = stem(g, lift, stage1)
    spread = cap_field(s, cap, up=0.0, droop=0.0)
    zt = float(s.positions[:, 2].max())

    def grow_cap(s):
        v = spread(s)
        # A Gaussian at the main top lifts the crown.
        p = s.positions
        v[:, 2] += 0.4 * np.exp(-(np.sum(p[:, :2] ** 2, axis=1)) / (2 * 3.0 ** 2)) * (
            p[:, 2] > zt - 3.0)
        return v
    g.grow(s, stage2, field=grow_cap)
    # Gravity acts on the cap's points (a weight they keep as they fall),
    # growing with the distance from the stem's axis.
    p = s.positions
    r = np.linalg.norm(p[:, :2], axis=1)
    zc = zt - 4.0  # the cap's base, where its rim grew out
    s.set_channel("cap_weight", (smoothstep((p[:, 2] - (zc - 4.0)) / 3.0)
                                 * smoothstep((r - 6.0) / 3.0)).astype(np.float32))

    def pull_down(s):
        p = s.positions.astype(np.float64)
        r = np.linalg.norm(p[:, :2], axis=1)
        v = np.zeros_like(p)
        v[:, 2] = -gravity * s.channel("cap_weight") * np.maximum(r - 6.0, 0.0)
        return v
    g.grow(s, stage3, field=pull_down)
    return s


def _lobes(centres, amps, width, floor=0.35):
    centres = np.asarray(centres, float)
    amps = np.asarray(amps, float)

    def f(az):
        d = np.angle(np.exp(1j * (az[:, None] - centres[None, :])))
        return floor + np.sum(amps[None, :] * np.exp(-(d / width) ** 2), axis=1)
    return f


@recipe("mushroom_asymmetric", "cap grown by Gaussians of different strengths on its edge",
        "7.4.1 (fig. 7.37)",
        cap=Param(1.3, 0.3, 3.0, "cap speed of the strongest Gaussian"),
        gaussians=Param(4, 2, 8, "Gaussians on the cap's edge", integer=True),
        stage2=Param(7.0, 2.0, 15.0, "seconds of cap growth"), **STEM)
def mushroom_asymmetric(g, lift, stage1, cap, gaussians, stage2):
    s = stem(g, lift, stage1)
    centres = g.rng.uniform(0, 2 * math.pi, size=gaussians)
    amps = g.rng.uniform(0.2, 1.0, size=gaussians)
    amps[0] = 1.0
    lobes = _lobes(centres, amps, g.rng.uniform(0.5, 0.9))
    g.grow(s, stage2, field=cap_field(s, cap, lobes=lobes))
    return s


@recipe("mushroom_symmetric", "cap grown by one Gaussian repeated at regular intervals, "
        "Voronoi detail (white borders, black regions)", "7.4.1 (fig. 7.38)",
        cap=Param(1.2, 0.3, 3.0, "cap speed at each Gaussian"),
        lobes=Param(6, 3, 12, "Gaussians around the cap's edge", integer=True),
        regions=Param(24, 4, 80, "Voronoi regions on the cap", integer=True),
        stage2=Param(7.0, 2.0, 15.0, "seconds of cap growth"), **STEM)
def mushroom_symmetric(g, lift, stage1, cap, lobes, regions, stage2):
    s = stem(g, lift, stage1)
    phase = g.rng.uniform(0, 2 * math.pi)
    width = 0.5 * math.pi / lobes
    f = _lobes(phase + 2 * math.pi * np.arange(lobes) / lobes, 0.45 * np.ones(lobes), width,
               floor=0.7)
    g.grow(s, stage2, field=cap_field(s, cap, lobes=f))
    capm = cap_mask(s, 6.0)
    ops.voronoi_regions(s, m=regions, iterations=4, seed=g.sub_seed(), mask=capm,
                        channel="cap_region", border_channel="cap_border")
    ops.paint_color(s, (0.05, 0.05, 0.05), mask=capm)
    ops.paint_color(s, (1.0, 1.0, 1.0), mask="cap_border")
    return s


def _voronoi_relief(g, s, mask, regions, speed, ridges: bool, prefix: str):
    """Velocities along the normals from each point's distance to its Voronoi
    region's centroid: pits at the region centres (``ridges`` False, the egg
    cap of figure 7.39) or ridges on the borders (the elaborated mushroom,
    figure 7.47). Smooth inside a region, zero at its far side."""
    res = ops.voronoi_regions(s, m=regions, iterations=4, seed=g.sub_seed(), mask=mask,
                              channel=f"{prefix}_region", border_channel=f"{prefix}_border",
                              full=True)
    lab = res.labels
    p = s.positions
    sel = np.flatnonzero(mask & (lab > 0))
    d = np.linalg.norm(p[sel] - res.centroids[lab[sel] - 1], axis=1)
    dmax = np.zeros(regions + 1)
    np.maximum.at(dmax, lab[sel], d)
    u = np.clip(d / np.maximum(dmax[lab[sel]], 1e-6), 0, 1)
    w = smoothstep((u - 0.45) / 0.55) if ridges else -(1.0 - smoothstep(u / 0.8))
    v = np.zeros_like(p)
    v[sel] = speed * w[:, None] * s.normals[sel]
    s.velocities = v.astype(np.float32)
    return res


EGG = dict(
    cap=Param(0.9, 0.3, 3.0, "cap speed at its base"),
    egg=Param(0.8, 0.0, 1.5, "upward speed making the cap egg-shaped"),
    stage2=Param(6.0, 2.0, 15.0, "seconds of cap growth"),
)


def egg_base(g, lift, stage1, cap, egg, stage2):
    s = stem(g, lift, stage1)
    # The ovoid: the cap's upper part lifts while its base widens.
    zc = float(s.positions[:, 2].max()) - 4.0
    spread = cap_field(s, cap, width=2.0, up=0.0, droop=0.0)

    def f(s):
        v = spread(s)
        z = s.positions[:, 2].astype(np.float64)
        v[:, 2] += egg * smoothstep((z - zc + 1.0) / 3.0)
        return v
    g.grow(s, stage2, field=f)
    return s


@recipe("mushroom_egg", "egg-shaped cap pitted at the centres of its Voronoi regions, "
        "Voronoi bumps on the stem's base", "7.4.1 (fig. 7.39)",
        regions=Param(20, 4, 80, "Voronoi regions on the cap", integer=True),
        pits=Param(0.6, 0.0, 1.5, "inward speed at the region centres"),
        stage3=Param(3.0, 0.0, 10.0, "seconds of cap and stem detail"), **STEM, **EGG)
def mushroom_egg(g, lift, stage1, cap, egg, stage2, regions, pits, stage3):
    s = egg_base(g, lift, stage1, cap, egg, stage2)
    capm = cap_mask(s, 7.0)
    _voronoi_relief(g, s, capm, regions, pits, ridges=False, prefix="cap")
    vcap = s.velocities.copy()
    # Stem detail: regions seeded on the stem's base, each point's speed a
    # function of its distance to the centre, zero past a threshold.
    p = s.positions
    z1 = float(p[:, 2].max())
    base = (p[:, 2] > -1.0) & (p[:, 2] < 0.45 * z1)
    res = ops.voronoi_regions(s, m=8, iterations=4, seed=g.sub_seed(), mask=base,
                              channel="stem_region", border_channel="stem_border", full=True)
    sel = np.flatnonzero(base & (res.labels > 0))
    d = np.linalg.norm(p[sel] - res.centroids[res.labels[sel] - 1], axis=1)
    w = 0.4 * (1.0 - smoothstep(d / 2.5))
    v = vcap
    v[sel] += w[:, None] * s.normals[sel]
    s.velocities = v.astype(np.float32)
    g.grow(s, stage3)
    return s


@recipe("mushroom_cloud", "egg mushroom with a skirt at the cap's lower end, the cap "
        "expanded and roughened", "7.4.5 (fig. 7.45)",
        skirt=Param(1.2, 0.2, 3.0, "speed of the Gaussian at the cap's lower end"),
        swell=Param(0.6, 0.1, 2.0, "speed expanding the rest of the cap"),
        height=Param(0.5, 0.1, 3.0, "roughening bump height"),
        stage3=Param(4.0, 1.0, 15.0, "seconds of expansion and roughening"), **STEM, **EGG)
def mushroom_cloud(g, lift, stage1, cap, egg, stage2, skirt, swell, height, stage3):
    s = egg_base(g, lift, stage1, cap, egg, stage2)
    p = s.positions
    z1 = float(p[:, 2].max())
    capm = cap_mask(s, 9.0)
    zlo = float(p[capm, 2].min())
    ops.roughen(s, regions=12, multiplier=2, height=height, octaves=2, seed=g.sub_seed(),
                mask=capm)
    rough = s.velocities.astype(np.float64)
    roughw = np.linalg.norm(rough, axis=1)
    s.set_channel("rough", roughw.astype(np.float32))
    zc = 0.5 * (zlo + z1)
    ring_z = zlo + 1.5

    def f(s):
        p = s.positions.astype(np.float64)
        d, r = radial_dir(p, core=2.0)
        ring = skirt * np.exp(-(((p[:, 2] - ring_z) / 1.5) ** 2))
        v = ring[:, None] * d
        # The rest of the cap swells away from its centre; the roughening bumps
        # ride along the normals (their speeds were inherited on the points).
        c = np.array([0.0, 0.0, zc])
        out = p - c
        out /= np.maximum(np.linalg.norm(out, axis=1), 1e-6)[:, None]
        v += (swell * smoothstep((p[:, 2] - ring_z) / 3.0))[:, None] * out
        v += s.channel("rough").astype(np.float64)[:, None] * s.normals
        return v
    g.grow(s, stage3, field=f)
    return s


@recipe("elaborated_mushroom", "irregular cap with Voronoi ridges grown outwards, eight "
        "downward thorns on the stem, an inflated base", "7.4.5 (figs. 7.46-7.50)",
        cap=Param(1.2, 0.3, 3.0, "cap speed of the strongest edge Gaussian"),
        regions=Param(20, 4, 80, "Voronoi regions on the cap", integer=True),
        ridges=Param(0.3, 0.0, 1.5, "outward speed of the region borders"),
        thorns=Param(8, 0, 12, "thorns along the stem (thesis: 8; fewer where the stem is too "
                     "short to hold their ring)", integer=True),
        base=Param(0.8, 0.0, 1.5, "inflation speed of the base at its bottom"),
        stage2=Param(6.0, 2.0, 15.0, "seconds of cap growth"),
        stage3=Param(4.0, 1.0, 15.0, "seconds of detail"), **STEM)
def elaborated_mushroom(g, lift, stage1, cap, regions, ridges, thorns, base, stage2, stage3):
    s = stem(g, lift, stage1)
    n = 4
    lobes = _lobes(g.rng.uniform(0, 2 * math.pi, n), g.rng.uniform(0.3, 1.0, n), 0.7)
    g.grow(s, stage2, field=cap_field(s, cap, lobes=lobes))
    # Ridges on the cap.
    capm = cap_mask(s, 6.0)
    _voronoi_relief(g, s, capm, regions, ridges, ridges=True, prefix="cap")
    # The base: the original lower half inflates, faster towards its bottom.
    p = s.positions
    w = base * smoothstep((1.0 - p[:, 2]) / 5.0)
    v = s.velocities + (w[:, None] * s.normals).astype(np.float32)
    s.velocities = v
    # Eight thorns along the stem, growing downwards.
    z1 = float(p[:, 2].max())
    # Two staggered rings along the stem (the thesis placed them by hand),
    # jittered, far enough apart that no thorn's trend pull feeds on another's.
    phase = g.rng.uniform(0, 2 * math.pi)
    per_ring = (thorns + 1) // 2
    r = np.linalg.norm(p[:, :2], axis=1)
    az = np.arctan2(p[:, 1], p[:, 0])
    for k in range(thorns):
        ring = k % 2
        zt = (0.2 + 0.2 * ring) * z1 + g.rng.uniform(-0.3, 0.3)
        a = phase + 2 * math.pi * (k // 2 + 0.5 * ring) / per_ring + g.rng.uniform(-0.1, 0.1)
        cand = np.flatnonzero((np.abs(p[:, 2] - zt) < 0.6) & (r < 6.6))
        if cand.size == 0:
            # A short stem (low lift or stage 1) has no point at this height within the stem's
            # radius (the cap spreads over it): no thorn there (it failed with an empty argmin
            # for much of the range; the stem's nearest points lay on the bottom, whose thorn
            # then ran away downwards).
            continue
        c = int(cand[np.argmin(np.abs(np.angle(np.exp(1j * (az[cand] - a)))))])
        out = np.array([math.cos(a), math.sin(a), 0.0])
        ops.thorn(s, c, radius=3.0, thinness=1.5, scale=0.8,
                  trend=(0.5 * out + np.array([0, 0, -1.0])).tolist(), duration=0.75 * stage3)
    g.grow(s, stage3)
    return s
