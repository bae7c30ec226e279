"""The shipped controller on the MuJoCo plant (plant.engine = mujoco).

MuJoCo is the independent witness: nothing of the paper's model is in it, so these tests
check physical properties of the engine's robot (it moves forward under equal positive
torques, turns left when the right track pushes harder, its compiled mass and yaw inertia
are the [plant] table's, its measured slip rises where the friction drops) and the wiring
of the closed loop around the generated controller API.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

pytest.importorskip("mujoco")

from trackslip_gen.cli import main
from trackslip_gen.sim import config, physics
from trackslip_gen.sim.engine import SAMPLE, LostError, MujocoPlant
from trackslip_gen.sim.run import simulate, summary

REALISTIC = "tracked-robot-mujoco"
COL = {name: n for n, name in enumerate(SAMPLE)}


def _open_loop(tau: tuple[float, float], seconds: float) -> tuple[np.ndarray, np.ndarray]:
    """The engine's first and last sample under constant torques, from rest at ψ = 0."""
    s = config.load(REALISTIC, ["initial.q=[0, 0, 0]", "controller.period=0.01"])
    plant = MujocoPlant(s)
    first = plant.sample()
    for _ in range(round(seconds / s.controller.period)):
        last = plant.advance(tau)
    return first, last


def test_equal_positive_torques_drive_the_robot_straight_forward():
    first, last = _open_loop((5.0, 5.0), 2.0)
    assert first[COL["X"]] == pytest.approx(0.0, abs=1e-9)
    assert last[COL["X"]] > 0.5  # forward along ψ = 0 ...
    assert abs(last[COL["Y"]]) < 1e-3 and abs(last[COL["psi"]]) < 1e-3  # ... and straight
    assert last[COL["omega_L"]] > 0 and last[COL["omega_R"]] > 0  # ξ > 0 drives forward
    # on μ = 0.8 the tracks grip: the belt speed r ω is the ground speed within 1 %
    assert last[COL["v"]] == pytest.approx(0.10 * last[COL["omega_L"]], rel=0.01)


def test_the_right_track_pushing_harder_turns_the_robot_left():
    """The derived B of (6): left track at y = +b/2, so τ_R > τ_L gives ω > 0."""
    _, last = _open_loop((-15.0, 15.0), 2.0)
    assert last[COL["omega"]] > 0.05 and last[COL["psi"]] > 0.05


def test_a_mujoco_warning_is_a_python_warning_and_writes_no_file(tmp_path, monkeypatch):
    """A non-finite torque makes MuJoCo warn; its default handler would append the warning to
    MUJOCO_LOG.TXT in the working directory."""
    monkeypatch.chdir(tmp_path)
    plant = MujocoPlant(config.load(REALISTIC, ["controller.period=0.01"]))
    with pytest.warns(RuntimeWarning, match="MuJoCo: Nan, Inf or huge value in CTRL"):
        plant.advance((math.nan, 0.0))
    assert list(tmp_path.iterdir()) == []


def test_an_unstable_engine_ends_the_run_instead_of_restarting_it():
    """MuJoCo resets mjData when its state or accelerations are not finite or huge, and the
    run would go on from the start pose (before: a RuntimeWarning, and a robot back at its
    start whose errors looked like the controller's)."""
    plant = MujocoPlant(config.load(REALISTIC, ["controller.period=0.01"]))
    plant.advance((1.0, 1.0))
    plant.data.qvel[plant.qvel] = 1e12  # a chassis speed no physics gives
    with pytest.warns(RuntimeWarning, match="QVEL"), \
            pytest.raises(LostError, match=r"unstable by t = 0.02 s \(mjWARN_BADQVEL.*reset"):
        plant.advance((1.0, 1.0))


def test_the_compiled_model_has_the_plant_tables_mass_and_yaw_inertia():
    s = config.load(REALISTIC)
    numbers = MujocoPlant(s).numbers()
    assert numbers["mass"] == pytest.approx(s.plant.m, rel=1e-9)
    # MuJoCo's own mass matrix at the free joint's yaw: wheels, sprockets and chassis
    assert numbers["yaw_inertia"] == pytest.approx(s.plant.I, rel=1e-6)


@pytest.fixture(scope="module")
def short_runs():
    """3 s of the realistic robot's line, on uniform μ = 0.8 and with an icy start."""
    base = ["sim.t_end=3", "controller.period=0.002"]
    uniform = simulate(config.load(REALISTIC, base), "c")
    table = config.read_table(REALISTIC)
    table["terrain"]["patch"] = [{"x": [-2.0, 1.0], "y": [-3.0, 3.0], "mu": 0.1}]
    icy = simulate(config.from_table(table, REALISTIC, base), "c")
    return uniform, icy


def test_the_closed_loop_drives_the_robot_forward_along_the_line(short_runs):
    uniform, _ = short_runs
    X, t = uniform.column("X"), uniform.column("t")
    assert t[-1] == pytest.approx(3.0)
    assert X[-1] > 1.0  # the reference runs at 0.5 m/s from X = 0: the robot follows it
    assert np.all(np.diff(X[t > 0.5]) > 0)


def test_the_measured_slip_rises_on_the_low_friction_patch(short_runs):
    uniform, icy = short_runs
    on_ice = icy.column("X") < 1.0
    assert on_ice[:50].all()  # the robot starts on the patch
    # after the start (20 N m spin the sprockets on either ground), over the same times
    window = on_ice & (icy.column("t") > 0.5)
    slip_ice = np.median(icy.column("i")[window])
    slip_grip = np.median(np.abs(uniform.column("i")[window]))
    assert slip_ice > 0.3 > 10 * slip_grip
    assert np.median(icy.column("a_true")[window]) > 1.4  # a = 1/(1 - i), what â adapts to
    # the terrain's segments: the patch, then the ground
    assert [seg.source for seg in icy.segments] == ["terrain mu = 0.1", "terrain mu = 0.8"]


def test_summary_has_the_mujoco_numbers_and_the_physics(short_runs):
    _, icy = short_runs
    data = json.loads(json.dumps(summary(icy)))
    assert data["config"]["plant"]["engine"] == "mujoco"
    assert data["config"]["mujoco"]["ground_frictions"] == [0.1, 0.8]
    assert data["config"]["mujoco"]["mass"] == pytest.approx(40.0)
    assert [seg["mu"] for seg in data["physics"]["segments"]] == [0.1, 0.8]
    assert data["segments"][0]["i_end"] == pytest.approx(icy.column("i")[icy.segment_rows[0].stop - 1])
    assert physics.table(icy).shape == (len(icy.rows), len(physics.COLUMNS))


def test_a_turn_meets_a_resistance_the_model_does_not_have():
    """Wong's estimate μ m g L / 4 of the resisting moment, within a factor 2 (measured
    while turning on the circle's first seconds); the model's is 0."""
    s = config.load("tracked-robot-mujoco-circular", ["sim.t_end=6", "controller.period=0.002"])
    data = summary(simulate(s, "c"))["physics"]["whole"]
    assert data["turning_fraction"] > 0.5
    assert 0.5 * data["wong_m_res"] < data["median_m_res_turning"] < 2 * data["wong_m_res"]


@pytest.mark.parametrize("setting, message", [
    ("terrain.mu=-0.5", "terrain.mu must be a non-negative"),
    ("terrain.x=[10, -10]", "terrain.x = [10.0, -10.0] must be an interval"),
    ("plant.engine=bullet", "plant.engine must be one of model, mujoco, got 'bullet'"),
    ("measurement.delay=0.0015", "measurement.delay = 0.0015 must be a multiple"),
    ("initial.q=[-30, 0, 0]", "outside the terrain"),
])
def test_bad_values_exit_2_with_one_line(tmp_path, capsys, setting, message):
    out = tmp_path / "run"
    assert main(["simulate", "--scenario", REALISTIC, "--set", setting, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err
    assert not out.exists()


def test_a_patch_with_x0_above_x1_is_refused(tmp_path):
    table = config.read_table(REALISTIC)
    table["terrain"]["patch"] = [{"x": [3.0, 2.0], "y": [-1.0, 1.0], "mu": 0.2}]
    with pytest.raises(config.ConfigError, match=r"terrain.patch\[0\].x = \[3.0, 2.0\]"):
        config.from_table(table, REALISTIC)


def test_a_robot_that_leaves_the_terrain_ends_as_diverged_with_the_time(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", "--scenario", REALISTIC, "--set", "terrain.x=[-2, 1.5]",
                 "--set", "sim.t_end=10", "--set", "controller.period=0.005", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "the robot left the terrain" in err and "at t = " in err and err.count("\n") == 1
    t = float(err.split("at t = ")[1].split(" s")[0])
    assert 1 < t < 10 and math.isfinite(t)
    assert not out.exists()


def test_the_mujoco_sweep_validates_with_the_engine_and_a_patch_as_keys():
    """sweeps/mujoco.toml: μ, the patch's placement and the engine are ordinary axes."""
    from pathlib import Path

    from trackslip_gen.sweep import spec

    s = spec.read(Path(__file__).resolve().parents[2] / "sweeps" / "mujoco.toml")
    spec.check(s)  # every axis at its extremes loads
    run = config.load(s.base, s.overrides(s.points()[0]))
    assert run.plant.engine == "mujoco" and run.terrain.patch[0].x == (2.0, 4.0)
    assert 0.3 <= run.terrain.mu <= 1.0


def test_a_patch_can_be_added_key_by_key_and_not_half():
    base = config.load(REALISTIC).terrain
    assert base.patch == ()
    s = config.load(REALISTIC, ["terrain.patch[0].x=[1, 2]", "terrain.patch[0].y=[-1, 1]",
                                "terrain.patch[0].mu=0.1"])
    assert s.terrain.patch[0].mu == 0.1
    with pytest.raises(config.ConfigError, match=r"missing key 'terrain.patch\[0\].y'"):
        config.load(REALISTIC, ["terrain.patch[0].x=[1, 2]"])
    with pytest.raises(config.ConfigError, match="has no tables"):
        config.load(REALISTIC, ["terrain.patch[1].mu=0.1"])
