"""``trackslip simulate`` and ``trackslip report``: outputs, listings, one-line errors."""

from __future__ import annotations

import csv
import io
import json
import os
import re
import subprocess
import sys

import pytest

from trackslip_gen.cli import main
from trackslip_gen.report.figures import paper_figures
from trackslip_gen.sim import config
from trackslip_gen.sim.output import COLUMNS
from trackslip_gen.sim.progress import ProgressBar
from trackslip_gen.sim.run import simulate

REQUIRED = ("t,X,Y,psi,omega_L,omega_R,X_r,Y_r,psi_r,e1,e2,e3,e4,e5,a_hat,a_true,i,tau_L,tau_R")


@pytest.mark.slow
def test_simulate_writes_the_trajectory_summary_and_figures(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", "--scenario", "paper-linear", "--set", "sim.t_end=35",
                 "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == \
        [".trackslip-output", "a_hat.png", "errors.png", "path.png", "summary.json", "trajectory.csv"]
    with (out / "trajectory.csv").open() as handle:
        rows = list(csv.reader(handle))
    assert ",".join(rows[0]) == ",".join(COLUMNS) and ",".join(COLUMNS).startswith(REQUIRED + ",")
    assert len(rows) == 1 + 3501
    last = dict(zip(rows[0], map(float, rows[-1]), strict=True))
    assert last["t"] == 35 and last["i"] == 0.25 and last["a_true"] == pytest.approx(4 / 3)
    summary = json.loads((out / "summary.json").read_text())
    assert {"final", "peak_abs_e", "segments", "wall_time_s", "backend", "steps"} <= set(summary)
    assert [s["t_end"] for s in summary["segments"]] == [30, 35]
    assert "a_hat_end" in summary["segments"][0] and "rms_e" in summary["segments"][0]
    assert "paper-linear on c (rk4): 35000 steps" in capsys.readouterr().out
    assert [p.name for p in tmp_path.iterdir()] == ["run"]


def test_dopri5_reports_its_accepted_and_rejected_steps(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", "--scenario", "paper-linear", "--set", "sim.integrator=dopri5",
                 "--no-figures", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["integrator"] == "dopri5" and summary["samples"] == 8001
    steps, rejected = summary["steps"], summary["rejected_steps"]
    assert 0 < rejected < steps < 80000
    assert f"paper-linear on c (dopri5): {steps} steps (+{rejected} rejected) in" in capsys.readouterr().out


@pytest.mark.slow
def test_simulate_replaces_an_older_output_directory(tmp_path):
    out = tmp_path / "run"
    assert main(["simulate", "--scenario", "paper-circular", "--set", "sim.t_end=1",
                 "--out", str(out)]) == 0
    assert main(["simulate", "--scenario", "paper-circular", "--set", "sim.t_end=1",
                 "--backend", "python", "--no-figures", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == [".trackslip-output", "summary.json", "trajectory.csv"]
    assert json.loads((out / "summary.json").read_text())["backend"] == "python"


def test_list_and_show(capsys):
    assert main(["simulate", "--list"]) == 0
    listing = capsys.readouterr().out
    assert all(name in listing for name in config.scenario_names()) and "interpreted" in listing
    # one column of names, each followed by a gap, however long the longest name is
    starts = {re.match(r"\S+ +", line).end() for line in listing.splitlines()}
    assert starts == {max(map(len, config.scenario_names())) + 2}
    assert main(["simulate", "--scenario", "paper-linear", "--set", "sim.dt=0.002", "--show"]) == 0
    shown = capsys.readouterr().out
    assert "[sim]\nt_end = 80.0\ndt = 0.002\n" in shown and 'law = "derived"' in shown


@pytest.mark.parametrize(("arguments", "code"), [(["simulate", "--list"], 0),
                                               (["simulate", "--scenario", "nope"], 2)])
def test_the_console_script_keeps_its_output_and_exit_status(arguments, code):
    """`cli.console` ends the process without the interpreter's teardown: what was printed to
    a pipe (block-buffered) must still arrive, and main's status must be the process's."""
    buffered = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    done = subprocess.run([sys.executable, "-m", "trackslip_gen.cli", *arguments],
                          capture_output=True, text=True, check=False, env=buffered)
    assert done.returncode == code, done.stderr
    if code == 0:
        assert all(name in done.stdout for name in config.scenario_names())
    else:
        assert done.stderr.startswith("error: ") and len(done.stderr.splitlines()) == 1


@pytest.mark.parametrize("arguments", [
    ["--scenario", "nope"],
    ["--scenario", "paper-linear", "--set", "robot.r=0"],
    ["--scenario", "paper-linear", "--set", "slip.level=1.2"],
    ["--scenario", "paper-linear", "--set", "sim.dt=-1"],
    ["--scenario", "paper-linear", "--set", "controller.k=[6,8,6,-10]"],
    ["--scenario", "paper-linear", "--set", "robot.I=inf"],
    ["--scenario", "paper-linear", "--set", "robot.mass=1"],
    ["--scenario", "paper-linear", "--set", "sim.integrator=cvodes"],
    ["--scenario", "paper-linear", "--set", "sim.integrator=dopri5", "--backend", "python"],
    ["--scenario", "paper-linear", "--backend", "fortran"],
    [],
])
def test_bad_input_exits_2_with_one_line_and_no_output(tmp_path, capsys, arguments):
    out = tmp_path / "run"
    assert main(["simulate", *arguments, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_malformed_toml_exits_2(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("name = [1,\n")
    assert main(["simulate", "--scenario", str(bad), "--out", str(tmp_path / "run")]) == 2
    assert "malformed TOML" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


def test_a_diverging_run_exits_1_naming_the_time_and_leaves_nothing(tmp_path, capsys):
    assert main(["simulate", "--scenario", "paper-linear", "--set", "sim.dt=0.5",
                 "--out", str(tmp_path / "run")]) == 1
    err = capsys.readouterr().err
    assert re.search(r"diverged at t = \d s", err) and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_bar_draws_only_after_its_delay():
    quiet, shown = _Terminal(), _Terminal()
    ProgressBar("run", quiet, delay=60.0)(5, 10)
    bar = ProgressBar("run", shown, delay=0.0)
    bar(5, 10)
    bar(10, 10)
    bar.close()
    assert quiet.getvalue() == ""
    assert "run [###############...............]  50%" in shown.getvalue()
    assert shown.getvalue().endswith("100%   0.0 s\n")


@pytest.mark.slow
def test_figures_are_deterministic(tmp_path):
    result = simulate(config.load("paper-circular", ["sim.t_end=5"]), "c")
    first, second = tmp_path / "a", tmp_path / "b"
    first.mkdir()
    second.mkdir()
    names = [p.name for p in paper_figures(result, first)]
    paper_figures(result, second)
    assert names == ["errors.png", "path.png", "a_hat.png"]
    for name in names:
        data = (first / name).read_bytes()
        assert data == (second / name).read_bytes() and data.startswith(b"\x89PNG")
        assert b"Software" not in data


@pytest.mark.slow
def test_report_assembles_the_page(tmp_path, capsys):
    derivation = tmp_path / "report.md"
    derivation.write_text("# Derivation audit\n\n## Errata\n\ntext\n")
    out = tmp_path / "page"
    assert main(["report", "--out", str(out), "--derivation", str(derivation)]) == 0
    page = (out / "README.md").read_text()
    assert "## Derivation audit\n\n### Errata" in page
    for name in ("paper-linear", "paper-circular"):
        for figure in ("errors", "path", "a_hat"):
            assert f"(figures/{name}-{figure}.png)" in page
            assert (out / "figures" / f"{name}-{figure}.png").is_file()
    assert "| paper-circular-as-printed | wheel odometry" in page and "**not met**" in page
    assert main(["report", "--out", str(out), "--derivation", str(tmp_path / "none.md")]) == 2
    assert "run `trackslip derive` first" in capsys.readouterr().err
