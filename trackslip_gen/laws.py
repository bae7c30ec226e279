"""The control laws, one table (`LAWS`): the name a scenario selects (``controller.law``),
each law's generated controller and closed loop (derive/model.py, trackslip_gen.functions),
and for the laws the MCU controller API offers (`API_LAWS`) the value of its
``TRACKSLIP_LAW_`` macro and its budgets on a Cortex-M4F (``make mcu``): of one step and
of one call of its kernel.

Plain data (no CasADi): the simulation (its closed loops, by their place in `CONTINUOUS`,
which is the C driver's law code), the scenario schema, the API's renderers and the firmware rigs
read it.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Law:
    """A control law: its ``controller.law`` name, its two generated functions and, when
    the MCU API offers it, its TRACKSLIP_LAW_ value and the M4F budgets of one step and of
    one kernel call."""

    name: str
    kernel: str  # the controller: torque, the estimates' rates, the tracking error
    closed_loop: str | None  # plant, reference, measurement and this controller: ż; None:
    # the law runs only through the MCU API (the sampled loop, controller.period > 0)
    summary: str
    value: int | None = None  # TRACKSLIP_LAW_<NAME>; None: not in the MCU API
    step_budget: int | None = None  # instructions per trackslip_ctl_step (max), Cortex-M4F
    kernel_budget: tuple[str, int] | None = None  # instructions per kernel call: (the
    # statistic over the calls, "max" or "median"; its limit), Cortex-M4F
    a_min_floor: float = 1.0  # the least controller.a_min (limits->a_min) the law accepts
    defaults: tuple[tuple[str, float], ...] = ()  # controller.<key> values of this law that
    # replace the schema's defaults where a scenario sets none

    @property
    def macro(self) -> str:
        return f"TRACKSLIP_LAW_{self.name.upper()}"

    @property
    def brakes(self) -> bool:
        """Whether it accepts a_min below 1 (a track that brakes, i < 0): its floor is then
        checked and documented apart from the others' 1."""
        return self.a_min_floor != 1


LAWS = (
    Law("derived", "trackslip_controller", "trackslip_closed_loop",
        "the paper's design (9) with the update law solved for in its section 3.2",
        value=0, step_budget=400, kernel_budget=("max", 290)),
    Law("paper", "trackslip_controller_paper", "trackslip_closed_loop_paper",
        "the paper's design with its update law (23) as printed"),
    Law("corrected", "trackslip_controller_corrected", "trackslip_closed_loop_corrected",
        "the corrected design of derive/correction.py, proved (recommended)",
        value=1, step_budget=480, kernel_budget=("median", 350)),
    Law("skid", "trackslip_controller_skid", None,
        "trackslip-gen's skid-steering design of derive/skid_control.py (not in the paper): a "
        "slip estimate per track and 12 lumped dynamic parameters, tracking the point at the "
        "offset d", value=2, step_budget=650, kernel_budget=("max", 500),
        # A skid-steered turn drags the inner track forward faster than its belt runs (i < 0,
        # a < 1; the engine's inner track reads a ≈ 0.7 on the plant study's circle): a ≥ 0.5
        # is i ≥ −1, a ground speed at most twice the belt's. a ≤ 2 (i ≤ 0.5): beyond it a
        # track spins, and an estimate that follows it commands faster wheels, spinning it
        # more (with a_max = 10, the generated kernels looped in Python on the MuJoCo robot
        # tipped it over from the plant study's paper pose). γ_p = 0.1: at 1 the lumped
        # parameters drifted in that loop under the skid EKF's η.
        a_min_floor=0.5, defaults=(("a_min", 0.5), ("a_max", 2.0), ("gamma_p", 0.1))),
)
NAMES = tuple(law.name for law in LAWS)
CONTINUOUS = tuple(law.name for law in LAWS if law.closed_loop)  # with a generated closed loop
BY_NAME = {law.name: law for law in LAWS}
API_LAWS = tuple(law for law in LAWS if law.value is not None)  # in TRACKSLIP_LAW_ order
