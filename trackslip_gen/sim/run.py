"""Run a scenario on a backend: the segment loop, noise, recording, and the summary.

Backends: ``c`` and ``c_f32`` (the whole loop in C around the generated double or
float32 kernels, by RK4 or DOPRI5), ``python`` (the generated Python module) and
``casadi`` (the CasADi Functions, also the only backend of the CVODES reference integrator).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

from trackslip_gen.layout import BACKENDS, C_BACKENDS, CASADI_BACKEND, PYTHON_BACKEND
from trackslip_gen.sim import profile
from trackslip_gen.sim.config import Scenario, as_dict
from trackslip_gen.sim.errors import ConfigError
from trackslip_gen.sim.loop import ROW, Loop, initial_state
from trackslip_gen.sim.profile import Segment

if TYPE_CHECKING:
    from trackslip_gen.sim.engine_loop import EngineRecord

CHUNK = {**dict.fromkeys(C_BACKENDS, 20000), PYTHON_BACKEND: 250, CASADI_BACKEND: 250}  # steps per call
E = slice(ROW.index("e1"), ROW.index("e5") + 1)
TAU = slice(ROW.index("tau_L"), ROW.index("tau_R") + 1)
# the tolerance-controlled integrators: the backends that run them, and how
ADAPTIVE = {"dopri5": (tuple(C_BACKENDS), "runs in the C driver"),
            "cvodes": ((CASADI_BACKEND,), "integrates the CasADi functions")}

Progress = Callable[[int, int], None]


class Stepper(Protocol):
    """What a backend family provides (rk4.PythonStepper, cdriver.CStepper)."""

    def sample(self, seg: Segment, h: float, k: int, noise: np.ndarray | None,
               z: np.ndarray) -> np.ndarray: ...

    def chunk(self, seg: Segment, h: float, n: int, every: int, k_begin: int, k_end: int,
              noise: np.ndarray | None, z: np.ndarray, rows: np.ndarray) -> int: ...


@dataclass(frozen=True)
class Result:
    """Recorded rows (columns `ROW`), the slip segments and the rows of each."""

    scenario: Scenario
    backend: str
    rows: np.ndarray
    segments: list[Segment]
    segment_rows: list[slice]  # the first segment's slice includes the t = 0 row
    steps: int  # accepted steps
    rejected_steps: int
    wall_time_s: float
    engine: EngineRecord | None = None  # plant.engine = mujoco: what the engine showed
    # the sampled loop (controller.period > 0): the controller's array estimates with each
    # row, before its step (trackslip_gen.sim.sil.estimates_layout); None: not recorded
    estimates: np.ndarray | None = None

    def column(self, name: str) -> np.ndarray:
        """One column: a name of `ROW`, or ``a_true`` = 1/(1 − i)."""
        if name == "a_true":
            return profile.slip_factor(self.rows[:, ROW.index("i")])
        return self.rows[:, ROW.index(name)]

    def estimate(self, name: str) -> np.ndarray:
        """An array estimate of the controller (``a_hat_lr``, ``p_hat``) at each row, one
        column per entry: the sampled loop's record (`estimates`)."""
        from trackslip_gen.sim.sil import estimates_layout

        if self.estimates is None:
            raise ValueError(f"{self.scenario.name}: the run recorded no array estimates (the "
                             "sampled loop does: controller.period > 0)")
        return self.estimates[:, estimates_layout().at(name)]

    def adapted_estimates(self) -> list[str]:
        """The recorded array estimates this run's law adapts (`sil.law_estimates`)."""
        if self.estimates is None:
            return []
        from trackslip_gen.sim.sil import law_estimates

        return [name for name, _ in law_estimates(self.scenario.controller.law)]


def stepper(backend: str, s: Scenario) -> Stepper:
    """The stepper of a backend (compiles the C driver on first use)."""
    if backend in C_BACKENDS:
        from trackslip_gen.sim.cdriver import CStepper

        return CStepper(backend, s)
    from trackslip_gen.sim.loop import casadi_closed_loop, python_closed_loop
    from trackslip_gen.sim.rk4 import PythonStepper

    loop = Loop.of(s)
    if backend == PYTHON_BACKEND:
        return PythonStepper(python_closed_loop(loop), s.sim.state_bound, loop.clamp)
    return PythonStepper(casadi_closed_loop(loop), s.sim.state_bound, loop.clamp)


def simulate(s: Scenario, backend: str = "c", progress: Progress | None = None) -> Result:
    """Integrate the scenario's closed loop; raises DivergenceError if it blows up."""
    if backend not in BACKENDS:
        raise ConfigError(f"unknown backend {backend!r}; choose one of {', '.join(BACKENDS)}")
    segments = profile.segments(s.slip, s.sim.t_end)
    if s.controller.period:
        return _sampled(s, backend, segments, progress)
    if s.sim.integrator == "rk4":
        return _rk4(s, backend, segments, progress)
    rows, segment_rows, steps, rejected, wall = _adaptive(s, backend, segments, progress)
    return Result(s, backend, rows, segments, segment_rows, steps, rejected, wall)


def _sampled(s: Scenario, backend: str, segments: list[Segment], progress: Progress | None
             ) -> Result:
    """The MCU API's step at controller.period (trackslip_gen.sim.sil), in the C driver."""
    if backend not in C_BACKENDS:
        why = ("measurement.velocity = estimated runs the sampled loop of the generated MCU "
               "APIs" if s.measurement.velocity == "estimated" else
               "plant.engine = mujoco runs the generated MCU API" if s.plant.engine == "mujoco" else
               "controller.period > 0 runs the generated MCU API")
        raise ConfigError(f"{why}, which is C: use --backend {' or '.join(C_BACKENDS)} "
                          f"(got {backend})")
    from trackslip_gen.sim import cdriver, sil

    library = cdriver.library(backend, sil.loop_filter(s))
    if s.plant.engine == "mujoco":
        from trackslip_gen.sim import engine_loop

        rows, estimates, segments, segment_rows, periods, wall, record = engine_loop.simulate(
            s, library, progress)
        return Result(s, backend, rows, segments, segment_rows, periods, 0, wall, record, estimates)
    rows, estimates, segment_rows, periods, wall = sil.simulate(s, library, segments, progress)
    return Result(s, backend, rows, segments, segment_rows, periods, 0, wall, estimates=estimates)


def _adaptive(s: Scenario, backend: str, segments: list[Segment], progress: Progress | None
              ) -> tuple[np.ndarray, list[slice], int, int, float]:
    """DOPRI5 in the C driver or CVODES on the CasADi functions, on the backend that has it."""
    backends, what = ADAPTIVE[s.sim.integrator]
    if backend not in backends:
        raise ConfigError(f"sim.integrator = {s.sim.integrator} {what}: use --backend "
                          f"{' or '.join(backends)} (got {backend})")
    if s.sim.integrator == "dopri5":
        from trackslip_gen.sim import cdriver

        return cdriver.integrate(s, backend, segments, progress)
    from trackslip_gen.sim import cvodes

    return cvodes.integrate(s, segments, progress)


def _rk4(s: Scenario, backend: str, segments: list[Segment], progress: Progress | None) -> Result:
    """Fixed-step RK4 on any backend, in chunks of steps (with the measurement noise)."""
    plan = [(seg, *profile.steps(seg, s.sim.dt, s.sim.output_dt)) for seg in segments]
    total = sum(n for _, n, _, _ in plan)
    rows = np.empty((1 + sum(len(profile.recorded(n, every)) for _, n, _, every in plan), len(ROW)))
    sigma = np.array([s.measurement.noise_v, s.measurement.noise_omega])
    run = stepper(backend, s)
    z = initial_state(s)
    rng = np.random.default_rng(s.measurement.seed) if sigma.any() else None
    count, done, wall, segment_rows = 0, 0, 0.0, []
    for seg, n, h, every in plan:
        first = count
        for k_begin in range(0, n, CHUNK[backend]):
            k_end = min(n, k_begin + CHUNK[backend])
            noise = None if rng is None else rng.standard_normal((k_end - k_begin, 2)) * sigma
            start = time.perf_counter()
            if count == 0:
                rows[0] = run.sample(seg, h, 0, None if noise is None else noise[0], z)
                count = 1
            count += run.chunk(seg, h, n, every, k_begin, k_end, noise, z, rows[count:])
            wall += time.perf_counter() - start
            done += k_end - k_begin
            if progress is not None:
                progress(done, total)
        segment_rows.append(slice(first, count))
    return Result(s, backend, rows, segments, segment_rows, total, 0, wall)


def summary(result: Result) -> dict:
    """Final and peak errors, the peak torque, RMS error and â at the end of each slip
    segment, timing."""
    e = result.rows[:, E]
    a_hat, a_true, slip = (result.column(n) for n in ("a_hat", "a_true", "i"))
    t = result.column("t")
    segments = []
    for seg, rows in zip(result.segments, result.segment_rows, strict=True):
        last = rows.stop - 1
        imposed = result.engine is None  # else the slip the engine showed
        segments.append({
            "t_start": seg.t0, "t_end": seg.t1,
            "i_start": seg.slip(seg.t0) if imposed else float(slip[rows.start]),
            "i_end": seg.slip(seg.t1) if imposed else float(slip[last]),
            "samples": rows.stop - rows.start,
            "rms_e": np.sqrt(np.mean(e[rows] ** 2, axis=0)).tolist(),
            "peak_abs_e": np.abs(e[rows]).max(axis=0).tolist(),
            "e_end": e[last].tolist(), "a_hat_end": float(a_hat[last]),
            "a_true_end": float(a_true[last]),
        } | {f"{name}_end": result.estimate(name)[last].tolist()
             for name in result.adapted_estimates()})
    return {
        "scenario": result.scenario.name,
        "backend": result.backend,
        "integrator": result.scenario.sim.integrator,
        "steps": result.steps,
        "rejected_steps": result.rejected_steps,
        "wall_time_s": result.wall_time_s,
        "samples": len(t),
        "final": {"t": float(t[-1]), "e": e[-1].tolist(), "a_hat": float(a_hat[-1]),
                  "a_true": float(a_true[-1]), "i": float(slip[-1])}
                 | {name: result.estimate(name)[-1].tolist() for name in result.adapted_estimates()},
        "peak_abs_e": np.abs(e).max(axis=0).tolist(),
        "peak_abs_e_t": t[np.abs(e).argmax(axis=0)].tolist(),
        "peak_abs_tau": float(np.abs(result.rows[:, TAU]).max()),  # max |τ_L|, |τ_R|, N·m
        "segments": segments,
        "config": as_dict(result.scenario),
    } | ({} if result.engine is None else engine_summary(result))


def engine_summary(result: Result) -> dict:
    """plant.engine = mujoco: the MuJoCo model's own numbers (in the config) and what the
    paper's model assumes and the engine does not do (trackslip_gen.sim.physics)."""
    from trackslip_gen.sim import physics

    config = as_dict(result.scenario) | {"mujoco": result.engine.numbers}
    return {"config": config, "physics": physics.summary(result)}
