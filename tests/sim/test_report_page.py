"""The committed report page (generated/report/) is what `trackslip report` writes now."""

import difflib

import pytest

from trackslip_gen import layout, outputs
from trackslip_gen.report.page import write_page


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
