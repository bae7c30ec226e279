"""Benchmark scripts: each prints a table and writes JSON under build/bench/ (never a test)."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path


def main(doc: str, name: str, study: Callable[[], dict], table: Callable[[dict], str]) -> None:
    """A study's command line: ``--out`` (default build/bench/NAME) refused before the work
    when it is not the tool's to write (one line, exit 2), then the study, its table printed,
    its JSON written with the commit and machine it was measured on."""
    from trackslip_gen import outputs
    from trackslip_gen.bench import provenance
    from trackslip_gen.layout import BENCH_OUT

    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("--out", type=Path, default=BENCH_OUT / name)
    args = parser.parse_args()
    try:
        outputs.json_target(args.out)
    except outputs.OutputError as error:
        parser.exit(2, f"error: {error}\n")
    measured_on = provenance.record()
    result = {**study(), "provenance": measured_on}
    print(table(result))
    print(f"wrote {outputs.write_json(args.out, result)}")
