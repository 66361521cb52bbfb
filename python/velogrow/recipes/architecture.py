"""Architectural models (thesis 7.4.4): the pyramid from a scalar velocity field."""

from __future__ import annotations

import numpy as np

from .. import _core, ops
from ._base import Param, recipe


@recipe("pyramid", "flat surface whose regions of a scalar field of initial speeds grow "
        "into a stepped pyramid", "7.4.4 (figs. 7.42-7.44)",
        levels=Param(4, 2, 8, "terraces", integer=True),
        size=Param(30.0, 16.0, 50.0, "side of the initial flat surface"),
        rise=Param(0.5, 0.2, 1.0, "speed added per terrace"),
        seconds=Param(6.0, 1.0, 20.0, "seconds of growth"))
def pyramid(g, levels, size, rise, seconds):
    s = _core.Surface.plane(size, size)
    p = s.positions
    # The scalar field: terrace index by the Chebyshev distance from a centre
    # jittered by the seed (the regions of figure 7.42, colour-coded).
    c = g.rng.uniform(-0.05, 0.05, size=2) * size
    half = 0.42 * size
    cheb = np.max(np.abs(p[:, :2] - c), axis=1)
    level = np.clip(np.floor((1.0 - cheb / half) * levels), -1, levels - 1).astype(np.int32) + 1
    s.set_channel("terrace", level)
    v = np.zeros_like(p)
    v[:, 2] = rise * level
    s.velocities = v.astype(np.float32)
    ops.color_by_speed(s, low=(0.55, 0.45, 0.3), high=(0.95, 0.85, 0.6))
    g.grow(s, seconds)
    return s
