"""The plant-study page is the rendering of the committed study JSON (make plant-study
writes both; nothing in it is typed by hand)."""

from __future__ import annotations

import json
from pathlib import Path

from trackslip_gen.report import plant_study

ROOT = Path(__file__).resolve().parents[2]
FOLDER = ROOT / plant_study.DOCS
STUDY = FOLDER / plant_study.JSON_FILE


def test_the_page_is_the_committed_study_rendered():
    study = json.loads(STUDY.read_text(encoding="utf-8"))
    figures = sorted(p.name for p in (FOLDER / "figures").glob("*.png"))
    page = (FOLDER / "README.md").read_text(encoding="utf-8")
    assert page == plant_study.page(study, figures)
    table = plant_study.rows_table(study).splitlines()
    assert len(table) == 2 + len(study["rows"])
