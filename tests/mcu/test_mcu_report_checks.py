"""`make mcu`'s verdicts (report.checks) on measurements made up at the budgets: every budget is
checked, and one over its limit fails that check alone. (The MCU tests measure the firmware
itself and assert the same budgets; make test does not run make mcu.)"""

import copy
import json
from pathlib import Path

import pytest

from trackslip_gen.mcu import report

MEASURED = Path(__file__).parents[2] / "docs" / "data" / "bench" / "mcu.json"  # a make mcu run's


def _at_the_limits() -> dict:
    b = report.BUDGETS
    laws = list(report.SUFFIX)
    source = {"stack": {entry: b["estimator worst-case stack bytes"] for entry in report.EST_ENTRIES},
              "deviation": {"max_d_pose": 0.0, "max_d_a_hat": 0.0, "max_d_posture": 0.0}}
    return {report.BUDGET_TARGET: {
        "instructions": {
            "kernel": {"max": b["kernel instructions per call"]},
            "step": {"max": b["API step instructions per call"]},
            **{f"kernel_{law}": {stat: b[f"{law} kernel instructions per call ({stat})"]}
               for law, (stat, _) in report.OTHER_KERNEL_BUDGETS.items()},
            **{f"step_{law}": {"max": b[f"{law} API step instructions per call"]}
               for law in report.OTHER_KERNEL_BUDGETS},
            "estimated_period_without_fix": {
                "max": b["estimator + controller instructions per period without a pose fix (max)"]},
            "estimated_period_mean": b["estimator + controller instructions per period (mean)"],
            "estimated_period_with_fix": {
                "max": b["estimator + controller instructions per period with a pose fix (max)"]}},
        "stack": {"static": {"trackslip_ctl_step": {"bytes": b["worst-case stack bytes"]}}},
        "size": {law: {"linked_text": b["controller text bytes"], "heap_bytes": 0} for law in laws},
        "estimated": {s: copy.deepcopy(source) for s in report.SLIP_SOURCES},
        **{"deviation" + suffix: {"max_d_a_hat": 0.0, "max_d_theta_hat": 0.0, "max_d_posture": 0.0,
                                  "max_d_a_hat_lr": 0.0}
           for suffix in report.SUFFIX.values()}}}


def test_every_budget_is_checked_and_met_at_its_limit():
    verdicts = report.checks(_at_the_limits())
    names = {v["check"].split(": ", 1)[-1] for v in verdicts}
    assert set(report.BUDGETS) <= names
    assert all(v["ok"] for v in verdicts), [v for v in verdicts if not v["ok"]]


def test_each_law_is_compared_on_the_estimates_it_adapts():
    """The skid law's a_hat and theta_hat never move: its host agreement is on a_hat_lr."""
    checked = {v["check"].split(": ")[1].split(" - ")[0] for v in report.checks(_at_the_limits())
               if v["check"].split(": ")[0].endswith("skid")}
    assert "max |a_hat_lr" in checked and "max |a_hat" not in checked
    assert report.adapted("corrected") == ("a_hat", "theta_hat")


@pytest.mark.parametrize("path", [
    ("instructions", "step", "max"),
    ("instructions", "kernel_corrected", "median"),
    ("instructions", "kernel_skid", "max"),
    ("instructions", "step_skid", "max"),
    ("instructions", "estimated_period_with_fix", "max"),
    ("stack", "static", "trackslip_ctl_step", "bytes"),
    ("size", "corrected", "heap_bytes"),
    ("estimated", report.SLIP_SOURCES[0], "stack", report.EST_ENTRIES[-1]),
    ("deviation_corrected", "max_d_theta_hat"),
    ("deviation_skid", "max_d_a_hat_lr"),
])
def test_one_value_over_its_limit_fails_that_check_alone(path):
    results = _at_the_limits()
    leaf = results[report.BUDGET_TARGET]
    for key in path[:-1]:
        leaf = leaf[key]
    leaf[path[-1]] += 1
    failed = [v for v in report.checks(results) if not v["ok"]]
    assert len(failed) == 1, failed


def test_the_summary_shows_each_law_the_estimates_it_adapts():
    """The summary's |da| is the skid law's â_L, â_R (its â never moves) and |dth| is
    shown only for the law that adapts θ̂."""
    results = json.loads(MEASURED.read_text())["targets"]
    target = next(iter(results))
    results[target]["deviation_skid"] |= {"max_d_a_hat_lr": 0.25, "max_d_a_hat": 0.75}
    rows = {line.split()[1]: line.split() for line in report.table(results).splitlines()
            if line.startswith(target) and "estimated" not in line}
    da, dth = -3, -2  # the columns |da|, |dth|
    assert rows["skid"][da] == "2.5e-01" and rows["skid"][dth] == "-" and rows["derived"][dth] == "-"
    assert rows["corrected"][dth] != "-"
