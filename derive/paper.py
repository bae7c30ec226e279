"""The whole derivation, section by section, and every claim it checks."""

from dataclasses import dataclass
from functools import cache

from derive import (
    adaptation,
    backstepping,
    correction,
    dynamics,
    kinematics,
    projection,
)
from trackslip_gen.claims import Claim


@dataclass(frozen=True)
class Derivation:
    """The derived objects of §2.1, §2.2, §3.1 and §3.2, and the corrected design with its
    projection."""

    kinematics: kinematics.Kinematics
    dynamics: dynamics.Dynamics
    backstepping: backstepping.Backstepping
    adaptation: adaptation.Adaptation
    correction: correction.Correction
    projection: projection.Projection


@cache
def derive_all() -> Derivation:
    """Run the derivation in the paper's order (each section uses the ones before)."""
    k = kinematics.derive()
    d = dynamics.derive(k)
    s = backstepping.derive(k, d)
    ad = adaptation.derive(k, s)
    cor = correction.derive(k, d, s, ad)
    return Derivation(k, d, s, ad, cor, projection.derive(cor))


def all_claims(p: Derivation) -> list[Claim]:
    """Every printed statement the derivation checks, in the paper's order."""
    k, d, s, ad = p.kinematics, p.dynamics, p.backstepping, p.adaptation
    return [
        *kinematics.claims(k),
        *dynamics.claims(k, d),
        *backstepping.claims(k, d, s),
        *adaptation.claims(k, s, ad),
        *correction.claims(p.correction),
        *projection.claims(p.projection),
    ]
