"""The committed report page (generated/report/) is what `trackslip report` writes now."""

import dataclasses
import difflib

import pytest

from trackslip_gen import layout, outputs
from trackslip_gen.report.page import PAPER, _common, write_page
from trackslip_gen.sim import config


@pytest.mark.slow
def test_committed_report_page_is_fresh(tmp_path):
    written = write_page(tmp_path / "report", layout.DERIVATION_REPORT)
    committed = layout.GENERATED / layout.REPORT
    fresh_text = (tmp_path / "report" / layout.PAGE_FILE).read_text()
    old_text = (committed / layout.PAGE_FILE).read_text()
    diff = "\n".join(list(difflib.unified_diff(old_text.splitlines(), fresh_text.splitlines(),
                                               "generated/report/README.md", "fresh", lineterm=""))[:60])
    assert fresh_text == old_text, "generated/report is stale; run `make report`:\n" + diff
    names = {p.relative_to(tmp_path / "report") for p in written}
    assert names == {p.relative_to(committed) for p in committed.rglob("*")
                     if p.is_file() and p.name != outputs.MARKER}


def test_the_common_paragraph_is_read_from_the_scenarios():
    linear, circular = (config.load(name) for name in PAPER)
    common = _common([linear, circular])
    assert (common["k"], common["gamma"], common["dt_ms"]) == (["6", "8", "6", "10"], "10", "1")
    assert (common["a_slip"], common["a_base"]) == ("4/3", "1")  # a = 1/(1 - i), exactly
    heavier = dataclasses.replace(circular, robot=dataclasses.replace(circular.robot, m=2.0))
    with pytest.raises(ValueError, match="no longer share"):
        _common([linear, heavier])
