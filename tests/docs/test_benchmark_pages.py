"""Every number on a benchmark page comes from its JSON: each numeric token of the page
(the benchmark's quoted docstring aside) is the formatting of a number of the JSON, a
number written in one of its strings, or a count of its entries; and a figure typed into
a page is caught."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from trackslip_gen.docs import bench_pages
from trackslip_gen.report import plant_study

ROOT = Path(__file__).resolve().parents[2]
NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:e[+-]?\d+)?(?![\w.])")
FORMATS = ("g", ".1e", ".2e", ".3e", ".1g", ".2g", ".3g", ".4g", ".6g", ".0f", ".1f", ".2f", ".3f", ".4f")
PAGES = [(ROOT / "docs" / "benchmarks" / b.page, ROOT / bench_pages.DATA / b.json)
         for b in bench_pages.BENCHMARKS if (ROOT / bench_pages.DATA / b.json).is_file()]
PAGES.append((ROOT / plant_study.DOCS / "README.md", ROOT / plant_study.DOCS / plant_study.JSON_FILE))


def _allowed(node: object, out: set[str]) -> set[str]:
    """Every text the JSON's numbers print as (also as percentages, the form of a ratio
    on a page), the numbers in its strings, and the sizes and true-counts of its lists and
    of their groups of rows."""
    if isinstance(node, bool):
        return out
    if isinstance(node, int | float):
        for value in (node, 100 * node):
            out.update(format(value, f) for f in FORMATS)
            if float(value).is_integer():
                out.add(str(int(value)))
    elif isinstance(node, str):
        out.update(NUMBER.findall(node))
    elif isinstance(node, dict):
        for key, value in node.items():
            out.update(NUMBER.findall(key))
            _allowed(value, out)
    elif isinstance(node, list):
        out.add(str(len(node)))
        for value in node:
            _allowed(value, out)
        rows = [v for v in node if isinstance(v, dict)]
        keys = {k for r in rows for k, v in r.items() if isinstance(v, bool)}
        for group in _groups(rows):
            members = [r for r in rows if group(r)]
            out.add(str(len(members)))
            out.update(str(sum(bool(r.get(k)) for r in members)) for k in keys)
    return out


def _groups(rows: list[dict]):
    """Every row, and the rows of each value of each string field (the pages count per
    robot, per start, …), and of each pair of such values."""
    fields = sorted({k for r in rows for k, v in r.items() if isinstance(v, str)})
    values = [(k, v) for k in fields for v in sorted({r.get(k) for r in rows}, key=str)]
    yield lambda r: True
    for k, v in values:
        yield lambda r, k=k, v=v: r.get(k) == v
    for n, (k1, v1) in enumerate(values):
        for k2, v2 in values[n + 1:]:
            yield lambda r, k1=k1, v1=v1, k2=k2, v2=v2: r.get(k1) == v1 and r.get(k2) == v2


def untraced(page: str, data: dict) -> list[str]:
    """The numbers of ``page`` (its quoted docstring aside) that its JSON does not give."""
    body = page.split('??? note "How it is measured', 1)[0]
    allowed = _allowed(data, set())
    return [token for token in NUMBER.findall(body) if token not in allowed]


@pytest.mark.parametrize(("page", "source"), PAGES, ids=[p.parent.name + "/" + p.name for p, _ in PAGES])
def test_every_number_on_the_page_comes_from_its_json(page, source):
    data = json.loads(source.read_text(encoding="utf-8"))
    assert untraced(page.read_text(encoding="utf-8"), data) == []


def test_a_typed_figure_is_caught():
    page, source = PAGES[0]
    text, data = page.read_text(encoding="utf-8"), json.loads(source.read_text(encoding="utf-8"))
    assert untraced(text.replace("\n\n", "\n\nAbout 123.457 ns on a good day.\n\n", 1), data) == ["123.457"]
