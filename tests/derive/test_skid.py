"""The skid extension: the model reduces to the paper's, and mutations of the model are caught."""

import dataclasses

import pytest
from trackslip_gen.derive import printed, skid
from trackslip_gen.derive.symbols import r

from trackslip_gen.claims import check

REDUCTIONS = ("skid-reduces-to-paper-S", "skid-reduces-to-paper-A", "skid-reduces-to-paper-xi-dot")


def model_claim(derivation, claim_id, model=None):
    model = model or derivation.skid
    (c,) = [c for c in skid.claims(derivation.kinematics, derivation.dynamics, model) if c.id == claim_id]
    return c


@pytest.mark.parametrize("claim_id", REDUCTIONS)
def test_the_model_reduces_to_the_papers_when_the_extra_parameters_vanish(derivation, claim_id):
    result = check(model_claim(derivation, claim_id))
    assert result.verdict == "holds" and result.evidence == "symbolic"


@pytest.mark.parametrize("claim_id", REDUCTIONS[:2])
def test_the_reduction_needs_the_limit(derivation, claim_id):
    # Not vacuous: with x_0 and two slips free, S and A are not the paper's.
    claim = dataclasses.replace(model_claim(derivation, claim_id), assumptions=())
    assert check(claim).verdict == "erratum"


def test_the_printed_input_matrix_breaks_the_reduction(derivation, monkeypatch):
    # A plausible bug: the model built with the paper's B (yaw row (b/2, b/2)/r, claim 6-B).
    monkeypatch.setattr(skid, "input_matrix", lambda: printed.EQ6_B)
    broken = skid.derive()
    assert check(model_claim(derivation, "skid-reduces-to-paper-xi-dot", broken)).verdict == "erratum"
    assert check(model_claim(derivation, "skid-dynamics", broken)).verdict == "erratum"


def test_a_slip_ratio_of_the_ground_speed_breaks_the_reduction(derivation, monkeypatch):
    # A plausible bug: the slip taken relative to the ground speed, i = (rω − v)/v.
    monkeypatch.setattr(printed, "slip_ratio", lambda w, g: (r * w - g) / g)
    broken = skid.derive()
    assert check(model_claim(derivation, "skid-reduces-to-paper-S", broken)).verdict == "erratum"
