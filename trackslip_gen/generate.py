"""``trackslip generate``: the derived model → CasADi → every emitter → generated/."""

from __future__ import annotations

from pathlib import Path

from trackslip_gen import api, emit, outputs
from trackslip_gen.derive.model import DerivedModel
from trackslip_gen.functions import PYTHON_NAMES, model_docs, model_functions
from trackslip_gen.layout import C_DOUBLE, C_FLOAT, MODEL_BASENAME, PYTHON

SOURCE = "derived model (derive/model.py) via trackslip_gen.functions"
# The kernels' backend of each folder of the generated tree.
TARGETS = {
    C_DOUBLE.folder: emit.CConfig(C_DOUBLE.precision),
    C_FLOAT.folder: emit.CConfig(C_FLOAT.precision, sincos=True),
    PYTHON.folder: emit.PythonConfig(PYTHON_NAMES),
}


def render_tree(model: DerivedModel | None = None) -> dict[str, dict[str, str]]:
    """Every generated file of the derived model (or of ``model``): ``c/``, ``c_f32/``
    (kernels and the controller API) and ``python/``, folder → file → text."""
    functions = model_functions(model)
    tree = emit.render_all(list(functions.values()), TARGETS, MODEL_BASENAME, SOURCE,
                           model_docs(model))
    for folder, files in api.render_api_tree(functions, MODEL_BASENAME).items():
        tree[folder] = {**tree[folder], **files}
    return tree


def generate(root: Path) -> list[Path]:
    """Write `render_tree` under ``root`` (each folder replaced whole); return the files."""
    return outputs.write_tree(root, render_tree())
