"""The whole derivation, section by section, and every claim it checks."""

from dataclasses import dataclass
from functools import cache

from trackslip_gen.claims import Claim

from . import (
    adaptation,
    backstepping,
    correction,
    dynamics,
    estimator,
    kinematics,
    observability,
    projection,
    repair,
)


@dataclass(frozen=True)
class Derivation:
    """The derived objects of §2.1, §2.2, §3.1 and §3.2, the corrected design with its
    projection, and the repaired proof of the paper's design."""

    kinematics: kinematics.Kinematics
    dynamics: dynamics.Dynamics
    backstepping: backstepping.Backstepping
    adaptation: adaptation.Adaptation
    correction: correction.Correction
    projection: projection.Projection
    repair: repair.Repair
    observability: observability.Observability


@cache
def derive_all() -> Derivation:
    """Run the derivation in the paper's order (each section uses the ones before)."""
    k = kinematics.derive()
    d = dynamics.derive(k)
    s = backstepping.derive(k, d)
    ad = adaptation.derive(k, s)
    cor = correction.derive(k, d, s, ad)
    return Derivation(k, d, s, ad, cor, projection.derive(cor), repair.derive(k, s, ad),
                      observability.derive(k))


def all_claims(p: Derivation) -> list[Claim]:
    """Every printed statement the derivation checks, in the paper's order."""
    k, d, s, ad = p.kinematics, p.dynamics, p.backstepping, p.adaptation
    repaired = repair.claims(p.repair)  # the paper's proof repaired, beside §3.1 and §3.2
    return [
        *kinematics.claims(k),
        *dynamics.claims(k, d),
        *backstepping.claims(k, d, s),
        *[c for c in repaired if c.section == "3.1"],
        *adaptation.claims(k, s, ad),
        *[c for c in repaired if c.section == "3.2"],
        *correction.claims(p.correction),
        *projection.claims(p.projection),
        *observability.claims(p.observability),
        *estimator.claims(),
    ]
