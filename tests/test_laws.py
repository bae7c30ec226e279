"""The one table of control laws (trackslip_gen.laws) names functions the model generates,
and the scenario schema, the simulation and the MCU API all read their laws from it."""

from __future__ import annotations

import typing

import pytest

from trackslip_gen import api_spec, laws
from trackslip_gen.functions import PYTHON_NAMES
from trackslip_gen.sim import config, loop


@pytest.mark.parametrize("law", laws.LAWS, ids=lambda law: law.name)
def test_each_law_names_a_generated_controller_and_closed_loop(law):
    """A closed loop, unless the law runs only through the MCU API (the sampled loop)."""
    assert law.kernel in PYTHON_NAMES
    assert law.closed_loop in PYTHON_NAMES if law.closed_loop else law in api_spec.LAWS


def test_the_api_laws_are_numbered_from_zero_in_the_tables_order_each_with_a_budget():
    assert [law.value for law in api_spec.LAWS] == list(range(len(api_spec.LAWS)))
    assert all(law.step_budget for law in api_spec.LAWS)
    assert all(law.step_budget is None for law in laws.LAWS if law.value is None)


def test_the_scenario_schema_and_the_simulation_take_the_tables_laws():
    (choices,) = [typing.get_args(hint) for name, hint in
                  typing.get_type_hints(config.Controller).items() if name == "law"]
    assert choices == laws.NAMES
    assert loop.LAWS == laws.CONTINUOUS == tuple(law.name for law in laws.LAWS if law.closed_loop)
    assert set(loop.CLOSED_LOOPS.values()) == {law.closed_loop for law in laws.LAWS} - {None}


def test_a_law_without_a_closed_loop_is_sampled_and_refused_continuous():
    """controller.law = skid: config.load samples it at sim.dt; a scenario built with
    controller.period = 0 is refused with the reason, not run without its loop."""
    import dataclasses

    s = config.load("paper-linear", ["controller.law=skid"])
    assert s.controller.period == s.sim.dt
    continuous = dataclasses.replace(s, controller=dataclasses.replace(s.controller, period=0.0))
    with pytest.raises(config.ConfigError, match="skid runs only through the MCU controller API"):
        config.validate(continuous)
