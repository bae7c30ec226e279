"""The make targets, read from the Makefile: each target of its ``.PHONY`` line with the
comment above its rule and the commands it runs."""

from __future__ import annotations

import re
from pathlib import Path

from trackslip_gen.docs.markdown import page, table

MAKEFILE = Path("Makefile")


def targets(text: str) -> list[tuple[str, str, list[str]]]:
    """(target, comment, commands) of every phony target, in the .PHONY line's order."""
    phony = re.search(r"^\.PHONY:(.*)$", text, re.MULTILINE)[1].split()
    lines = text.splitlines()
    rules = {}
    for n, line in enumerate(lines):
        rule = re.match(r"^([\w.-]+):", line)
        if rule and rule[1] in phony:
            comment = []
            for above in reversed(lines[:n]):
                if not above.startswith("#"):
                    break
                comment.insert(0, above.lstrip("# "))
            commands = [c.strip() for c in _recipe(lines[n + 1:])]
            rules[rule[1]] = (" ".join(comment), commands, line.split(":", 1)[1].split())
    return [(name, rules[name][0], rules[name][1] or [f"make {' '.join(rules[name][2])}"])
            for name in phony if name in rules]


def _recipe(lines: list[str]) -> list[str]:
    recipe = []
    for line in lines:
        if not line.startswith("\t"):
            break
        recipe.append(line)
    return recipe


def render(makefile: Path = MAKEFILE) -> str:
    """docs/reference/make-targets.md."""
    rows = [(f"`make {name}`", comment, "<br>".join(f"`{c}`" for c in commands))
            for name, comment, commands in targets(makefile.read_text(encoding="utf-8"))]
    return page("make targets", "the Makefile",
                "Every target bootstraps the virtual environment in `.venv/` when it is missing "
                "(`$(BIN)` is `.venv/bin`). A target without commands runs the targets it depends on.",
                table(("target", "what for (the Makefile's comment)", "runs"), rows))
