"""Run every claim, write the audit files, and compare with the recorded expectations.

``derive/expected.json`` records, per claim, the verdict and the derived form that
the derivation gave when it was last reviewed. Any change to either is a regression
until someone looks at it and records it again (``trackslip derive --update-expected``).
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import json
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from trackslip_gen import claim_workers, outputs
from trackslip_gen.claims import Claim, Result
from trackslip_gen.layout import AUDIT_FILE, DERIVATION_REPORT_FILE
from trackslip_gen.report.derivation import render_report

VERDICTS = ("holds", "conditional", "erratum", "definition", "undecided")


@dataclass(frozen=True)
class Audit:
    """The results of one run, in the paper's order."""

    results: tuple[Result, ...]

    def records(self) -> dict[str, list[dict[str, object]]]:
        """The content of ``audit.json``."""
        return {"claims": list(self._records)}

    @functools.cached_property
    def _records(self) -> tuple[dict[str, object], ...]:
        """Each result's record, printed once (`records` and `expectations` both read them)."""
        return tuple(r.as_record() for r in self.results)

    def expectations(self) -> dict[str, dict[str, str]]:
        """What ``derive/expected.json`` records for this run."""
        return {str(record["id"]): {"verdict": str(record["verdict"]), "derived": str(record["derived"])}
                for record in self._records}

    def table(self) -> str:
        """A fixed-width table: claim, equation, verdict, time."""
        width = max([22, *(len(r.claim.id) for r in self.results)])
        lines = [f"{'claim':<{width}} {'eq':>3}  {'verdict':<12} {'time':>7}"]
        for r in self.results:
            lines.append(f"{r.claim.id:<{width}} {r.claim.equation:>3}  {r.verdict:<12} "
                         f"{r.seconds:6.2f}s")
        counted = [r for r in self.results if not r.claim.restates]
        counts = {v: sum(r.verdict == v for r in counted) for v in VERDICTS}
        line = ", ".join(f"{n} {v}" for v, n in counts.items() if n or v != "undecided")
        restated = [r.claim.id for r in self.results if r.claim.restates]
        if restated:
            line += f"; {', '.join(restated)} restate earlier claims (counted once)"
        lines.append(line)
        return "\n".join(lines)


def run(claims: Sequence[Claim], processes: int = 1) -> Audit:
    """Check every claim; claim ids must be unique (`run_groups` with one group)."""
    return run_groups([(0, claims)], processes)


def run_groups(groups: Iterable[tuple[int, Sequence[Claim]]], processes: int = 1) -> Audit:
    """Check the claims of numbered groups as they arrive (`paper.claims_as_derived`): with
    ``processes`` > 1 by worker processes (`claim_workers`) while the caller makes the next
    group. The audit lists the groups in their numbers' order, whatever finished
    first; claim ids must be unique.

    A claim that restates an earlier one (`Claim.restates`) must compare the same forms
    under the same assumptions; it is not checked again but given that claim's result.
    """
    arrived: dict[int, Sequence[Claim]] = {}
    with claim_workers.Workers(processes) as workers:
        for number, group in groups:
            arrived[number] = group
            for c in group:
                if not c.restates:
                    workers.submit(c)
        results = workers.results()
    claims = [c for number in sorted(arrived) for c in arrived[number]]
    ids = [c.id for c in claims]
    duplicates = sorted({x for x in ids if ids.count(x) > 1})
    if duplicates:
        raise ValueError(f"duplicate claim ids: {', '.join(duplicates)}")
    by_id = {c.id: c for c in claims}
    for c in claims:
        if c.restates:
            _check_restatement(c, by_id.get(c.restates), ids)
    return Audit(tuple(results[c.id] if not c.restates else _restated(c, results[c.restates])
                       for c in claims))


def _check_restatement(claim: Claim, original: Claim | None, order: list[str]) -> None:
    if original is None or order.index(original.id) > order.index(claim.id) or original.restates:
        raise ValueError(f"claim {claim.id} restates {claim.restates!r}, which is not an earlier "
                         "claim that is itself checked")
    same = (claim.printed == original.printed and claim.derived == original.derived
            and claim.assumptions == original.assumptions and claim.relation == original.relation
            and claim.cases == original.cases)
    if not same:
        raise ValueError(f"claim {claim.id} restates claim {original.id} but does not compare "
                         "the same forms under the same assumptions")


def _restated(claim: Claim, original: Result) -> Result:
    return dataclasses.replace(original, claim=claim, seconds=0.0,
                               evidence=f"the comparison of claim {original.claim.id}, printed "
                                        f"again: {original.evidence}")


def default_processes() -> int:
    """The CPUs this process may use (the claim checks' default parallelism)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def dumps(data: object) -> str:
    """Deterministic JSON text (sorted keys, two-space indent, final newline)."""
    return json.dumps(data, indent=2, sort_keys=True, ensure_ascii=False) + "\n"


def write_outputs(audit: Audit, outdir: Path, notes: Sequence[str]) -> list[Path]:
    """Write ``audit.json`` and ``report.md`` as the directory ``outdir`` (replaced whole,
    `outputs.staged_directory`); return their paths."""
    files = {AUDIT_FILE: dumps(audit.records()),
             DERIVATION_REPORT_FILE: render_report(audit.results, notes)}
    return outputs.write_tree(outdir.parent, {outdir.name: files})


def is_expectations(path: Path) -> bool:
    """True when ``path`` is missing or holds recorded expectations (safe to replace)."""
    if not path.exists():
        return True
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    return isinstance(data, dict) and all(isinstance(v, dict) and "verdict" in v for v in data.values())


def expectation_diff(audit: Audit, expected_path: Path) -> str:
    """A unified diff from the recorded expectations to this run ('' when they agree)."""
    expected = expected_path.read_text(encoding="utf-8") if expected_path.exists() else ""
    actual = dumps(audit.expectations())
    if expected == actual:
        return ""
    return "".join(difflib.unified_diff(expected.splitlines(keepends=True),
                                        actual.splitlines(keepends=True),
                                        fromfile=str(expected_path), tofile="this derivation"))
