"""Scenario files, --set overrides and validation: one clear ConfigError per mistake."""

from __future__ import annotations

import math
import re
import tomllib

import pytest

from trackslip_gen.sim import config, sil
from trackslip_gen.sim.binder import build, dumps, parse_override
from trackslip_gen.sim.config import Scenario, load
from trackslip_gen.sim.errors import ConfigError


def test_the_four_paper_scenarios_ship_with_the_section_4_values():
    assert {"paper-linear", "paper-circular", "paper-linear-as-printed",
            "paper-circular-as-printed"} <= set(config.scenario_names())
    for name in (n for n in config.scenario_names() if n.startswith("paper-")):
        s = load(name)
        assert (s.robot.b, s.robot.r, s.robot.m, s.robot.I) == (0.65, 0.35, 0.80, 0.0608)
        assert s.controller.k == (6, 8, 6, 10) and s.controller.gamma == 10
        assert s.sim.t_end == 80 and s.sim.dt == 1e-3 and s.initial.a_hat == 1
        assert s.initial.q_r == (0, 0, 0) and s.initial.xi == (0, 0)
        assert (s.slip.profile, s.slip.base, s.slip.level, s.slip.t_on, s.slip.t_off) == \
            ("step", 0, 0.25, 30, 60)
        assert s.controller.law == "derived" and s.measurement.velocity == "true"
        assert s.description
    assert load("paper-linear").initial.q == (0, -1, math.pi / 8)
    assert load("paper-circular").initial.q == (0, 1, math.pi / 6)
    references = {n: (load(n).reference.v_r, load(n).reference.omega_r) for n in config.scenario_names()}
    assert references["paper-linear"] == (0.5, 0.0)
    assert references["paper-circular"] == (0.5, 0.3)
    assert references["paper-linear-as-printed"] == (0.5, 0.3)
    assert references["paper-circular-as-printed"] == (0.3, 0.0)


def test_set_overrides_scalars_lists_and_choices():
    s = load("paper-linear", ["reference.v_r=0.4", "reference.omega_r=0.1", "initial.q=[0,-1,0.3927]",
                              "sim.t_end=2", "sim.dt=0.002", "controller.law=paper",
                              "measurement.velocity=wheel-odometry", "measurement.seed=3",
                              "description=a test"])
    assert (s.reference.v_r, s.reference.omega_r, s.initial.q) == (0.4, 0.1, (0.0, -1.0, 0.3927))
    assert (s.sim.t_end, s.sim.dt, s.controller.law) == (2.0, 0.002, "paper")
    assert s.measurement.velocity == "wheel-odometry" and s.measurement.seed == 3
    assert s.description == "a test" and isinstance(s.initial.q[0], float)


def test_parse_override_keeps_the_text_for_the_schema():
    assert parse_override(" a.b = [1, 2.5] ") == ("a.b", "[1, 2.5]")
    assert parse_override("a=x=y") == ("a", "x=y")


def test_set_values_are_read_by_the_schema_not_guessed():
    """Issue 8: TOML read `true` as a boolean and `42` as an integer, and refused `.5`."""
    s = load("paper-linear", ["measurement.velocity=true", "name=42", "sim.t_end=.5",
                              "sim.dt=5e-4", "reference.v_r=5.", "slip.file=1.5",
                              "description=true", "initial.q=[ .1, -1 , 2. ]", "measurement.seed=7"])
    assert s.measurement.velocity == "true" and s.name == "42" and s.description == "true"
    assert (s.sim.t_end, s.sim.dt, s.reference.v_r) == (0.5, 5e-4, 5.0)
    assert s.slip.file == "1.5" and s.initial.q == (0.1, -1.0, 2.0) and s.measurement.seed == 7


@pytest.mark.parametrize(("assignment", "message"), [
    ("sim.t_end=abc", "sim.t_end must be a number, got 'abc'"),
    ("measurement.seed=1.5", "measurement.seed must be an integer, got '1.5'"),
    ("controller.law=Paper", "controller.law must be one of derived, paper, corrected, skid, got 'Paper'"),
    ("initial.q=[1,2]", "initial.q must be a list of 3 numbers like [0, 0, 0], got [1.0, 2.0]"),
    ("initial.q=1,2,3", "initial.q must be a list of 3 numbers"),
    ("initial.q=[1,x,3]", "initial.q[1] must be a number, got 'x'"),
    ("sim=1", "sim is a table; set one of its keys"),
    ("sim.t_end.x=1", "sim.t_end is not a table"),
])
def test_a_set_value_that_does_not_fit_names_key_type_and_text(assignment, message):
    with pytest.raises(ConfigError, match=re.escape(message)):
        load("paper-linear", [assignment])


@pytest.mark.parametrize("name", ["", ".", "..", "../../tests", "a/b", "a\\b"])
def test_a_name_must_be_a_plain_file_name(name):
    with pytest.raises(ConfigError, match="name must be a plain file name"):
        load("paper-linear", [f"name={name}"])


def test_show_prints_toml_that_loads_back_to_the_same_scenario():
    s = load("paper-circular", ["slip.profile=ramp", "slip.rise=2", "initial.q=[1,2,3]"])
    assert build(Scenario, tomllib.loads(dumps(s))) == s


def test_a_scenario_file_path_is_accepted(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text(dumps(load("paper-linear", ["sim.t_end=3"])).replace('name = "paper-linear"\n', ""))
    s = load(str(path))
    assert s.name == "mine" and s.sim.t_end == 3


BAD = [
    (["robot.r=-1"], "robot.r must be positive, got -1.0"),
    (["robot.b=0"], "robot.b must be positive, got 0.0"),
    (["robot.m=-0.8"], "robot.m must be positive"),
    (["robot.I=0"], "robot.I must be positive"),
    (["robot.m=nan"], "robot.m must be finite, got nan"),
    (["sim.t_end=inf"], "sim.t_end must be finite, got inf"),
    (["initial.q=[0,nan,0]"], r"initial.q\[1\] must be finite"),
    (["controller.k=[6,8,0,10]"], r"controller.k\[2\] must be positive, got 0.0"),
    (["controller.k=[6,8,10]"], "controller.k must be a list of 4 numbers"),
    (["controller.gamma=-10"], "controller.gamma must be non-negative"),
    (["sim.dt=0"], "sim.dt must be positive, got 0.0"),
    (["sim.dt=-0.001"], "sim.dt must be positive"),
    (["sim.dt=100"], "sim.dt must not exceed sim.t_end"),
    (["sim.output_dt=0"], "sim.output_dt must be positive"),
    (["sim.t_end=1e6"], "would record 1e.08 samples"),
    (["sim.dt=abc"], "sim.dt must be a number, got 'abc'"),
    (["sim.dt=true"], "sim.dt must be a number, got 'true'"),
    (["measurement.noise_v=-1"], "measurement.noise_v must be non-negative"),
    (["slip.level=1"], r"the slip must stay in \[0, 1\): slip.level = 1.0 gives i = 1"),
    (["slip.level=-0.1"], "the slip must stay in"),
    (["slip.base=1.5", "slip.t_on=200", "slip.t_off=300"], "slip.base = 1.5"),
    (["slip.profile=sinusoid", "slip.level=0.2", "slip.amplitude=0.3"], "i from -0.1 to 0.5"),
    (["slip.t_off=10"], "slip.t_off must be at least slip.t_on"),
    (["slip.profile=ramp", "slip.rise=40"], "slip.rise must not exceed"),
    (["slip.profile=piecewise"], "slip.file must name a CSV file"),
    (["slip.profile=piecewise", "slip.file=/nonexistent/slip.csv"], "cannot read it"),
    (["controller.law=foo"], "controller.law must be one of derived, paper, corrected, skid, got 'foo'"),
    (["measurement.velocity=odometry"], "measurement.velocity must be one of true, wheel-odometry"),
    (["robot.q=1"], r"unknown key 'robot.q'; \[robot\] has b, r, m, I"),
    (["nonsense=1"], "unknown key 'nonsense'; the top level has"),
    (["robot.b.x=1"], "unknown key 'robot.b.x'"),
    (["robot=3"], "robot is a table; set one of its keys"),
    (["sim.dt"], "--set expects key=value, got 'sim.dt'"),
    (["sim.integrator=cvodes", "measurement.noise_v=0.1"], "only simulated with rk4"),
    (["sim.integrator=dopri5", "measurement.noise_omega=0.1"],
     "sim.integrator = dopri5 needs a deterministic loop"),
    (["sim.integrator=rk45"], "sim.integrator must be one of rk4, dopri5, cvodes, got 'rk45'"),
    (["sim.rtol=0"], "sim.rtol must be positive, got 0.0"),
    (["sim.atol=-1e-10"], "sim.atol must be positive"),
]


@pytest.mark.parametrize(("overrides", "message"), BAD, ids=[" ".join(o) for o, _ in BAD])
def test_bad_values_give_one_clear_error(overrides, message):
    with pytest.raises(ConfigError, match=message) as error:
        load("paper-linear", overrides)
    assert "\n" not in str(error.value)


def test_unknown_scenario_and_malformed_toml(tmp_path):
    with pytest.raises(ConfigError, match=r"unknown scenario 'nope'; choose one of .*paper-linear"):
        load("nope")
    bad = tmp_path / "bad.toml"
    bad.write_text("[robot\nb = 1\n")
    with pytest.raises(ConfigError, match=r"malformed TOML in .*bad\.toml"):
        load(str(bad))
    with pytest.raises(ConfigError, match="not found"):
        load(str(tmp_path / "missing.toml"))
    missing = tmp_path / "short.toml"
    missing.write_text("[robot]\nb = 1\nr = 1\nm = 1\nI = 1\n")
    with pytest.raises(ConfigError, match="missing key 'controller'"):
        load(str(missing))


def test_estimate_bounds_default_to_1_and_10():
    c = load("paper-circular").controller
    assert (c.a_min, c.a_max) == (1.0, 10.0)
    c = load("paper-circular", ["controller.a_min=1.2", "controller.a_max=3"]).controller
    assert (c.a_min, c.a_max) == (1.2, 3.0)


@pytest.mark.parametrize("overrides, message", [
    (["controller.a_min=0.9"], r"controller.a_min must be at least 1 .*got 0.9"),
    (["controller.a_min=nan"], r"controller.a_min must be finite, got nan"),
    (["controller.a_max=1"], r"controller.a_max must exceed controller.a_min = 1.0, got 1.0"),
    (["controller.a_min=3", "controller.a_max=2"], r"controller.a_max must exceed .* got 2.0"),
    (["controller.law=corrected", "initial.a_hat=12"],
     r"initial.a_hat must lie in \[controller.a_min, controller.a_max\] = \[1.0, 10.0\] .*got 12.0"),
    (["controller.law=corrected", "initial.theta_hat=0.05"],
     r"initial.theta_hat must lie in \[1/controller.a_max, 1/controller.a_min\] = \[0.1, 1.0\]"),
    (["controller.law=corrected", "controller.a_min=1.5"],
     r"initial.a_hat must lie in .* \[1.5, 10.0\] .*got 1.0"),
])
def test_estimate_bounds_are_validated(overrides, message):
    with pytest.raises(ConfigError, match=message):
        load("paper-circular", overrides)


def test_bounds_of_the_estimates_matter_only_to_the_corrected_law():
    # â(0) = 1 outside [1.5, 10] is fine for the paper's design, which has no projection
    assert load("paper-circular", ["controller.a_min=1.5"]).initial.a_hat == 1.0


def test_the_controller_api_bounds_a_hat_under_every_law():
    s = load("paper-circular", ["controller.a_min=1.5"])  # fine for the simulation (above)
    with pytest.raises(ConfigError, match=r"initial.a_hat must lie in .* \[1.5, 10.0\] for the "
                                          r"MCU controller API, got 1.0"):
        config.validate(s, api=True)
    assert config.validate(load("paper-circular"), api=True).initial.a_hat == 1.0


def test_the_controller_api_starts_theta_hat_at_one_over_a_hat():
    """One check for the sampled loop and the firmware alike (both validate with api=True);
    the continuous simulation starts θ̂ wherever the scenario says."""
    s = load("paper-circular", ["controller.law=corrected", "initial.theta_hat=0.5"])
    with pytest.raises(ConfigError, match=r"API starts theta_hat at 1/initial.a_hat = 1.0, "
                                          r"not initial.theta_hat = 0.5"):
        config.validate(s, api=True)
    with pytest.raises(ConfigError, match=r"API starts theta_hat"):
        sil.setup_array(load("paper-circular", ["controller.law=corrected", "initial.theta_hat=0.5",
                                                "controller.period=0.001"]))
    assert config.validate(s).initial.theta_hat == 0.5
    assert config.validate(load("paper-circular", ["controller.law=corrected", "initial.a_hat=2",
                                                   "initial.theta_hat=0.5"]), api=True)


def test_the_skid_law_brings_its_own_defaults_and_takes_a_braking_track():
    """laws.Law.defaults fill what the scenario leaves unset; a set key stays; a_min below 1
    is the skid law's alone (its inner track brakes in a turn)."""
    name = "tracked-robot-mujoco-circular"
    skid = load(name, ["controller.law=skid"]).controller
    assert (skid.a_min, skid.a_max, skid.gamma_p) == (0.5, 2.0, 0.1)
    assert load(name, ["controller.law=skid", "controller.a_max=3"]).controller.a_max == 3.0
    corrected = load(name, ["controller.law=corrected"]).controller
    assert (corrected.a_min, corrected.a_max, corrected.gamma_p) == (1.0, 10.0, 1.0)
    with pytest.raises(ConfigError, match=r"a_min must be at least 1 for controller.law = corrected"):
        load(name, ["controller.law=corrected", "controller.a_min=0.75"])
    with pytest.raises(ConfigError, match=r"at least 0.5 for controller.law = skid \(i >= -1"):
        load(name, ["controller.law=skid", "controller.a_min=0.4"])
