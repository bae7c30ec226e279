"""The pipeline's layers, read from the source: no import cycle among the project's modules,
and nothing that `make derive` or `make generate` runs imports the simulation package.

The graph is of run-time imports (module level and inside functions); an import under
``if TYPE_CHECKING:`` names a type for annotations and is not followed. ``derive/`` is
installed as ``trackslip_gen.derive`` and read as such.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = {"trackslip_gen": ROOT / "trackslip_gen", "trackslip_gen.derive": ROOT / "derive"}
SKIPPED = ("generated", "templates")  # data folders installed inside the namespace
# what the derivation and the generation run, and the package they must not import
GENERATION = ("trackslip_gen.generate", "trackslip_gen.derive.paper")
SIMULATION = "trackslip_gen.sim"


def _modules() -> dict[str, Path]:
    found = {}
    for package, folder in PACKAGES.items():
        for path in folder.rglob("*.py"):
            parts = path.relative_to(folder).with_suffix("").parts
            if parts[0] in SKIPPED:
                continue
            if parts[-1] == "__init__":
                parts = parts[:-1]
            found[".".join((package, *parts))] = path
    return found


def _runtime_imports(tree: ast.Module) -> list[ast.Import | ast.ImportFrom]:
    """The import statements of ``tree`` outside ``if TYPE_CHECKING:`` blocks."""
    found, todo = [], list(ast.iter_child_nodes(tree))
    while todo:
        node = todo.pop()
        if isinstance(node, ast.If) and ast.unparse(node.test) in ("TYPE_CHECKING",
                                                                    "typing.TYPE_CHECKING"):
            todo.extend(node.orelse)
            continue
        if isinstance(node, ast.Import | ast.ImportFrom):
            found.append(node)
        todo.extend(ast.iter_child_nodes(node))
    return found


def _graph(modules: dict[str, Path]) -> dict[str, set[str]]:
    """Module → the project's modules it imports (``from p import m`` is an edge to the
    module p.m when there is one, else to p)."""
    def owner(name: str) -> str | None:
        while name and name not in modules:
            name = name.rpartition(".")[0]
        return name or None

    graph = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        targets = []
        for node in _runtime_imports(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                targets += [alias.name for alias in node.names]
                continue
            base = node.module or ""
            if node.level:
                parent = package.split(".")[:len(package.split(".")) - node.level + 1]
                base = ".".join([*parent, base] if base else parent)
            targets += [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base
                        for a in node.names]
        graph[name] = {m for m in map(owner, targets) if m is not None and m != name}
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while not component or component[-1] != v:
                component.append(stack.pop())
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def _reached(graph: dict[str, set[str]], start: str) -> dict[str, str]:
    """Every module ``start`` imports, directly or not, with the module that imports it."""
    via, todo = {start: start}, [start]
    while todo:
        v = todo.pop()
        for w in sorted(graph[v] - via.keys()):
            via[w] = v
            todo.append(w)
    return via


def test_the_import_graph_has_no_cycle():
    assert _cycles(_graph(_modules())) == []


def test_the_derivation_and_the_generation_import_no_simulation():
    graph = _graph(_modules())
    for start in GENERATION:
        via = _reached(graph, start)
        leaks = sorted(f"{via[m]} imports {m}" for m in via if m.startswith(SIMULATION))
        assert leaks == [], f"{start} reaches the simulation: {leaks}"


def test_the_checker_sees_a_cycle_and_a_leak():
    """The two checks on a graph with a planted cycle and a planted import of sim."""
    modules = _modules()
    graph = _graph(modules)
    assert "trackslip_gen.sim.cdriver" in graph["trackslip_gen.sim.batch"]
    graph["trackslip_gen.sim.cdriver"].add("trackslip_gen.sim.batch")
    assert ["trackslip_gen.sim.batch", "trackslip_gen.sim.cdriver"] in _cycles(graph)
    graph["trackslip_gen.wiring"].add("trackslip_gen.sim.loop")
    assert "trackslip_gen.sim.loop" in _reached(graph, "trackslip_gen.generate")


def test_imports_under_type_checking_and_in_functions():
    tree = ast.parse("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import a\n"
                     "else:\n    import b\ndef f():\n    import c\n")
    assert sorted(map(ast.unparse, _runtime_imports(tree))) == [
        "from typing import TYPE_CHECKING", "import b", "import c"]
