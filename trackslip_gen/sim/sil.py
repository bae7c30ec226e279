"""Software in the loop: the generated MCU API at ``controller.period``, on the host.

With ``controller.period`` > 0 the c and c_f32 backends run the shipped controller
itself: the C driver links ``generated/<backend>/trackslip_controller.c`` and calls
``trackslip_ctl_step`` once per period (its guards, kernel, Euler update and projection of
the estimates, saturation), holds the torque over the period (zero-order hold) and
integrates the plant in between by RK4 steps of ``sim.dt``; ``measurement.delay`` hands
the controller the sample of that long ago (a ring buffer). The loop's code
(templates/sim/sil.c.j2: its sizes, tables and kernel wiring, with the runtime C of
templates/sim/runtime/sil_loop.c, sil_kernels.c and sil_period.c: slip, sampling, delay,
hold, the kernels' calls, the plant's steps) is the same text in
the closed-loop firmware (templates/mcu/closed_loop.c), so a float32 run here and the
emulated Cortex-M4F compare sample by sample. The estimates evolve only through the API.
"""

from __future__ import annotations

import ctypes
import functools
import itertools
import time
from collections.abc import Callable

import numpy as np

from trackslip_gen import api_spec as api
from trackslip_gen import contract, wiring
from trackslip_gen.sim import profile, runtime_c
from trackslip_gen.sim.config import LATE_PERIODS, PENDING_FIXES, Scenario, filter_tuning, multiple, validate
from trackslip_gen.sim.entry_points import doubles
from trackslip_gen.sim.errors import ConfigError, DivergenceError
from trackslip_gen.sim.loop import ROW, STATE
from trackslip_gen.sim.profile import Segment
from trackslip_gen.sim.records import Layout
from trackslip_gen.sim.rk4 import diverged
from trackslip_gen.templating import render

PLANT = "trackslip_plant_ode_slip_rate"
VELOCITY = "trackslip_body_velocity"
ODOMETRY = "trackslip_wheel_odometry"
TRACKING_ERROR = "trackslip_tracking_error"
# measurement.velocity → sil.c.j2's SIL_TRUE, SIL_ODOMETRY, SIL_ESTIMATED
VELOCITY_MODES = {"true": 0, "wheel-odometry": 1, "estimated": 2}
LIMITS = ("a_min", "a_max", "tau_max")  # trackslip_limits' fields, in the setup's order
# measurement.seed (a uint64_t) crosses in two exact 32-bit halves, high first: a double
# holds only 53 bits.
SEED_HALF = 2**32


@functools.cache
def sizes(f: api.Filter = api.FILTERS[0]) -> dict[str, int]:
    """The sampled loop's array sizes (sil.c.j2's ``SIL_<NAME>``), read from the generated
    layout (the kernels' ports), the state of the estimator API of filter ``f`` and the slip
    segment's record."""
    def port(kernel: str, side: int, name: str) -> int:
        return dict(wiring.ports(kernel)[side])[name]

    return {"NX": port(PLANT, 0, "x"), "NP": port(PLANT, 0, "p"), "NQ": port(TRACKING_ERROR, 0, "q"),
            "NXI": port(VELOCITY, 0, "xi"), "NETA": port(VELOCITY, 1, "eta"),
            "NE": port(TRACKING_ERROR, 1, "e"), "NTAU": port(PLANT, 0, "tau"),
            "NEST": len(f.state), "NEST_P": len(f.upper), "NSEGMENT": len(profile.COEFFICIENTS)}


def loop_filter(s: Scenario) -> api.Filter:
    """The filter of the scenario's sampled loop: its law's (`api_spec.filter_of`) when the
    loop runs one (measurement.velocity = estimated), else the slip filter (built, not run)."""
    return api.filter_of(s.controller.law) if s.measurement.velocity == "estimated" else api.FILTERS[0]


@functools.cache
def setup_layout(f: api.Filter = api.FILTERS[0]) -> Layout:
    """The host run's setup array (trackslip_sil_run's first argument) under the estimator
    API of filter ``f``, field by field."""
    n = sizes(f)
    return Layout("SETUP", (
        ("plant_p", n["NP"]), ("params", len(api.PARAMS)), ("gains", len(api.GAINS)),
        ("limits", len(LIMITS)), ("qr", n["NQ"]), ("eta_r", n["NETA"]), ("deta_r", n["NETA"]),
        ("a_hat0", 1), ("law", 1), ("period", 1), ("substeps", 1), ("delay", 1), ("velocity", 1),
        ("pose_every", 1), ("pose_sigma", n["NQ"]), ("gyro_sigma", 1), ("gyro_bias", 1),
        ("certainty", 1), ("est_q", n["NEST"]), ("est_sigma0", n["NEST"]), ("est_sigma_xi", 1), ("seed", 2),
        ("pose_delay", 1), ("xi_still", 1)))


@functools.cache
def estimates_layout() -> Layout:
    """The controller's estimates kept as arrays in its state (the skid law's a_hat_lr and
    p_hat: the estimates of `api_spec.ESTIMATES` that an API law's kernel takes as a port
    larger than 1), recorded with each row beside it (the row holds a_hat and theta_hat)."""
    sizes: dict[str, int] = {}
    for law in api.LAWS:
        for name, size in wiring.ports(law.kernel)[0]:
            if name in api.ESTIMATES and size > 1:
                sizes[name] = size
    return Layout("ESTIMATES", tuple(sizes.items()))


def law_estimates(law: str) -> list[tuple[str, int]]:
    """The recorded array estimates (`estimates_layout`) that ``law``'s controller adapts:
    (name, size), in the record's order; none for a law the API does not offer."""
    kernel = api.LAW_BY_NAME[law].kernel if law in api.LAW_BY_NAME else None
    taken = set() if kernel is None else {name for name, _ in wiring.ports(kernel)[0]}
    return [(name, size) for name, size in estimates_layout().fields if name in taken]


# The setup's array fields and the C arrays (struct type, member) they fill: the driver
# checks at compile time that each field is as long as its array.
SETUP_ARRAYS = (("qr", "trackslip_reference", "qr"), ("eta_r", "trackslip_reference", "eta_r"),
                ("deta_r", "trackslip_reference", "deta_r"), ("plant_p", "sil_plant", "p"),
                ("pose_sigma", "sil_sensors", "pose_sigma"), ("est_q", "trackslip_est_noise", "q"),
                ("pose_sigma", "trackslip_est_noise", "sigma_pose"))


@functools.cache
def state_layout() -> Layout:
    """Where a host run's recorded state z (`loop.STATE`) comes from: the plant's x (pose,
    wheel speeds), the reference's pose qr, the controller's two estimates; checked
    against `loop.STATE` (raises ValueError when they part)."""
    n = sizes()
    z = Layout("STATE", (("x", n["NX"]), ("qr", n["NQ"]), ("a_hat", 1), ("theta_hat", 1)))
    places = {"x": STATE.index("X"), "qr": STATE.index("X_r"), "a_hat": STATE.index("a_hat"),
              "theta_hat": STATE.index("theta_hat")}
    if z.size != len(STATE) or any(z.at(name).start != at for name, at in places.items()):
        raise ValueError(f"loop.STATE {STATE} is not the plant's x, the reference's qr, a_hat "
                         f"and theta_hat in that order ({z.fields})")
    return z


def velocity_macro(velocity: str) -> str:
    """The C name of a measurement.velocity mode: SIL_TRUE, SIL_ODOMETRY, SIL_ESTIMATED."""
    return "SIL_" + velocity.removeprefix("wheel-").upper()


def loop_context(fixed: dict, f: api.Filter = api.FILTERS[0]) -> dict:
    """The context of templates/sim/sil.c.j2 (``fixed``: the RK4 context of the driver) over
    the estimator API of filter ``f``; the kernels' calls (``calls``: macro, kernel, lines)
    on the locals of templates/sim/runtime/sil_kernels.c."""
    plant_args = {"x": "xc", "tau": "tau", "i": "&slip", "di": "&slip_rate", "p": "pl->p"}
    calls = [("SIL_CALL_PLANT", PLANT, wiring.call(PLANT, plant_args, {"xdot": "dxc"})),
             ("SIL_CALL_VELOCITY", VELOCITY,
              wiring.call(VELOCITY, {"xi": "xi", "i": "&slip", "p": "pl->p"}, {"eta": "eta"})),
             ("SIL_CALL_ODOMETRY", ODOMETRY,
              wiring.call(ODOMETRY, {"xi": "xi", "a_hat": "&a_hat", "p": "pl->p"}, {"eta": "eta"})),
             ("SIL_CALL_TRACKING_ERROR", TRACKING_ERROR,
              wiring.call(TRACKING_ERROR, {"q": "pose", "qr": "ref->qr"}, {"e": "e"}))]
    slip = {"coefficients": profile.COEFFICIENTS, "text": profile.SLIP}
    (linear, sine), (rate_linear, rate_sine) = ([profile.c_formula(part) for part in parts]
                                                for parts in (profile.SLIP, profile.SLIP_RATE))
    slip_terms = [("SIM_SLIP_HAS_SINE", f"({profile.c_formula('c2')} != 0.0)"),
                  ("SIM_SLIP_LINEAR", linear), ("SIM_SLIP_SINE", sine),
                  ("SIM_SLIP_RATE_LINEAR", rate_linear), ("SIM_SLIP_RATE_SINE", rate_sine)]
    return {"sizes": sizes(f), "fixed": fixed, "pending_fixes": PENDING_FIXES, "runtime": runtime_c.sources(),
            "sil_work": wiring.work_sizes([kernel for _, kernel, _ in calls], "SIL"),
            "slip": slip, "slip_terms": slip_terms, "diagonal": f.diagonal,
            "velocity_modes": [(velocity_macro(name), value) for name, value in VELOCITY_MODES.items()],
            "calls": calls}


def render_loop(fixed: dict) -> str:
    """templates/sim/sil.c.j2 alone (the firmware includes it as a header; it runs the slip
    filter's estimator API)."""
    return render("sim/sil.c.j2", **loop_context(fixed))


def host_context(f: api.Filter = api.FILTERS[0]) -> dict:
    """The context of the driver's host loops (templates/sim/runtime/sil_host.c) over the
    estimator API of filter ``f``: the setup's and the recorded state's offsets and lengths
    as #defines, the setup's array fields with the C arrays they fill, and the fields of the
    controller's parameters, gains, limits."""
    setup = setup_layout(f)
    z = state_layout()
    recorded = estimates_layout()
    return {"defines": [*setup.defines(), *setup.lengths(), *z.defines(), *z.lengths(),
                        *recorded.defines(), *recorded.lengths()],
            "setup_arrays": SETUP_ARRAYS,
            "recorded_estimates": [name for name, _ in recorded.fields],
            "late_periods": LATE_PERIODS,
            "fields": {"PARAMS": [f.name for f in api.PARAMS], "GAINS": [f.name for f in api.GAINS],
                       "LIMITS": list(LIMITS)}}


def setup_array(s: Scenario) -> np.ndarray:
    """The scenario as trackslip_sil_run's setup (`setup_layout`), checked for the controller API
    first (`config.validate` with ``api=True``: e.g. â(0) in [a_min, a_max] under any law)."""
    validate(s, api=True)
    c, i, m = s.controller, s.initial, s.measurement
    f = loop_filter(s)
    tuning = filter_tuning(s, f)
    # the robots, the gains and the reference's velocity as the closed loops take them
    shared = {field: tuple(contract.SOURCES[source].scenario(s)) for field, source in
              (("plant_p", "p_plant"), ("params", "p"), ("gains", "gains"), ("eta_r", "eta_r"),
               ("deta_r", "deta_r"))}
    values = {**shared, "limits": (c.a_min, c.a_max, c.tau_max), "qr": i.q_r, "a_hat0": (i.a_hat,),
              "law": (api.LAW_BY_NAME[c.law].value,),
              "period": (c.period,), "substeps": (_count(c.period, s.sim.dt, "controller.period"),),
              "delay": (_count(s.measurement.delay, c.period, "measurement.delay"),),
              "velocity": (VELOCITY_MODES[m.velocity],), "pose_sigma": m.pose_sigma,
              "pose_every": (_count(1 / m.pose_rate, c.period, "1/measurement.pose_rate")
                             if m.velocity == "estimated" else 1,),
              "gyro_sigma": (m.gyro_sigma,), "gyro_bias": (m.gyro_bias,),
              "certainty": (float(c.slip_source == "estimator"),), "est_q": tuning.q,
              "est_sigma0": tuning.sigma0, "est_sigma_xi": (tuning.sigma_xi if f.speed_noise else 0.0,),
              "seed": divmod(m.seed, SEED_HALF),
              "pose_delay": (_count(m.pose_delay, c.period, "measurement.pose_delay"),),
              "xi_still": (s.estimator.xi_still,)}
    return np.array([v for name, size in setup_layout(f).fields
                     for v in _sized(values[name], size, name)])


def _sized(values: tuple[float, ...], size: int, name: str) -> tuple[float, ...]:
    if len(values) != size:
        raise ValueError(f"setup {name}: {len(values)} values for {size}")
    return values


def _count(value: float, step: float, what: str) -> int:
    """value / step as a whole number (`config.multiple`; validate has checked it is one)."""
    n = multiple(value, step)
    if n is None:
        raise ConfigError(f"{what} = {value!r} must be a multiple of {step!r}")
    return n


def segments_array(s: Scenario, segments: list[Segment]) -> np.ndarray:
    """The slip segments as rows of sim_slip's coefficients, each switch on the plant's step
    grid (a step never straddles one)."""
    for seg in segments[1:]:
        if abs(round(seg.t0 / s.sim.dt) * s.sim.dt - seg.t0) > 1e-9 * seg.t0:
            raise ConfigError(f"controller.period > 0 needs the slip switches on the sim.dt grid: "
                              f"{seg.source} switches at t = {seg.t0:g} s")
    return np.ascontiguousarray([seg.coefficients() for seg in segments], dtype=float)


def simulate(s: Scenario, dll: ctypes.CDLL, segments: list[Segment],
             progress: Callable[[int, int], None] | None
             ) -> tuple[np.ndarray, np.ndarray, list[slice], int, float]:
    """(rows, the array estimates of each row (`estimates_layout`), rows of each segment,
    control periods, wall time) of the sampled loop."""
    setup = setup_array(s)
    period = s.controller.period
    n_periods = int(s.sim.t_end / period * (1 + 1e-12))  # the last sample at or before t_end
    every = max(1, round(s.sim.output_dt / period))
    sigma = np.array([s.measurement.noise_v, s.measurement.noise_omega])
    noise = None
    if sigma.any():
        noise = np.random.default_rng(s.measurement.seed).standard_normal((n_periods + 1, 2)) * sigma
    rows = np.empty((n_periods // every + 2, len(ROW)))
    estimates = np.empty((len(rows), estimates_layout().size))
    x = np.array([*s.initial.q, *s.initial.xi], dtype=float)
    t_fail, code = np.zeros(1), np.zeros(1, dtype=np.intc)
    coefficients = segments_array(s, segments)
    start = time.perf_counter()
    count = dll.trackslip_sil_run(
        doubles(setup), doubles(coefficients), len(coefficients), n_periods, every,
        doubles(None if noise is None else np.ascontiguousarray(noise)), s.sim.state_bound, doubles(x),
        doubles(rows), doubles(estimates), doubles(t_fail),
        code.ctypes.data_as(ctypes.POINTER(ctypes.c_int)))
    wall = time.perf_counter() - start
    if count == -3:
        raise ConfigError(f"measurement.delay = {s.measurement.delay!r}: cannot allocate its buffer "
                          f"of {int(setup[setup_layout(loop_filter(s)).at('delay')][0]) + 1} samples")
    if count == -1:
        raise diverged(float(t_fail[0]), s.sim.state_bound,
                       "a shorter controller.period or measurement.delay, or milder gains")
    if count < 0:
        raise DivergenceError(f"the controller API failed at t = {t_fail[0]:.6g} s: "
                              f"{api.error_meaning(int(code[0]))} ({int(code[0])})", float(t_fail[0]))
    if progress is not None:
        progress(1, 1)
    rows = rows[:count]
    t = rows[:, 0]
    # a segment's rows: the samples from its start to before the next switch (the controller
    # sampled at a switch already sees the new slip); the last one keeps its end
    ends = [int(np.searchsorted(t, seg.t1, side="left")) for seg in segments[:-1]]
    bounds = [0, *ends, len(rows)]
    return rows, estimates[:count], [slice(a, b) for a, b in itertools.pairwise(bounds)], n_periods, wall


def seed_of(halves: np.ndarray) -> int:
    """measurement.seed from its two halves in the setup array."""
    return int(halves[0]) * SEED_HALF + int(halves[1])
