"""The contract table: where each input of the generated controllers and closed loops
comes from, in the controller API and in the simulation harness.

The kernels' inputs, their order and their sizes are the derived model's
(derive/model.py, derive/closed_loop.py); this table only says, by input name, what
each caller hands over:

- ``api``: the pointer ``trackslip_ctl_step`` passes a controller (templates/api/), or
  None for an input the API does not have;
- ``scenario``: the values the harness passes a closed loop, from the scenario, or None
  for an input the closed loop gets from its state or its driver (`DRIVEN`).

A closed-loop input that is neither driven nor in the table, or a controller input
without an ``api`` entry, is an error naming the input (`scenario_values`,
`api_expression`): adding an input to the model means adding its row here, and nothing
else.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from trackslip_gen.sim.config import Scenario

# The inputs every closed loop takes first, in this order, which the integrator supplies at
# each stage, with their meanings.
DRIVEN = {
    "z": "the closed loop's state at the stage",
    "i": "the slip at the stage's time",
    "di": "its rate di/dt",
    "noise": "the measurement noise sample of the period",
}


@dataclass(frozen=True)
class Source:
    """Where one input comes from (the module docstring)."""

    name: str
    meaning: str
    api: str | None = None
    scenario: Callable[[Scenario], Sequence[float]] | None = None


def _gains(s: Scenario) -> tuple[float, ...]:
    c = s.controller
    return (*c.k, c.gamma, c.gamma2, c.gamma_p, c.kappa)


def _bounds(s: Scenario) -> tuple[float, ...]:
    c = s.controller
    return (c.a_min, c.a_max, 1 / c.a_max, 1 / c.a_min)


TABLE = (
    Source("q", "pose (X, Y, psi)", api="q"),
    Source("xi", "wheel speeds (omega_L, omega_R)", api="xi"),
    Source("eta", "body velocity (v, omega)", api="eta"),
    Source("qr", "reference pose", api="ref->qr"),
    Source("eta_r", "reference velocity (v_r, omega_r)", api="ref->eta_r",
           scenario=lambda s: (s.reference.v_r, s.reference.omega_r)),
    Source("deta_r", "its rate (constant references: 0)", api="ref->deta_r",
           scenario=lambda s: (0.0, 0.0)),
    Source("a_hat", "estimate of a = 1/(1 - i)", api="&ctl->a_hat"),
    Source("theta_hat", "estimate of 1 - i (corrected design)", api="&ctl->theta_hat"),
    Source("gains", "(k1, k2, k3, k4, gamma, gamma2, gamma_p, kappa): a closed loop takes the first n; "
           "the API keeps the law's own (api_spec.used)", api="ctl->gains", scenario=_gains),
    Source("p", "robot parameters (b, r, m, I) and the skid law's tracked point d: as gains",
           api="ctl->p",
           scenario=lambda s: (s.robot.b, s.robot.r, s.robot.m, s.robot.I, s.controller.d)),
    Source("a_hat_lr", "estimates of a_L, a_R, one per track (skid law)", api="ctl->a_hat_lr"),
    Source("p_hat", "estimates of the 12 lumped parameters (skid law)", api="ctl->p_hat"),
    Source("p_plant", "the true robot's parameters (b, r, m, I): the plant and its sensor",
           scenario=lambda s: (s.plant.b, s.plant.r, s.plant.m, s.plant.I)),
    Source("tau_max", "torque saturation, N m (0: none)", scenario=lambda s: (s.controller.tau_max,)),
    Source("odometry", "1: eta from wheel odometry, 0: measured at the true slip",
           scenario=lambda s: (float(s.measurement.velocity == "wheel-odometry"),)),
    Source("bounds", "(a_min, a_max, 1/a_max, 1/a_min) of a_hat and theta_hat",
           scenario=_bounds),
)
SOURCES = {source.name: source for source in TABLE}


def api_expression(kernel: str, name: str) -> str:
    """The pointer the controller API passes the input ``name`` of ``kernel``."""
    source = SOURCES.get(name)
    if source is None or source.api is None:
        raise ValueError(f"input {name} of {kernel} has no controller API source in the "
                         "contract table (trackslip_gen/contract.py)")
    return source.api


def scenario_values(s: Scenario, kernel: str, ports: Sequence[tuple[str, int]]
                    ) -> list[tuple[str, list[float]]]:
    """The values of the closed loop ``kernel``'s inputs after `DRIVEN`, in the kernel's
    order: (name, values) for each of its ``ports`` (name, size)."""
    values = []
    for name, size in ports:
        if name in DRIVEN:
            continue
        source = SOURCES.get(name)
        if source is None or source.scenario is None:
            raise ValueError(f"input {name} of {kernel} has no scenario source in the "
                             "contract table (trackslip_gen/contract.py)")
        given = [float(v) for v in source.scenario(s)]
        if len(given) < size:
            raise ValueError(f"input {name} of {kernel} takes {size} values, the contract "
                             f"table gives {len(given)}")
        values.append((name, given[:size]))
    return values
