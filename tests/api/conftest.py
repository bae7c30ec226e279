"""Session fixtures: the generated controller API compiled for the host, both precisions."""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

import pytest

from trackslip_gen import layout

# Under --import-mode=importlib test modules cannot import a sibling module, so the
# ctypes binding is registered here, before any of them is collected.
_SPEC = importlib.util.spec_from_file_location("api_host", Path(__file__).with_name("api_host.py"))
api_host = importlib.util.module_from_spec(_SPEC)
sys.modules["api_host"] = api_host
_SPEC.loader.exec_module(api_host)

# one folder per pytest-xdist worker: each writes its translation units before compiling them
UNITS = layout.BUILD / "api" / os.environ.get("PYTEST_XDIST_WORKER", "main")


@pytest.fixture(scope="session", params=["float", "double"])
def api(request: pytest.FixtureRequest) -> api_host.Api:
    UNITS.mkdir(parents=True, exist_ok=True)
    return api_host.Api(request.param, UNITS)


@pytest.fixture(scope="session")
def api_float() -> api_host.Api:
    UNITS.mkdir(parents=True, exist_ok=True)
    return api_host.Api("float", UNITS)


@pytest.fixture(scope="session")
def api_double() -> api_host.Api:
    UNITS.mkdir(parents=True, exist_ok=True)
    return api_host.Api("double", UNITS)



@pytest.fixture(scope="session", params=["float", "double"])
def skid_api(request: pytest.FixtureRequest) -> api_host.Api:
    """The API with the skid filter's estimator API (skid_est/ of the C folder)."""
    UNITS.mkdir(parents=True, exist_ok=True)
    return api_host.Api(request.param, UNITS, estimator="skid")
