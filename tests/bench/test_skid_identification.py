"""The skid EKF replayed on a MuJoCo run (`bench.skid_identification`): the engine, which
nothing of the derivation is in, is the witness of the slips it tells."""

from __future__ import annotations

import dataclasses

import pytest

from trackslip_gen.bench import plant_study, skid_identification
from trackslip_gen.sim.run import simulate


@pytest.fixture(scope="module")
def circle():
    pytest.importorskip("mujoco")
    s = plant_study.scenario("on reference", "circle", "realistic", "uniform", "skid", "true")
    # 20 s: at the study's gains for this law the turn's slips settle over the first 15 s or so
    # (a_R from 1.41 at 12 s to 1.31 at 20 s), and the filter's last second is judged on them
    return simulate(dataclasses.replace(s, sim=dataclasses.replace(s.sim, t_end=20.0)), backend="c")


def test_pose_fixes_tell_the_slips_the_engine_measures_on_the_circle(circle):
    (segment,) = skid_identification.segments(circle, skid_identification.replay(circle))
    assert segment["worst_slip_error"] <= skid_identification.A_TOLERANCE
    a_L, a_R = segment["a_lr_measured"]
    assert a_L < 1.0 < a_R  # the inner track is driven over the ground: no single slip fits
    assert abs(segment["x0_hat"] - segment["x0_measured"]) < 0.05


def test_without_pose_fixes_the_filter_keeps_its_prior(circle):
    estimates = skid_identification.replay(circle, pose_fixes=False)
    assert (estimates == [1.0, 1.0, 0.0]).all()  # encoders alone tell nothing
    (segment,) = skid_identification.segments(circle, estimates)
    assert segment["worst_slip_error"] > 0.2


def test_with_the_gyro_its_variance_must_carry_the_belt_speeds_chatter(circle):
    speed_sigma = skid_identification.SENSORS["pose fixes + gyro"]
    (segment,) = skid_identification.segments(
        circle, skid_identification.replay(circle, speed_sigma=speed_sigma))
    assert segment["worst_slip_error"] <= skid_identification.A_TOLERANCE
    # the gyro's variance without the belt speeds' term (σ_ξ = 0: σ_g alone, as the slip
    # EKF's) takes the chatter for information and loses the slips
    (misled,) = skid_identification.segments(circle, skid_identification.replay(circle, speed_sigma=0.0))
    assert misled["worst_slip_error"] > 1.0
