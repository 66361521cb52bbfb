"""Branching structures (thesis 7.3): a stem, and branches each grown by its
own Petri net (figure 7.28) placed at random along the stem, with timing and
angle drawn from ranges: from a disc (figures 7.30-7.32), from a sphere
(figure 7.33) and the cactus (a ribbed stem with branches).

The net holds the branch's state (initial seed -> grow half sphere -> grow
stem -> twisting -> grow up -> finished, timed and conditional transitions);
the state selects the branch's velocity field. A branch is a ball moving
through space that carries the surface points inside it and, fading to rest
over a shell, stretches the points around it into a tube behind it; twisting
turns the ball's direction upwards around the pivot axis. The thesis rotated
the branch's points rigidly (a twist operator); held on the points, that
shears the junction with the stem until edges collapse below 0.5 r_min (why
the first branching recipe failed check()). The moving ball is a smooth field
of the current positions, so the branch bends without shearing.
"""

from __future__ import annotations

import builtins
import math

import numpy as np

from .. import _core, ops
from ..petri import PetriNet
from ._base import Param, azimuth, lift_upper, radial_dir, recipe, smoothstep

UP = np.array([0.0, 0.0, 1.0])


def branch_net(k: int, center, grow_steps: int, out_steps: int, angle: float,
               angular_speed: float, up_steps: int) -> dict:
    """The branch net of thesis figure 7.28 for branch ``k`` seeded at ``center``.

    The places' names select the branch's motion (see :class:`Branch`); entering
    the initial seed marks the seed region in the int channel ``branch{k}``."""
    ch = f"branch{k}"
    return {
        "name": ch,
        "places": [
            {"name": "initial_seed", "initial": True,
             "on_enter": [{"op": "select_reach", "params": {
                 "center": builtins.list(map(float, center)), "distance": 1.6, "channel": ch}}]},
            {"name": "grow_half_sphere"},
            {"name": "grow_stem"},
            {"name": "twisting"},
            {"name": "grow_up"},
            {"name": "finished"},
        ],
        "transitions": [
            {"name": "T1", "kind": "soft", "from": "initial_seed", "to": "grow_half_sphere"},
            {"name": "T2", "kind": "timed", "steps": int(grow_steps), "from": "grow_half_sphere",
             "to": "grow_stem"},
            {"name": "T3", "kind": "timed", "steps": int(out_steps), "from": "grow_stem",
             "to": "twisting"},
            {"name": "T4", "kind": "conditional", "query": "elapsed_time", "compare": ">=",
             "threshold": float(angle / angular_speed), "from": "twisting", "to": "grow_up"},
            {"name": "T5", "kind": "timed", "steps": int(up_steps), "from": "grow_up",
             "to": "finished"},
        ],
    }


class Branch:
    """One branch: its net and the ball its state moves."""

    def __init__(self, k, s, seed_point, outward, radius, speed, grow_steps, out_steps, angle,
                 angular_speed, up_steps, shell=None):
        self.k = k
        self.out = np.asarray(outward, float) / np.linalg.norm(outward)
        self.radius = float(radius)
        self.shell = float(shell if shell is not None else 0.8 * radius)
        self.speed = float(speed)
        self.angle = float(angle)
        self.angular_speed = float(angular_speed)
        self.theta = 0.0
        # The ball starts inside the stem, poking out at the seed point.
        self.centre = np.asarray(seed_point, float) - 0.6 * self.radius * self.out
        self.net = PetriNet(branch_net(k, seed_point, grow_steps, out_steps, angle,
                                       angular_speed, up_steps))
        self.net.start(s)
        self.path = [self.centre.copy()]

    @property
    def state(self) -> str:
        return self.net.marked[0] if self.net.marked else "finished"

    def direction(self):
        st = self.state
        if st in ("grow_half_sphere", "grow_stem"):
            return self.out
        if st in ("twisting", "grow_up"):
            return math.cos(self.theta) * self.out + math.sin(self.theta) * UP
        return None

    def velocity(self, p, dt):
        """This step's velocity of every point, and the ball's advance."""
        d = self.direction()
        if d is None:
            return None
        speed = self.speed * (0.6 if self.state == "grow_half_sphere" else 1.0)
        dist = np.linalg.norm(p - self.centre, axis=1)
        w = 1.0 - smoothstep((dist - self.radius) / self.shell)
        v = np.outer(w * speed, d)
        self.centre = self.centre + speed * dt * d
        if self.state == "twisting":
            self.theta = min(self.angle, self.theta + self.angular_speed * dt)
        self.path.append(self.centre.copy())
        return v


def branches_field(branches):
    def f(s):
        p = s.positions.astype(np.float64)
        v = np.zeros_like(p)
        for b in branches:
            vb = b.velocity(p, s.params.dt)
            if vb is not None:
                v += vb
        return v
    return f


def grow_branches(g, s, count, stem_mask, branch_phase, radius, speed, zrange=(0.35, 0.8),
                  axis_xy=(0.0, 0.0), out_steps=(20, 35), up_steps=(40, 70),
                  angle=(0.9, 1.4)):
    """Places ``count`` branch nets at random times of ``branch_phase`` seconds
    and random heights/azimuths of the stem, then runs until every net has
    finished. Returns the branches."""
    dt = s.params.dt
    total = int(round(branch_phase / dt))
    starts = sorted(int(x) for x in g.rng.integers(0, max(1, total // 2), size=count))
    phase = g.rng.uniform(0, 2 * math.pi)
    branches = []
    field = branches_field(branches)
    nets = []

    def place(s, step):
        while starts and starts[0] <= step:
            starts.pop(0)
            k = len(branches)
            az = phase + 2 * math.pi * k / count + g.rng.normal(0, 0.25)
            out = np.array([math.cos(az), math.sin(az), 0.0])
            p = s.positions
            m = stem_mask(s)
            zlo, zhi = float(np.min(p[m, 2])), float(np.max(p[m, 2]))
            zc = zlo + g.rng.uniform(*zrange) * (zhi - zlo)
            band = np.flatnonzero(m & (np.abs(p[:, 2] - zc) < 1.0))
            rel = p[band, :2] - np.asarray(axis_xy)
            best = int(band[np.argmax(rel @ out[:2])])
            b = Branch(k, s, p[best], out, radius, speed,
                       grow_steps=int(g.rng.integers(10, 16)),
                       out_steps=int(g.rng.integers(*out_steps)),
                       angle=float(g.rng.uniform(*angle)), angular_speed=0.5,
                       up_steps=int(g.rng.integers(*up_steps)))
            branches.append(b)
            nets.append(b.net)

    step = 0
    while True:
        place(s, step)
        g.step(s, field, nets)
        step += 1
        if not starts and all(b.net.finished for b in branches):
            break
        if step > 10 * total + 1000:  # a net that never finishes is a bug
            raise _core.VelogrowError("branch nets did not finish")
    return branches


BRANCH = dict(
    branches=Param(3, 1, 6, "number of branch nets", integer=True),
    stem=Param(12.0, 4.0, 20.0, "seconds of stem growth"),
    branch_radius=Param(2.2, 1.5, 3.5, "radius of a branch"),
    speed=Param(1.0, 0.3, 1.5, "growth speed of a branch"),
)


def _stem_mask_by_height(zmin):
    return lambda s: (s.positions[:, 2] > zmin)


@recipe("branching_disc", "a stem pulled up from a flat disc, branches grown by one Petri "
        "net each", "7.3 (figs. 7.28-7.32)", **BRANCH)
def branching_disc(g, branches, stem, branch_radius, speed):
    s = _core.Surface.disc(10.0)
    # The stem: the disc's inner part moves up, the ring around it stretches.
    ops.erase(s)
    r0 = g.rng.uniform(3.5, 4.5)
    ops.select_plane_radius(s, (0.0, 0.0, 0.0), radius=r0, channel="stem")
    ops.pull(s, (0, 0, 1), 1.2, mask="stem")
    g.grow(s, stem)
    ops.erase(s)

    def stem_side(s):
        p = s.positions
        return (p[:, 2] > 2.0) & (np.linalg.norm(p[:, :2], axis=1) < r0 + 2.0)
    grow_branches(g, s, branches, stem_side, 6.0, branch_radius, speed)
    return s


@recipe("branching_sphere", "a stem from a sphere with Petri-net branches", "7.3 (fig. 7.33)",
        **BRANCH)
def branching_sphere(g, branches, stem, branch_radius, speed):
    s = _core.Surface.sphere(6.0)
    lift_upper(g, s, 2.0, 1.0, stem, channel="stem")
    grow_branches(g, s, branches, _stem_mask_by_height(3.0), 6.0, branch_radius, speed)
    return s


@recipe("cactus", "a tall ribbed stem with branches, one Petri net each",
        "7.3 (branching structures, cactus-like)",
        branches=Param(3, 1, 6, "number of branch nets", integer=True),
        ribs=Param(8, 0, 16, "ribs around the stem", integer=True),
        rib_depth=Param(1.6, 0.0, 2.5, "how far the ribs stand out"),
        stem=Param(12.0, 4.0, 20.0, "seconds of stem growth"),
        branch_radius=Param(2.0, 1.5, 3.0, "radius of a branch"),
        speed=Param(0.8, 0.3, 1.5, "growth speed of a branch"))
def cactus(g, branches, ribs, rib_depth, stem, branch_radius, speed):
    s = _core.Surface.sphere(3.5)
    lift_upper(g, s, 0.0, 1.6, stem, channel="stem")
    # Ribs: the column's wall moves out where cos(n azimuth) is high.
    z1 = float(s.positions[:, 2].max())
    phase = g.rng.uniform(0, 2 * math.pi)
    seconds = 2.0

    def ribs_field(s):
        p = s.positions.astype(np.float64)
        d, r = radial_dir(p, core=1.5)
        a = 0.5 * (1.0 + np.cos(ribs * (azimuth(p) - phase))) if ribs else np.ones(len(p))
        h = smoothstep((p[:, 2] + 2.0) / 3.0) * (1.0 - smoothstep((p[:, 2] - (z1 - 3.0)) / 3.0))
        return (rib_depth / seconds * a * h)[:, None] * d
    if ribs and rib_depth > 0:
        g.grow(s, seconds, field=ribs_field)
    grow_branches(g, s, branches, _stem_mask_by_height(2.0), 6.0, branch_radius, speed,
                  zrange=(0.3, 0.6), out_steps=(10, 18), up_steps=(50, 80),
                  angle=(1.3, 1.5))
    return s
