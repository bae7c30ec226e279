"""Shared fixtures: the derivation is computed once per test session."""

import pytest
from trackslip_gen.derive.paper import Derivation, derive_all


@pytest.fixture(scope="session")
def derivation() -> Derivation:
    return derive_all()
