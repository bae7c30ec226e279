"""The Dormand–Prince 5(4) pair with its quartic continuous extension, as exact fractions.

Hairer, Nørsett & Wanner, Solving ODEs I, Table II.5.2 (``c``, ``a``, ``b``, ``e``), and
Shampine (1986) for the dense output ``p`` (the values of scipy's ``RK45``). The one table
the C driver's adaptive integrator is rendered from (templates/sim/driver.c.j2).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

F = Fraction


@dataclass(frozen=True)
class Tableau:
    """An explicit embedded Runge–Kutta pair whose last stage is first-same-as-last.

    Stage s is k_s = f(t + c_s h, y + h Σ_j a_sj k_j); the last stage's argument is the
    step's result y₁ = y + h Σ b_j k_j (``a[-1]`` is ``b``), so its k is the next step's
    first. ``e`` gives the error estimate h Σ e_j k_j over all stages, controlled as of
    order ``error_order``; ``p[j][m]`` the dense output y(t + θh) = y + h Σ_j k_j Σ_m
    p_jm θ^(m+1).
    """

    name: str
    title: str
    c: tuple[F, ...]
    a: tuple[tuple[F, ...], ...]
    b: tuple[F, ...]
    e: tuple[F, ...]
    p: tuple[tuple[F, ...], ...]
    error_order: int

    @property
    def stages(self) -> int:
        """The number of stages, the first-same-as-last one included."""
        return len(self.c)


DOPRI5 = Tableau(
    name="dopri5",
    title="Dormand-Prince 5(4)",
    c=(F(0), F(1, 5), F(3, 10), F(4, 5), F(8, 9), F(1), F(1)),
    a=((),
       (F(1, 5),),
       (F(3, 40), F(9, 40)),
       (F(44, 45), F(-56, 15), F(32, 9)),
       (F(19372, 6561), F(-25360, 2187), F(64448, 6561), F(-212, 729)),
       (F(9017, 3168), F(-355, 33), F(46732, 5247), F(49, 176), F(-5103, 18656)),
       (F(35, 384), F(0), F(500, 1113), F(125, 192), F(-2187, 6784), F(11, 84))),
    b=(F(35, 384), F(0), F(500, 1113), F(125, 192), F(-2187, 6784), F(11, 84), F(0)),
    e=(F(-71, 57600), F(0), F(71, 16695), F(-71, 1920), F(17253, 339200), F(-22, 525), F(1, 40)),
    p=((F(1), F(-8048581381, 2820520608), F(8663915743, 2820520608), F(-12715105075, 11282082432)),
       (F(0), F(0), F(0), F(0)),
       (F(0), F(131558114200, 32700410799), F(-68118460800, 10900136933),
        F(87487479700, 32700410799)),
       (F(0), F(-1754552775, 470086768), F(14199869525, 1410260304), F(-10690763975, 1880347072)),
       (F(0), F(127303824393, 49829197408), F(-318862633887, 49829197408),
        F(701980252875, 199316789632)),
       (F(0), F(-282668133, 205662961), F(2019193451, 616988883), F(-1453857185, 822651844)),
       (F(0), F(40617522, 29380423), F(-110615467, 29380423), F(69997945, 29380423))),
    error_order=4,
)

