"""``trackslip generate``: the derived model → CasADi → every emitter → generated/."""

from __future__ import annotations

from pathlib import Path

from trackslip_gen import api, emit
from trackslip_gen.functions import PYTHON_NAMES, model_functions

SOURCE = "derived model (derive/model.py) via trackslip_gen.functions"
BASENAME = "trackslip_model"


def generate(root: Path) -> list[Path]:
    """Write ``c/``, ``c_f32/`` (kernels and the controller API) and ``python/`` under
    ``root``; return the files written."""
    functions = model_functions()
    written = emit.write_all(list(functions.values()), PYTHON_NAMES, root, SOURCE, BASENAME,
                             float_sincos=True)
    return written + api.write_api(functions, root, BASENAME)
