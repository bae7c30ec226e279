"""The ``trackslip`` command line: ``derive``, ``generate``, ``simulate``, ``report``.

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


def _simulate(args: argparse.Namespace) -> int:
    from trackslip_gen.sim import config
    from trackslip_gen.sim.errors import ConfigError

    if args.list:
        for name in config.scenario_names():
            print(f"{name:28} {config.read_table(name).get('description', '')}")
        return 0
    if args.scenario is None:
        raise UsageError("trackslip simulate: --scenario NAME is required (see --list)")
    try:
        scenario = config.load(args.scenario, args.set)
    except ConfigError as error:
        raise UsageError(f"trackslip simulate: {error}") from None
    if args.show:
        print(config.dumps(scenario), end="")
        return 0

    from trackslip_gen.native import CompileError
    from trackslip_gen.report.figures import paper_figures
    from trackslip_gen.sim import output, run
    from trackslip_gen.sim.errors import DivergenceError
    from trackslip_gen.sim.progress import ProgressBar

    out = args.out if args.out is not None else paths.BUILD / "sim" / scenario.name
    bar = ProgressBar(f"{scenario.name} on {args.backend}")
    try:
        with output.staged_directory(out) as staging:
            result = run.simulate(scenario, args.backend, bar)
            bar.close()
            written = [output.write_trajectory(result, staging / "trajectory.csv"),
                       output.write_summary(result, staging / "summary.json")]
            if not args.no_figures:
                written += paper_figures(result, staging)
    except (ConfigError, FileExistsError) as error:
        raise UsageError(f"trackslip simulate: {error}") from None
    except (DivergenceError, CompileError, OSError) as error:
        bar.close()
        print(f"error: trackslip simulate: {error}", file=sys.stderr)
        return 1
    final = run.summary(result)["final"]
    rejected = f" (+{result.rejected_steps} rejected)" if scenario.sim.integrator != "rk4" else ""
    print(f"{scenario.name} on {args.backend} ({scenario.sim.integrator}): {result.steps} steps{rejected} in "
          f"{result.wall_time_s:.3g} s; at t = {final['t']:g} s max|e| = {max(map(abs, final['e'])):.3g}, "
          f"a_hat = {final['a_hat']:.6g} (a = {final['a_true']:.6g})")
    print(f"wrote {out}/{{{', '.join(p.name for p in written)}}}")
    return 0


def _report(args: argparse.Namespace) -> int:
    from trackslip_gen.report.page import write_page

    if not args.derivation.is_file():
        raise UsageError(f"trackslip report: {args.derivation} not found; run `trackslip derive` first")
    for path in write_page(args.out, args.derivation):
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
    simulate = sub.add_parser("simulate", help="run a closed-loop scenario (Section 4) on a backend")
    simulate.add_argument("--scenario", metavar="NAME",
                          help="a shipped scenario (see --list) or a path ending in .toml")
    simulate.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                          help="override one field, e.g. --set sim.dt=0.002 or "
                               "--set initial.q=[0,-1,0.3927] (repeatable)")
    simulate.add_argument("--backend", choices=("c", "c_f32", "python", "casadi"), default="c",
                          help="generated double C, float32 C, generated Python or the CasADi "
                               "Functions (default: %(default)s)")
    simulate.add_argument("--out", type=Path, metavar="DIR",
                          help="output directory (default: build/sim/NAME)")
    simulate.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    simulate.add_argument("--list", action="store_true", help="list the shipped scenarios")
    simulate.add_argument("--show", action="store_true",
                          help="print the resolved configuration as TOML and exit")
    simulate.set_defaults(run=_simulate)
    report = sub.add_parser("report", help="assemble the derivation report and the Section 4 "
                                           "figures into one Markdown page")
    report.add_argument("--out", type=Path, default=paths.GENERATED / "report",
                        help="directory of the page and its figures (default: %(default)s)")
    report.add_argument("--derivation", type=Path, default=paths.DERIVATION_OUT / "report.md",
                        help="the derivation report to include (default: %(default)s)")
    report.set_defaults(run=_report)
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
