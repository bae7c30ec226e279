"""report.md from a results table: list-valued axes as read back from Parquet, the counts."""

from __future__ import annotations

import json

import numpy as np

from trackslip_gen.sweep import campaign, spec
from trackslip_gen.sweep.report import value_label, write_report


def test_the_report_tables_list_and_numeric_axes_and_counts_outcomes(tmp_path):
    s = spec.read({"base": "paper-linear", "runs": 2, "set": {"sim.t_end": 1.0},
                   "axes": {"initial.q": {"choice": [[0.0, -1.0, 0.3], [0.0, 1.0, 0.5]]},
                            "reference.v_r": {"grid": [0.3, 0.5]}}})
    rows = []
    for n, point in enumerate(s.points()):
        rows.append({"run": n, **point, "status": "diverged" if n == 3 else "succeeded",
                     "diverged": n == 3, "t_diverged": 0.5 if n == 3 else np.nan,
                     "peak_abs_tau": 1.0, "a_hat_seg0": 1.0, "a_true_seg0": 1.0,
                     "max_e_seg0": 1e-4 if n == 0 else 1e-2, "error": "boom" if n == 3 else ""})
    results = campaign.table(s.keys, rows)
    results["initial.q"] = results["initial.q"].map(np.array)  # as pyarrow gives lists back
    assert list(campaign.tracked(results)) == [True, False, False, False]
    assert list(campaign.succeeded(results)) == [True, True, True, False]
    assert campaign.counts(results) == {"succeeded": 3, "diverged": 1, "invalid": 0, "failed": 0,
                                        "tracked": 1}
    out = tmp_path / "campaign"
    out.mkdir()
    summary = {"runs": 4, "runs_computed": 4, "workers": 1, "wall_time_s": 1.0, "runs_per_s": 4.0,
               **campaign.counts(results)}
    written = write_report(out, s, results, summary, figures=False)
    assert written == [out.resolve() / "report.md"]
    text = (out / "report.md").read_text()
    assert "| [0, -1, 0.3] |" in text and "## reference.v_r (grid)" in text
    assert "| 0.3 | 2 | 0.500 |" in text
    assert "| 4 | 4 | 1 | 1 | 4 | 3 | 1 | 0 | 0 | 1 |" in text  # runs … succeeded … tracked
    assert "report.md" in json.loads((out / ".trackslip-output").read_text())["files"]
    assert value_label(np.array([1.0, 2.5])) == "[1, 2.5]" and value_label(True) == "true"
