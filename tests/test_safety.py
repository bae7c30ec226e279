"""Issue 8: never lose a user's files, one line per failure, bounded adaptive integrators.

Each test reproduces one report of the issue (what happened before the fix is in its
docstring) and shows the fixed behaviour.
"""

from __future__ import annotations

import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from trackslip_gen import outputs
from trackslip_gen.cli import main
from trackslip_gen.sim.progress import ProgressBar

QUICK = ["--scenario", "paper-linear", "--set", "sim.t_end=1", "--no-figures"]


def _one_error_line(err: str) -> str:
    assert err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err, err
    return err


def _tree(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def _no_temporaries(folder: Path) -> None:
    assert not [p.name for p in folder.iterdir() if ".tmp-" in p.name or ".old-" in p.name
                or ".partial-" in p.name]


def test_a_folder_with_a_users_file_survives_out_on_it(tmp_path, capsys):
    """Before: --out DIR replaced DIR wholesale, leaving only the run's files (exit 0)."""
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "thesis.tex").write_text("months of work")
    assert main(["simulate", *QUICK, "--out", str(mine)]) == 2
    assert "holds files that trackslip-gen did not write" in _one_error_line(capsys.readouterr().err)
    assert _tree(mine) == {"thesis.tex": b"months of work"}
    _no_temporaries(tmp_path)


def test_a_users_file_added_to_an_earlier_run_is_not_deleted(tmp_path, capsys):
    run = tmp_path / "run"
    assert main(["simulate", *QUICK, "--out", str(run)]) == 0
    assert main(["simulate", *QUICK, "--set", "sim.t_end=2", "--out", str(run)]) == 0  # replaced
    assert json.loads((run / "summary.json").read_text())["final"]["t"] == 2
    (run / "notes.txt").write_text("mine")
    capsys.readouterr()
    assert main(["simulate", *QUICK, "--out", str(run)]) == 2
    _one_error_line(capsys.readouterr().err)
    assert (run / "notes.txt").read_text() == "mine" and (run / "summary.json").is_file()


@pytest.mark.parametrize("name", ["../../tests", "../x", "", ".", "..", "a/b"])
def test_a_name_with_a_path_in_it_is_refused_and_nothing_is_deleted(tmp_path, monkeypatch, capsys, name):
    """Before: the default build/sim/<name> took the name unchecked: `name=../../tests`
    deleted the repository's tests/, `name=` wiped build/sim/."""
    work = tmp_path / "work"
    (work / "build" / "sim" / "older").mkdir(parents=True)
    (work / "build" / "sim" / "older" / "summary.json").write_text("{}")
    (work / "tests").mkdir()
    (work / "tests" / "test_x.py").write_text("pass")
    (tmp_path / "x").mkdir()
    before = _tree(tmp_path)
    monkeypatch.chdir(work / "build")
    assert main(["simulate", *QUICK, "--set", f"name={name}"]) == 2
    assert "name must be a plain file name" in _one_error_line(capsys.readouterr().err)
    assert _tree(tmp_path) == before


@pytest.mark.parametrize("out", [".", "..", "/", "../.."])
def test_out_on_the_current_directory_its_parents_or_the_root_is_one_line_exit_2(
        tmp_path, monkeypatch, capsys, out):
    """Before: --out . / .. / / ended in tracebacks and left *.partial-PID folders."""
    work = tmp_path / "a" / "b"
    work.mkdir(parents=True)
    (work / "keep.txt").write_text("x")
    monkeypatch.chdir(work)
    assert main(["simulate", *QUICK, "--out", out]) == 2
    _one_error_line(capsys.readouterr().err)
    assert sorted(p.name for p in work.iterdir()) == ["keep.txt"]
    _no_temporaries(work.parent)
    _no_temporaries(tmp_path)


def test_a_symlinked_out_is_resolved_never_moved(tmp_path, capsys):
    """Before: a symlinked --out ended in a traceback. (A dangling link is refused:
    tests/sim/test_cli_edges.py.)"""
    real = tmp_path / "real"
    real.mkdir()
    link = tmp_path / "link"
    link.symlink_to(real, target_is_directory=True)
    assert main(["simulate", *QUICK, "--out", str(link)]) == 0  # the link's target is written
    assert link.is_symlink() and (real / "summary.json").is_file()
    assert main(["simulate", *QUICK, "--out", str(link)]) == 0  # and replaced, the link kept
    assert link.is_symlink() and os.readlink(link) == str(real)
    dangling_into_user_data = tmp_path / "to-mine"
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "data.csv").write_text("1")
    dangling_into_user_data.symlink_to(tmp_path / "mine")
    capsys.readouterr()
    assert main(["simulate", *QUICK, "--out", str(dangling_into_user_data)]) == 2
    _one_error_line(capsys.readouterr().err)
    assert (tmp_path / "mine" / "data.csv").read_text() == "1"


def test_a_non_utf8_slip_file_is_one_line_exit_2(tmp_path, capsys):
    """Before: a UnicodeDecodeError traceback."""
    bad = tmp_path / "slip.csv"
    bad.write_bytes(b"t,i\n0,0.1\n\xff\xfe,0.2\n")
    assert main(["simulate", *QUICK, "--set", "slip.profile=piecewise", "--set", f"slip.file={bad}",
                 "--out", str(tmp_path / "run")]) == 2
    assert "not UTF-8 text (byte 0xff" in _one_error_line(capsys.readouterr().err)
    assert not (tmp_path / "run").exists()


def test_the_readme_example_measurement_velocity_true_runs(tmp_path):
    """Before: TOML read `true` as a boolean and the README's own example failed."""
    assert main(["simulate", *QUICK, "--set", "measurement.velocity=true",
                 "--out", str(tmp_path / "run")]) == 0


def test_without_out_the_run_goes_under_the_current_directory(tmp_path, monkeypatch):
    """Before: outputs without --out were computed from the package's location."""
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", *QUICK, "--backend", "python"]) == 0
    assert (tmp_path / "build" / "sim" / "paper-linear" / "summary.json").is_file()


def _cli(*argv: str, **kwargs) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "trackslip_gen.cli", *argv], text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, **kwargs)


@pytest.mark.slow
@pytest.mark.parametrize(("signum", "status"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_in_the_middle_of_a_run_keeps_the_old_output_and_no_partial_folder(
        tmp_path, signum, status):
    """Before: Ctrl-C was a traceback; SIGTERM left *.partial-PID folders behind."""
    run = tmp_path / "run"
    assert main(["simulate", *QUICK, "--backend", "python", "--out", str(run)]) == 0
    old = _tree(run)
    proc = _cli("simulate", "--scenario", "paper-linear", "--backend", "python", "--no-figures",
                "--set", "sim.t_end=2000", "--out", str(run))
    time.sleep(4.0)  # imports done, the 2000 s run on the python backend (≈ 80 s) under way
    assert proc.poll() is None
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == status
    assert f"interrupted by {signal.Signals(signum).name}" in _one_error_line(err)
    assert _tree(run) == old
    _no_temporaries(tmp_path)


def test_a_signal_while_the_output_is_being_written_removes_the_temporary(tmp_path):
    run = tmp_path / "run"
    with outputs.staged_directory(run) as staging:
        (staging / "a.txt").write_text("first")
    with outputs.signals_raised(), pytest.raises(outputs.Interrupted), \
            outputs.staged_directory(run) as staging:
        (staging / "a.txt").write_text("second")
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(1.0)  # the handler raises here at the latest
    assert (run / "a.txt").read_text() == "first"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


@pytest.mark.slow
def test_dopri5_with_an_impossible_tolerance_ends_within_seconds(tmp_path, capsys):
    """Before: sim.rtol=1e-300 ran for minutes."""
    start = time.monotonic()
    for backend, bound in (("c_f32", "sim.max_steps = 1000000"), ("c", "sim.min_step = 1e-12")):
        assert main(["simulate", *QUICK[:2], "--backend", backend, "--set", "sim.integrator=dopri5",
                     "--set", "sim.rtol=1e-300", "--set", f"sim.atol={1e-300 if backend == 'c' else 1e-10}",
                     "--no-figures", "--out", str(tmp_path / "run")]) == 1
        err = _one_error_line(capsys.readouterr().err)
        assert "the run stopped at t = " in err and bound in err
    assert time.monotonic() - start < 120  # a bound for a hung run, not a timing assertion
    assert not (tmp_path / "run").exists()


def test_dopri5_with_a_huge_gain_exits_1_as_diverged(tmp_path, capsys):
    """Before: controller.gamma=1e12 'succeeded' with errors of 1e14 (exit 0)."""
    assert main(["simulate", *QUICK[:2], "--set", "sim.integrator=dopri5", "--set",
                 "controller.gamma=1e12", "--no-figures", "--out", str(tmp_path / "run")]) == 1
    err = _one_error_line(capsys.readouterr().err)
    assert "diverged" in err and "t = " in err
    assert not (tmp_path / "run").exists()


def test_rk4_and_dopri5_share_the_state_bound(tmp_path, capsys):
    for integrator in ("rk4", "dopri5"):
        assert main(["simulate", *QUICK, "--set", f"sim.integrator={integrator}",
                     "--set", "sim.state_bound=0.5", "--out", str(tmp_path / "run")]) == 1
        assert "exceeds sim.state_bound = 0.5" in _one_error_line(capsys.readouterr().err)


def test_the_progress_bar_is_drawn_on_a_terminal_only():
    """Before: the bar was written into logs."""

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    log, terminal, quiet = io.StringIO(), Terminal(), Terminal()
    for stream, flag in ((log, False), (terminal, False), (quiet, True)):
        bar = ProgressBar("run", stream, delay=0.0, quiet=flag)
        bar(10, 10)
        bar.close()
    assert log.getvalue() == "" and quiet.getvalue() == ""
    assert terminal.getvalue().startswith("\rrun [")


def test_figures_without_matplotlib_keep_the_data_and_say_how(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib fails
    run = tmp_path / "run"
    assert main(["simulate", *QUICK[:-1], "--out", str(run)]) == 0
    assert sorted(p.name for p in run.iterdir()) == [".trackslip-output", "summary.json",
                                                     "trajectory.csv"]
    assert "pip install 'trackslip-gen[sim]'" in capsys.readouterr().err


def test_write_json_replaces_only_its_own_files(tmp_path):
    path = tmp_path / "bench.json"
    outputs.write_json(path, {"x": 1})
    outputs.write_json(path, {"x": 2})
    assert json.loads(path.read_text()) == {"written_by": "trackslip-gen", "x": 2}
    foreign = tmp_path / "results.json"
    foreign.write_text('{"x": 0}')
    with pytest.raises(outputs.OutputError, match="trackslip-gen did not write it"):
        outputs.write_json(foreign, {"x": 3})
    assert foreign.read_text() == '{"x": 0}'
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bench.json", "results.json"]


def test_generate_and_derive_write_elsewhere_and_refuse_foreign_folders(tmp_path, capsys):
    (tmp_path / "gen" / "c").mkdir(parents=True)
    (tmp_path / "gen" / "c" / "main.c").write_text("int main(void) { return 0; }")
    assert main(["generate", "--out", str(tmp_path / "gen")]) == 2
    _one_error_line(capsys.readouterr().err)
    assert _tree(tmp_path / "gen") == {"c/main.c": b"int main(void) { return 0; }"}
    (tmp_path / "audit").mkdir()
    (tmp_path / "audit" / "mine.md").write_text("x")
    assert main(["derive", "--out", str(tmp_path / "audit")]) == 2
    assert _tree(tmp_path / "audit") == {"mine.md": b"x"}
