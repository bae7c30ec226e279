"""``trackslip generate``: the derived model → CasADi → every emitter → generated/."""

from __future__ import annotations

from pathlib import Path

from trackslip_gen import emit
from trackslip_gen.functions import PYTHON_NAMES, model_functions

SOURCE = "derived model (derive/model.py) via trackslip_gen.functions"
BASENAME = "trackslip_model"


def generate(root: Path) -> list[Path]:
    """Write ``c/``, ``c_f32/`` and ``python/`` under ``root``; return the files written."""
    functions = list(model_functions().values())
    return emit.write_all(functions, PYTHON_NAMES, root, SOURCE, BASENAME)
