"""The shipped controller on the MuJoCo plant: the sampled loop of the C driver, its plant
a callback into trackslip_gen.sim.engine.

``trackslip_sil_run_engine`` (templates/sim/driver.c.j2) is trackslip_sil_run with the
plant outside: the generated controller API (``trackslip_ctl_step``, backend c or c_f32)
at ``controller.period``, the estimator and its sensors (measurement.velocity =
estimated), the measurement delay and the zero-order hold are the same C; every period
it calls back for the engine's sample after holding the torque over the period. The
recorded slip ``i`` (and so ``a_true`` = 1/(1 − i)) is the engine's measured common slip.
The run's slip segments are the terrain's: a segment ends where the friction under the
robot's centre changes (`terrain_segments`), so that "the last second before each terrain
change" is the summary's last second of each segment.
"""

from __future__ import annotations

import ctypes
import itertools
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from trackslip_gen import api_spec
from trackslip_gen.sim import entry_points, sil
from trackslip_gen.sim.config import Scenario
from trackslip_gen.sim.engine import MEASURED, SAMPLE, LostError, MujocoPlant
from trackslip_gen.sim.entry_points import doubles
from trackslip_gen.sim.errors import DivergenceError
from trackslip_gen.sim.loop import ROW
from trackslip_gen.sim.profile import Segment
from trackslip_gen.sim.rk4 import diverged
from trackslip_gen.sim.terrain import friction_at

PROGRESS_EVERY = 500  # periods between progress reports


@dataclass(frozen=True)
class EngineRecord:
    """What the engine showed: every period's sample (`engine.SAMPLE`), the rows of it that
    were recorded, and the model's own numbers."""

    samples: np.ndarray
    recorded: np.ndarray  # period indices of the recorded rows
    numbers: dict


def simulate(s: Scenario, dll: ctypes.CDLL, progress: Callable[[int, int], None] | None
             ) -> tuple[np.ndarray, np.ndarray, list[Segment], list[slice], int, float, EngineRecord]:
    """(rows, the array estimates of each row (`sil.estimates_layout`), terrain segments,
    rows of each, control periods, wall time, engine record)."""
    setup = sil.setup_array(s)
    plant = MujocoPlant(s)
    period = s.controller.period
    n_periods = int(s.sim.t_end / period * (1 + 1e-12))
    every = max(1, round(s.sim.output_dt / period))
    sigma = np.array([s.measurement.noise_v, s.measurement.noise_omega])
    noise = None
    if sigma.any():
        noise = np.random.default_rng(s.measurement.seed).standard_normal((n_periods + 1, 2)) * sigma
    samples = np.full((n_periods + 1, len(SAMPLE)), np.nan)
    failure: list[BaseException] = []
    done = [0]

    def advance(tau: ctypes.Array, measured: ctypes.Array) -> int:
        try:
            k = done[0]
            sample = plant.sample() if not tau else plant.advance((tau[0], tau[1]))
            if tau:
                k = done[0] = done[0] + 1
            samples[k] = sample
            for j in range(MEASURED):
                measured[j] = sample[j]
            if progress is not None and k % PROGRESS_EVERY == 0:
                progress(k, n_periods)
            return 0
        except BaseException as error:  # re-raised below: nothing may unwind through C
            failure.append(error)
            return 1

    callback = entry_points.CTYPES["sil_engine"](advance)
    rows = np.empty((n_periods // every + 2, len(ROW)))
    estimates = np.empty((len(rows), sil.estimates_layout().size))
    t_fail, code = np.zeros(1), np.zeros(1, dtype=np.intc)
    start = time.perf_counter()
    count = dll.trackslip_sil_run_engine(
        doubles(setup), n_periods, every, doubles(None if noise is None else np.ascontiguousarray(noise)),
        s.sim.state_bound, callback, doubles(rows), doubles(estimates), doubles(t_fail),
        code.ctypes.data_as(ctypes.POINTER(ctypes.c_int)))
    wall = time.perf_counter() - start
    if failure and not isinstance(failure[0], LostError):
        raise failure[0]
    if count == -4:
        raise DivergenceError(f"the run diverged: {failure[0]}", float(t_fail[0]))
    if count == -1:
        raise diverged(float(t_fail[0]), s.sim.state_bound, "milder gains or a torque limit")
    if count < 0:
        raise DivergenceError(f"the controller API failed at t = {t_fail[0]:.6g} s: "
                              f"{api_spec.error_meaning(int(code[0]))} ({int(code[0])})", float(t_fail[0]))
    if progress is not None:
        progress(n_periods, n_periods)
    rows = rows[:count]
    recorded = np.unique(np.append(np.arange(0, n_periods + 1, every), n_periods))[:count]
    segments, slices = terrain_segments(s, rows)
    return (rows, estimates[:count], segments, slices, n_periods, wall,
            EngineRecord(samples, recorded, plant.numbers()))


def terrain_segments(s: Scenario, rows: np.ndarray) -> tuple[list[Segment], list[slice]]:
    """The run cut where the friction under the robot's centre changes: the segments (their
    c0 is 0: no slip is imposed; ``source`` names the friction) and their rows."""
    t, X, Y = rows[:, 0], rows[:, ROW.index("X")], rows[:, ROW.index("Y")]
    mu = np.array([friction_at(s.terrain, x, y) for x, y in zip(X, Y, strict=True)])
    starts = [0, *(np.flatnonzero(mu[1:] != mu[:-1]) + 1).tolist()]
    bounds = [*starts, len(rows)]
    segments = [Segment(float(t[a]), float(t[b]) if b < len(rows) else s.sim.t_end, 0.0,
                        source=f"terrain mu = {mu[a]:g}")
                for a, b in itertools.pairwise(bounds)]
    return segments, [slice(a, b) for a, b in itertools.pairwise(bounds)]
