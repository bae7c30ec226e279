"""Scenario configuration: the schema (one dataclass tree), its files, and `validate`.

A scenario is a TOML file (shipped in `layout.SCENARIOS`, or any path ending in .toml),
overridden by ``--set`` and bound to `Scenario` by trackslip_gen.sim.binder, which
reports unknown keys and wrong types; `validate` then checks every physical and
numerical range, for the simulation and (``api=True``) for the MCU controller API, the
only place that checks them. Every mistake is one `ConfigError` naming the key and the
value given. The slip's table (`profile.Slip`) is defined beside its meaning.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import tomllib
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from trackslip_gen import laws
from trackslip_gen.api_spec import LAW_BY_NAME, Filter, filter_of
from trackslip_gen.layout import SCENARIOS
from trackslip_gen.sim import binder, profile, terrain
from trackslip_gen.sim.errors import ConfigError
from trackslip_gen.sim.profile import Slip
from trackslip_gen.sim.terrain import Terrain

MAX_SAMPLES = 1e7  # recorded rows of 19 doubles: 1.5 GB
SEED_LIMIT = 2**64  # measurement.seed is a uint64_t in the loop's noise generator
# The host loop's late-fix buffer (TRACKSLIP_EST_LATE_N, trackslip_gen.sim.sil): a pose fix
# arrives at most LATE_PERIODS - 1 periods after its epoch, at most PENDING_FIXES in flight.
LATE_PERIODS = 1024
PENDING_FIXES = 8


@dataclass(frozen=True)
class Robot:
    """Physical parameters p = (b, r, m, I) of (1)–(8), in m, m, kg, kg·m²."""

    b: float
    r: float
    m: float
    I: float


@dataclass(frozen=True)
class Plant:
    """The true robot the plant and its sensors simulate, p = (b, r, m, I); each key not
    given is the ``robot`` value, which stays what the controller believes (model mismatch:
    ``--set plant.m=0.96``).

    ``engine``: ``model`` integrates the derived plant (1), (8) under the ``[slip]``
    profile; ``mujoco`` is a physics plant the design was not derived from
    (trackslip_gen.sim.engine): a MuJoCo tracked robot of these b, r, m, I whose
    ``road_wheels`` per side (coupled to the driven sprocket, spread over
    ``track_length``, ``track_width`` wide) push on the ``[terrain]``; its centre of mass
    is ``com_height`` above the ground. The paper gives no track length: 0.70 m makes the
    paper's I = 0.0608 kg·m² that of a uniform 0.80 kg slab of L × b = 0.70 m × 0.65 m.
    """

    b: float
    r: float
    m: float
    I: float
    engine: Literal["model", "mujoco"] = "model"
    track_length: float = 0.70
    track_width: float = 0.10
    com_height: float = 0.20
    road_wheels: int = 4


@dataclass(frozen=True)
class Controller:
    """Gains k1…k4 of (15), (18), γ of the update law; ``law`` selects the design.

    ``derived``: the â̇ solved for in §3.2 (``trackslip_controller``); ``paper``: (23) as
    printed (``trackslip_controller_paper``); ``corrected``: the design proved in
    derive/correction.py (``trackslip_controller_corrected``), whose second estimate θ̂ of
    1 − i adapts with the gain ``gamma2``; ``gamma = 0`` (and, corrected, ``gamma2 = 0``)
    is no adaptation, the non-adaptive baseline; both its estimates are projected, â onto
    [``a_min``, ``a_max``] and θ̂ onto [1/``a_max``, 1/``a_min``] (the bounds the true
    a = 1/(1 − i) is known to lie in). ``skid``: trackslip-gen's skid-steering design
    (derive/skid_control.py, ``trackslip_controller_skid``, not in the paper): a slip
    estimate per track (both from ``initial.a_hat``, each projected onto [``a_min``,
    ``a_max``]) and 12 lumped dynamic parameters (from 0) adapting with ``gamma_p``, tracking
    the point ``d`` m ahead of the body origin (the ICR's longitudinal offset x_0 when
    known); each slip estimate also follows its track's prediction error â_k s_k − r ω_k
    (s_k the track's ground speed from the measured or estimated η), weighted by ``kappa``
    (s; 0: the tracking errors alone); it runs only through the MCU API (``period`` > 0).
    A law's own defaults (trackslip_gen.laws ``Law.defaults``: the skid law's ``a_min``,
    ``a_max`` and ``gamma_p``) replace the schema's where the scenario sets none, and
    ``a_min`` must be at least the law's floor (``Law.a_min_floor``: 1, a slip i ≥ 0, unless
    the law's tracks may brake, i < 0, as the inner track of a skid-steered turn does).

    ``period`` (s): 0 evaluates the controller continuously inside the right-hand side; a
    positive period runs the generated MCU API step itself once per period, its torque
    held in between (software in the loop, trackslip_gen.sim.sil); with
    ``measurement.velocity = estimated`` (or ``plant.engine = mujoco``, or a law with no
    continuous closed loop: ``skid``) the loop is sampled, at ``sim.dt`` when the period is
    not given. ``tau_max`` (N·m) saturates each track's torque to [−tau_max, tau_max]; 0,
    the default, is none. ``slip_source`` (with the estimated velocity): ``adaptive``
    runs the law's update of â on the estimated pose and velocity; ``estimator`` sets â to
    the filter's 1/θ (clamped onto [a_min, a_max]) before every step (certainty equivalence,
    ``trackslip_ctl_set_slip``).
    """

    k: tuple[float, float, float, float]
    gamma: float
    law: Literal[laws.NAMES] = "derived"  # trackslip_gen.laws
    gamma2: float = 0.1
    gamma_p: float = 1.0
    kappa: float = 5.0
    d: float = 0.0
    a_min: float = 1.0
    a_max: float = 10.0
    period: float = 0.0
    tau_max: float = 0.0
    slip_source: Literal["adaptive", "estimator"] = "adaptive"


@dataclass(frozen=True)
class Reference:
    """Constant reference velocities η_r = (v_r, ω_r) of (12), in m/s and rad/s."""

    v_r: float
    omega_r: float


@dataclass(frozen=True)
class Initial:
    """q(0) = (X, Y, ψ), q_r(0), ξ(0) = (ω_L, ω_R), â(0) and θ̂(0) (corrected design)."""

    q: tuple[float, float, float]
    q_r: tuple[float, float, float] = (0.0, 0.0, 0.0)
    xi: tuple[float, float] = (0.0, 0.0)
    a_hat: float = 1.0
    theta_hat: float = 1.0


@dataclass(frozen=True)
class Measurement:
    """What the controller's η input is.

    ``true``: the plant's body velocity T(i)ξ at the current slip; ``wheel-odometry``:
    η̂ = T(î)ξ at the estimate î = 1 − 1/â. Optional Gaussian noise (standard deviations in
    m/s and rad/s) is drawn once per integration step (per control period in the loop with
    ``controller.period``) from ``seed``. ``delay`` (s, a multiple of ``controller.period``)
    hands the controller the pose, wheel speeds and body velocity of that long ago.

    ``estimated``: no body-velocity sensor; the slip estimator (trackslip_est, the EKF of
    derive/estimator.py) gives the controller its pose and η, from the wheel speeds, a gyro
    every period (ω + ``gyro_bias`` + noise of ``gyro_sigma``, rad/s) and a pose fix at
    ``pose_rate`` Hz (the pose + noise of ``pose_sigma`` = (σ_X, σ_Y, σ_ψ) in m, m, rad),
    the noise drawn in the loop from ``seed``; the filter's tuning is ``[estimator]``. A fix
    arrives ``pose_delay`` s after its epoch (a multiple of ``controller.period``; GNSS:
    50–200 ms) and the filter applies it at its stamp (trackslip_est_late: the periods since
    re-run).
    """

    velocity: Literal["true", "wheel-odometry", "estimated"] = "true"
    noise_v: float = 0.0
    noise_omega: float = 0.0
    seed: int = 0
    delay: float = 0.0
    pose_rate: float = 10.0
    pose_delay: float = 0.0
    pose_sigma: tuple[float, float, float] = (0.01, 0.01, 0.01)
    gyro_sigma: float = 0.005
    gyro_bias: float = 0.002


@dataclass(frozen=True)
class Estimator:
    """The slip estimator's tuning (``measurement.velocity = estimated``): the process noise
    densities ``q`` of (X, Y, ψ, θ, b_g) (its variance grows by dt·q per step: m²/s, m²/s,
    rad²/s, 1/s, rad²/s³) and the initial standard deviations ``sigma0`` of the same; the
    filter starts at the initial pose, θ = 1/â(0) and no bias. While both wheel speeds are
    below ``xi_still`` (rad/s; 0: never) the robot stands still, where the slip is not
    observable (derive/observability.py), and θ is held (trackslip_est_late).
    """

    q: tuple[float, float, float, float, float] = (1e-6, 1e-6, 1e-6, 1e-4, 1e-8)
    sigma0: tuple[float, float, float, float, float] = (0.01, 0.01, 0.01, 0.2, 0.01)
    xi_still: float = 0.05


@dataclass(frozen=True)
class SkidEstimator:
    """The skid filter's tuning (derive/skid_estimator.py), which the estimated loop runs under
    ``controller.law = skid`` (api_spec.FILTERS): the process noise densities ``q`` of
    (X, Y, ψ, θ_L, θ_R, x_0, b_g) (m²/s, m²/s, rad²/s, 1/s, 1/s, m²/s, rad²/s³), the initial
    standard deviations ``sigma0`` of the same, and the encoder speeds' deviation ``sigma_xi``
    (rad/s) in the gyro update's variance (claim skid-ekf-gyro-variance; on the MuJoCo robot
    the wheel speeds chatter by about half of it, and not white). The filter starts at the
    initial pose, θ_L = θ_R = 1/â(0), x_0 = 0 and no bias; standing still (``estimator.xi_still``)
    θ_L, θ_R and x_0 are held.
    """

    q: tuple[float, float, float, float, float, float, float] = (1e-6, 1e-6, 1e-6, 1e-3, 1e-3, 1e-4, 1e-8)
    sigma0: tuple[float, float, float, float, float, float, float] = (0.01, 0.01, 0.01, 0.5, 0.5, 0.3, 0.01)
    sigma_xi: float = 1.0


@dataclass(frozen=True)
class Sim:
    """Horizon, RK4 step, sampling of the outputs, and the integrator.

    ``rk4``: fixed step ``dt`` (steps never straddle a slip switch); ``dopri5``: the
    error-controlled Dormand–Prince 5(4) pair in the C driver (c and c_f32 backends) and
    ``cvodes``: CasADi's CVODES (casadi backend), both at ``rtol``/``atol``, restarted at
    every switch and sampled on RK4's grid (every ``output_dt`` on the ``dt`` grid; an
    ``output_dt`` below ``dt`` is raised to ``dt``, a row a step, as summary.json says). On
    c_f32 the float32 kernels' rounding (~1e-7 relative) floors DOPRI5's error estimate:
    tighter tolerances cost rejected steps, not accuracy.

    The adaptive integrators are bounded: a step below ``min_step`` seconds, or more than
    ``max_steps`` steps (accepted and rejected) in one slip segment, ends the run. Every
    integrator stops the run as diverged when a state component is not finite or exceeds
    ``state_bound`` in magnitude (positions in m, angles in rad, wheel speeds in rad/s,
    estimates).
    """

    t_end: float
    dt: float = 1e-3
    output_dt: float = 1e-2
    integrator: Literal["rk4", "dopri5", "cvodes"] = "rk4"
    rtol: float = 1e-10
    atol: float = 1e-10
    min_step: float = 1e-12
    max_steps: int = 1_000_000
    state_bound: float = 1e9


@dataclass(frozen=True)
class Scenario:
    """A complete closed-loop run: Section 4 of the paper, or a variant of it."""

    name: str
    robot: Robot
    plant: Plant  # `load` fills each key not given from robot
    controller: Controller
    reference: Reference
    initial: Initial
    sim: Sim
    slip: Slip = field(default_factory=Slip)
    measurement: Measurement = field(default_factory=Measurement)
    estimator: Estimator = field(default_factory=Estimator)
    skid_estimator: SkidEstimator = field(default_factory=SkidEstimator)
    terrain: Terrain = field(default_factory=Terrain)
    description: str = ""


# -- loading ------------------------------------------------------------------------------

def scenario_names() -> list[str]:
    """The scenarios shipped with the package, sorted."""
    return sorted(p.name.removesuffix(".toml") for p in SCENARIOS.iterdir() if p.name.endswith(".toml"))


def read_table(scenario: str) -> dict:
    """The raw TOML table of a shipped scenario NAME or of a ``.toml`` file path."""
    if scenario.endswith(".toml"):
        path = Path(scenario)
        try:
            text, where = path.read_text(encoding="utf-8"), str(path)
        except FileNotFoundError:
            raise ConfigError(f"scenario file {scenario!r} not found") from None
        except (OSError, UnicodeDecodeError) as error:
            raise ConfigError(f"cannot read the scenario file {scenario!r}: {error}") from None
    elif scenario in scenario_names():
        text, where = (SCENARIOS / f"{scenario}.toml").read_text(encoding="utf-8"), f"{scenario}.toml"
    else:
        raise ConfigError(f"unknown scenario {scenario!r}; choose one of "
                          f"{', '.join(scenario_names())} or give a path ending in .toml")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"malformed TOML in {where}: {error}") from None


def load(scenario: str, overrides: typing.Iterable[str] = ()) -> Scenario:
    """Read, override, build and validate a scenario (the one entry point for callers)."""
    return from_table(read_table(scenario), scenario, overrides)


_PLANT_KEYS = tuple(f.name for f in dataclasses.fields(Plant))


def from_table(table: dict, scenario: str, overrides: typing.Iterable[str] = (),
               memo: dict | None = None) -> Scenario:
    """`load` of the scenario's table already read (`read_table`; a campaign reads its base
    once per batch of runs); ``table`` is not modified. ``memo``: shared by the calls on one
    ``table``, its untouched tables are built once (`binder.build`)."""
    table = binder.apply_overrides(Scenario, table, [binder.parse_override(s) for s in overrides])
    table = _law_defaults(table)
    table.setdefault("name", Path(scenario).stem if scenario.endswith(".toml") else scenario)
    robot, plant = table.get("robot"), table.get("plant", {})
    if isinstance(plant, dict):
        plant = table["plant"] = dict(plant)  # the caller's table stays as it was
    if isinstance(robot, dict) and isinstance(plant, dict):
        for key in _PLANT_KEYS:
            if key in robot:
                plant.setdefault(key, robot[key])
    s = binder.build(Scenario, table, memo=memo)
    if 0 < s.sim.output_dt < s.sim.dt:  # a row is recorded at most once a step: say so in the config
        s = dataclasses.replace(s, sim=dataclasses.replace(s.sim, output_dt=s.sim.dt))
    sampled = (s.measurement.velocity == "estimated" or s.plant.engine == "mujoco"
               or s.controller.law not in laws.CONTINUOUS)
    if sampled and not s.controller.period:
        s = dataclasses.replace(s, controller=dataclasses.replace(s.controller, period=s.sim.dt))
    return validate(s)


def _law_defaults(table: dict) -> dict:
    """``table`` with the controller's law's own defaults (`laws.Law.defaults`) for the keys
    its controller table does not set; an unknown law is left to the schema's error."""
    controller = table.get("controller")
    if not isinstance(controller, dict):
        return table
    law = laws.BY_NAME.get(controller.get("law", Controller.law))
    missing = {key: value for key, value in (law.defaults if law else ()) if key not in controller}
    return {**table, "controller": {**controller, **missing}} if missing else table


# -- validation ---------------------------------------------------------------------------

def validate(s: Scenario, api: bool = False) -> Scenario:
    """Check every physical and numerical range, and the name; return ``s`` unchanged.

    ``api=True`` checks the scenario for the MCU controller API as well (the sampled loop,
    the closed-loop firmware): its law must be one the API implements (`api_spec.LAWS`), and
    the API projects â onto [a_min, a_max] under every law, so its init refuses an initial â
    outside them under the derived law too, where the simulation, which projects under the
    corrected law only, accepts it.
    """
    check_name(s.name)
    if not all(map(math.isfinite, _floats(s))):  # fast; the slow walk names the key
        key, value = next((k, v) for k, v in _numbers(s, "") if not math.isfinite(v))
        raise ConfigError(f"{key} must be finite, got {value!r}")
    checks = [
        *((f"robot.{n}", getattr(s.robot, n), "> 0") for n in ("b", "r", "m", "I")),
        *((f"plant.{n}", getattr(s.plant, n), "> 0")
          for n in ("b", "r", "m", "I", "track_length", "track_width", "com_height")),
        ("controller.tau_max", s.controller.tau_max, ">= 0"),
        *((f"controller.k[{n}]", k, "> 0") for n, k in enumerate(s.controller.k)),
        ("controller.gamma", s.controller.gamma, ">= 0"),  # 0: no adaptation
        ("controller.gamma2", s.controller.gamma2, ">= 0"),
        ("controller.gamma_p", s.controller.gamma_p, ">= 0"),
        ("controller.kappa", s.controller.kappa, ">= 0"),
        ("controller.d", s.controller.d, ">= 0"),
        ("initial.a_hat", s.initial.a_hat, "> 0"),
        ("initial.theta_hat", s.initial.theta_hat, "> 0"),
        ("sim.t_end", s.sim.t_end, "> 0"),
        ("sim.dt", s.sim.dt, "> 0"),
        ("sim.output_dt", s.sim.output_dt, "> 0"),
        ("sim.rtol", s.sim.rtol, "> 0"),
        ("sim.atol", s.sim.atol, "> 0"),
        ("sim.min_step", s.sim.min_step, "> 0"),
        ("sim.max_steps", s.sim.max_steps, "> 0"),
        ("sim.state_bound", s.sim.state_bound, "> 0"),
        ("measurement.noise_v", s.measurement.noise_v, ">= 0"),
        ("measurement.noise_omega", s.measurement.noise_omega, ">= 0"),
        ("controller.period", s.controller.period, ">= 0"),
        ("measurement.delay", s.measurement.delay, ">= 0"),
        ("slip.rise", s.slip.rise, "> 0"),
        ("slip.period", s.slip.period, "> 0"),
        ("slip.t_on", s.slip.t_on, ">= 0"),
    ]
    for key, value, rule in checks:
        if not (value > 0 if rule == "> 0" else value >= 0):
            raise ConfigError(f"{key} must be {'positive' if rule == '> 0' else 'non-negative'}, "
                              f"got {value!r}")
    if not s.controller.period and s.controller.law not in laws.CONTINUOUS:
        raise ConfigError(f"controller.law = {s.controller.law} runs only through the MCU "
                          "controller API: set controller.period > 0 (config.load sets it to "
                          "sim.dt; backend c or c_f32)")
    if api and s.controller.law not in LAW_BY_NAME:
        raise ConfigError(f"the MCU controller API implements the laws {', '.join(LAW_BY_NAME)}, "
                          f"not controller.law = {s.controller.law!r}")
    if not 0 <= s.measurement.seed < SEED_LIMIT:
        raise ConfigError(f"measurement.seed must be an integer in [0, 2**64), got {s.measurement.seed!r}")
    _check_bounds(s, api)
    if s.slip.t_off < s.slip.t_on:
        raise ConfigError(f"slip.t_off must be at least slip.t_on = {s.slip.t_on!r}, "
                          f"got {s.slip.t_off!r}")
    samples = s.sim.t_end / max(s.sim.output_dt, s.sim.dt)
    if samples > MAX_SAMPLES:
        raise ConfigError(f"sim.output_dt = {s.sim.output_dt!r} would record {samples:.3g} samples "
                          f"over sim.t_end = {s.sim.t_end!r}, more than {MAX_SAMPLES:.0e}; raise it")
    if s.sim.dt > s.sim.t_end:
        raise ConfigError(f"sim.dt must not exceed sim.t_end = {s.sim.t_end!r}, got {s.sim.dt!r}")
    if s.slip.profile == "piecewise" and not s.slip.file:
        raise ConfigError("slip.file must name a CSV file (columns t,i) for slip.profile = piecewise")
    profile.segments(s.slip, s.sim.t_end)  # the slip stays in [0, 1), the file reads
    if s.sim.integrator != "rk4" and (s.measurement.noise_v or s.measurement.noise_omega):
        raise ConfigError(f"sim.integrator = {s.sim.integrator} needs a deterministic loop: "
                          "measurement noise is only simulated with rk4")
    _check_sampling(s)
    _check_estimated(s)
    _check_engine(s)
    return s


def _check_engine(s: Scenario) -> None:
    """The physics plant's robot and ground (plant.engine = mujoco)."""
    terrain.check(s.terrain)
    if s.plant.road_wheels < 2:
        raise ConfigError(f"plant.road_wheels must be at least 2 a side, got {s.plant.road_wheels!r}")
    if s.plant.engine != "mujoco":
        return
    if not s.controller.period:
        raise ConfigError("plant.engine = mujoco runs the MCU API step in a sampled loop: set "
                          "controller.period > 0 (config.load sets it to sim.dt)")
    X, Y, _ = s.initial.q
    (x0, x1), (y0, y1) = s.terrain.x, s.terrain.y
    if not (x0 < X < x1 and y0 < Y < y1):
        raise ConfigError(f"initial.q puts the robot at (X, Y) = ({X!r}, {Y!r}) m, outside the "
                          f"terrain [{x0!r}, {x1!r}] x [{y0!r}, {y1!r}] m")


def multiple(value: float, of: float) -> int | None:
    """value / of when it is a whole number (to 1e-9 relative), else None: the one rule for
    periods, delays and step grids."""
    n = round(value / of)
    return n if abs(n * of - value) <= 1e-9 * max(value, of) else None


def _check_sampling(s: Scenario) -> None:
    """controller.period and measurement.delay (the loop with a sampled controller)."""
    period, delay = s.controller.period, s.measurement.delay
    if delay and not period:
        raise ConfigError(f"measurement.delay = {delay!r} needs a sampled controller: set "
                          "controller.period > 0")
    if not period:
        return
    if s.sim.integrator != "rk4":
        raise ConfigError(f"controller.period = {period!r} integrates the plant by RK4 steps of "
                          f"sim.dt between samples; sim.integrator = {s.sim.integrator} is not "
                          "supported with it")
    if period > s.sim.t_end:
        raise ConfigError(f"controller.period must not exceed sim.t_end = {s.sim.t_end!r}, "
                          f"got {period!r}")
    if multiple(period, s.sim.dt) is None:
        raise ConfigError(f"controller.period = {period!r} must be a multiple of sim.dt = "
                          f"{s.sim.dt!r} (the plant's RK4 steps between samples)")
    if multiple(delay, period) is None:
        raise ConfigError(f"measurement.delay = {delay!r} must be a multiple of "
                          f"controller.period = {period!r}")
    if multiple(s.sim.t_end, period) is None:
        raise ConfigError(f"sim.t_end = {s.sim.t_end!r} must be a multiple of controller.period = "
                          f"{period!r} (the run ends on a controller sample)")
    if delay >= s.sim.t_end:
        raise ConfigError(f"measurement.delay must be shorter than sim.t_end = {s.sim.t_end!r}, "
                          f"got {delay!r}")
    for seg in profile.segments(s.slip, s.sim.t_end):
        if seg.t1 - seg.t0 < period * (1 - 1e-9):
            raise ConfigError(f"controller.period = {period!r} is longer than the slip segment "
                              f"[{seg.t0:g}, {seg.t1:g}] s ({seg.source}): every segment needs a "
                              "controller sample")


def _check_estimated(s: Scenario) -> None:
    """The estimated loop's sensors and filter (measurement.velocity = estimated)."""
    m, c = s.measurement, s.controller
    if m.velocity != "estimated":
        if m.pose_delay:
            raise ConfigError(f"measurement.pose_delay = {m.pose_delay!r} delays the pose fixes of "
                              "the slip estimator: set measurement.velocity = estimated")
        if c.slip_source != "adaptive":
            raise ConfigError(f"controller.slip_source = {c.slip_source} needs the slip "
                              "estimator: set measurement.velocity = estimated")
        return
    f = filter_of(c.law)  # the law's (api_spec.filter_of)
    tuning, table = filter_tuning(s, f), f.tuning
    speed = ((f"{table}.sigma_xi", tuning.sigma_xi),) if f.speed_noise else ()
    positive = [("measurement.pose_rate", m.pose_rate), ("measurement.gyro_sigma", m.gyro_sigma),
                *((f"measurement.pose_sigma[{n}]", v) for n, v in enumerate(m.pose_sigma)),
                *((f"{table}.sigma0[{n}]", v) for n, v in enumerate(tuning.sigma0)), *speed]
    for key, value in positive:
        if not value > 0:
            raise ConfigError(f"{key} must be positive, got {value!r}")
    for n, value in enumerate(tuning.q):
        if not value >= 0:
            raise ConfigError(f"{table}.q[{n}] must be non-negative, got {value!r}")
    if len(f.positive) > 1 and c.slip_source != "adaptive":  # a slip factor per track
        raise ConfigError(f"controller.slip_source = {c.slip_source} hands the controller one slip "
                          "(trackslip_ctl_set_slip); the skid law adapts one per track: use adaptive")
    if not c.period:
        raise ConfigError("measurement.velocity = estimated runs a sampled loop: set "
                          "controller.period > 0 (config.load sets it to sim.dt)")
    if m.noise_v or m.noise_omega:
        raise ConfigError("measurement.noise_v and noise_omega are a body-velocity sensor's; "
                          "measurement.velocity = estimated has none (see gyro_sigma, pose_sigma)")
    if multiple(1 / m.pose_rate, c.period) is None:
        raise ConfigError(f"measurement.pose_rate = {m.pose_rate!r} Hz must give a whole number "
                          f"of controller periods of {c.period!r} s between fixes")
    _check_pose_delay(s)


def filter_tuning(s: Scenario, f: Filter) -> Estimator | SkidEstimator:
    """The scenario's tuning of the filter ``f``: its table `Filter.tuning`."""
    return getattr(s, f.tuning)


def _check_pose_delay(s: Scenario) -> None:
    """measurement.pose_delay: whole periods, within the host's late-fix buffer."""
    m, period = s.measurement, s.controller.period
    if not s.estimator.xi_still >= 0:
        raise ConfigError(f"estimator.xi_still must be non-negative, got {s.estimator.xi_still!r}")
    if not m.pose_delay >= 0:
        raise ConfigError(f"measurement.pose_delay must be non-negative, got {m.pose_delay!r}")
    delay = multiple(m.pose_delay, period) if m.pose_delay else 0
    if delay is None:
        raise ConfigError(f"measurement.pose_delay = {m.pose_delay!r} must be a multiple of "
                          f"controller.period = {period!r}")
    if delay >= LATE_PERIODS:
        raise ConfigError(f"measurement.pose_delay = {m.pose_delay!r} is {delay} periods; the "
                          f"late-fix buffer keeps {LATE_PERIODS - 1}")
    if delay // round(1 / (m.pose_rate * period)) + 1 > PENDING_FIXES:
        raise ConfigError(f"measurement.pose_delay = {m.pose_delay!r} holds more than "
                          f"{PENDING_FIXES} fixes in flight at pose_rate = {m.pose_rate!r} Hz")


def check_name(name: str) -> str:
    """A scenario name names its output folder: a plain file name, nothing else."""
    if name in ("", ".", "..") or any(c in name for c in "/\\\0") or name != name.strip():
        raise ConfigError(f"name must be a plain file name (no path separators, not '.' or "
                          f"'..', not empty, no surrounding spaces), got {name!r}")
    return name


def _check_bounds(s: Scenario, api: bool) -> None:
    """The law's floor ≤ a_min < a_max; the initial estimates lie in the bounds they are
    projected onto: â and θ̂ under the corrected law, and (``api``) â under every law;
    (``api``) θ̂(0) is 1/â(0), where ``trackslip_ctl_init`` starts it."""
    c, i = s.controller, s.initial
    floor = laws.BY_NAME[c.law].a_min_floor
    if not c.a_min >= floor:
        why = ("a = 1/(1 - i) >= 1 for a slip i >= 0" if floor == 1 else
               f"i >= {1 - 1 / floor:g}: the inner track of a skid-steered turn brakes")
        raise ConfigError(f"controller.a_min must be at least {floor:g} for controller.law = "
                          f"{c.law} ({why}), got {c.a_min!r}")
    if not c.a_max > c.a_min:
        raise ConfigError(f"controller.a_max must exceed controller.a_min = {c.a_min!r}, "
                          f"got {c.a_max!r}")
    corrected = c.law == "corrected"
    if (corrected or api) and not c.a_min <= i.a_hat <= c.a_max:
        whom = "controller.law = corrected" if corrected else "the MCU controller API"
        raise ConfigError(f"initial.a_hat must lie in [controller.a_min, controller.a_max] = "
                          f"[{c.a_min!r}, {c.a_max!r}] for {whom}, got {i.a_hat!r}")
    if corrected and not 1 / c.a_max <= i.theta_hat <= 1 / c.a_min:
        raise ConfigError(f"initial.theta_hat must lie in [1/controller.a_max, 1/controller.a_min] "
                          f"= [{1 / c.a_max!r}, {1 / c.a_min!r}] for controller.law = corrected, "
                          f"got {i.theta_hat!r}")
    if corrected and api and i.theta_hat != 1 / i.a_hat:
        raise ConfigError(f"the MCU controller API starts theta_hat at 1/initial.a_hat = "
                          f"{1 / i.a_hat!r}, not initial.theta_hat = {i.theta_hat!r}")


@functools.cache
def _kinds(cls: type) -> tuple[tuple[str, str], ...]:
    """(field, "table" | "tables" | "tuple" | "float" | "other") of a schema dataclass."""
    def kind(hint: object) -> str:
        args = typing.get_args(hint)
        if dataclasses.is_dataclass(hint):
            return "table"
        if typing.get_origin(hint) is tuple:
            return "tables" if args and dataclasses.is_dataclass(args[0]) else "tuple"
        return "float" if hint is float else "other"
    hints = typing.get_type_hints(cls)
    return tuple((f.name, kind(hints[f.name])) for f in dataclasses.fields(cls))


def _floats(node: object) -> list[float]:
    """Every real number of the scenario tree ``node`` (its floats and tuples)."""
    values: list[float] = []
    for name, kind in _kinds(type(node)):
        value = getattr(node, name)
        if kind == "table":
            values += _floats(value)
        elif kind == "tables":
            for item in value:
                values += _floats(item)
        elif kind == "tuple":
            values += value
        elif kind == "float":
            values.append(value)
    return values


def _numbers(node: object, prefix: str) -> typing.Iterator[tuple[str, float]]:
    for f in dataclasses.fields(node):
        value, key = getattr(node, f.name), prefix + f.name
        if dataclasses.is_dataclass(value):
            yield from _numbers(value, key + ".")
        elif isinstance(value, tuple):
            for n, v in enumerate(value):
                if dataclasses.is_dataclass(v):
                    yield from _numbers(v, f"{key}[{n}].")
                else:
                    yield f"{key}[{n}]", v
        elif isinstance(value, float):
            yield key, value


# -- output -------------------------------------------------------------------------------

def as_dict(s: Scenario) -> dict:
    """The scenario as plain JSON-able data (for summary.json)."""
    return dataclasses.asdict(s)
