"""The benchmark pages, rendered from the benchmarks' JSON only.

A benchmark (trackslip_gen.bench, and ``make mcu``) writes its JSON under build/ with the
commit and machine it was measured on (trackslip_gen.bench.provenance). ``python -m
trackslip_gen.docs --take build/bench/NAME.json`` copies one into ``docs/data/bench/``
(committed, so that a fresh clone builds the site); each page of ``docs/benchmarks/`` is
rendered from the copy by the benchmark's own table function, under a line naming where it
was measured. Nothing here runs a benchmark or types a figure.
"""

from __future__ import annotations

import importlib
import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from trackslip_gen.docs.markdown import cell, docstring, page, table
from trackslip_gen.layout import BENCH_OUT, MCU_BUILD

DATA = Path("docs") / "data" / "bench"


@dataclass(frozen=True)
class Benchmark:
    """A benchmark page: its JSON (where the benchmark writes it, and its copy's name), the
    module that measured it and that module's table of the JSON."""

    json: str  # the copy's name in docs/data/bench/
    title: str
    make: str
    module: str
    table: str  # the module's function of the JSON's dict (or of its entry `select`) to text
    source: Path | None = None  # where the benchmark writes it (default build/bench/<json>)
    select: str | None = None
    fixed_width: bool = False  # a plain-text table, shown as such

    @property
    def page(self) -> str:
        return self.json.removesuffix(".json").replace("_", "-") + ".md"

    @property
    def written(self) -> Path:
        return self.source or BENCH_OUT / self.json

    def render_table(self, data: dict) -> str:
        function: Callable[[dict], str] = getattr(importlib.import_module(self.module), self.table)
        text = function(data[self.select] if self.select else data)
        return f"```text\n{text}\n```" if self.fixed_width else text


BENCHMARKS = (
    Benchmark("controller_calls.json", "Controller calls per backend", "make bench",
              "trackslip_gen.bench.controller_calls", "table"),
    Benchmark("sampling.json", "The sampled loop: control period and delay", "make sampling",
              "trackslip_gen.bench.sampling", "tables"),
    Benchmark("estimation.json", "The loop through the slip estimator", "make estimation",
              "trackslip_gen.bench.estimation", "table"),
    Benchmark("skid_identification.json", "The skid EKF on the MuJoCo plant's record",
              "make skid-identification", "trackslip_gen.bench.skid_identification", "table"),
    Benchmark("estimator_cost.json", "The estimator kernels on the Cortex-M4F",
              "make estimator-cost", "trackslip_gen.bench.estimator_cost", "table"),
    Benchmark("sweep.json", "Campaigns against JAX + diffrax", "make bench-sweep",
              "trackslip_gen.bench.sweep", "table", fixed_width=True),
    Benchmark("mcu.json", "Microcontroller cost (QEMU)", "make mcu", "trackslip_gen.mcu.report", "table",
              source=MCU_BUILD / "report.json", select="targets", fixed_width=True),
)


def provenance(data: dict) -> str:
    """The line naming the commit and machine of a benchmark's JSON."""
    record = data.get("provenance")
    if record is None:
        return ("**Measured on:** not recorded in this JSON (it predates "
                "trackslip_gen.bench.provenance); rerun the benchmark to record it.")
    m = record["machine"]
    load = ", ".join(f"{x:.2f}" for x in m["load_average"]) if m.get("load_average") else "not known"
    return (f"**Measured on:** commit `{record['commit']}`, machine `{m['node']}` ({m['cpu']}, "
            f"{m['cpus']} CPUs, {m['system']}, Python {m['python']}; load average {load} at the start).")


def render(benchmark: Benchmark, data: dict) -> str:
    """One benchmark's page."""
    module = importlib.import_module(benchmark.module)
    return page(benchmark.title, f"{DATA / benchmark.json}",
                provenance(data),
                f"Rendered from [`{benchmark.json}`](../data/bench/{benchmark.json}), written by "
                f"`{benchmark.make}` (`{benchmark.module}`); every figure below is the JSON's. "
                "Timings depend on what else the machine ran: compare figures of one run only.",
                benchmark.render_table(data),
                '??? note "How it is measured (the module\'s docstring)"\n\n'
                + "\n".join(f"    {line}" if line else "" for line in docstring(module).splitlines()))


def index(available: dict[Benchmark, dict]) -> str:
    """docs/benchmarks/index.md: the benchmark pages and where each was measured."""
    rows = [(f"[{b.title}]({b.page})", f"`{b.make}`", cell(provenance(data).split(":** ", 1)[1]))
            for b, data in available.items()]
    return page("Benchmarks", f"{DATA}/*.json",
                "Each benchmark is a script that prints a table and writes JSON under `build/bench/`; "
                "the pages here are rendered from the copies in `docs/data/bench/` (tests never "
                "assert on time). The MuJoCo plant study has its own page, with figures: "
                "[the plant study](../plant-study/README.md).",
                table(("benchmark", "command", "measured on"), rows))


def pages(data: Path = DATA) -> dict[str, str]:
    """{file name: text} of docs/benchmarks/ for every benchmark whose JSON is in ``data``."""
    available = {b: json.loads((data / b.json).read_text(encoding="utf-8"))
                 for b in BENCHMARKS if (data / b.json).is_file()}
    return {**{b.page: render(b, d) for b, d in available.items()}, "index.md": index(available)}
