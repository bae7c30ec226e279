"""What the paper's model assumes and the MuJoCo plant does not do, measured from the engine.

The model (1)–(8) has one slip i for both tracks, no lateral velocity (the kinematics (1)
are those of a robot that moves only along its heading), and no turning resistance (the
yaw row of (8) is I ω̇ = (b/2r)(τ_R − τ_L) up to the slip factor). From every period's
engine sample (trackslip_gen.sim.engine.SAMPLE) this module measures:

- the two tracks' slips i_L, i_R (1 − ground speed / belt speed) beside the common i;
- the lateral skid velocity v_lat of the robot's centre (body frame, left positive);
- while turning (|ω| > `TURNING`), the instantaneous centre of rotation: its longitudinal
  offset x_ICR = −v_lat/ω (0 in the model) and, per track, the lateral position of the
  point of the track's ground plane that does not move, y_ICR,j = (v − r ω_j)/ω (±b/2 in
  the model without slip; Martínez et al. 2005);
- the turning resistance: the yaw moment the track thrusts produce beyond what turns the
  yaw inertia, M_res = sgn(ω)·((b/2r)(τ_R − τ_L) − I ω̇) (0 in the model at i = 0;
  positive when it resists the turn), and the torque difference it takes, 2 r M_res / b,
  beside Wong's estimate μ m g L / 4 of a track pair's resisting moment.
"""

from __future__ import annotations

import math

import numpy as np

from trackslip_gen.sim import mjcf
from trackslip_gen.sim.engine import SAMPLE
from trackslip_gen.sim.terrain import friction_at

TURNING = 0.05  # rad/s: |ω| above which the robot is turning (the ICR is measured)
COLUMNS = ("t", "v", "v_lat", "omega", "i", "i_L", "i_R", "x_icr", "y_icr_L", "y_icr_R",
           "tau_L_applied", "tau_R_applied", "m_res", "mu")


def measures(result) -> dict[str, np.ndarray]:
    """Every period's measures (`COLUMNS`), from the engine record of a result."""
    record, s = result.engine, result.scenario
    x = {name: record.samples[:, n] for n, name in enumerate(SAMPLE)}
    period, b, r = s.controller.period, s.plant.b, s.plant.r
    n = len(record.samples)
    t = np.arange(n) * period
    turning = np.abs(x["omega"]) > TURNING
    omega = np.where(turning, x["omega"], np.nan)
    with np.errstate(invalid="ignore", divide="ignore"):
        omega_dot = np.gradient(x["omega"], period) if n > 1 else np.zeros(n)
    yaw_inertia = record.numbers["yaw_inertia"]
    return {
        "t": t, "v": x["v"], "v_lat": x["v_lat"], "omega": x["omega"], "i": x["i"],
        "i_L": x["i_L"], "i_R": x["i_R"],
        "x_icr": -x["v_lat"] / omega,
        "y_icr_L": (x["v"] - r * x["omega_L"]) / omega,
        "y_icr_R": (x["v"] - r * x["omega_R"]) / omega,
        "tau_L_applied": x["tau_L"], "tau_R_applied": x["tau_R"],
        "m_res": np.sign(x["omega"]) * (b / (2 * r) * (x["tau_R"] - x["tau_L"]) - yaw_inertia * omega_dot),
        "mu": np.array([friction_at(s.terrain, X, Y) for X, Y in zip(x["X"], x["Y"], strict=True)]),
    }


def table(result) -> np.ndarray:
    """The measures at the recorded rows, as columns `COLUMNS` (engine.csv)."""
    m = measures(result)
    return np.column_stack([m[name][result.engine.recorded] for name in COLUMNS])


def _stat(values: np.ndarray, how) -> float | None:
    values = values[np.isfinite(values)]
    return float(how(values)) if values.size else None


def summary(result) -> dict:
    """Per terrain segment and over the run: the tracks' slips at the segment's end, the
    largest skid, the median ICR and turning resistance while turning, Wong's estimate."""
    m, s, record = measures(result), result.scenario, result.engine
    period = s.controller.period
    weight = record.numbers["mass"] * mjcf.GRAVITY

    def over(a: int, b: int) -> dict:
        part = slice(a, b)
        turning = np.abs(m["omega"][part]) > TURNING
        mu = float(np.median(m["mu"][part]))
        return {
            "i_end": float(m["i"][b - 1]), "i_L_end": float(m["i_L"][b - 1]),
            "i_R_end": float(m["i_R"][b - 1]),
            "max_abs_i_L_minus_i_R": _stat(np.abs(m["i_L"][part] - m["i_R"][part]), np.max),
            "max_abs_v_lat": _stat(np.abs(m["v_lat"][part]), np.max),
            "turning_fraction": float(turning.mean()),
            "median_x_icr": _stat(m["x_icr"][part], np.median),
            "median_y_icr_L": _stat(m["y_icr_L"][part], np.median),
            "median_y_icr_R": _stat(m["y_icr_R"][part], np.median),
            "median_m_res_turning": _stat(np.where(turning, m["m_res"][part], np.nan), np.median),
            "median_tau_difference_beyond_model": _stat(
                np.where(turning, 2 * s.plant.r * m["m_res"][part] / s.plant.b, np.nan), np.median),
            "wong_m_res": mu * weight * s.plant.track_length / 4,
            "mu": mu,
        }

    ends = [min(len(m["t"]), math.floor(seg.t1 / period + 1e-9) + 1) for seg in result.segments]
    starts = [0, *ends[:-1]]
    return {"turning_threshold": TURNING, "whole": over(0, len(m["t"])),
            "segments": [over(a, b) for a, b in zip(starts, ends, strict=True) if b > a]}
