"""Every generated page of the site, by folder, and writing them.

``docs/reference/`` (the command line, the scenario keys, the generated functions, the C
API's error codes, the contract table, the make targets, the modules) and ``docs/benchmarks/`` (from
``docs/data/bench/``) are tool-owned folders: written whole through a temporary sibling
(trackslip_gen.outputs), never edited by hand. The hand-written pages link into them.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

from trackslip_gen import outputs
from trackslip_gen.docs import (
    api_reference,
    bench_pages,
    cli_reference,
    contract_reference,
    make_reference,
    module_reference,
    scenario_reference,
)

DOCS = Path("docs")
REFERENCE: dict[str, Callable[[], str]] = {
    "cli.md": cli_reference.render,
    "scenario-keys.md": scenario_reference.render,
    "functions.md": api_reference.functions,
    "error-codes.md": api_reference.errors,
    "contract.md": contract_reference.render,
    "make-targets.md": make_reference.render,
    "modules.md": module_reference.render,
}


def pages(data: Path = bench_pages.DATA) -> dict[str, dict[str, str]]:
    """{folder under docs/: {file name: text}} of every generated page."""
    return {"reference": {name: render() for name, render in REFERENCE.items()},
            "benchmarks": bench_pages.pages(data)}


def write(docs: Path = DOCS, data: Path = bench_pages.DATA) -> list[Path]:
    """Write every generated folder into ``docs``; returns the folders written."""
    written = []
    for folder, files in pages(data).items():
        with outputs.staged_directory(docs / folder) as staging:
            for name, text in files.items():
                (staging / name).write_text(text, encoding="utf-8")
        written.append(docs / folder)
    return written


def take(json_files: list[Path], data: Path = bench_pages.DATA) -> list[Path]:
    """Copy benchmark JSON files (written by trackslip-gen where a benchmark with a page
    writes it) into ``data`` under the page's name, unchanged; a ValueError names a file
    that is neither."""
    copied = []
    for path in json_files:
        benchmark = next((b for b in bench_pages.BENCHMARKS if b.written.parts[-2:] == path.parts[-2:]), None)
        text = path.read_text(encoding="utf-8")
        if benchmark is None or json.loads(text).get("written_by") != outputs.SIGNATURE:
            raise ValueError(f"{path} is not the JSON of a benchmark with a page (one of "
                             f"{', '.join(str(b.written) for b in bench_pages.BENCHMARKS)}, "
                             "written by trackslip-gen)")
        data.mkdir(parents=True, exist_ok=True)
        copied.append(outputs.replace_file(data / benchmark.json, text))
    return copied
