"""The README's plant-study block is the rendering of the committed study JSON (make
plant-study writes both; nothing in it is typed by hand), and the renderer's own rules."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from trackslip_gen.report import plant_study

ROOT = Path(__file__).resolve().parents[2]
STUDY = ROOT / plant_study.DOCS / plant_study.JSON_FILE


def test_the_readme_block_is_the_committed_study_rendered():
    study = json.loads(STUDY.read_text(encoding="utf-8"))
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    start, end = readme.index(plant_study.BEGIN), readme.index(plant_study.END) + len(plant_study.END)
    assert readme[start:end] == plant_study.block(study)
    table = plant_study.rows_table(study).splitlines()
    assert len(table) == 2 + len(study["rows"])
    page = (ROOT / plant_study.DOCS / "README.md").read_text(encoding="utf-8")
    assert plant_study.rows_table(study) in page


def test_splice_replaces_only_the_block_and_refuses_a_readme_without_one():
    text = f"before\n{plant_study.BEGIN}\nold\n{plant_study.END}\nafter\n"
    assert plant_study.splice(text, "NEW") == "before\nNEW\nafter\n"
    with pytest.raises(ValueError, match="no block"):
        plant_study.splice("no markers here\n", "NEW")
