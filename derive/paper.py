"""The whole derivation, section by section, and every claim it checks."""

from dataclasses import dataclass
from functools import cache

from trackslip_gen.claims import Claim

from . import adaptation, backstepping, correction, dynamics, kinematics


@dataclass(frozen=True)
class Derivation:
    """The derived objects of §2.1, §2.2, §3.1 and §3.2, and the corrected design."""

    kinematics: kinematics.Kinematics
    dynamics: dynamics.Dynamics
    backstepping: backstepping.Backstepping
    adaptation: adaptation.Adaptation
    correction: correction.Correction


@cache
def derive_all() -> Derivation:
    """Run the derivation in the paper's order (each section uses the ones before)."""
    k = kinematics.derive()
    d = dynamics.derive(k)
    s = backstepping.derive(k, d)
    ad = adaptation.derive(k, s)
    return Derivation(k, d, s, ad, correction.derive(k, d, s, ad))


def all_claims(p: Derivation) -> list[Claim]:
    """Every printed statement the derivation checks, in the paper's order."""
    k, d, s, ad = p.kinematics, p.dynamics, p.backstepping, p.adaptation
    return [
        *kinematics.claims(k),
        *dynamics.claims(k, d),
        *backstepping.claims(k, d, s),
        *adaptation.claims(k, s, ad),
        *correction.claims(p.correction),
    ]
