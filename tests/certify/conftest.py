"""The certification tests need cppcheck (and, for the proofs, Frama-C): they skip when a
tool is missing, unless TRACKSLIP_REQUIRE_CERTIFY=1 (CI), which makes it a failure."""

from __future__ import annotations

import os
import shutil

import pytest


def require(tool: str) -> str:
    found = shutil.which(tool)
    if found is None:
        reason = f"{tool} not found on PATH"
        if os.environ.get("TRACKSLIP_REQUIRE_CERTIFY") == "1":
            pytest.fail(f"{reason} (TRACKSLIP_REQUIRE_CERTIFY=1)")
        pytest.skip(reason)
    return found


@pytest.fixture(scope="session")
def cppcheck() -> str:
    return require("cppcheck")


@pytest.fixture(scope="session")
def frama_c() -> str:
    return require("frama-c")
