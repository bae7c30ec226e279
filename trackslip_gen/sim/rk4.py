"""Fixed-step RK4 over one slip segment, in Python (the casadi and python backends).

The same steps, stage times, noise use and recording rule as the C driver's
``trackslip_sim_chunk``, operation for operation, so that the backends agree to rounding:
the step (`rk4_step`) is compiled from the text `tableau.increment` renders for the C
driver too.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from trackslip_gen.sim.errors import DivergenceError
from trackslip_gen.sim.loop import ClosedLoop
from trackslip_gen.sim.profile import Segment
from trackslip_gen.tableau import RK4, Tableau, increment, offset

Step = Callable[[ClosedLoop, Segment, float, float, "np.ndarray | None", np.ndarray], np.ndarray]


def step_source(tableau: Tableau) -> str:
    """``step(f, seg, t, h, noise, z) -> z1``: one step of ``tableau``, as Python text."""
    lines = ["def step(f, seg, t, h, noise, z):",
             "    k = [f(seg.slip(t), seg.slip_rate(t), noise, z)[0]]"]
    for s in range(1, tableau.stages):
        lines += [f"    u = t + {offset(tableau.c[s], 'h')}",
                  f"    k.append(f(seg.slip(u), seg.slip_rate(u), noise, "
                  f"z + {increment(tableau.a[s], 'h', lambda j: f'k[{j}]')})[0])"]
    lines.append(f"    return z + {increment(tableau.b, 'h', lambda j: f'k[{j}]')}")
    return "\n".join(lines) + "\n"


def _compile(tableau: Tableau) -> Step:
    namespace: dict = {}
    exec(compile(step_source(tableau), f"<{tableau.name} step>", "exec"), namespace)
    return namespace["step"]


rk4_step = _compile(RK4)


def has_diverged(z: np.ndarray, bound: float) -> bool:
    """The divergence test of every integrator (the C driver's ``sim_diverged``): a state
    component is not finite or exceeds ``bound`` (``sim.state_bound``) in magnitude."""
    return not bool((np.abs(z) <= bound).all())


def diverged(t: float, bound: float, remedy: str = "a smaller sim.dt or milder gains"
             ) -> DivergenceError:
    """The error for a state that diverged at time t."""
    return DivergenceError(f"the closed loop diverged at t = {t:.6g} s (a state component is not "
                           f"finite or exceeds sim.state_bound = {bound:g}); try {remedy}", t)


class PythonStepper:
    """RK4 with the closed loop f(i, noise, z) → (ż, e, τ) evaluated at every stage;
    ``clamp(z)`` (the loop's projection of the estimates, `Loop.clamp`) after every step."""

    def __init__(self, f: ClosedLoop, bound: float,
                 clamp: Callable[[np.ndarray], None] | None = None) -> None:
        self.f, self.bound, self.clamp = f, bound, clamp

    def sample(self, seg: Segment, h: float, k: int, noise: np.ndarray | None,
               z: np.ndarray) -> np.ndarray:
        """The recorded row (t, z, i, e, τ) at the k-th grid point of the segment."""
        t = seg.t0 + k * h
        slip = seg.slip(t)
        _, e, tau = self.f(slip, seg.slip_rate(t), noise, z)
        return np.concatenate(((t,), z, (slip,), e, tau))

    def chunk(self, seg: Segment, h: float, n: int, every: int, k_begin: int, k_end: int,
              noise: np.ndarray | None, z: np.ndarray, rows: np.ndarray) -> int:
        """Steps k_begin..k_end−1 of the segment's n; z advances in place, rows fill up
        after every ``every``-th step and the last; returns the number of rows."""
        f = self.f
        n_rows = 0
        for k in range(k_begin, k_end):
            nk = None if noise is None else noise[k - k_begin]
            try:
                with np.errstate(over="ignore", invalid="ignore"):
                    z[:] = rk4_step(f, seg, seg.t0 + k * h, h, nk, z)
                if self.clamp is not None:
                    self.clamp(z)
            except (ArithmeticError, ValueError) as error:  # Python's math on inf, or x/0
                if isinstance(error, ValueError) and "math domain error" not in str(error):
                    raise
                raise diverged(seg.t0 + (k + 1) * h, self.bound) from None
            if has_diverged(z, self.bound):
                raise diverged(seg.t0 + (k + 1) * h, self.bound)
            if (k + 1) % every == 0 or k + 1 == n:
                rows[n_rows] = self.sample(seg, h, k + 1, nk, z)
                n_rows += 1
        return n_rows
