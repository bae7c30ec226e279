"""The tolerance-controlled reference: CasADi's CVODES on the same closed loop.

The closed loop's CasADi Function (`loop.casadi_function`) applied to symbols gives ż as
one SX expression; CVODES integrates
it at ``sim.rtol``/``sim.atol``, restarted at every slip switch, and returns the state on
the same sample times as RK4 (so rows compare one to one).
"""

from __future__ import annotations

import time
from collections.abc import Callable

import casadi as ca
import numpy as np

from trackslip_gen.sim import profile
from trackslip_gen.sim.config import Scenario
from trackslip_gen.sim.errors import DivergenceError
from trackslip_gen.sim.loop import NO_NOISE, NZ, Loop, casadi_function, initial_state
from trackslip_gen.sim.profile import Segment
from trackslip_gen.sim.rk4 import diverged, has_diverged


def integrate(s: Scenario, segments: list[Segment], progress: Callable[[int, int], None] | None
              ) -> tuple[np.ndarray, list[slice], int, int, float]:
    """(rows, rows of each segment, CVODES steps, its error test failures, wall time) like
    RK4 in `run.simulate`."""
    loop = Loop.of(s)
    closed_loop, constants = casadi_function(loop), loop.arguments()
    t, z = ca.SX.sym("t"), ca.SX.sym("z", NZ)
    state = initial_state(s)
    blocks, segment_rows, steps, rejected, wall, count = [], [], 0, 0, 0.0, 0
    # CVODES counts max_num_steps between two outputs, not per segment (a looser bound), and
    # keeps its own least step (sim.min_step is DOPRI5's)
    options = {"abstol": s.sim.atol, "reltol": s.sim.rtol, "max_num_steps": s.sim.max_steps}
    for n_seg, seg in enumerate(segments):
        slip = seg.slip(t, ca.sin)
        dz, e, tau = closed_loop(z, slip, seg.slip_rate(t, ca.cos), NO_NOISE, *constants)
        outputs = ca.Function("outputs", [t, z], [slip, e, tau])
        times = profile.sample_times(seg, s.sim.dt, s.sim.output_dt).tolist()
        integrator = ca.integrator("closed_loop", "cvodes", {"t": t, "x": z, "ode": dz},
                                   seg.t0, times, options)
        first = count
        if n_seg == 0:
            blocks.append(_rows(outputs, [seg.t0], state[:, None]))
            count = 1
        start = time.perf_counter()
        try:
            xf = np.array(integrator(x0=state)["xf"])
        except RuntimeError as error:
            raise DivergenceError(f"CVODES failed between t = {seg.t0:g} s and {seg.t1:g} s: "
                                  f"{str(error).splitlines()[-1]}", seg.t0) from None
        wall += time.perf_counter() - start
        stats = integrator.stats()
        steps, rejected = steps + int(stats["nsteps"]), rejected + int(stats["netfails"])
        bad = [has_diverged(column, s.sim.state_bound) for column in xf.T]
        if any(bad):
            raise diverged(times[bad.index(True)], s.sim.state_bound)
        blocks.append(_rows(outputs, times, xf))
        count += len(times)
        segment_rows.append(slice(first, count))
        state = xf[:, -1]
        if progress is not None:
            progress(n_seg + 1, len(segments))
    return np.vstack(blocks), segment_rows, steps, rejected, wall


def _rows(outputs: ca.Function, times: list[float], states: np.ndarray) -> np.ndarray:
    """Rows (t, z, i, e, τ) for states (columns) at times."""
    slip, e, tau = (np.array(o) for o in outputs.map(len(times))(np.array(times)[None, :], states))
    return np.vstack([np.array(times)[None, :], states, slip, e, tau]).T
