"""The skid EKF (derive/skid_estimator.py) on the MuJoCo engine's record: does it tell the two
track slips the engine measures? (issue 20's 10 % match.)

Each row runs the plant study's realistic robot with the skid law and true velocity from
the reference (`plant_study.scenario`), then replays the engine's record of every control
period through the generated Python kernels of the skid filter: the prediction from the
sprocket speeds ξ each period, and a pose fix (X, Y, ψ) + noise of measurement.pose_sigma at
measurement.pose_rate, drawn from measurement.seed; and again with the gyro's update every
period too (ω + measurement.gyro_bias + noise of measurement.gyro_sigma). That update
compares the body's smooth yaw rate with r(θ_Rω_R − θ_Lω_L)/b at the belt speeds of that
instant, which chatter under the 1 kHz torque: its variance carries the belt speeds'
deviation σ_ξ (claim skid-ekf-gyro-variance), the scenario's skid_estimator.sigma_xi (1 rad/s
by default), about twice the speeds' standard deviation on the circle (the chatter is not
white). The filter's tuning is the scenario's skid_estimator table, as in the estimated
loop. The slips are told by the pose fixes (claim skid-ekf-observable-turning). Per terrain
segment: â_L, â_R = 1/θ_L, 1/θ_R and x̂_0, medians over its last second before the tracks
meet the next friction (the plant study's `slips_windows`), against the engine's a_L, a_R =
1/(1 − i_L), 1/(1 − i_R) and x_0 = −v_y/ω over the same second (`physics.measures`; none
on a straight line, where ω ≈ 0 and x_0 is unobservable: claim
skid-ekf-unobservable-straight), and the worst relative error of the slips. Run with
``python -m trackslip_gen.bench.skid_identification``; prints a Markdown table and writes
``build/bench/skid_identification.json``.
"""

from __future__ import annotations

import numpy as np

from trackslip_gen import bench, committed, layout
from trackslip_gen.bench import plant_study
from trackslip_gen.derive import skid_estimator
from trackslip_gen.derive.estimator import upper_entries
from trackslip_gen.sim import physics
from trackslip_gen.sim.config import SkidEstimator
from trackslip_gen.sim.engine import SAMPLE
from trackslip_gen.sim.profile import slip_factor
from trackslip_gen.sim.run import Result, simulate

A_TOLERANCE = 0.10  # relative, the issue's
TRAJECTORIES = ("line", "circle")
UNIT = (skid_estimator.theta_L, skid_estimator.theta_R)  # no slip: where the filter starts
X_0 = list(skid_estimator.STATE).index(skid_estimator.x_0)
# The sensor sets replayed: pose fixes alone, and with the gyro every period (its variance
# with the belt speeds' deviation σ_ξ, claim skid-ekf-gyro-variance; rad/s)
SENSORS = {"pose fixes": None, "pose fixes + gyro": SkidEstimator().sigma_xi}


def replay(result: Result, pose_fixes: bool = True, speed_sigma: float | None = None) -> np.ndarray:
    """The skid filter over the engine's record of ``result``: per control period k the
    estimates (â_L, â_R, x_0), the slips as the filter's output kernel gives them, after
    sample k's gyro reading (when ``speed_sigma``, σ_ξ in
    rad/s, is given) and its pose fix (if one is due), before the prediction from ξ_k over
    the period; starting at the initial pose with θ_L = θ_R = 1, x_0 = 0, tuned by the
    scenario's skid_estimator (q, sigma0)."""
    kernels = committed.python_module(layout.ESTIMATOR_BASENAME)
    s, samples = result.scenario, result.engine.samples
    x = {name: samples[:, n] for n, name in enumerate(SAMPLE)}
    m, p = s.measurement, [s.robot.b, s.robot.r, s.robot.m, s.robot.I]
    every = max(1, round(1 / (m.pose_rate * s.controller.period)))
    rng = np.random.default_rng(m.seed)
    start = dict(zip(skid_estimator.STATE[:3], s.initial.q, strict=True))  # θ = 1, x_0 = b_g = 0
    state = [start.get(name, 1.0 if name in UNIT else 0.0) for name in skid_estimator.STATE]
    q, P0 = s.skid_estimator.q, np.diag(np.square(s.skid_estimator.sigma0))
    P = [P0[r, c] for r, c in upper_entries(len(state))]
    out = np.empty((len(samples), 3))
    for k in range(len(samples)):
        xi = [x["omega_L"][k], x["omega_R"][k]]
        if speed_sigma is not None:
            z = x["omega"][k] + m.gyro_bias + rng.normal(0.0, m.gyro_sigma)
            state, P = kernels.skid_estimator_update_gyro(state, P, xi, z, m.gyro_sigma,
                                                          speed_sigma, p)
        if pose_fixes and k % every == every - 1:
            pose = np.array([x["X"][k], x["Y"][k], x["psi"][k]]) + rng.normal(0.0, m.pose_sigma)
            state, P = kernels.skid_estimator_update_pose(state, P, pose, m.pose_sigma)
        out[k] = [*kernels.skid_estimator_output(state, xi, p)[2], state[X_0]]
        state, P = kernels.skid_estimator_predict(state, P, xi, s.controller.period, q, p)
    return out


def segments(result: Result, estimates: np.ndarray) -> list[dict]:
    """Per terrain segment, over the plant study's second for its slips
    (`plant_study.slips_windows`: its last second before the tracks meet the next friction):
    the medians of the estimates and of the engine's measures, and the worst relative error of
    the slips."""
    measured = physics.measures(result)
    t = measured["t"]
    with np.errstate(divide="ignore"):
        engine = np.column_stack([slip_factor(measured["i_L"]), slip_factor(measured["i_R"]),
                                  measured["x_icr"]])
    out = []
    for seg, window in zip(result.segments, plant_study.slips_windows(result, t), strict=True):
        told = np.median(estimates[window, :2], axis=0)
        truth = np.median(engine[window, :2], axis=0)
        x_0 = engine[window, 2][np.isfinite(engine[window, 2])]  # none where ω ≈ 0
        out.append({"t_end": seg.t1, "mu": float(seg.source.split("= ")[1]),
                    "a_hat_lr": told.tolist(), "a_lr_measured": truth.tolist(),
                    "x0_hat": float(np.median(estimates[window, 2])),
                    "x0_measured": float(np.median(x_0)) if x_0.size else None,
                    "worst_slip_error": float(np.max(np.abs(told / truth - 1)))})
    return out


def rows(trajectory: str, terrain: str) -> list[dict]:
    """One trajectory and terrain: the engine run, and per sensor set its replay's segments."""
    s = plant_study.scenario("on reference", trajectory, "realistic", terrain, "skid", "true")
    result = simulate(s, backend="c")
    out = []
    for sensors, speed_sigma in SENSORS.items():
        segs = segments(result, replay(result, speed_sigma=speed_sigma))
        out.append({"trajectory": trajectory, "terrain": terrain, "sensors": sensors,
                    "speed_sigma": speed_sigma, "segments": segs,
                    "within_tolerance": all(g["worst_slip_error"] <= A_TOLERANCE for g in segs)})
    return out


def study() -> dict:
    tuning = SkidEstimator()  # the scenarios' (plant_study.scenario sets none)
    return {"tolerance": A_TOLERANCE, "q": list(tuning.q), "sigma0": list(tuning.sigma0),
            "rows": [r for trajectory in TRAJECTORIES for terrain in plant_study.TERRAINS
                     for r in rows(trajectory, terrain)]}


def _number(x: float | None) -> str:
    return "—" if x is None else f"{x:.3f}"


def table(result: dict) -> str:
    lines = ["| trajectory | terrain | sensors | until t | μ | â_L / a_L | â_R / a_R | "
             "x̂_0 / x_0 (m) | worst |", "|---|---|---|---|---|---|---|---|---|"]
    for r in result["rows"]:
        for g in r["segments"]:
            (aL, aR), (mL, mR) = g["a_hat_lr"], g["a_lr_measured"]
            lines.append(f"| {r['trajectory']} | {r['terrain']} | {r['sensors']} | "
                         f"{g['t_end']:g} | {g['mu']:g} | "
                         f"{aL:.3f} / {mL:.3f} | {aR:.3f} / {mR:.3f} | "
                         f"{g['x0_hat']:.3f} / {_number(g['x0_measured'])} | "
                         f"{g['worst_slip_error']:.1%} |")
    return "\n".join(lines)


if __name__ == "__main__":
    bench.main(__doc__, "skid_identification.json", study, table)
