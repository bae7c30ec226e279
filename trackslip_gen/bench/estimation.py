"""Without a body-velocity sensor: the loop closed through the slip estimator against the
exact and the wheel-odometry velocity, on both paper scenarios (docs/benchmarks/estimation.md).

Every variant runs the shipped controller API at 1 kHz (controller.period = 1 ms, the
derived law): ``true`` (η = T(i)ξ measured), ``wheel-odometry`` (η̂ = T(î)ξ),
``estimated`` × controller.slip_source {adaptive, estimator} × measurement.pose_rate
{5, 10, 50} Hz with the default sensors, and ``estimated`` with the gyro alone (pose fixes
of 100 m deviation: none to speak of). Per slip segment: â at its end, the true a, and
max |e1|, |e2| of the true pose over its last second; the issue's criterion (â within 2 %,
|e1|, |e2| < 0.05 m at every segment end). Run with ``make estimation`` or ``python -m
trackslip_gen.bench.estimation``; prints a Markdown table and writes
``build/bench/estimation.json``.
"""

from __future__ import annotations

import numpy as np

from trackslip_gen import bench
from trackslip_gen.sim import config
from trackslip_gen.sim.errors import DivergenceError
from trackslip_gen.sim.loop import ROW
from trackslip_gen.sim.run import Result, simulate
from trackslip_gen.sweep.metrics import LAST_SECOND

SCENARIOS = ("paper-linear", "paper-circular")
POSE_RATES = (5, 10, 50)
A_TOLERANCE = 0.02  # relative
E_TOLERANCE = 0.05  # m
SAMPLED = ["controller.period=0.001"]
ESTIMATED = [*SAMPLED, "measurement.velocity=estimated"]


def variants() -> list[tuple[str, list[str]]]:
    """(label, --set overrides) of every row."""
    rows = [("true", SAMPLED), ("wheel-odometry", [*SAMPLED, "measurement.velocity=wheel-odometry"])]
    for source in ("adaptive", "estimator"):
        rows += [(f"estimated, {source}, {rate} Hz fixes",
                  [*ESTIMATED, f"controller.slip_source={source}", f"measurement.pose_rate={rate}"])
                 for rate in POSE_RATES]
        rows.append((f"estimated, {source}, gyro only",
                     [*ESTIMATED, f"controller.slip_source={source}",
                      "measurement.pose_sigma=[100,100,100]"]))
    return rows


def segments(result: Result) -> list[dict]:
    """Per slip segment: â and the true a at its end, max |e1|, |e2| over its last second."""
    t, e12 = result.column("t"), result.rows[:, [ROW.index("e1"), ROW.index("e2")]]
    out = []
    for seg, rows in zip(result.segments, result.segment_rows, strict=True):
        window = t[rows] >= seg.t1 - LAST_SECOND
        out.append({"t_end": seg.t1, "a_hat_end": float(result.column("a_hat")[rows.stop - 1]),
                    "a_true_end": float(result.column("a_true")[rows.stop - 1]),
                    "max_e12_last_second": float(np.abs(e12[rows][window]).max())})
    return out


def meets(segs: list[dict]) -> bool:
    return all(abs(s["a_hat_end"] - s["a_true_end"]) <= A_TOLERANCE * s["a_true_end"]
               and s["max_e12_last_second"] < E_TOLERANCE for s in segs)


def study() -> dict:
    rows = []
    for name in SCENARIOS:
        for label, sets in variants():
            try:
                segs = segments(simulate(config.load(name, sets), "c"))
                rows.append({"scenario": name, "variant": label, "sets": sets, "diverged": False,
                             "segments": segs, "meets": meets(segs)})
            except DivergenceError as error:
                rows.append({"scenario": name, "variant": label, "sets": sets, "diverged": True,
                             "t_diverged": error.t, "meets": False})
    return {"benchmark": "loop closed through the slip estimator", "a_tolerance": A_TOLERANCE,
            "e_tolerance_m": E_TOLERANCE, "rows": rows}


def table(result: dict) -> str:
    lines = ["| scenario | η from | â at 30 / 60 / 80 s (true 1 / 1.333 / 1) | max\\|e₁\\|, \\|e₂\\| "
             "last 1 s before 30 / 60 / 80 s (m) | criteria |", "|---|---|---|---|---|"]
    for row in result["rows"]:
        if row["diverged"]:
            cells = f"diverged at {row['t_diverged']:.3g} s | — | no"
        else:
            a = " / ".join(f"{s['a_hat_end']:.4f}" for s in row["segments"])
            e = " / ".join(f"{s['max_e12_last_second']:.2g}" for s in row["segments"])
            cells = f"{a} | {e} | {'yes' if row['meets'] else 'no'}"
        lines.append(f"| {row['scenario']} | {row['variant']} | {cells} |")
    return "\n".join(lines)


if __name__ == "__main__":
    bench.main(__doc__, "estimation.json", study, table)
