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
    assert {law.kernel, law.closed_loop} <= PYTHON_NAMES.keys()


def test_the_api_laws_are_numbered_from_zero_in_the_tables_order_each_with_a_budget():
    assert [law.value for law in api_spec.LAWS] == list(range(len(api_spec.LAWS)))
    assert all(law.step_budget for law in api_spec.LAWS)
    assert all(law.step_budget is None for law in laws.LAWS if law.value is None)


def test_the_scenario_schema_and_the_simulation_take_the_tables_laws():
    (choices,) = [typing.get_args(hint) for name, hint in
                  typing.get_type_hints(config.Controller).items() if name == "law"]
    assert choices == laws.NAMES == loop.LAWS
    assert set(loop.CLOSED_LOOPS.values()) == {law.closed_loop for law in laws.LAWS}
