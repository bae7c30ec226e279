"""The MuJoCo model (MJCF) of a scenario's robot and terrain (plant.engine = "mujoco").

`Robot.of` lays out the robot from the ``[plant]`` table: the chassis carries a free joint
(the robot is a rigid body of (X, Y, ψ) and everything the paper's kinematics (1) forbids:
lateral skid, roll, pitch, bouncing); each side has a torque-driven sprocket of radius r at
y = ±b/2 (left at +y, as the derived B of (6)) and ``road_wheels`` capsules of radius r_w
spread over the track length, each coupled to its sprocket by a joint equality
constraint so that its rim moves with the sprocket's rim (the belt speed r ω). The masses
add up to m and the yaw inertia about the centre to I; the centre of mass sits
``com_height`` above the ground. `render` writes templates/mujoco/tracked_robot.xml.j2;
the terrain is a set of boxes with their tops at z = 0, tiling ``[terrain]``'s rectangle
into cells of one friction each (so a wheel on a patch touches that patch only), beyond
which the robot falls.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

from trackslip_gen.sim.config import Scenario
from trackslip_gen.sim.errors import ConfigError
from trackslip_gen.sim.terrain import Terrain, friction_at
from trackslip_gen.templating import render

GRAVITY = 9.81  # m/s²
WHEEL_MASS_FRACTION = 0.10  # of m, in the road wheels (shared equally)
SPROCKET_MASS_FRACTION = 0.01  # of m, in each sprocket (a thin disc of radius r)
GROUND_DEPTH = 0.1  # m, the terrain boxes' thickness


@dataclass(frozen=True)
class Robot:
    """The robot's layout as MuJoCo gets it (SI units; x forward, y left, z up)."""

    b: float
    r: float
    r_wheel: float
    wheel_x: tuple[float, ...]
    wheel_mass: float
    sprocket_mass: float
    chassis_mass: float
    chassis_inertia: tuple[float, float, float]
    chassis_com_z: float  # above the wheel axles (the chassis frame's origin)
    width: float
    length: float

    @classmethod
    def of(cls, s: Scenario) -> Robot:
        """The layout of the scenario's ``[plant]`` (`ConfigError` if its I is too small
        for its wheels, or its centre of mass below the axles)."""
        p = s.plant
        n, length = p.road_wheels, p.track_length
        r_wheel = min(p.r, 0.9 * length / (2 * n))
        wheel_x = tuple(-length / 2 + r_wheel + k * (length - 2 * r_wheel) / (n - 1) for k in range(n))
        wheel_mass = WHEEL_MASS_FRACTION * p.m / (2 * n)
        sprocket_mass = SPROCKET_MASS_FRACTION * p.m
        chassis_mass = p.m - 2 * n * wheel_mass - 2 * sprocket_mass
        w_yaw = wheel_mass * (3 * r_wheel**2 + p.track_width**2) / 12
        s_yaw = sprocket_mass * p.r**2 / 4
        yaw = p.I - 2 * sum(wheel_mass * (x**2 + p.b**2 / 4) + w_yaw for x in wheel_x) \
            - 2 * (sprocket_mass * (length**2 + p.b**2) / 4 + s_yaw)  # sprockets at x = -L/2
        if yaw <= 0:
            raise ConfigError(f"plant.I = {p.I!r} kg m^2 is less than the yaw inertia of the "
                              f"MuJoCo robot's wheels and sprockets alone ({p.I - yaw:.4g}): "
                              "raise it or shorten plant.track_length")
        # the centre of mass at com_height: the road wheels' at r_wheel, the sprockets' at r
        com_z = (p.m * p.com_height - 2 * n * wheel_mass * r_wheel - 2 * sprocket_mass * p.r) \
            / chassis_mass - r_wheel
        if com_z < 0:
            raise ConfigError(f"plant.com_height = {p.com_height!r} m puts the chassis below the "
                              f"road wheels' axles ({r_wheel:.4g} m): raise it")
        height = 2 * max(com_z, 0.02)
        roll = chassis_mass * (p.b**2 + height**2) / 12
        pitch = chassis_mass * (length**2 + height**2) / 12
        return cls(p.b, p.r, r_wheel, wheel_x, wheel_mass, sprocket_mass, chassis_mass,
                   (roll, pitch, yaw), com_z, p.track_width, length)


def tiles(terrain: Terrain) -> list[tuple[float, float, float, float, float]]:
    """The terrain as (x0, x1, y0, y1, mu) cells: the rectangle cut at every patch edge,
    each cell of the friction at its centre, neighbours of one friction along x merged."""
    xs = sorted({terrain.x[0], terrain.x[1],
                 *(min(max(v, terrain.x[0]), terrain.x[1]) for p in terrain.patch for v in p.x)})
    ys = sorted({terrain.y[0], terrain.y[1],
                 *(min(max(v, terrain.y[0]), terrain.y[1]) for p in terrain.patch for v in p.y)})
    cells = []
    for y0, y1 in itertools.pairwise(ys):
        row: list[list[float]] = []
        for x0, x1 in itertools.pairwise(xs):
            mu = friction_at(terrain, (x0 + x1) / 2, (y0 + y1) / 2)
            if row and row[-1][4] == mu:
                row[-1][1] = x1
            else:
                row.append([x0, x1, y0, y1, mu])
        cells += [tuple(c) for c in row]
    return cells


def _v(*values: float) -> str:
    return " ".join(f"{v:.12g}" for v in values)


def render_model(s: Scenario) -> str:
    """The MJCF text of the scenario's robot at its initial pose on its terrain."""
    robot = Robot.of(s)
    X, Y, psi = s.initial.q
    grounds = []
    for x0, x1, y0, y1, mu in tiles(s.terrain):
        shade = 0.25 + 0.5 * min(mu, 1.0)  # the slipperier, the darker
        grounds.append({"pos": _v((x0 + x1) / 2, (y0 + y1) / 2, -GROUND_DEPTH / 2),
                        "size": _v((x1 - x0) / 2, (y1 - y0) / 2, GROUND_DEPTH / 2),
                        "mu": f"{mu:.12g}", "rgba": _v(shade, shade, 0.3 + 0.6 * shade, 1)})
    sides = [{"name": "L", "y": robot.b / 2}, {"name": "R", "y": -robot.b / 2}]
    for side in sides:
        side["sprocket_pos"] = _v(-robot.length / 2, side["y"], robot.r - robot.r_wheel)
    wheels = [{"name": f"wheel_{side['name']}{k}", "side": side["name"], "pos": _v(x, side["y"], 0)}
              for side in sides for k, x in enumerate(robot.wheel_x)]
    axle = robot.wheel_mass * robot.r_wheel**2 / 2
    across = robot.wheel_mass * (3 * robot.r_wheel**2 + robot.width**2) / 12
    disc = robot.sprocket_mass * robot.r**2
    return render(
        "mujoco/tracked_robot.xml.j2", source=f"scenario {s.name}", timestep=f"{s.sim.dt:.12g}",
        gravity=f"{GRAVITY:.12g}", tiles=grounds,
        start={"pos": _v(X, Y, robot.r_wheel), "quat": _v(math.cos(psi / 2), 0, 0, math.sin(psi / 2))},
        chassis={"com_z": f"{robot.chassis_com_z:.12g}", "mass": f"{robot.chassis_mass:.12g}",
                 "inertia": _v(*robot.chassis_inertia),
                 "size": _v(robot.length / 2, robot.b / 2, max(robot.chassis_com_z, 0.02))},
        sides=sides,
        sprocket={"mass": f"{robot.sprocket_mass:.12g}", "inertia": _v(disc / 4, disc / 2, disc / 4),
                  "radius": f"{robot.r:.12g}", "half_width": f"{robot.width / 2:.12g}"},
        wheels=wheels,
        wheel_body={"mass": f"{robot.wheel_mass:.12g}", "inertia": _v(across, axle, across),
                    "radius": f"{robot.r_wheel:.12g}", "half_width": f"{robot.width / 2:.12g}"},
        ratio=f"{robot.r / robot.r_wheel:.17g}",
        tau_max=f"{s.controller.tau_max:.12g}" if s.controller.tau_max else "")
