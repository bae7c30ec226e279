"""The generated pages of docs/ are fresh: regenerated into a temporary folder they equal
the committed ones (as tests/test_generated.py does for generated/), and a change of the
command line's help or of the scenario schema makes them stale."""

from __future__ import annotations

import dataclasses
import difflib
from pathlib import Path

import pytest

from trackslip_gen import cli, contract, outputs
from trackslip_gen.docs import cli_reference, contract_reference, scenario_reference, site
from trackslip_gen.sim import config

ROOT = Path(__file__).resolve().parents[2]


def _files(folder: Path) -> dict[str, str]:
    return {p.name: p.read_text(encoding="utf-8") for p in sorted(folder.iterdir())
            if p.is_file() and p.name != outputs.MARKER}


def _diff(old: str, new: str, name: str) -> str:
    return "\n".join(list(difflib.unified_diff(old.splitlines(), new.splitlines(), f"docs/{name}",
                                               "fresh", lineterm=""))[:60])


@pytest.fixture(scope="module")
def fresh(tmp_path_factory) -> Path:
    docs = tmp_path_factory.mktemp("docs")
    site.write(docs, ROOT / "docs" / "data" / "bench")
    return docs


@pytest.mark.parametrize("folder", list(site.pages()))
def test_the_committed_pages_are_the_fresh_ones(fresh, folder, monkeypatch):
    committed, regenerated = _files(ROOT / "docs" / folder), _files(fresh / folder)
    assert committed.keys() == regenerated.keys(), f"docs/{folder} is stale; run `make docs`"
    for name, text in regenerated.items():
        assert committed[name] == text, (f"docs/{folder}/{name} is stale; run `make docs`:\n"
                                         + _diff(committed[name], text, f"{folder}/{name}"))


def test_a_changed_help_text_makes_the_cli_reference_stale(monkeypatch):
    committed = (ROOT / "docs" / "reference" / "cli.md").read_text(encoding="utf-8")
    parser = cli._parser

    def changed():
        p = parser()
        sub = next(a for a in p._actions if a.dest == "command")
        option = next(a for a in sub.choices["simulate"]._actions if a.dest == "quiet")
        option.help = "no progress bar, nor anything else"
        return p

    assert cli_reference.render() == committed
    monkeypatch.setattr(cli, "_parser", changed)
    assert cli_reference.render() != committed


def test_a_changed_default_makes_the_scenario_reference_stale(monkeypatch):
    committed = (ROOT / "docs" / "reference" / "scenario-keys.md").read_text(encoding="utf-8")
    assert scenario_reference.render() == committed
    monkeypatch.setattr(dataclasses.fields(config.Sim)[1], "default", 2e-3)  # sim.dt
    assert "| `sim.dt` | number | `0.002` |" in scenario_reference.render()


def test_the_contract_page_has_a_row_per_input_with_who_passes_it(monkeypatch):
    """Rendered from the table and the kernels: an input one law takes is named with that
    law, an input with no API pointer shows none, and a row added to the table appears."""
    page = contract_reference.render()
    assert "| `theta_hat` | estimate of 1 - i (corrected design) | controller: corrected | " \
           "`&ctl->theta_hat` | — (computed inside, from z) |" in page
    assert "| `z` | the closed loop's state at the stage | closed loop: every law | — | " \
           "the integrator, at each stage |" in page
    extra = contract.Source("tau_min", "a new input", api="limits->tau_min", scenario=lambda s: (0.0,))
    monkeypatch.setattr(contract, "TABLE", (*contract.TABLE, extra))
    monkeypatch.setattr(contract, "SOURCES", {**contract.SOURCES, "tau_min": extra})
    assert "| `tau_min` | a new input | — | `limits->tau_min` | the scenario's values |" \
           in contract_reference.render()
