"""MISRA C:2012 on the generated C: no Mandatory or Required finding, every Advisory one
deviated with its reason, the committed page fresh, and a template change that adds a
finding fails."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import jinja2
import pytest

from trackslip_gen import api, layout, templating
from trackslip_gen.certify import misra
from trackslip_gen.certify.misra_rules import ADVISORY, CATEGORIES, MANDATORY, REQUIRED
from trackslip_gen.functions import model_functions

# its module fixtures are expensive: the module runs on one pytest-xdist worker
pytestmark = pytest.mark.xdist_group("misra")


@pytest.fixture(scope="module")
def report(cppcheck: str) -> dict:
    """The whole tree's check: about two CPU-minutes (cppcheck's value flow over the model
    kernels in each of their configurations), so its tests are slow (make ci)."""
    return misra.check_tree(layout.GENERATED)


@pytest.mark.slow
def test_no_mandatory_or_required_finding_and_every_advisory_one_deviated(report):
    assert report["problems"] == []
    assert {r["status"] for r in report["rules"]} <= {"compliant", "deviation", "not checked"}
    for finding in report["findings"]:
        assert CATEGORIES[finding["rule"]] == ADVISORY, finding


@pytest.mark.slow
def test_every_deviation_is_still_needed(report):
    deviated = {r["rule"]: r["findings"] for r in report["rules"] if r["status"] == "deviation"}
    assert set(deviated) == set(misra.load_deviations())
    assert all(count > 0 for count in deviated.values()), deviated


def test_every_generated_c_file_is_checked():
    """Every .c of each C folder, its filters' subfolders' (skid_est/) too, is among the
    sources of some check."""
    checked = {p for folder in misra.FOLDERS for p in misra.sources(layout.GENERATED / folder)}
    for target in (layout.C_DOUBLE, layout.C_FLOAT):
        folder = layout.GENERATED / target.folder
        units = set(folder.rglob("*.c"))
        assert any(p.parent != folder for p in units)  # a filter's subfolder
        assert units <= checked and folder / "trackslip_kernel_calls.h" in checked


@pytest.mark.slow
def test_committed_page_and_json_are_fresh(report):
    """`make misra` after a change of the generated C; the page comes from this JSON."""
    committed = json.loads((layout.GENERATED / layout.MISRA / layout.MISRA_JSON_FILE).read_text())
    committed.pop("written_by")
    assert committed == report, "generated/misra/ is stale; run `make misra`"
    page = (layout.GENERATED / layout.MISRA / layout.MISRA_PAGE_FILE).read_text()
    assert page == templating.render("report/misra.md.j2", **report)


def _mutated_controller(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, old: str,
                        new: str) -> Path:
    """generated/c_f32 with trackslip_controller.c written out from a changed source."""
    templates = tmp_path / "templates"
    shutil.copytree(layout.TEMPLATES, templates)
    source = templates / "api" / "trackslip_controller.c"
    text = source.read_text()
    assert old in text
    source.write_text(text.replace(old, new, 1))
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(templates),
                             undefined=jinja2.StrictUndefined, trim_blocks=True,
                             lstrip_blocks=True, keep_trailing_newline=True, autoescape=False)
    monkeypatch.setattr(templating, "environment", lambda: env)
    folder = tmp_path / "c_f32"
    shutil.copytree(layout.C_FLOAT.directory(), folder)
    files = api.render_api(model_functions(), "float", layout.MODEL_BASENAME)
    (folder / "trackslip_controller.c").write_text(files["trackslip_controller.c"])
    return folder / "trackslip_controller.c"


@pytest.mark.parametrize("old, new, rule, kind", [
    # an early return (Advisory 15.5, not deviated)
    ("#endif\n  if (ctl != NULL) {\n",
     "#endif\n  if (ctl == NULL) {\n    return rc;\n  }\n  if (ctl != NULL) {\n",
     "15.5", ADVISORY),
    # an if without braces (Required 15.6)
    ("    if (ctl != NULL) {\n      ctl->status = rc;\n    }\n",
     "    if (ctl != NULL) ctl->status = rc;\n", "15.6", REQUIRED),
], ids=["early-return", "no-braces"])
def test_a_template_change_that_adds_a_finding_fails(cppcheck, tmp_path, monkeypatch, old, new,
                                                     rule, kind):
    deviations = misra.load_deviations()
    unchanged = _mutated_controller(tmp_path / "same", monkeypatch, old, old)
    assert misra.problems(misra.check_folder(unchanged.parent, [unchanged]), deviations) == []
    mutated = _mutated_controller(tmp_path / "mutated", monkeypatch, old, new)
    found = misra.problems(misra.check_folder(mutated.parent, [mutated]), deviations)
    assert any(f"rule {rule} ({kind}" in line for line in found), found


def test_only_advisory_rules_may_be_deviated(tmp_path):
    table = tmp_path / "deviations.toml"
    table.write_text('[rules."15.6"]\nwhere = "x"\nreason = "braces are noise"\n')
    with pytest.raises(ValueError, match=r"rule 15\.6 is Required"):
        misra.load_deviations(table)
    table.write_text('[rules."15.5"]\nwhere = "x"\nreason = ""\n')
    with pytest.raises(ValueError, match="no reason"):
        misra.load_deviations(table)


def test_problems_classify_by_category():
    deviations = {"2.5": {"where": "h", "reason": "interface"}}
    findings = [misra.Finding("c/a.c", 1, "2.5", ""), misra.Finding("c/a.c", 2, "15.5", ""),
                misra.Finding("c/a.c", 3, "9.1", ""), misra.Finding("c/a.c", 4, "uninitvar", "x")]
    assert misra.problems(findings, deviations) == [
        "c/a.c:2: MISRA C:2012 rule 15.5 (Advisory, not deviated)",
        f"c/a.c:3: MISRA C:2012 rule 9.1 ({MANDATORY}, may not be deviated)"]
