"""Many DOPRI5 runs in one call of the C driver, measured on the fly, no trajectory kept.

``trackslip_sim_batch`` (templates/sim/runtime/dopri5.c) integrates each run of a batch by the
same segment integrator as ``trackslip_sim_dopri5`` (the same steps: the step sequence does
not depend on the sample times, which the dense output serves), but measures only what the
campaign's metrics need, at the cost they need: rows (dense output and one closed-loop
evaluation each) only at the sample times of `profile.sample_times` in the last ``last``
seconds of each segment, where max|e| is taken, and the torque at every accepted step's end
for free (the FSAL stage's). It hands them to an accumulator instead of storing them: per
run the largest |τ_L|, |τ_R| over the t = 0 row, the accepted steps and those rows, and per
slip segment the row at its end (â and i, hence a = 1/(1 − i)) and the largest |e_j| over
its rows at t ≥ its end − ``last``. What
crosses the line is four flat arrays of doubles whose records are `RUN`, `SEGMENT`,
`RESULT` and `SEGMENT_RESULT` (`records`): the driver is rendered with their offsets, so
each layout is defined there only.

`batchable` says which scenarios take this path: the C backends' DOPRI5 with a continuous
controller (``controller.period`` = 0; DOPRI5 has no noise). Every other configuration is
run by `run.simulate`, one call per run.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from trackslip_gen.layout import C_BACKENDS
from trackslip_gen.sim import cdriver, profile
from trackslip_gen.sim.config import Scenario
from trackslip_gen.sim.entry_points import doubles
from trackslip_gen.sim.errors import DivergenceError
from trackslip_gen.sim.loop import LAWS, Loop, initial_state
from trackslip_gen.sim.records import RESULT, RUN, SEGMENT, SEGMENT_RESULT


def batchable(s: Scenario, backend: str) -> bool:
    """Whether `run` can take the scenario: DOPRI5 in the C driver, continuous controller."""
    return backend in C_BACKENDS and s.sim.integrator == "dopri5" and not s.controller.period


@dataclass(frozen=True)
class Outcome:
    """One run's measures: ``failure`` (the DivergenceError `run.simulate` would raise) or
    None, the largest |τ| over its rows and per segment (â, a, max|e| from ``window``)
    at its end. A failed run has no measures (NaN, and no segments)."""

    failure: DivergenceError | None
    peak_abs_tau: float
    segments: tuple[tuple[float, float, float], ...]


def run(scenarios: Sequence[Scenario], backend: str, last: float) -> list[Outcome]:
    """Integrate every scenario (each `batchable`) in one call of the driver; ``last``:
    max|e| of a segment is taken over its rows at t ≥ its end − ``last``."""
    for s in scenarios:
        if not batchable(s, backend):
            raise ValueError(f"scenario {s.name!r} cannot run batched on {backend}: it needs a C "
                             "backend, sim.integrator = dopri5 and controller.period = 0")
    plans = [profile.segments(s.slip, s.sim.t_end) for s in scenarios]
    width = max((len(p) for p in plans), default=0)
    runs = np.zeros((len(scenarios), RUN.size))
    segments = np.zeros((len(scenarios), width, SEGMENT.size))
    times: list[np.ndarray] = []
    placed: dict[tuple[float, float, float, float], tuple[int, int]] = {}  # a window's times, once
    at = 0
    for n, (s, plan) in enumerate(zip(scenarios, plans, strict=True)):
        record, constants = runs[n], Loop.of(s).array()
        record[RUN.at("law")] = LAWS.index(s.controller.law)
        record[RUN.at("n_segments")] = len(plan)
        record[RUN.at("limits")] = (s.sim.min_step, float(s.sim.max_steps), s.sim.state_bound)
        record[RUN.at("rtol")] = s.sim.rtol
        record[RUN.at("atol")] = s.sim.atol
        record[RUN.at("z0")] = initial_state(s)
        record[RUN.at("constants").start:RUN.at("constants").start + len(constants)] = constants
        for k, seg in enumerate(plan):
            key = (seg.t0, seg.t1, s.sim.dt, s.sim.output_dt)
            if key not in placed:
                seg_times = profile.sample_times(seg, s.sim.dt, s.sim.output_dt)
                seg_times = seg_times[seg_times >= seg.t1 - last]
                placed[key] = (at, len(seg_times))
                times.append(seg_times)
                at += len(seg_times)
            entry = segments[n, k]
            entry[SEGMENT.at("coefficients")] = seg.coefficients()
            entry[SEGMENT.at("times_at")], entry[SEGMENT.at("n_times")] = placed[key]
            entry[SEGMENT.at("window")] = seg.t1 - last
    stride = RESULT.size + width * SEGMENT_RESULT.size
    results = np.full((len(scenarios), stride), math.nan)
    flat_times = np.concatenate(times) if times else np.zeros(1)
    cdriver.library(backend).trackslip_sim_batch(
        len(scenarios), width, doubles(runs), doubles(segments), doubles(flat_times), doubles(results))
    return [_outcome(s, len(plan), results[n])
            for n, (s, plan) in enumerate(zip(scenarios, plans, strict=True))]


def _outcome(s: Scenario, n_segments: int, result: np.ndarray) -> Outcome:
    status = int(result[RESULT.at("status")][0])
    if status != 0:
        return Outcome(cdriver.failure(status, float(result[RESULT.at("t_fail")][0]), s.sim),
                       math.nan, ())
    per = result[RESULT.size:].reshape(-1, SEGMENT_RESULT.size)[:n_segments]
    fields = [SEGMENT_RESULT.at(name).start for name in ("a_hat", "a_true", "max_e")]
    return Outcome(None, float(result[RESULT.at("peak_abs_tau")][0]),
                   tuple(tuple(float(v) for v in row[fields]) for row in per))
