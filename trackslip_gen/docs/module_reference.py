"""The modules of the repository, each with the first paragraph of its docstring, read
from the sources (``ast``: nothing is imported), package by package: the layout as it is."""

from __future__ import annotations

import ast
from pathlib import Path

from trackslip_gen.docs.markdown import page, table

ROOTS = (Path("derive"), Path("trackslip_gen"))


def summary(path: Path) -> str:
    """The first paragraph of the module's docstring ("" without one)."""
    doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
    return doc.split("\n\n", 1)[0].replace("``", "`")


def packages(root: Path) -> dict[Path, list[Path]]:
    """{package folder: its modules}, sorted, the package's __init__ first."""
    found: dict[Path, list[Path]] = {}
    for path in sorted(root.rglob("*.py")):
        if "__pycache__" not in path.parts:
            found.setdefault(path.parent, []).append(path)
    return {folder: sorted(paths, key=lambda p: (p.name != "__init__.py", p.name))
            for folder, paths in sorted(found.items())}


def render() -> str:
    """docs/reference/modules.md."""
    blocks = ["Every Python module of `derive/` (the derivation, one module per section of the "
              "paper) and `trackslip_gen/` (everything after it), with the first paragraph of its "
              "docstring."]
    for root in ROOTS:
        for folder, paths in packages(root).items():
            rows = [(f"`{p.as_posix()}`", summary(p)) for p in paths]
            blocks += [f"## `{folder.as_posix()}/`", table(("module", "what it is"), rows)]
    return page("Modules", "the docstrings of derive/ and trackslip_gen/", *blocks)
