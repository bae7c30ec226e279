"""The MuJoCo plant (plant.engine = "mujoco"): a physics robot the design was not derived from.

The robot and the ground are trackslip_gen.sim.mjcf's model; MuJoCo integrates them
(``implicitfast``, elliptic friction cones, its timestep = ``sim.dt``) under the torques
the controller API holds over each period. What the controller's sensors see is read
from the engine's state: the pose (X, Y, ψ) of the chassis (ψ unwrapped), the sprockets'
speeds ξ = (ω_L, ω_R) and the body velocity η = (v, ω) (forward speed, yaw rate). No
slip is imposed: the slip is measured (`Slips`), the belt speeds r ω_j of the tracks
against the ground speeds v ∓ ωb/2 of their centre lines (y = ±b/2, left at +y). MuJoCo
is the independent witness here: nothing of the paper's model (1), (8) is in it.

The run ends (the robot is lost) when the chassis tilts beyond `MAX_TILT` or its centre
leaves the terrain's rectangle.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from trackslip_gen.sim import mjcf
from trackslip_gen.sim.config import Scenario, multiple

MAX_TILT = math.radians(60)  # rad: beyond it the robot has tipped over
MIN_BELT_SPEED = 1e-3  # m/s: below it on both tracks the slip is not defined (held)
# The columns of an engine sample (`MujocoPlant.sample`): the sensors' (pose, wheel speeds,
# body velocity), the common slip, then what the paper's model has no place for.
SAMPLE = ("X", "Y", "psi", "omega_L", "omega_R", "v", "omega", "i",
          "v_lat", "i_L", "i_R", "tau_L", "tau_R")
MEASURED = len(SAMPLE) - 5  # the sampled loop's part (SIL_NENGINE)


def _mujoco():
    try:
        import mujoco
    except ModuleNotFoundError:
        from trackslip_gen.sim.errors import ConfigError

        raise ConfigError("plant.engine = mujoco needs the MuJoCo engine: pip install "
                          "'trackslip-gen[physics]'") from None
    mujoco.set_mju_user_warning(_warn)
    return mujoco


def _warn(message: str) -> None:
    """A MuJoCo warning as a Python RuntimeWarning: MuJoCo's own handler prints it and appends
    it to MUJOCO_LOG.TXT in the working directory, a folder the tool does not own."""
    warnings.warn(f"MuJoCo: {message}", RuntimeWarning, stacklevel=2)


@dataclass(frozen=True)
class Slips:
    """The slips the engine shows: i_j = 1 − (ground speed)/(belt speed) of each track and
    the common i of the paper's (1)–(2), the θ = 1 − i that best maps both belt speeds
    onto both ground speeds (least squares: η = T(i)ξ holds with this i when the two
    tracks slip alike)."""

    i: float
    i_L: float
    i_R: float

    @classmethod
    def of(cls, belt: tuple[float, float], ground: tuple[float, float], last: Slips) -> Slips:
        """From belt speeds r ω_j and ground speeds v_j; ``last`` where a belt stands."""
        norm = belt[0] ** 2 + belt[1] ** 2
        if norm < MIN_BELT_SPEED**2:
            return last
        theta = (belt[0] * ground[0] + belt[1] * ground[1]) / norm
        per_track = [1 - g / c if abs(c) >= MIN_BELT_SPEED else previous
                     for c, g, previous in zip(belt, ground, (last.i_L, last.i_R), strict=True)]
        return cls(1 - theta, *per_track)


# MuJoCo's warnings that it found the state or the accelerations not finite or huge: it then
# resets mjData (its auto-reset) and the run would go on from the model's initial state.
UNSTABLE = ("mjWARN_BADQPOS", "mjWARN_BADQVEL", "mjWARN_BADQACC")


class LostError(Exception):
    """The plant lost the robot (tipped over, left the terrain, or the engine found its state
    unstable); the message says how."""


class MujocoPlant:
    """The scenario's MuJoCo robot, stepped one control period at a time."""

    def __init__(self, s: Scenario) -> None:
        mujoco = _mujoco()
        self.mujoco, self.scenario = mujoco, s
        self.model = mujoco.MjModel.from_xml_string(mjcf.render_model(s))
        self.data = mujoco.MjData(self.model)
        self.substeps = multiple(s.controller.period, s.sim.dt)
        self.chassis = self.model.body("chassis").id
        free = self.model.joint("chassis")
        self.qpos, self.qvel = free.qposadr[0], free.dofadr[0]
        self.sprockets = [self.model.joint(f"sprocket_{side}").dofadr[0] for side in "LR"]
        self.actuators = [self.model.actuator(f"tau_{side}").id for side in "LR"]
        mujoco.mj_forward(self.model, self.data)
        self.psi, self.slips, self.t = s.initial.q[2], Slips(0.0, 0.0, 0.0), 0.0

    def numbers(self) -> dict:
        """The model's own numbers, as MuJoCo compiled them (for summary.json's config)."""
        mujoco, m = self.mujoco, self.model
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, self.data, full)
        robot = mjcf.Robot.of(self.scenario)
        frictions = sorted({float(m.geom_friction[g, 0]) for g in range(m.ngeom)
                            if m.geom(g).name.startswith("ground")})
        return {"version": mujoco.__version__, "timestep": float(m.opt.timestep),
                "integrator": "implicitfast", "cone": "elliptic",
                "mass": float(m.body_subtreemass[self.chassis]),
                "yaw_inertia": float(full[self.qvel + 5, self.qvel + 5]),
                "ground_frictions": frictions, "ground_tiles": len(mjcf.tiles(self.scenario.terrain)),
                "track_separation": robot.b, "sprocket_radius": robot.r,
                "road_wheel_radius": robot.r_wheel, "road_wheels_per_side": len(robot.wheel_x),
                "road_wheel_x": list(robot.wheel_x), "track_length": robot.length,
                "track_width": robot.width, "com_height": self.scenario.plant.com_height,
                "gravity": mjcf.GRAVITY, "bodies": int(m.nbody), "dofs": int(m.nv),
                "equality_constraints": int(m.neq)}

    def sample(self) -> np.ndarray:
        """The engine's state as `SAMPLE` (ψ unwrapped across ±π)."""
        d, b, r = self.data, self.scenario.plant.b, self.scenario.plant.r
        w, x, y, z = d.qpos[self.qpos + 3: self.qpos + 7]
        psi = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
        self.psi += math.remainder(psi - self.psi, 2 * math.pi)
        rotation = d.xmat[self.chassis].reshape(3, 3)
        omega = float((rotation @ d.qvel[self.qvel + 3: self.qvel + 6])[2])
        vx, vy = d.qvel[self.qvel], d.qvel[self.qvel + 1]
        c, s = math.cos(self.psi), math.sin(self.psi)
        v, v_lat = vx * c + vy * s, -vx * s + vy * c
        xi = [float(d.qvel[j]) for j in self.sprockets]
        self.slips = Slips.of((r * xi[0], r * xi[1]), (v - omega * b / 2, v + omega * b / 2),
                              self.slips)
        tau = [float(d.actuator_force[a]) for a in self.actuators]
        return np.array([d.qpos[self.qpos], d.qpos[self.qpos + 1], self.psi, *xi, v, omega,
                         self.slips.i, v_lat, self.slips.i_L, self.slips.i_R, *tau])

    def advance(self, tau: tuple[float, float]) -> np.ndarray:
        """Hold the torques (N·m) over one control period; the sample at its end (`LostError`
        when the robot tipped over or left the terrain)."""
        mujoco, d = self.mujoco, self.data
        d.ctrl[self.actuators] = tau
        for _ in range(self.substeps):
            mujoco.mj_step(self.model, d)
        self.t += self.scenario.controller.period
        self._check()
        return self.sample()

    def _check(self) -> None:
        d, terrain = self.data, self.scenario.terrain
        X, Y = d.qpos[self.qpos], d.qpos[self.qpos + 1]
        tilt = math.acos(max(-1.0, min(1.0, d.xmat[self.chassis][8])))
        if not (np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()):
            raise LostError(f"the MuJoCo state is not finite at t = {self.t:.6g} s")
        unstable = [name for name in UNSTABLE if d.warning[getattr(self.mujoco.mjtWarning, name)].number]
        if unstable:  # MuJoCo then resets the state to the model's initial one and goes on
            raise LostError(f"MuJoCo found the simulation unstable by t = {self.t:.6g} s "
                            f"({', '.join(unstable)}: a state or acceleration not finite or huge) "
                            "and reset the robot to its start")
        if tilt > MAX_TILT:
            raise LostError(f"the robot tipped over at t = {self.t:.6g} s (tilt {math.degrees(tilt):.0f} "
                       f"deg > {math.degrees(MAX_TILT):.0f}) at (X, Y) = ({X:.3g}, {Y:.3g}) m")
        if not (terrain.x[0] <= X <= terrain.x[1] and terrain.y[0] <= Y <= terrain.y[1]):
            raise LostError(f"the robot left the terrain [{terrain.x[0]:g}, {terrain.x[1]:g}] x "
                       f"[{terrain.y[0]:g}, {terrain.y[1]:g}] m at t = {self.t:.6g} s, at "
                       f"(X, Y) = ({X:.3g}, {Y:.3g}) m")
