"""Deformation operators (thesis 5.1): selections, velocity operators, the
Thorn, Crater, Roughening and Crack operators and Voronoi regionalization.

Operators are free functions on a :class:`velogrow.Surface`. Every operator
with a centre takes ``center`` as a point index or an ``(x, y, z)`` position,
snapped to the nearest point. Velocity operators take an optional ``mask``
(an int/float channel name, a boolean array of one flag per point, or a
selection's result) and a ``blend`` mode:

``"set"``
    replace the velocity (default);
``"add"``
    add to it;
``"max"``
    keep whichever is faster;
``"subtract_from_unit"``
    use ``scale * (1 - w)`` instead of ``scale * w`` (the pear's 1 - Gaussian).

Selections return a boolean array (and write it to an int channel when
``channel`` is given; spawned points take the larger value, so a selected
region keeps growing with the surface). Combine them with ``&``, ``|``, ``~``.

Active operators (the thorn's trend pull, :func:`gravity`, :func:`twist`) stay
attached to the surface and update velocities in C++ at the start of every
``step()`` until their duration ends or :func:`detach` is called. Their
state lives in channels named after them (``"thorn1"``, ``"thorn1.dvx"``...).
Random operators take a ``seed``: the same seed gives the same result.
Bad parameters raise :class:`velogrow.InvalidInputError` (a ``ValueError``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence, Union

import numpy as np

from . import _core

_ops = _core._ops

Center = Union[int, Sequence[float], np.ndarray]
MaskLike = Union[None, str, np.ndarray, Sequence[bool]]

__all__ = [
    "CrackResult",
    "CraterResult",
    "RoughenResult",
    "ThornResult",
    "VoronoiResult",
    "active",
    "color_by_speed",
    "crack",
    "crater",
    "detach",
    "erase",
    "gaussian",
    "gravity",
    "inflate",
    "as_mask",
    "paint_channel",
    "paint_color",
    "pull",
    "radial",
    "roughen",
    "select_half_space",
    "select_height_band",
    "select_label",
    "select_plane_radius",
    "select_reach",
    "select_weight",
    "snap",
    "thorn",
    "twist",
    "voronoi_regions",
]


def as_mask(s: _core.Surface, m: MaskLike) -> Optional[np.ndarray]:
    """A mask as a boolean array (None stays None, meaning every point).

    A string names a channel (int: non-zero; float: > 0.5)."""
    if m is None:
        return None
    if isinstance(m, str):
        return _ops.mask_from_channel(s, m)
    a = np.asarray(m)
    if a.dtype.kind not in "biu":
        raise _core.InvalidTypeError(f"mask must be boolean or integer flags, got dtype {a.dtype}")
    if a.shape != (s.num_points,):
        raise _core.InvalidInputError(
            f"mask must have shape ({s.num_points},), got {a.shape}"
        )
    return a.astype(bool)


_INT32 = (-(2 ** 31), 2 ** 31 - 1)
_SEED = (0, 2 ** 64 - 1)


def _integers(**named) -> None:
    """Checks that each (value, (low, high)) is an integer the core can take:
    one out of range got pybind11's list of signatures, naming no parameter."""
    for name, (v, (lo, hi)) in named.items():
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
            raise _core.InvalidTypeError(f"{name} must be an integer, got {v!r}")
        if not lo <= int(v) <= hi:
            raise _core.InvalidInputError(f"{name} = {int(v)} is out of range [{lo}, {hi}]")


def snap(s: _core.Surface, center: Center) -> int:
    """The point index of a centre (an index, or a position snapped to the nearest point)."""
    return int(_ops.resolve_center(s, center))


def _selected(s, sel: np.ndarray, channel: Optional[str]) -> np.ndarray:
    if channel:
        _ops.write_mask(s, channel, sel)
    return sel


# --- selections ---------------------------------------------------------------


def select_plane_radius(s, center: Center, radius: float = 1.5, depth: float = np.inf,
                        within: MaskLike = None, channel: Optional[str] = None) -> np.ndarray:
    """Points whose projection onto the centre's tangent plane lies within ``radius``
    (thesis figure 5.2); ``depth`` bounds the distance from that plane."""
    return _selected(s, _ops.select_plane_radius(s, center, radius, depth, as_mask(s, within)),
                     channel)


def select_reach(s, center: Center, distance: float, within: MaskLike = None,
                 channel: Optional[str] = None) -> np.ndarray:
    """Points within ``distance`` of the centre reachable through such points (figure 5.5)."""
    return _selected(s, _ops.select_reach(s, center, distance, as_mask(s, within)), channel)


def select_half_space(s, origin=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0),
                      within: MaskLike = None, channel: Optional[str] = None) -> np.ndarray:
    """Points with ``dot(p - origin, normal) >= 0``."""
    return _selected(s, _ops.select_half_space(s, origin, normal, as_mask(s, within)), channel)


def select_height_band(s, low: float, high: float, axis=(0.0, 0.0, 1.0),
                       within: MaskLike = None, channel: Optional[str] = None) -> np.ndarray:
    """Points whose height along ``axis`` lies in ``[low, high]``."""
    return _selected(s, _ops.select_height_band(s, low, high, axis, as_mask(s, within)), channel)


def select_label(s, label_channel: str, label: int, within: MaskLike = None,
                 channel: Optional[str] = None) -> np.ndarray:
    """Points whose int channel equals ``label`` (e.g. a Voronoi region)."""
    return _selected(s, _ops.select_label(s, label_channel, int(label), as_mask(s, within)), channel)


def select_weight(s, weight_channel: str, low: float, high: float = np.inf,
                  within: MaskLike = None, channel: Optional[str] = None) -> np.ndarray:
    """Points whose channel value (a vertex weight) lies in ``[low, high]``."""
    return _selected(s, _ops.select_weight(s, weight_channel, low, high, as_mask(s, within)), channel)


# --- velocity operators ---------------------------------------------------------


def inflate(s, speed: float = 1.0, mask: MaskLike = None, blend: str = "set") -> None:
    """Constant ``speed`` along the normals (negative deflates)."""
    _ops.inflate(s, speed, as_mask(s, mask), blend)


def pull(s, direction=(0.0, 0.0, 1.0), speed: float = 1.0, falloff: str = "none",
         origin=None, axis=None, radius: float = 1.0, mask: MaskLike = None,
         blend: str = "set") -> None:
    """``speed`` along a constant direction, weighted by a falloff (``"none"``,
    ``"linear"``, ``"smooth"``, ``"gaussian"``) of the distance from ``origin``
    (a point, or the line along ``axis`` through it) with ``radius``."""
    _ops.pull(s, direction, speed, falloff, origin, axis, radius, as_mask(s, mask), blend)


def radial(s, origin=(0.0, 0.0, 0.0), axis=(0.0, 0.0, 1.0), speed: float = 1.0,
           falloff: str = "none", radius: float = 1.0, mask: MaskLike = None,
           blend: str = "set") -> None:
    """``speed`` straight away from the axis (negative: towards it), with an optional
    falloff of the distance from the axis."""
    _ops.radial(s, origin, axis, speed, falloff, radius, as_mask(s, mask), blend)


def erase(s, mask: MaskLike = None) -> None:
    """Zero the velocities (of the masked points). Active operators keep running;
    stop them with :func:`detach`."""
    _ops.erase(s, as_mask(s, mask))


def color_by_speed(s, max_speed: float = 0.0, low=(0.0, 0.0, 0.0), high=(1.0, 1.0, 1.0),
                   mask: MaskLike = None) -> None:
    """Color intensity proportional to speed: ``lerp(low, high, |v| / max_speed)``;
    ``max_speed <= 0`` uses the fastest point."""
    _ops.color_by_speed(s, max_speed, low, high, as_mask(s, mask))


def paint_color(s, color, mask: MaskLike = None) -> None:
    """Set the color (RGB in [0, 1]) of the masked points."""
    _ops.paint_color(s, color, as_mask(s, mask))


def paint_channel(s, channel: str, value: float, mask: MaskLike = None,
                  blend: str = "set") -> None:
    """Write ``value`` to a channel at the masked points (a float channel is
    created if missing; int channels get the rounded value)."""
    _ops.paint_channel(s, channel, value, as_mask(s, mask), blend)


def gaussian(s, center: Center, sigma: float = 2.25, distance: float = 8.0, scale: float = 1.0,
             mask: MaskLike = None, blend: str = "set") -> np.ndarray:
    """ScaledUnitaryGaussian(p, sigma, d) (thesis 5.1.2): ``scale * n_i *
    exp(-|p - p_i|^2 / (2 sigma^2))`` over the points reachable within ``distance``.
    Returns the indices given a velocity, centre first."""
    return _ops.gaussian(s, center, sigma, distance, scale, as_mask(s, mask), blend)


# --- active operators ---------------------------------------------------------


def active(s) -> list:
    """Names of the active operators attached to ``s``, in run order."""
    return list(_ops.active_names(s))


def detach(s, name: Optional[str] = None) -> None:
    """End an active operator now (its velocity contribution is removed), or all of them."""
    _ops.detach(s, name or "")


def gravity(s, strength: float = 0.1, axis_origin=(0.0, 0.0, 0.0), axis=(0.0, 0.0, 1.0),
            direction=(0.0, 0.0, -1.0), duration: float = 0.0, mask: MaskLike = None) -> str:
    """Active: adds ``strength * distance-from-axis`` along ``direction`` every step
    (the mushroom cap of thesis figure 7.36). ``duration`` 0 runs until detached.
    Returns the operator's name."""
    return _ops.gravity(s, axis_origin, axis, direction, strength, duration,
                        as_mask(s, mask))


def twist(s, pivot=(0.0, 0.0, 0.0), axis=(0.0, 0.0, 1.0), angular_speed: float = 0.2,
          angle: float = 0.0, mask: MaskLike = None) -> str:
    """Active: rotates the masked points around the axis through ``pivot`` at
    ``angular_speed`` rad/s until ``angle`` radians are done (0: until detached)."""
    return _ops.twist(s, pivot, axis, angular_speed, angle, as_mask(s, mask))


# --- combined operators ---------------------------------------------------------


@dataclass
class ThornResult:
    base: np.ndarray  #: indices of the base disc, centre first
    active: str  #: name of the attached trend operator


def thorn(s, center: Center, radius: float = 6.0, thinness: float = 2.0, scale: float = 1.0,
          trend="normal", trend_strength: float = 1.0, duration: float = 0.0,
          stop_at_end: bool = True, mask: MaskLike = None, blend: str = "set") -> ThornResult:
    """Thorn (thesis 5.1.3, eq. 5.1): base velocities ``scale * (1 - r) e^(-r t)``
    along the normals, ``r = dist / radius``, plus an active trend pull towards
    ``trend`` (a vector, or ``"normal"`` for the centre's normal) that grows with
    each point's distance from where it started. ``duration`` 0 runs until
    detached; at its end the thorn's points stop when ``stop_at_end``."""
    if isinstance(trend, str):
        if trend != "normal":
            raise _core.InvalidInputError(f"trend must be a vector or 'normal', got {trend!r}")
        trend = None
    base, name = _ops.thorn(s, center, radius, thinness, scale, trend, trend_strength, duration,
                            stop_at_end, as_mask(s, mask), blend)
    return ThornResult(base, name)


@dataclass
class CraterResult:
    points: np.ndarray  #: indices given a velocity
    peak_centres: np.ndarray  #: (peaks, 3) positions on the outline
    outline: np.ndarray  #: D_i, the outline radius at each inflection point


def crater(s, center: Center, radius: float = 4.0, radius_variation: float = 30.0,
           base_segments: int = 8, peaks: int = 16, peak_height: float = 1.0,
           peak_asymmetry: float = 2.0, peak_radius: float = 1.8, depth: float = 1.0,
           seed: int = 0, mask: MaskLike = None, blend: str = "set") -> CraterResult:
    """Cratering (thesis 5.1.3, eqs. 5.2, 5.3): a depression (sinking at ``depth``
    at the centre) inside an irregular outline, ringed by ``peaks`` random cosine
    peaks steeper on the inner side; the highest peak wins where they overlap."""
    _integers(base_segments=(base_segments, _INT32), peaks=(peaks, _INT32), seed=(seed, _SEED))
    pts, centres, outline = _ops.crater(s, center, radius, radius_variation, base_segments, peaks,
                                        peak_height, peak_asymmetry, peak_radius, depth, seed,
                                        as_mask(s, mask), blend)
    return CraterResult(pts, centres, outline)


@dataclass
class RoughenResult:
    octaves: list  #: per octave, the bump speed of every point
    labels: list  #: per octave, the Voronoi region of every point


def roughen(s, regions: int = 10, multiplier: int = 2, height: float = 1.0, octaves: int = 3,
            iterations: int = 4, seed: int = 0, mask: MaskLike = None,
            blend: str = "set") -> RoughenResult:
    """Roughening (thesis 5.1.3, eq. 5.4): cosine bumps over Voronoi regions,
    ``regions * multiplier^k`` regions of height ``height / multiplier^k`` for
    each octave k, summed along the normals."""
    _integers(regions=(regions, _INT32), multiplier=(multiplier, _INT32),
              octaves=(octaves, _INT32), iterations=(iterations, _INT32), seed=(seed, _SEED))
    oct_, labels = _ops.roughen(s, regions, multiplier, height, octaves, iterations, seed,
                                as_mask(s, mask), blend)
    return RoughenResult(list(oct_), list(labels))


@dataclass
class CrackResult:
    path: np.ndarray  #: the refined crack, end to end through the seed point
    selected: np.ndarray  #: boolean, path plus dilation
    width: np.ndarray  #: remaining dilation per point (-1 outside)
    tree_points: int  #: points of the tree before refinement


def crack(s, center: Center, threshold: float = 0.55, radius: float = 20.0, max_width: int = 5,
          speed: float = 1.0, seed: int = 0, mask: MaskLike = None, blend: str = "set",
          channel: Optional[str] = None) -> CrackResult:
    """Cracking (thesis 5.1.3): random edge weights, a tree over edges heavier than
    ``threshold`` within ``radius``, refined to the deepest branches, widened up to
    ``max_width`` rings at its centre, sinking at ``speed`` along -normal."""
    _integers(max_width=(max_width, _INT32), seed=(seed, _SEED))
    if channel and s.channels.get(channel) == "float32":
        # Refused before the crack moves anything (it was refused after, with the crack's
        # velocities already set).
        raise _core.InvalidInputError(f"channel '{channel}' already exists as a float channel; "
                                      "remove it first or use float32 data")
    path, sel, width, tree = _ops.crack(s, center, threshold, radius, max_width, speed, seed,
                                        as_mask(s, mask), blend)
    if channel:
        _ops.write_mask(s, channel, sel)
    return CrackResult(path, sel, width, int(tree))


@dataclass
class VoronoiResult:
    labels: np.ndarray
    centroids: np.ndarray
    center_points: np.ndarray
    shifts: np.ndarray
    border: np.ndarray


def voronoi_regions(s, m: int = 17, iterations: int = 6, seed: int = 0, mask: MaskLike = None,
                    channel: str = "region", border_channel: Optional[str] = "region_border",
                    full: bool = False):
    """VoronoiRegionalization(m, t) (thesis 5.1.1): labels 1..m grown over the edges
    from the points nearest the centres, ``iterations`` Lloyd passes. Writes the
    labels to the int channel ``channel`` (and region borders to
    ``border_channel``). Returns the labels, or a :class:`VoronoiResult` with
    centroids, centre points, per-pass centroid motion and borders if ``full``."""
    _integers(m=(m, _INT32), iterations=(iterations, _INT32), seed=(seed, _SEED))
    labels, centroids, cps, shifts, border = _ops.voronoi_regions(
        s, m, iterations, seed, as_mask(s, mask), channel, border_channel or "")
    if full:
        return VoronoiResult(labels, centroids, cps, shifts, border)
    return labels
