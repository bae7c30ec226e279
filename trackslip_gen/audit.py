"""Run every claim, write the audit files, and compare with the recorded expectations.

``derive/expected.json`` records, per claim, the verdict and the derived form that
the derivation gave when it was last reviewed. Any change to either is a regression
until someone looks at it and records it again (``trackslip derive --update-expected``).
"""

from __future__ import annotations

import difflib
import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from trackslip_gen import outputs
from trackslip_gen.claims import Claim, Result, check
from trackslip_gen.layout import AUDIT_FILE, DERIVATION_REPORT_FILE
from trackslip_gen.report.derivation import render_report


@dataclass(frozen=True)
class Audit:
    """The results of one run, in the paper's order."""

    results: tuple[Result, ...]

    def records(self) -> dict[str, list[dict[str, object]]]:
        """The content of ``audit.json``."""
        return {"claims": [r.as_record() for r in self.results]}

    def expectations(self) -> dict[str, dict[str, str]]:
        """What ``derive/expected.json`` records for this run."""
        return {r.claim.id: {"verdict": r.verdict, "derived": str(r.as_record()["derived"])}
                for r in self.results}

    def table(self) -> str:
        """A fixed-width table: claim, equation, verdict, time."""
        width = max([22, *(len(r.claim.id) for r in self.results)])
        lines = [f"{'claim':<{width}} {'eq':>3}  {'verdict':<12} {'time':>7}"]
        for r in self.results:
            lines.append(f"{r.claim.id:<{width}} {r.claim.equation:>3}  {r.verdict:<12} "
                         f"{r.seconds:6.2f}s")
        counts = {v: sum(r.verdict == v for r in self.results)
                  for v in ("holds", "conditional", "erratum", "definition")}
        lines.append(", ".join(f"{n} {v}" for v, n in counts.items()))
        return "\n".join(lines)


def run(claims: Sequence[Claim]) -> Audit:
    """Check every claim; claim ids must be unique."""
    ids = [c.id for c in claims]
    duplicates = sorted({x for x in ids if ids.count(x) > 1})
    if duplicates:
        raise ValueError(f"duplicate claim ids: {', '.join(duplicates)}")
    return Audit(tuple(check(c) for c in claims))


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
