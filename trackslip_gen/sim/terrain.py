"""The ground the physics plant drives on (``[terrain]``, plant.engine = "mujoco").

The derived plant (plant.engine = "model") has no ground: its slip is the ``[slip]``
profile's i(t), imposed. The MuJoCo plant (trackslip_gen.sim.engine) has no slip parameter:
its tracks push on a ground of Coulomb friction ``mu`` over the rectangle ``x`` × ``y`` (m;
beyond it the robot falls off, and the run ends as diverged), with any number of
rectangular patches of another friction (ice, mud), ``[[terrain.patch]] x = [x0, x1],
y = [y0, y1], mu = ...``; a later patch lies on an earlier one where they overlap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from trackslip_gen.sim.errors import ConfigError


@dataclass(frozen=True)
class Patch:
    """A rectangle [x0, x1] × [y0, y1] (m, world frame) of Coulomb friction ``mu``."""

    x: tuple[float, float]
    y: tuple[float, float]
    mu: float


@dataclass(frozen=True)
class Terrain:
    """The ground: friction ``mu`` over ``x`` × ``y`` (m) and the ``patch`` rectangles."""

    mu: float = 0.8
    x: tuple[float, float] = (-50.0, 100.0)
    y: tuple[float, float] = (-50.0, 50.0)
    patch: tuple[Patch, ...] = ()


def check(terrain: Terrain) -> None:
    """Non-negative frictions, rectangles with x0 < x1 and y0 < y1 (`ConfigError` naming
    the key and the value)."""
    rectangles = [("terrain", terrain.x, terrain.y, terrain.mu),
                  *((f"terrain.patch[{n}]", p.x, p.y, p.mu) for n, p in enumerate(terrain.patch))]
    for key, x, y, mu in rectangles:
        if not (math.isfinite(mu) and mu >= 0):
            raise ConfigError(f"{key}.mu must be a non-negative friction coefficient, got {mu!r}")
        for axis, (lo, hi) in (("x", x), ("y", y)):
            if not lo < hi:
                raise ConfigError(f"{key}.{axis} = [{lo!r}, {hi!r}] must be an interval "
                                  f"[{axis}0, {axis}1] with {axis}0 < {axis}1")


def friction_at(terrain: Terrain, x: float, y: float) -> float:
    """The friction under the point (x, y): the last patch that holds it, else ``mu``."""
    for p in reversed(terrain.patch):
        if p.x[0] <= x <= p.x[1] and p.y[0] <= y <= p.y[1]:
            return p.mu
    return terrain.mu
