"""`make misra`: cppcheck's MISRA C:2012 addon on every generated C file, both precisions.

Each C folder of the generated tree is checked as one project: its ``.c`` files and the
headers no ``.c`` of the folder includes, directly or through a header (the test rigs'
kernel calls), with ``--std=c99``; a filter's estimator API in its subfolder
(`api_spec.FILTERS`: skid_est/) is a project of its own over its C folder's headers, its
findings those in its subfolder.  A finding is a problem when its rule is Mandatory or Required
(`misra_rules`) or when it is Advisory and not deviated in ``deviations.toml`` (one
reason per rule).  The findings, the problems and, per rule, compliant / deviation /
not checked by the tool (the rules the addon does not implement) are written as JSON
and as the compliance page (templates/report/misra.md.j2); the exit status is 1 while
there is a problem.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import os
import re
import shutil
import subprocess
import sys
import tempfile
import tomllib
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

from trackslip_gen import layout, outputs
from trackslip_gen.api_spec import FILTERS
from trackslip_gen.certify.misra_rules import ADVISORY, CATEGORIES, category, rule_key
from trackslip_gen.templating import render

DEVIATIONS = Path(__file__).with_name("deviations.toml")
FOLDERS = tuple(f"{target.folder}/{f.folder}" if f.folder else target.folder
                for target in (layout.C_DOUBLE, layout.C_FLOAT) for f in FILTERS)
_TEMPLATE = "{file}\t{line}\t{id}\t{message}"
_MISRA_ID = "misra-c2012-"
_INCLUDE = re.compile(r'^#include "([^"]+)"', re.MULTILINE)
_CHECK = re.compile(r"executeCheck\(\s*(\d+)\s*,")


class CheckerError(RuntimeError):
    """cppcheck is missing or failed (the message says which)."""


@dataclass(frozen=True, order=True)
class Finding:
    """One report of the checker: where (relative to the generated tree) and what."""

    file: str
    line: int
    rule: str  # "15.5" for MISRA, else cppcheck's own id ("uninitvar")
    message: str


def cppcheck() -> str:
    """The cppcheck executable, or CheckerError naming the Debian package."""
    found = shutil.which("cppcheck")
    if found is None:
        raise CheckerError("cppcheck not found on PATH (Debian/Ubuntu: apt-get install cppcheck)")
    return found


def checker_version() -> str:
    return subprocess.run([cppcheck(), "--version"], capture_output=True, text=True,
                          check=True).stdout.strip()


def checked_rules() -> list[str]:
    """The rules the installed MISRA addon implements (its ``executeCheck`` calls)."""
    root = Path(cppcheck()).resolve().parents[1]
    for addon in (*root.glob("lib/*/cppcheck/addons/misra.py"),
                  *root.glob("share/cppcheck/addons/misra.py"),
                  *root.glob("lib/cppcheck/addons/misra.py")):
        numbers = {int(n) for n in _CHECK.findall(addon.read_text(encoding="utf-8"))}
        return sorted((f"{n // 100}.{n % 100}" for n in numbers), key=rule_key)
    raise CheckerError(f"cppcheck's misra.py addon not found under {root}")


def sources(folder: Path) -> list[Path]:
    """The files to check in ``folder``: every ``.c`` and each header no ``.c`` includes,
    directly or through the headers it includes (a public header's generated configuration
    is checked where it is used, not alone)."""
    units = sorted(folder.glob("*.c"))
    included: set[str] = set()
    texts = [unit.read_text() for unit in units]
    while texts:
        for name in _INCLUDE.findall(texts.pop()):
            if name not in included and (folder / name).is_file():
                included.add(name)
                texts.append((folder / name).read_text())
    return units + [h for h in sorted(folder.glob("*.h")) if h.name not in included]


def check_folder(folder: Path, files: Sequence[Path] | None = None, within: Path | None = None
                 ) -> list[Finding]:
    """cppcheck with the MISRA addon over ``files`` (default `sources`) of ``folder``,
    run on a copy (the addon leaves its dump files beside the sources); the findings name
    the files as ``<folder name>/<file>``. A filter's subfolder is checked ``within`` its C
    folder (whose headers it includes, found after its own), its findings its own."""
    names = [p.name for p in (sources(folder) if files is None else files)]
    top = within or folder
    with tempfile.TemporaryDirectory(prefix="trackslip-misra-") as scratch:
        copy = Path(scratch) / top.name
        shutil.copytree(top, copy, ignore=shutil.ignore_patterns("__pycache__"))
        here = (copy / folder.relative_to(top)).relative_to(scratch).as_posix()
        command = [cppcheck(), "--addon=misra", "--std=c99", "--language=c", "-q",
                   *dict.fromkeys((f"-I{here}", f"-I{copy.name}")), f"--template={_TEMPLATE}",
                   *(f"{here}/{n}" for n in names)]
        done = subprocess.run(command, capture_output=True, text=True, check=False, cwd=scratch)
    if done.returncode != 0:
        raise CheckerError(f"{' '.join(command)} failed:\n{done.stderr[-2000:]}")
    findings = set()
    for line in done.stderr.splitlines():
        parts = line.split("\t")
        if len(parts) != 4 or not parts[1].isdigit():
            continue  # cppcheck's code excerpt under a finding
        file, number, ident, message = parts
        if Path(file).parent.as_posix() != here:
            continue  # in the C folder's headers: that folder's own check reports it
        rule = ident.removeprefix(_MISRA_ID) if ident.startswith(_MISRA_ID) else ident
        findings.add(Finding(Path(file).as_posix(), int(number), rule,
                             "" if rule in CATEGORIES else message))
    return sorted(findings)


def load_deviations(path: Path = DEVIATIONS) -> dict[str, dict[str, str]]:
    """rule → {where, reason}; a deviation of a rule that is not Advisory is an error."""
    rules = tomllib.loads(path.read_text(encoding="utf-8"))["rules"]
    for rule, entry in rules.items():
        if category(rule) != ADVISORY:
            raise ValueError(f"{path}: rule {rule} is {category(rule)}; only Advisory rules "
                             "may be deviated")
        if not entry.get("reason"):
            raise ValueError(f"{path}: rule {rule} has no reason")
    return rules


def problems(findings: Sequence[Finding], deviations: dict[str, dict[str, str]]) -> list[str]:
    """One line per MISRA finding that is not allowed: Mandatory or Required, or Advisory
    and not deviated."""
    lines = []
    for f in findings:
        if f.rule not in CATEGORIES:
            continue
        kind = category(f.rule)
        if kind != ADVISORY or f.rule not in deviations:
            why = "not deviated" if kind == ADVISORY else "may not be deviated"
            lines.append(f"{f.file}:{f.line}: MISRA C:2012 rule {f.rule} ({kind}, {why})")
    return lines


def summary(findings: Sequence[Finding], deviations: dict[str, dict[str, str]],
            checked: Sequence[str], version: str) -> dict:
    """The JSON report: the findings, the problems and every rule's status."""
    misra = [f for f in findings if f.rule in CATEGORIES]
    by_rule: dict[str, list[Finding]] = {}
    for f in misra:
        by_rule.setdefault(f.rule, []).append(f)
    rules = []
    for rule in sorted(CATEGORIES, key=rule_key):
        if rule in by_rule:
            status = "deviation" if rule in deviations and category(rule) == ADVISORY else "violation"
        else:
            status = "compliant" if rule in checked else "not checked"
        rules.append({"rule": rule, "category": category(rule), "status": status,
                      "findings": len(by_rule.get(rule, [])),
                      **({"reason": deviations[rule]["reason"], "where": deviations[rule]["where"]}
                         if status == "deviation" else {})})
    return {"checker": version, "command": "cppcheck --addon=misra --std=c99 --language=c",
            "folders": list(FOLDERS), "problems": problems(findings, deviations),
            "rules": rules, "findings": [asdict(f) for f in misra],
            "other_findings": [asdict(f) for f in findings if f.rule not in CATEGORIES]}


def check_tree(root: Path = layout.GENERATED) -> dict:
    """`summary` of every C folder of the generated tree ``root`` (the folders checked at
    once, one cppcheck each, as the CPUs allow; the findings in FOLDERS' order)."""
    with concurrent.futures.ThreadPoolExecutor(min(len(FOLDERS), os.cpu_count() or 1)) as pool:
        checked = list(pool.map(
            lambda folder: check_folder(root / folder, within=root / Path(folder).parts[0]), FOLDERS))
    findings = [f for folder_findings in checked for f in folder_findings]
    return summary(findings, load_deviations(), checked_rules(), checker_version())


def write(report: dict, out: Path) -> list[Path]:
    """The JSON report and the compliance page into ``out`` (a safe output)."""
    with outputs.staged_directory(out) as staging:
        outputs.write_json(staging / layout.MISRA_JSON_FILE, report)
        (staging / layout.MISRA_PAGE_FILE).write_text(
            render("report/misra.md.j2", **report), encoding="utf-8")
    return [out / layout.MISRA_JSON_FILE, out / layout.MISRA_PAGE_FILE]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m trackslip_gen.certify.misra",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--generated", type=Path, default=layout.GENERATED,
                        help="the generated tree to check (default: the committed one)")
    parser.add_argument("--out", type=Path, default=layout.MISRA_OUT,
                        help=f"where the report and page go (default {layout.MISRA_OUT})")
    args = parser.parse_args(argv)
    try:
        report = check_tree(args.generated)
        write(report, args.out)
    except (CheckerError, outputs.OutputError, ValueError) as error:
        print(f"misra: {error}", file=sys.stderr)
        return 2 if isinstance(error, outputs.OutputError) else 1
    for line in report["problems"]:
        print(line, file=sys.stderr)
    counts = {s: sum(r["status"] == s for r in report["rules"])
              for s in ("compliant", "deviation", "violation", "not checked")}
    print(f"MISRA C:2012 on {', '.join(FOLDERS)}: " + ", ".join(f"{n} {s}" for s, n in counts.items())
          + f"; {len(report['findings'])} findings, {len(report['problems'])} problems; "
          f"wrote {args.out}")
    return 1 if report["problems"] else 0


if __name__ == "__main__":
    sys.exit(main())
