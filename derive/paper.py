"""The whole derivation, section by section, and every claim it checks."""

import multiprocessing
import pickle
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from functools import cache

import sympy as sp

from trackslip_gen.claims import Claim, fork_safe, loads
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
from .algebra import DerivationError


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


# Sections that `claims_as_derived` derives in a forked child (with their claims) as soon as
# the sections they need are (by name; the child has only those): while the parent derives
# §2.2, when the claim workers have little to check yet. Nothing else may need them.
BRANCHES = {"observability": ("kinematics",)}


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
    derived; the `BRANCHES` in forked children where forking is safe (not with JAX loaded:
    its threads). The groups in index order are `all_claims`' list."""
    _seeded()
    p: dict = {}
    done: set[int] = set()
    branched: set[str] = set()  # derived in a child, which makes their claim groups
    pending: dict[str, tuple] = {}  # the children whose groups have not arrived yet
    fork = fork_safe()
    sections = dict(SECTIONS)

    def ready(wait: bool = False) -> Iterator[tuple[int, list[Claim]]]:
        for name, needs in BRANCHES.items():
            if fork and name in sections and name not in branched and all(n in p for n in needs):
                branched.add(name)
                pending[name] = _branch(name, {n: p[n] for n in needs})
        for name, (process, receive) in list(pending.items()):
            if receive.poll(None if wait else 0):
                del pending[name]
                try:
                    groups = loads(receive.recv_bytes())
                except EOFError:
                    process.join()
                    raise DerivationError(f"section {name}, derived in a child process, failed "
                                          f"(exit status {process.exitcode}; its error above)") from None
                process.join()
                for n, group in groups:
                    done.add(n)
                    yield n, group
        for n, (needs, group) in enumerate(CLAIMS):
            if n not in done and all(name in p for name in needs):
                done.add(n)
                yield n, group(p)

    with flint_factoring():
        yield from ready()
        for name, derive in SECTIONS:
            if name not in branched:
                p[name] = derive(p)
            yield from ready()
        yield from ready(wait=True)
    if len(done) != len(CLAIMS):  # a group that needs a branch and a section it lacks
        raise DerivationError(f"claim groups {sorted(set(range(len(CLAIMS))) - done)} were not made")


def _branch(name: str, p: dict) -> tuple:
    """A child process that derives section ``name`` from ``p`` and sends back its claim
    groups, pickled (`CLAIMS` that need it and nothing else than ``p`` has); (the process,
    the end of the pipe they arrive on)."""
    receive, send = multiprocessing.get_context("fork").Pipe(duplex=False)
    process = multiprocessing.get_context("fork").Process(target=_derive_branch,
                                                           args=(name, p, send), daemon=True)
    process.start()
    send.close()
    return process, receive


def _derive_branch(name: str, p: dict, send) -> None:
    with flint_factoring():
        p[name] = dict(SECTIONS)[name](p)
        groups = [(n, group(p)) for n, (needs, group) in enumerate(CLAIMS)
                  if name in needs and all(k in p for k in needs)]
    send.send_bytes(pickle.dumps(groups))
