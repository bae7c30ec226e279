"""`make prove`: Eva finds no alarm in any harness of the C API (both precisions), proves
its assertions, and the committed page and JSON are fresh; a real run-time error in the
generated C is found."""

from __future__ import annotations

import json
import shutil

import pytest

from trackslip_gen import layout, templating
from trackslip_gen.certify import prove

# its module fixtures are expensive: the module runs on one pytest-xdist worker
pytestmark = pytest.mark.xdist_group("prove")


@pytest.fixture(scope="module")
def report(frama_c: str) -> dict:
    return prove.prove_tree(layout.GENERATED)


def test_every_harness_has_no_alarm_and_proves_its_assertions(report):
    assert {(r["entry"], r["precision"]) for r in report["results"]} == {
        (e.name, t.precision) for e in prove.ENTRIES for t in (layout.C_FLOAT, layout.C_DOUBLE)}
    for r in report["results"]:
        assert r["alarms"] == 0, r
        assert r["assertions"].get("valid", 0) >= 3 and set(r["assertions"]) == {"valid"}, r
        assert r["on_success"], r  # the successful path is reached
    assert report["proven"]


def test_the_step_bounds_are_the_limits(report):
    for r in report["results"]:
        if r["entry"].startswith("trackslip_ctl_step"):
            limit = prove.LIMITS["tau_max"]
            assert f"[-{limit:g}. .. {limit:g}.], [-{limit:g}. .. {limit:g}.]" in r["on_success"][0]


def test_committed_page_and_json_are_fresh(report):
    committed = json.loads((layout.GENERATED / layout.PROOF / layout.PROOF_JSON_FILE).read_text())
    committed.pop("written_by")
    assert committed == json.loads(json.dumps(report)), "generated/proof/ is stale; run `make prove`"
    page = (layout.GENERATED / layout.PROOF / layout.PROOF_PAGE_FILE).read_text()
    assert page == templating.render("report/proof.md.j2", **report)


def test_a_division_that_can_reach_zero_is_an_alarm(frama_c, tmp_path):
    """The mutation: the step's clamp reads 1/(tau_max - tau_max) — Eva must object."""
    folder = tmp_path / layout.C_FLOAT.folder
    shutil.copytree(layout.C_FLOAT.directory(), folder)
    source = folder / f"{layout.API_BASENAME}.c"
    text = source.read_text()
    old = "    const trackslip_real limit = ctl->tau_max;"
    assert old in text
    source.write_text(text.replace(old, "    const trackslip_real limit = ctl->tau_max / "
                                        "(ctl->tau_max - ctl->tau_max);", 1))
    result = prove.analyse(prove.ENTRIES[0], folder, "float")
    assert result["alarms"] > 0


def test_the_pose_update_is_proven_by_its_comparisons(frama_c, tmp_path):
    """The mutation: the pose update commits with the sum-times-zero test, as the others
    do; its intermediates may overflow (IEEE_INTERMEDIATES), so Eva can no longer prove the
    state taken finite."""
    assert ("trackslip_est_update_pose", "float") in prove.IEEE_INTERMEDIATES
    folder = tmp_path / layout.C_FLOAT.folder
    shutil.copytree(layout.C_FLOAT.directory(), folder)
    source = folder / f"{layout.EST_API_BASENAME}.c"
    text = source.read_text()
    old = "rc = trackslip_est_commit_compared(est, &next);"
    assert text.count(old) == 1
    source.write_text(text.replace(old, "rc = trackslip_est_commit(est, &next);"))
    pose = next(e for e in prove.ENTRIES if e.name == "trackslip_est_update_pose")
    result = prove.analyse(pose, folder, "float")
    assert result["alarms"] == 0 and result["assertions"].get("unknown", 0) > 0, result
