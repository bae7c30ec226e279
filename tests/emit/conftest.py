"""Session fixtures: the toys generated once (write_all), loaded and compiled."""

from __future__ import annotations

import importlib.util
import sys
import types
from pathlib import Path

import pytest

from trackslip_gen import emit, layout, native

# The toys live in emit_toys.py.  Under --import-mode=importlib test modules cannot
# import a sibling module, so it is registered here, before any of them is collected.
_SPEC = importlib.util.spec_from_file_location("emit_toys", Path(__file__).with_name("emit_toys.py"))
emit_toys = importlib.util.module_from_spec(_SPEC)
sys.modules["emit_toys"] = emit_toys
_SPEC.loader.exec_module(emit_toys)


@pytest.fixture(scope="session")
def generated(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """write_all output for the toys: {"c", "c_f32", "python"} -> folder."""
    outdir = tmp_path_factory.mktemp("generated")
    emit.write_all(emit_toys.functions(), emit_toys.TARGETS, outdir, emit_toys.BASENAME,
                   emit_toys.SOURCE, emit_toys.DOCS)
    return {t.folder: t.directory(outdir) for t in layout.CODE_TARGETS}


@pytest.fixture(scope="session")
def toys_module(generated: dict[str, Path]) -> types.ModuleType:
    return emit_toys.load_module(generated["python"] / f"{emit_toys.BASENAME}.py")


@pytest.fixture(scope="session")
def c_double(generated: dict[str, Path]) -> native.Library:
    return native.build(generated["c"] / f"{emit_toys.BASENAME}.c")


@pytest.fixture(scope="session")
def c_float(generated: dict[str, Path]) -> native.Library:
    return native.build(generated["c_f32"] / f"{emit_toys.BASENAME}.c")
