"""Fixed-step RK4 over one slip segment, in Python (the casadi and python backends).

The same steps, stage times, noise use and recording rule as the C driver's
``trackslip_sim_chunk``, operation for operation, so that the backends agree to rounding.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from trackslip_gen.sim.errors import DivergenceError
from trackslip_gen.sim.loop import ClosedLoop
from trackslip_gen.sim.profile import Segment


def has_diverged(z: np.ndarray, bound: float) -> bool:
    """The divergence test of every integrator (the C driver's ``sim_diverged``): a state
    component is not finite or exceeds ``bound`` (``sim.state_bound``) in magnitude."""
    return not bool((np.abs(z) <= bound).all())


def diverged(t: float, bound: float) -> DivergenceError:
    """The error for a state that diverged at time t."""
    return DivergenceError(f"the closed loop diverged at t = {t:.6g} s (a state component is not "
                           f"finite or exceeds sim.state_bound = {bound:g}); try a smaller "
                           "sim.dt or milder gains")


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
            t = seg.t0 + k * h
            s0, s1, s2 = ((seg.slip(u), seg.slip_rate(u)) for u in (t, t + 0.5 * h, t + h))
            try:
                with np.errstate(over="ignore", invalid="ignore"):
                    k1 = f(*s0, nk, z)[0]
                    k2 = f(*s1, nk, z + 0.5 * h * k1)[0]
                    k3 = f(*s1, nk, z + 0.5 * h * k2)[0]
                    k4 = f(*s2, nk, z + h * k3)[0]
                    z[:] = z + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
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
