"""Shared fixtures: the derivation is computed once per test session.

Tests under tests/mcu, tests/certify and tests/cmake are marked ``mcu``, ``certify`` and
``cmake`` here (they need the cross toolchain and QEMU, cppcheck and Frama-C, CMake), so
that ``make check`` can leave them to ``make test``.
"""

from pathlib import Path

import pytest
from trackslip_gen.derive.paper import Derivation, derive_all

TOOL_FOLDERS = ("mcu", "certify", "cmake")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    tests = Path(__file__).parent
    for item in items:
        folder = Path(item.path).relative_to(tests).parts[0]
        if folder in TOOL_FOLDERS:
            item.add_marker(folder)


@pytest.fixture(scope="session")
def derivation() -> Derivation:
    return derive_all()
