"""The whole derivation, section by section, and every claim it checks."""

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from functools import cache

import sympy as sp

from trackslip_gen.claims import Claim
from trackslip_gen.factoring import flint_factoring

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
    skid,
    skid_control,
    skid_estimator,
)


@dataclass(frozen=True)
class Derivation:
    """The derived objects of §2.1, §2.2, §3.1 and §3.2, the corrected design with its
    projection, the repaired proof of the paper's design, and trackslip-gen's extension to
    a skid-steered robot with two slips, its controller and its filter."""

    kinematics: kinematics.Kinematics
    dynamics: dynamics.Dynamics
    backstepping: backstepping.Backstepping
    adaptation: adaptation.Adaptation
    correction: correction.Correction
    projection: projection.Projection
    repair: repair.Repair
    observability: observability.Observability
    skid: skid.Skid
    skid_control: skid_control.SkidControl
    skid_estimator: skid_estimator.SkidEstimator


# The sections in the paper's order, each derived from the ones before (by field name).
SECTIONS: tuple[tuple[str, Callable[[dict], object]], ...] = (
    ("kinematics", lambda p: kinematics.derive()),
    ("dynamics", lambda p: dynamics.derive(p["kinematics"])),
    ("backstepping", lambda p: backstepping.derive(p["kinematics"], p["dynamics"])),
    ("adaptation", lambda p: adaptation.derive(p["kinematics"], p["backstepping"])),
    ("correction", lambda p: correction.derive(p["kinematics"], p["dynamics"],
                                               p["backstepping"], p["adaptation"])),
    ("projection", lambda p: projection.derive(p["correction"])),
    ("repair", lambda p: repair.derive(p["kinematics"], p["backstepping"], p["adaptation"])),
    ("observability", lambda p: observability.derive(p["kinematics"])),
    ("skid", lambda p: skid.derive(p["dynamics"].B)),  # the extension: needs §2.2's B only
    ("skid_control", lambda p: skid_control.derive(p["skid"])),
    ("skid_estimator", lambda p: skid_estimator.derive(p["skid"])),
)


def _repaired(p: dict, section: str) -> list[Claim]:
    """The repaired proof's claims of ``section`` (made once, kept in ``p``)."""
    if "repaired" not in p:
        p["repaired"] = repair.claims(p["repair"])
    return [c for c in p["repaired"] if c.section == section]


# The claims in the paper's order, in groups: the sections a group needs, and its claims.
CLAIMS: tuple[tuple[tuple[str, ...], Callable[[dict], list[Claim]]], ...] = (
    (("kinematics",), lambda p: kinematics.claims(p["kinematics"])),
    (("dynamics",), lambda p: dynamics.claims(p["kinematics"], p["dynamics"])),
    (("backstepping",), lambda p: backstepping.claims(p["kinematics"], p["dynamics"],
                                                      p["backstepping"])),
    (("repair",), lambda p: _repaired(p, "3.1")),  # the paper's proof repaired, beside §3.1
    (("adaptation",), lambda p: adaptation.claims(p["kinematics"], p["backstepping"],
                                                  p["adaptation"])),
    (("repair",), lambda p: _repaired(p, "3.2")),  # and beside §3.2
    (("correction",), lambda p: correction.claims(p["correction"])),
    (("projection",), lambda p: projection.claims(p["projection"])),
    (("observability",), lambda p: observability.claims(p["observability"])),
    ((), lambda p: estimator.claims()),
    (("kinematics", "dynamics", "skid"), lambda p: skid.claims(p["kinematics"], p["dynamics"], p["skid"])),
    (("skid_control",), lambda p: skid_control.claims(p["skid_control"])),
    (("kinematics", "skid_estimator"), lambda p: skid_estimator.claims(p["skid_estimator"],
                                                                      p["kinematics"])),
)


def _seeded() -> None:
    """Seed SymPy's random choices before a derivation: multivariate factorisation (Wang's
    EEZ algorithm, behind ``factor``) evaluates at random integer points, drawn from a
    generator that Python seeds afresh in each process. The factors do not depend on the
    points, the time can; seeded, every run draws the same points and takes the same path."""
    sp.core.random.seed(0)


def _derivation(p: dict) -> Derivation:
    return Derivation(**{name: p[name] for name, _ in SECTIONS})


@cache
def derive_all() -> Derivation:
    """Run the derivation in the paper's order (each section uses the ones before)."""
    _seeded()
    p: dict = {}
    with flint_factoring():
        for name, derive in SECTIONS:
            p[name] = derive(p)
    return _derivation(p)


def all_claims(p: Derivation) -> list[Claim]:
    """Every printed statement the derivation checks, in the paper's order."""
    sections = {name: getattr(p, name) for name, _ in SECTIONS}
    with flint_factoring():
        return [c for _, group in CLAIMS for c in group(sections)]


def claims_as_derived() -> Iterator[tuple[int, list[Claim]]]:
    """(index in `CLAIMS`, its claims) for every group, each as soon as the sections it
    needs are derived, so that a caller can check them while the next sections are
    derived. The groups in index order are `all_claims`' list."""
    _seeded()
    p: dict = {}
    done: set[int] = set()

    def ready() -> Iterator[tuple[int, list[Claim]]]:
        for n, (needs, group) in enumerate(CLAIMS):
            if n not in done and all(name in p for name in needs):
                done.add(n)
                yield n, group(p)

    with flint_factoring():
        yield from ready()
        for name, derive in SECTIONS:
            p[name] = derive(p)
            yield from ready()
