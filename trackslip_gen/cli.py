"""The ``trackslip`` command line: ``derive``, ``generate``, ``simulate``, ``sweep``, ``report``.

Every failure is one line on stderr, never a traceback: exit status 2 for bad input (a
wrong option, scenario value or output folder), 1 for a run that diverged or a tool that
failed, 130 after Ctrl-C and 143 after SIGTERM (the partial output removed, an earlier one
intact). ``TRACKSLIP_DEBUG=1`` shows the traceback of an unexpected error.
"""

from __future__ import annotations

import argparse
import importlib
import os
import re
import signal
import sys
import sysconfig
import time
from collections.abc import Sequence
from pathlib import Path
from typing import NoReturn

from trackslip_gen import __version__, layout, outputs
from trackslip_gen.sim.errors import ConfigError

FIGURES_HINT = "figures skipped: matplotlib is not installed (pip install 'trackslip-gen[sim]')"


class UsageError(Exception):
    """A mistake in how the command was called (exit status 2)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2
        raise UsageError(f"{self.prog}: {message}")


def _derive(args: argparse.Namespace) -> int:
    from trackslip_gen import audit
    from trackslip_gen.derive.algebra import DerivationError
    from trackslip_gen.derive.paper import claims_as_derived
    from trackslip_gen.derive.printed import READING_NOTES

    if args.update_expected and _installed(args.expected):
        raise UsageError(f"trackslip derive: --update-expected would write into the installed "
                         f"package ({args.expected}); run it in a source checkout or pass --expected")
    if args.update_expected and not audit.is_expectations(args.expected):
        raise UsageError(f"trackslip derive: --expected {args.expected} is not a file of "
                         "recorded expectations; it was left alone")
    outputs.target_directory(args.out)  # refuse a bad --out before the work
    start = time.perf_counter()
    try:  # each section's claims checked while the next sections are derived
        result = audit.run_groups(claims_as_derived(), processes=audit.default_processes())
    except DerivationError as error:
        print(f"error: the derivation failed: {error}", file=sys.stderr)
        return 1
    checked_at = time.perf_counter()
    written = audit.write_outputs(result, args.out, READING_NOTES)
    print(result.table())
    print(f"derivation and claims {checked_at - start:.2f}s, "
          f"total {time.perf_counter() - start:.2f}s; wrote {', '.join(str(p) for p in written)}")
    if args.update_expected:
        outputs.replace_file(args.expected, audit.dumps(result.expectations()))
        print(f"recorded the expectations in {args.expected}")
        return 0
    diff = audit.expectation_diff(result, args.expected)
    if diff:
        print(f"the derivation differs from {args.expected}:\n" + diff, file=sys.stderr)
        print("if the change is intended, review it and run `trackslip derive --update-expected`",
              file=sys.stderr)
        return 1
    print(f"all verdicts and derived forms match {args.expected}")
    return 0


def _slip_estimates(final: dict, arrays: list[str]) -> str:
    """The run's final slip estimate for the summary line: a_hat, or the skid law's a_hat_lr
    (its a_hat is not adapted)."""
    if "a_hat_lr" in arrays:
        return f"a_hat_lr = ({', '.join(f'{a:.6g}' for a in final['a_hat_lr'])})"
    return f"a_hat = {final['a_hat']:.6g}"


def _installed(path: Path) -> bool:
    """True when ``path`` lies inside an installed package (site-packages)."""
    roots = {Path(sysconfig.get_paths()[key]).resolve() for key in ("purelib", "platlib")}
    real = path.resolve()
    return any(real.is_relative_to(root) for root in roots)


def _generate(args: argparse.Namespace) -> int:
    from trackslip_gen.generate import generate

    for target in layout.CODE_TARGETS:  # refuse a bad --out before the work
        outputs.target_directory(target.directory(args.out))
    for path in generate(args.out):
        print(f"wrote {path}")
    return 0


def _simulate(args: argparse.Namespace) -> int:
    from trackslip_gen.sim import binder, config

    if args.list:
        names = config.scenario_names()
        width = max(map(len, names), default=0)
        for name in names:
            print(f"{name:{width}}  {config.read_table(name).get('description', '')}")
        return 0
    if args.scenario is None:
        raise UsageError("trackslip simulate: --scenario NAME is required (see --list)")
    scenario = config.load(args.scenario, args.set)
    if args.show:
        print(binder.dumps(scenario), end="")
        return 0

    from trackslip_gen.report.figures import paper_figures
    from trackslip_gen.sim import output, run
    from trackslip_gen.sim.progress import ProgressBar

    out = args.out if args.out is not None else layout.SIM_OUT / scenario.name
    outputs.target_directory(out)  # refuse a bad --out before the run
    bar = ProgressBar(f"{scenario.name} on {args.backend}", quiet=args.quiet)
    try:
        result = run.simulate(scenario, args.backend, bar)
    finally:
        bar.close()
    with outputs.staged_directory(out) as staging:
        written = [output.write_trajectory(result, staging / layout.TRAJECTORY_FILE),
                   output.write_summary(result, staging / layout.SUMMARY_FILE)]
        if result.engine is not None:
            written.append(output.write_engine(result, staging / layout.ENGINE_FILE))
        if result.adapted_estimates():
            written.append(output.write_estimates(result, staging / layout.ESTIMATES_FILE))
        if not args.no_figures:
            try:
                written += paper_figures(result, staging)
            except ModuleNotFoundError as error:
                if error.name != "matplotlib":
                    raise
                print(FIGURES_HINT, file=sys.stderr)
    final = run.summary(result)["final"]
    rejected = f" (+{result.rejected_steps} rejected)" if scenario.sim.integrator != "rk4" else ""
    steps = "steps"
    if scenario.controller.period:
        steps = f"controller steps every {scenario.controller.period:g} s"
    print(f"{scenario.name} on {args.backend} ({scenario.sim.integrator}): {result.steps} {steps}"
          f"{rejected} in "
          f"{result.wall_time_s:.3g} s; at t = {final['t']:g} s max|e| = {max(map(abs, final['e'])):.3g}, "
          f"{_slip_estimates(final, result.adapted_estimates())} (a = {final['a_true']:.6g})")
    print(f"wrote {out}/{{{', '.join(p.name for p in written)}}}")
    return 0


def _require(command: str, modules: tuple[str, ...], extra: str, purpose: str) -> None:
    """A UsageError naming the extra to install when one of ``modules`` is missing."""
    for name in modules:
        try:
            importlib.import_module(name)
        except ModuleNotFoundError:
            raise UsageError(f"trackslip {command} needs {name} {purpose}, which is not installed: "
                             f"pip install 'trackslip-gen[{extra}]'") from None


def _sweep(args: argparse.Namespace) -> int:
    _require("sweep", ("pandas", "pyarrow", "dask.distributed"), "sweep", "for campaigns")
    from trackslip_gen.sim.progress import ProgressBar
    from trackslip_gen.sweep import campaign, spec
    from trackslip_gen.sweep.report import write_report

    if args.batch is not None and args.batch <= 0:
        raise UsageError(f"trackslip sweep: --batch must be > 0, got {args.batch}")
    if args.scheduler is not None and not re.fullmatch(r"([a-z]+://)?\[?[\w.:-]+\]?:\d+", args.scheduler):
        raise UsageError(f"trackslip sweep: --scheduler expects an address like tcp://HOST:PORT, "
                         f"got {args.scheduler!r}")
    if args.workers is not None and args.workers <= 0:
        raise UsageError(f"trackslip sweep: --workers must be > 0, got {args.workers}")
    if args.max_runs <= 0:
        raise UsageError(f"trackslip sweep: --max-runs must be > 0, got {args.max_runs}")
    campaign_spec = spec.read(args.spec)  # every spec error before any work
    workers, notice = campaign.worker_count(args.workers)
    if notice and args.scheduler is None:
        print(notice, file=sys.stderr)
    campaign.check_size(campaign_spec, args.backend, workers, args.max_runs)
    batch = args.batch or campaign.batch_size(campaign_spec, args.backend, workers, args.out)
    # campaign.execute checks --out (new, empty or this campaign's) before it starts a cluster
    bar = ProgressBar(f"sweep of {campaign_spec.total} runs", quiet=args.quiet)
    def dashboard(address: str) -> None:
        print(f"Dask dashboard: {address}", file=sys.stderr)

    try:
        summary = campaign.execute(campaign_spec, args.out, args.scheduler, args.backend,
                                   batch, workers, bar, dashboard if args.dashboard else None)
    except (outputs.Interrupted, KeyboardInterrupt) as error:
        error.batches_kept = campaign.batches_written(args.out)  # for the last line (main)
        raise
    finally:
        bar.close()
    written = [layout.RESULTS_FILE, layout.SUMMARY_FILE]
    folder = outputs.target_directory(args.out)
    written += [p.relative_to(folder).as_posix()
                for p in write_report(args.out, campaign_spec, campaign.read_results(args.out), summary,
                                      figures=not args.no_figures)]
    rate = summary["runs_per_s"]
    if summary["batches_resumed"] == summary["batches"]:
        how = f"all {summary['batches']} batches were written before"
    else:
        workers_text = f"{summary['workers']} worker" + ("s" if summary["workers"] != 1 else "")
        how = (f"{summary['runs_computed']} computed on {workers_text}"
               + (f", {rate:.4g} runs/s" if rate else "")
               + f"; {summary['batches_resumed']} of {summary['batches']} batches resumed")
    print(f"sweep: {summary['runs']} runs ({how}): " + ", ".join(
        f"{summary[status]} {status}" for status in campaign.metrics.STATUSES)
        + f"; {summary['tracked']} tracked to max|e| < {summary['tracking_max_e']:g}")
    print(f"wrote {args.out}/{{{', '.join(written)}}}")
    return 0


def _report(args: argparse.Namespace) -> int:
    from trackslip_gen.report.page import write_page

    if not args.derivation.is_file():
        raise UsageError(f"trackslip report: {args.derivation} not found; run `trackslip derive` first")
    _require("report", ("matplotlib",), "sim", "for the page's figures")
    outputs.target_directory(args.out)  # refuse a bad --out before the work
    for path in write_page(args.out, args.derivation):
        print(f"wrote {path}")
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="trackslip", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"trackslip-gen {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    derive = sub.add_parser("derive", help="rederive the paper and check every printed claim")
    derive.add_argument("--out", type=Path, default=layout.DERIVATION_OUT,
                        help=f"directory for {layout.AUDIT_FILE} and {layout.DERIVATION_REPORT_FILE} "
                             "(default: %(default)s)")
    derive.add_argument("--expected", type=Path, default=layout.EXPECTED,
                        help="the recorded verdicts and derived forms to compare with "
                             "(default: derive/expected.json of the package)")
    derive.add_argument("--update-expected", action="store_true",
                        help="record this run's verdicts and derived forms as the expectations")
    derive.set_defaults(run=_derive)
    generate = sub.add_parser("generate", help="write the C, float32 C and Python code")
    generate.add_argument("--out", type=Path, default=layout.GENERATED_OUT,
                          help="root of the generated tree: "
                               f"{', '.join(f'{t.folder}/' for t in layout.CODE_TARGETS)} "
                               "(default: %(default)s)")
    generate.set_defaults(run=_generate)
    simulate = sub.add_parser("simulate", help="run a closed-loop scenario (Section 4) on a backend")
    simulate.add_argument("--scenario", metavar="NAME",
                          help="a shipped scenario (see --list) or a path ending in .toml")
    simulate.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                          help="override one field, read as its type: --set sim.dt=.002, "
                               "--set initial.q=[0,-1,0.3927], --set name=42 (repeatable)")
    simulate.add_argument("--backend", choices=layout.BACKENDS, default="c",
                          help="generated double C, float32 C, generated Python or the CasADi "
                               "Functions (default: %(default)s)")
    simulate.add_argument("--out", type=Path, metavar="DIR",
                          help="output directory: new, empty or an earlier run's "
                               "(default: build/sim/NAME under the current directory)")
    simulate.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    simulate.add_argument("--quiet", action="store_true", help="no progress bar")
    simulate.add_argument("--list", action="store_true", help="list the shipped scenarios")
    simulate.add_argument("--show", action="store_true",
                          help="print the resolved configuration as TOML and exit")
    simulate.set_defaults(run=_simulate)
    sweep = sub.add_parser("sweep", help="a campaign of closed loops over sampled scenario keys, "
                                         "on Dask (see the documentation's Campaigns page)")
    sweep.add_argument("spec", type=Path, metavar="SPEC.toml", help="the campaign spec")
    sweep.add_argument("--out", type=Path, metavar="DIR", required=True,
                       help="campaign folder: new, empty, or this campaign's (resumes it)")
    sweep.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                       help="an existing Dask scheduler (default: a LocalCluster, one worker per core)")
    sweep.add_argument("--workers", type=int, metavar="N",
                       help="workers of the LocalCluster (default and most: one per core)")
    sweep.add_argument("--max-runs", type=int, default=10**7, metavar="N",
                       help="refuse a larger campaign before any work, with its estimated time "
                            "(default: %(default)s)")
    sweep.add_argument("--dashboard", action="store_true",
                       help="serve Dask's dashboard on 127.0.0.1 and print its address "
                            "(default: no dashboard)")
    sweep.add_argument("--batch", type=int, metavar="RUNS",
                       help="runs per Dask task and per batch file (default: those of the campaign "
                            "in --out, else about 0.5 s of runs a task at the cost measured on a few)")
    sweep.add_argument("--backend", choices=layout.BACKENDS, default="c",
                       help="the backend of every run, as for simulate (default: %(default)s)")
    sweep.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    sweep.add_argument("--quiet", action="store_true", help="no progress bar")
    sweep.set_defaults(run=_sweep)
    report = sub.add_parser("report", help="assemble the derivation report and the Section 4 "
                                           "figures into one Markdown page")
    report.add_argument("--out", type=Path, default=layout.REPORT_OUT,
                        help="directory of the page and its figures (default: %(default)s)")
    report.add_argument("--derivation", type=Path, default=layout.DERIVATION_REPORT,
                        help="the derivation report to include (default: the package's "
                             f"{layout.DERIVATION_OUT / layout.DERIVATION_REPORT_FILE})")
    report.set_defaults(run=_report)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``trackslip`` console script."""
    from trackslip_gen.native import CompileError
    from trackslip_gen.sim.errors import DivergenceError

    try:
        with outputs.signals_raised():
            args = _parser().parse_args(argv)
            return args.run(args)
    except (UsageError, ConfigError, outputs.OutputError) as error:
        prefix = "" if isinstance(error, UsageError) else f"trackslip {_command(argv)}: "
        print(f"error: {prefix}{_one_line(error)}", file=sys.stderr)
        return 2
    except (DivergenceError, CompileError, OSError) as error:
        print(f"error: trackslip {_command(argv)}: {_one_line(error)}", file=sys.stderr)
        return 1
    except (outputs.Interrupted, KeyboardInterrupt) as error:
        signum = getattr(error, "signum", signal.SIGINT)
        batches = getattr(error, "batches_kept", None)
        kept = ("no partial output was kept" if batches is None else "no batch was written yet"
                if batches == 0 else f"the {batches} batches written so far are kept: rerun with the "
                "same --out to resume")
        print(f"error: interrupted by {signal.Signals(signum).name}; {kept}", file=sys.stderr)
        return 128 + signum
    except Exception as error:
        if os.environ.get("TRACKSLIP_DEBUG"):
            raise
        print(f"error: trackslip {_command(argv)}: unexpected {type(error).__name__}: "
              f"{_one_line(error)} (TRACKSLIP_DEBUG=1 shows the traceback)", file=sys.stderr)
        return 1


def _command(argv: Sequence[str] | None) -> str:
    words = list(sys.argv[1:] if argv is None else argv)
    return next((w for w in words if not w.startswith("-")), "")


def _one_line(error: BaseException) -> str:
    """The message on one line: a compiler's diagnostics are shortened to their first line."""
    text = str(error).strip() or type(error).__name__
    lines = text.splitlines()
    return lines[0] + (f" (+{len(lines) - 1} more lines)" if len(lines) > 1 else "")


def console() -> NoReturn:
    """The ``trackslip`` console script: `main`, then the exit without the interpreter's
    teardown (which frees SymPy's objects one by one: 0.1-0.2 s of every command, as mypy
    found for its own) when no child process or other thread is left for it to wait for."""
    import multiprocessing
    import threading

    code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    if not multiprocessing.active_children() and threading.active_count() == 1:
        os._exit(code)
    sys.exit(code)


if __name__ == "__main__":
    console()
