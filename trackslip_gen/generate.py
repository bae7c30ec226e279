"""``trackslip generate``: the derived model → CasADi → every emitter → generated/."""

from __future__ import annotations

from pathlib import Path

from trackslip_gen import api, emit, outputs
from trackslip_gen.cmake_package import render_cmake, render_zephyr
from trackslip_gen.derive.model import DerivedModel
from trackslip_gen.functions import ESTIMATOR_NAMES, PYTHON_NAMES, model_docs, model_functions
from trackslip_gen.layout import C_DOUBLE, C_FLOAT, CMAKE, ESTIMATOR_BASENAME, MODEL_BASENAME, PYTHON, ZEPHYR

SOURCE = "derived model (derive/model.py) via trackslip_gen.functions"


def targets(names: set[str]) -> dict[str, emit.Backend]:
    """The kernels' backend of each folder of the generated tree, for the functions
    ``names`` (their public Python names)."""
    return {
        C_DOUBLE.folder: emit.CConfig(C_DOUBLE.precision),
        C_FLOAT.folder: emit.CConfig(C_FLOAT.precision, sincos=True),
        PYTHON.folder: emit.PythonConfig({n: p for n, p in PYTHON_NAMES.items() if n in names}),
    }


def render_tree(model: DerivedModel | None = None) -> dict[str, dict[str, str]]:
    """Every generated file of the derived model (or of ``model``): ``c/``, ``c_f32/``
    (kernels and the controller API), ``python/``, ``cmake/`` (the C as a CMake package) and
    ``zephyr/`` (generated/ as a Zephyr module),
    folder → file → text."""
    functions, docs = model_functions(model), model_docs(model)
    groups = {MODEL_BASENAME: [n for n in functions if n not in ESTIMATOR_NAMES],
              ESTIMATOR_BASENAME: list(ESTIMATOR_NAMES)}
    tree: dict[str, dict[str, str]] = {}
    for basename, names in groups.items():
        rendered = emit.render_all([functions[n] for n in names], targets(set(names)), basename,
                                   SOURCE, {n: docs[n] for n in names})
        for folder, files in rendered.items():
            tree[folder] = {**tree.get(folder, {}), **files}
    for folder, files in api.render_api_tree(functions, MODEL_BASENAME).items():
        tree[folder] = {**tree[folder], **files}
    tree[CMAKE] = render_cmake()
    tree[ZEPHYR] = render_zephyr()
    return tree


def generate(root: Path) -> list[Path]:
    """Write `render_tree` under ``root`` (each folder replaced whole); return the files."""
    return outputs.write_tree(root, render_tree())
