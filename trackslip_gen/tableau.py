"""The Runge–Kutta tableaux of every integrator, as exact fractions, and their rendering.

`RK4`, the classical fourth-order method, is the one fixed-step integrator: the Python
stepper (`rk4.PythonStepper`) and the controller API's ``trackslip_ref_step`` are rendered
from it with `increment`, whose text is both C and Python; the C driver's
``trackslip_sim_chunk`` and the sampled loop's plant step (host and firmware) take it as C
tables of `over_common_denominator` (trackslip_gen.sim.cdriver.fixed_context), summed in
the order `increment` writes. `DOPRI5` is the Dormand–Prince 5(4) pair with its quartic
continuous extension (Hairer, Nørsett & Wanner, Solving ODEs I, Table II.5.2 for ``c``,
``a``, ``b``, ``e``; Shampine (1986) for the dense output ``p``, the values of scipy's
``RK45``), the C driver's adaptive integrator (its tables rendered in
templates/sim/driver.c.j2, its stages and step control in templates/sim/runtime/dopri5.c).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction

F = Fraction


@dataclass(frozen=True)
class Tableau:
    """An explicit Runge–Kutta method: stage s is k_s = f(t + c_s h, y + h Σ_j a_sj k_j),
    the step's result y₁ = y + h Σ b_j k_j.

    An embedded pair (``e`` not empty) is first-same-as-last: its last stage's argument
    is y₁ (``a[-1]`` is ``b``), so its k is the next step's first; ``e`` gives the error
    estimate h Σ e_j k_j over all stages, controlled as of order ``error_order``;
    ``p[j][m]`` the dense output y(t + θh) = y + h Σ_j k_j Σ_m p_jm θ^(m+1).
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



RK4 = Tableau(
    name="rk4",
    title="classical Runge-Kutta",
    c=(F(0), F(1, 2), F(1, 2), F(1)),
    a=((), (F(1, 2),), (F(0), F(1, 2)), (F(0), F(0), F(1))),
    b=(F(1, 6), F(1, 3), F(1, 3), F(1, 6)),
    e=(),
    p=(),
    error_order=0,
)


def previous_stage_steps(tableau: Tableau) -> tuple[F, ...]:
    """The c_s of a method whose stage s steps from y along k_(s−1) alone, by c_s h (RK4):
    what a loop over the stages computes as y + (c_s h)·k_(s−1). Raises ValueError for
    any other tableau."""
    for s in range(1, tableau.stages):
        if any(a for a in tableau.a[s][:-1]) or tableau.a[s][-1] != tableau.c[s]:
            raise ValueError(f"{tableau.name}: stage {s} does not step along the previous "
                             "stage's k alone")
    return tableau.c


def _number(value: int) -> str:
    return f"{value}.0"


def over_common_denominator(weights: tuple[F, ...]) -> tuple[tuple[int, ...], int]:
    """The weights as integer numerators over their least common denominator."""
    denominator = math.lcm(*(w.denominator for w in weights))
    return tuple(int(w * denominator) for w in weights), denominator


def increment(weights: tuple[F, ...], h: str, term: Callable[[int], str],
              number: Callable[[int], str] = _number) -> str:
    """h Σ_j w_j k_j as text that is both C and Python: ``(h / D) * ((n_0 * k_0) + …)`` over
    the weights' common denominator D (``h * …`` when D = 1), unit factors and zero terms
    left out, every product parenthesised (MISRA C:2012 rule 12.1; the same evaluation);
    ``term(j)`` names k_j and ``number(n)`` writes an integer as a literal (of
    the working precision: ``6.0`` or ``6.0F``). For RK4 this is exactly the textbook
    h/6·(k1 + 2k2 + 2k3 + k4), and a halving h/2 is exact."""
    numerators, denominator = over_common_denominator(weights)
    parts = [term(j) if n == 1 else f"({number(n)} * {term(j)})"
             for j, n in enumerate(numerators) if n]
    total = parts[0] if len(parts) == 1 else f"({' + '.join(parts)})"
    scale = h if denominator == 1 else f"({h} / {number(denominator)})"
    return f"{scale} * {total}"


def offset(c: F, h: str, number: Callable[[int], str] = _number) -> str:
    """c·h as text (both C and Python): ``h``, ``h / 2.0``, ``h * 3.0 / 4.0``."""
    scaled = h if c.numerator == 1 else f"{h} * {number(c.numerator)}"
    return scaled if c.denominator == 1 else f"{scaled} / {number(c.denominator)}"
