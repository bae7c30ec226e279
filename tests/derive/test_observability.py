"""Observability of the slip (derive/observability.py): the three sensor sets decided."""

from __future__ import annotations

import dataclasses

import sympy as sp
from trackslip_gen.derive import observability as ob
from trackslip_gen.derive.paper import derive_all
from trackslip_gen.derive.symbols import b, omega_L, omega_R, psi, r

from trackslip_gen.claims import check

POINT = {b: sp.Rational(13, 20), r: sp.Rational(7, 20), psi: sp.Rational(1, 3)}


def measures() -> dict[str, sp.Expr]:
    return derive_all().observability.measure


def test_pose_fixes_need_motion_and_the_gyro_needs_turning():
    m = measures()
    moving, turning = {omega_L: 2, omega_R: 2}, {omega_L: 1, omega_R: 3}
    assert m["pose"].subs({**POINT, **moving}) > 0 and m["pose"].subs({**POINT, **turning}) > 0
    assert m["pose"].subs({**POINT, omega_L: 0, omega_R: 0}) == 0
    assert m["gyro"].subs({**POINT, **moving}) == 0  # straight: the gyro sees nothing
    assert m["gyro"].subs({**POINT, **turning}) > 0
    assert m["encoders"] == 0


def test_every_observability_claim_holds():
    claims = ob.claims(derive_all().observability)
    assert {c.id for c in claims} == {"observability-encoders-pose", "observability-encoders-gyro",
                                      "observability-encoders-only",
                                      "observability-unobservable-cases"}
    assert all(check(c).verdict == "holds" for c in claims)


def test_a_model_where_the_slip_does_not_act_fails_the_claims():
    """Mutation: kinematics without the slip factor (θ absent from ẋ) leave the pose and
    the gyro blind to it; the claims catch it."""
    k = derive_all().kinematics
    blind = ob.derive(dataclasses.replace(k, S=k.S.subs(ob.i, 0)))
    verdicts = {c.id: check(c).verdict for c in ob.claims(blind)}
    assert verdicts["observability-encoders-pose"] == "erratum"
    assert verdicts["observability-encoders-gyro"] == "erratum"
