"""Campaign specs: every bad spec is one line and exit 2 before any work, no folder made;
the run list is deterministic from the seed."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from trackslip_gen.cli import main
from trackslip_gen.sim.errors import ConfigError
from trackslip_gen.sweep import spec

BASE = {"base": "paper-linear", "runs": 4, "seed": 1, "set": {"sim.t_end": 2.0}}

BAD = {
    "unknown axis key": ({"axes": {"plant.mass": {"uniform": [0.6, 0.9]}}}, "unknown key 'plant.mass'"),
    "unknown set key": ({"set": {"sim.t_end": 2.0, "sim.tend": 3.0}}, "unknown key 'sim.tend'"),
    "empty axis": ({"axes": {"plant.m": {"grid": []}}}, "non-empty list"),
    "uniform low > high": ({"axes": {"plant.m": {"uniform": [0.9, 0.6]}}}, "low 0.9 > high 0.6"),
    "runs = 0": ({"runs": 0}, "runs must be an integer > 0, got 0"),
    "runs < 0": ({"runs": -3}, "runs must be an integer > 0, got -3"),
    "axis and set": ({"set": {"sim.t_end": 2.0, "plant.m": 0.8},
                      "axes": {"plant.m": {"grid": [0.7, 0.9]}}}, "both an axis and a [set] entry"),
    "unknown distribution": ({"axes": {"plant.m": {"normal": [0.8, 0.1]}}}, "unknown distribution 'normal'"),
    "unknown top-level key": ({"run": 3}, "unknown key 'run'"),
    "bad choice value": ({"axes": {"controller.law": {"choice": ["derived", "nope"]}}}, "nope"),
    "out of range": ({"axes": {"slip.level": {"uniform": [0.0, 1.5]}}}, "slip.level"),
    "uniform on a string key": ({"axes": {"controller.law": {"uniform": [0.0, 1.0]}}}, "real-valued"),
    "unknown base": ({"base": "no-such-scenario"}, "unknown scenario"),
}


def _toml(table: dict) -> str:
    def value(v):
        if isinstance(v, str):
            return f'"{v}"'
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + " }"
        return repr(v)

    lines = [f"{k} = {value(v)}" for k, v in table.items() if not isinstance(v, dict)]
    for name in ("set", "axes"):
        if name in table:
            lines += [f"[{name}]"] + [f'"{k}" = {value(v)}' for k, v in table[name].items()]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("case", sorted(BAD))
def test_a_bad_spec_is_one_line_and_exit_2_before_any_work(case, tmp_path, capsys):
    change, words = BAD[case]
    path = tmp_path / "spec.toml"
    path.write_text(_toml({**BASE, **change}), encoding="utf-8")
    out = tmp_path / "campaign"
    assert main(["sweep", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: trackslip sweep: "), err
    assert words in err
    assert not out.exists()


def test_malformed_toml_and_missing_file_are_exit_2(tmp_path, capsys):
    path = tmp_path / "spec.toml"
    path.write_text("base = \n", encoding="utf-8")
    assert main(["sweep", str(path), "--out", str(tmp_path / "a")]) == 2
    assert main(["sweep", str(tmp_path / "none.toml"), "--out", str(tmp_path / "b")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and "malformed TOML" in err[0] and "not found" in err[1]
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


def test_the_run_list_is_deterministic_from_the_seed_and_grids_multiply():
    table = {**BASE, "axes": {"plant.m": {"uniform": [0.64, 0.96]},
                              "controller.law": {"choice": ["derived", "corrected"]},
                              "reference.v_r": {"grid": [0.3, 0.5, 0.8]}}}
    one, two = spec.read(table), spec.read(dict(table))
    assert one.total == 12 and one.points() == two.points()
    points = one.points()
    assert [p["reference.v_r"] for p in points[:3]] == [0.3, 0.5, 0.8]
    assert len({p["plant.m"] for p in points[:3]}) == 1  # a grid point shares the sample
    assert all(0.64 <= p["plant.m"] <= 0.96 for p in points)
    assert spec.read({**table, "seed": 2}).points() != points
    assert one.overrides(points[0])[0] == "sim.t_end=2.0"


def test_values_reach_the_scenario_typed_by_the_schema():
    s = spec.read({**BASE, "set": {"sim.t_end": 2, "initial.q": [0, -1, 0.5]}})
    from trackslip_gen.sim import config

    scenario = config.load(s.base, s.overrides({}))
    assert scenario.sim.t_end == 2.0 and scenario.initial.q == (0.0, -1.0, 0.5)
    with pytest.raises(ConfigError, match=r"measurement\.seed"):
        spec.read({**BASE, "axes": {"measurement.seed": {"grid": [1.5]}}})


def test_a_base_scenario_file_is_relative_to_the_spec(tmp_path, monkeypatch):
    from trackslip_gen.layout import SCENARIOS

    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "robot.toml").write_text((SCENARIOS / "paper-linear.toml").read_text())
    (tmp_path / "mine" / "spec.toml").write_text('base = "robot.toml"\nruns = 2\n')
    monkeypatch.chdir(tmp_path)
    s = spec.read(tmp_path / "mine" / "spec.toml")
    assert s.base == str(tmp_path / "mine" / "robot.toml")
    with pytest.raises(ConfigError, match="not found"):
        spec.read({"base": "robot.toml", "runs": 2})


@pytest.mark.parametrize("option", [["--batch", "0"], ["--workers", "0"], ["--scheduler", "nonsense"],
                                    ["--backend", "fortran"]])
def test_bad_options_are_exit_2_with_no_folder(option, tmp_path, capsys):
    path = tmp_path / "spec.toml"
    path.write_text('base = "paper-linear"\nruns = 2\n', encoding="utf-8")
    assert main(["sweep", str(path), "--out", str(tmp_path / "c"), *option]) == 2
    assert capsys.readouterr().err.count("\n") == 1
    assert not (tmp_path / "c").exists()


def _eager_points(s: spec.Spec) -> list[dict]:
    """The documented scheme drawn the direct way (what `points` did before it drew lazily):
    each random axis in spec order, ``runs`` values in one call, then the grid product."""
    rng = np.random.default_rng(s.seed)
    drawn = {}
    for a in s.axes:
        if a.kind == "uniform":
            drawn[a.key] = rng.uniform(a.values[0], a.values[1], s.runs).tolist()
        elif a.kind == "choice":
            drawn[a.key] = [a.values[k] for k in rng.integers(len(a.values), size=s.runs)]
    grid = [a for a in s.axes if a.kind == "grid"]
    points = []
    for n in range(s.runs):
        for combo in itertools.product(*(g.values for g in grid)):
            values = {**{k: v[n] for k, v in drawn.items()},
                      **dict(zip([g.key for g in grid], combo, strict=True))}
            points.append({a.key: values[a.key] for a in s.axes})
    return points


def test_points_drawn_per_range_are_those_of_the_documented_scheme(monkeypatch):
    """Choice axes between uniform ones (a choice leaves half a 64-bit draw buffered in the
    generator, which a uniform's advance must keep), chunks smaller than the axis, and any
    range of runs: the same values as one eager draw."""
    monkeypatch.setattr(spec, "CHUNK", 7)
    table = {**BASE, "runs": 50, "seed": 11,
             "axes": {"controller.law": {"choice": ["derived", "corrected", "paper"]},
                      "plant.m": {"uniform": [0.64, 0.96]},
                      "controller.gamma": {"choice": [1.0, 2.0, 3.0, 4.0, 5.0]},
                      "reference.v_r": {"grid": [0.3, 0.5]},
                      "plant.I": {"uniform": [0.01, 0.02]}}}
    s = spec.read(table)
    eager = _eager_points(s)
    assert s.points() == eager
    for start, stop in [(0, 1), (3, 4), (17, 61), (99, 100), (0, 100), (40, 1000)]:
        assert s.points(start, stop) == eager[start:stop], (start, stop)
