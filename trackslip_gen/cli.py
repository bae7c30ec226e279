"""The ``trackslip`` command line: ``derive``, ``generate`` (and later stages of the pipeline).

Errors are one line on stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from trackslip_gen import __version__, paths


class UsageError(Exception):
    """A mistake in how the command was called (exit status 2)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2
        raise UsageError(f"{self.prog}: {message}")


def _derive(args: argparse.Namespace) -> int:
    from derive.algebra import DerivationError
    from derive.paper import all_claims, derive_all
    from derive.printed import READING_NOTES
    from trackslip_gen import audit

    start = time.perf_counter()
    try:
        derivation = derive_all()
    except DerivationError as error:
        print(f"error: the derivation failed: {error}", file=sys.stderr)
        return 1
    derived_at = time.perf_counter()
    result = audit.run(all_claims(derivation))
    checked_at = time.perf_counter()
    written = audit.write_outputs(result, args.out, READING_NOTES)
    print(result.table())
    print(f"derivation {derived_at - start:.2f}s, claims {checked_at - derived_at:.2f}s, "
          f"total {time.perf_counter() - start:.2f}s; wrote {', '.join(str(p) for p in written)}")
    if args.update_expected:
        paths.EXPECTED.write_text(audit.dumps(result.expectations()), encoding="utf-8")
        print(f"recorded the expectations in {paths.EXPECTED}")
        return 0
    diff = audit.expectation_diff(result, paths.EXPECTED)
    if diff:
        print("the derivation differs from derive/expected.json:\n" + diff, file=sys.stderr)
        print("if the change is intended, review it and run `trackslip derive --update-expected`",
              file=sys.stderr)
        return 1
    print("all verdicts and derived forms match derive/expected.json")
    return 0


def _generate(args: argparse.Namespace) -> int:
    from trackslip_gen.generate import generate

    for path in generate(args.out):
        print(f"wrote {path}")
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="trackslip", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"trackslip-gen {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    derive = sub.add_parser("derive", help="rederive the paper and check every printed claim")
    derive.add_argument("--out", type=Path, default=paths.DERIVATION_OUT,
                        help="directory for audit.json and report.md (default: %(default)s)")
    derive.add_argument("--update-expected", action="store_true",
                        help="record this run's verdicts and derived forms as the expectations")
    derive.set_defaults(run=_derive)
    generate = sub.add_parser("generate", help="write the C, float32 C and Python code to generated/")
    generate.add_argument("--out", type=Path, default=paths.GENERATED,
                          help="root of the generated tree (default: %(default)s)")
    generate.set_defaults(run=_generate)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``trackslip`` console script."""
    try:
        args = _parser().parse_args(argv)
        return args.run(args)
    except UsageError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
