"""The paper's design on a physics plant: the shipped controller API against the MuJoCo
robot (plant.engine = mujoco) on both trajectories, two robots and two terrains.

Rows: start {the paper's offset pose, on the reference} × trajectory {line, circle} ×
robot {the paper's (0.8 kg, r = 0.35 m), a realistic 40 kg one with 0.1 m sprockets and
20 N·m motors (tracked-robot-mujoco)} × terrain {uniform μ = 0.8, a low-friction patch of
μ = `PATCH_MU` across the path} × law {derived, corrected, skid} × measurement.velocity
{true, estimated}; the non-adaptive baseline of each law (controller.gamma = 0, gamma2 = 0,
gamma_p = 0; true velocity); the skid law on the realistic robot at its scenario's gains, the
paper's (the variant "paper's k", both velocities), where its other rows run at the study's
`LAW_GAINS`; and the skid law's estimated-velocity rows of the realistic robot again at the
measurement noise's seeds `SEEDS` ("seed_rows"); all at controller.period = 1 ms on the c
backend, 80 s. The
skid law (issue 20) tracks the body origin (controller.d = 0: the engine's ICR stays within
a centimetre of the axle line on these runs, physics' median_x_icr) with one slip estimate
per track, â_L and â_R (its â is "—"), each following its tracking errors and its track's
prediction error (controller.kappa), on the law's defaults (trackslip_gen.laws: â_k on
[0.5, 2], γ_p = 0.1); its γ = 0 row adapts neither. With measurement.velocity = estimated
each law's sampled loop runs its filter's C API (api_spec.filter_of): the skid law the skid
EKF of two track slips and the ICR offset (skid_estimator's tuning), the others the slip EKF.
Per row, over the terrain segments (a segment ends
where the friction under the robot's centre changes; one ending in the run's first second is
recorded but not counted, "counted": its last second measures the start's offset, not the law:
the paper's pose on the circle begins on the patch's edge): max |e1|, |e2| over the last second
before each terrain change and at the end, â against the engine's measured a (both medians
over the slips' second, `slips_window`: the last second before the tracks' front half meets
the next friction, or the run's last second; the engine's slips jitter with its contacts
and the per-track estimates follow them), for the skid law â_L, â_R against the engine's
a_L, a_R = 1/(1 − i_L), 1/(1 − i_R) (the same medians) and their swings, the worst
|estimate / measured − 1| of them over the counted segments, the peak |τ|, diverged or
not; whether the Section 4
criterion (max|e| < 1e-3 over the last second before every counted change and at the end, â (or
â_L and â_R) within 0.5 % of a) and a practical one (|e1|, |e2| < 5 cm, the estimates
within 2 % of the measured ones) hold; and the physics the model leaves out (trackslip_gen.sim.physics):
per-track slips, lateral skid, ICR, turning resistance against Wong's μ m g L / 4. The
figure runs (uniform and patch, derived law, true velocity) keep their path and â, a at
0.1 s for trackslip_gen.report.plant_study.

Run with ``make plant-study`` (this, then the page docs/plant-study/ from the JSON)
or ``python -m trackslip_gen.bench.plant_study``; writes ``build/bench/plant_study.json``.
"""

from __future__ import annotations

import itertools
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from trackslip_gen import bench
from trackslip_gen.laws import BY_NAME
from trackslip_gen.report.plant_study import counted, estimate_errors
from trackslip_gen.sim import config, physics
from trackslip_gen.sim.errors import DivergenceError
from trackslip_gen.sim.loop import ROW
from trackslip_gen.sim.profile import slip_factor
from trackslip_gen.sim.run import Result, simulate
from trackslip_gen.sweep.metrics import LAST_SECOND
from trackslip_gen.wiring import ports

TRAJECTORIES = {"line": ("paper-linear", "tracked-robot-mujoco"),
                "circle": ("paper-circular", "tracked-robot-mujoco-circular")}
ROBOTS = ("paper", "realistic")
PATCH_MU = 0.2
# A patch across each path: the line meets it from X = 10 m to 15 m (20–30 s), the circle
# (centre (0, 5/3), radius 5/3) has its right half on it.
PATCHES = {"line": {"x": [10.0, 15.0], "y": [-5.0, 5.0], "mu": PATCH_MU},
           "circle": {"x": [0.0, 3.0], "y": [-1.0, 5.0], "mu": PATCH_MU}}
TERRAINS = ("uniform", "patch")
# where the robot starts: the paper's Section 4 pose (1 m off the line, or inside the
# circle, heading off by π/8 or π/6), or on the reference (q(0) = q_r(0))
STARTS = ("paper", "on reference")
LAWS = ("derived", "corrected", "skid")
VELOCITIES = ("true", "estimated")
# A law's gains on a robot where its scenario's (the paper's) do not suit it: from the paper's
# offset pose the realistic robot's skid law at (6, 8, 6, 10) spins its tracks and does not
# recover on the circle with the patch nor with the estimated velocity (the rows "skid, paper's
# k"); a higher k2 than 2 costs it the circle from that pose, while the single-slip laws need
# the paper's k2 to turn against the resisting moment at all. k4 = 8: at 5 that pose on the
# circle with the patch, with the estimated velocity, ended its first segment 0.10 and 0.12 m
# off at two of the four noise seeds (at 8: within 0.085 m at all four).
LAW_GAINS = {("realistic", "skid"): (2.0, 2.0, 2.0, 8.0)}
# each law: adaptive, its non-adaptive baseline, and at its scenario's gains (where
# `LAW_GAINS` has others)
VARIANTS = {"adaptive": "", "none": ", γ = 0", "paper's k": ", paper's k"}
SEEDS = (1, 2, 3)  # the estimated-velocity skid rows again at these noise seeds (the rows': 0)
COMMON = ["controller.period=0.001", "sim.t_end=80", "terrain.x=[-20, 60]", "terrain.y=[-20, 20]",
          "terrain.mu=0.8"]
SECTION4_E, SECTION4_A = 1e-3, 0.005
PRACTICAL_E, PRACTICAL_A = 0.05, 0.02
TRACE_DT = 0.1  # s between the figure runs' kept samples


def scenario(start: str, trajectory: str, robot: str, terrain: str, law: str, velocity: str,
             variant: str = "adaptive", seed: int | None = None) -> config.Scenario:
    """The row's scenario: the robot's shipped scenario on the MuJoCo plant, in the law's
    `VARIANTS` ``variant``, at measurement.seed ``seed`` (None: the scenario's)."""
    name = TRAJECTORIES[trajectory][ROBOTS.index(robot)]
    table = config.read_table(name)
    table.setdefault("terrain", {})["patch"] = [PATCHES[trajectory]] if terrain == "patch" else []
    sets = [*COMMON, "plant.engine=mujoco", f"controller.law={law}", f"measurement.velocity={velocity}",
            *([] if seed is None else [f"measurement.seed={seed}"])]
    if variant == "none":
        sets += ["controller.gamma=0", "controller.gamma2=0", "controller.gamma_p=0"]
    if variant != "paper's k" and (robot, law) in LAW_GAINS:
        sets.append(f"controller.k=[{', '.join(map(repr, LAW_GAINS[robot, law]))}]")
    if start == "on reference":
        q_r = config.from_table(table, name).initial.q_r
        sets.append(f"initial.q=[{', '.join(map(repr, q_r))}]")
    return config.from_table(table, name, sets)


def adapts_a_hat(law: str) -> bool:
    """Whether the law's controller adapts the common slip's â (a_hat_dot among its
    outputs): the runs record â only then."""
    return "a_hat_dot" in dict(ports(BY_NAME[law].kernel)[1])


def segments(result: Result) -> list[dict]:
    """Per terrain segment: its friction, whether it is counted (it ends after the run's
    first second), max |e1|, |e2| and max|e| over its last second, â at its end and its
    median (None when the law has no common â) and the median measured a over the slips'
    second (`slips_window`); for a law with a slip estimate per track, â_L, â_R at the end,
    their medians and swings (max − min) and the median measured a_L, a_R over that second.
    The estimates are judged by their medians, as the measured slips, which the engine's
    contacts make jitter (the per-track estimates follow them: their swings)."""
    recorded = adapts_a_hat(result.scenario.controller.law)
    t, e = result.column("t"), result.rows[:, ROW.index("e1"): ROW.index("e5") + 1]
    a_hat, a_true = result.column("a_hat"), result.column("a_true")
    per_track = "a_hat_lr" in result.adapted_estimates()
    if per_track:
        a_hat_lr = result.estimate("a_hat_lr")
        measured = physics.measures(result)
        with np.errstate(divide="ignore"):
            a_lr = np.column_stack([slip_factor(measured[name][result.engine.recorded])
                                    for name in ("i_L", "i_R")])
    out = []
    for seg, rows, compared in zip(result.segments, result.segment_rows, slips_windows(result, t),
                                   strict=True):
        window = t[rows] >= seg.t1 - LAST_SECOND
        slips = compared[rows]
        out.append({"t_start": seg.t0, "t_end": seg.t1, "mu": float(seg.source.split("= ")[1]),
                    "counted": seg.t1 > LAST_SECOND,
                    "max_e12_last_second": float(np.abs(e[rows][window][:, :2]).max()),
                    "max_e_last_second": float(np.abs(e[rows][window]).max()),
                    "a_hat_end": float(a_hat[rows.stop - 1]) if recorded else None,
                    "a_hat_median": float(np.median(a_hat[rows][slips])) if recorded else None,
                    "a_measured": float(np.median(a_true[rows][slips]))})
        if per_track:
            judged = a_hat_lr[rows][slips]
            out[-1] |= {"a_hat_lr_end": a_hat_lr[rows.stop - 1].tolist(),
                        "a_hat_lr_median": np.median(judged, axis=0).tolist(),
                        "a_hat_lr_swing": np.ptp(judged, axis=0).tolist(),
                        "a_lr_measured": np.median(a_lr[rows][slips], axis=0).tolist()}
    return out


def slips_window(t: np.ndarray, t0: float, t1: float, lead: float) -> np.ndarray:
    """Which of the segment [t0, t1]'s sample times ``t`` its slips are compared over: its
    last second, ended ``lead`` earlier as far as the segment is longer than that second."""
    end = t1 - min(lead, max(0.0, t1 - t0 - LAST_SECOND))
    return (t >= end - LAST_SECOND) & (t <= end)


def slips_windows(result: Result, t: np.ndarray) -> list[np.ndarray]:
    """Per terrain segment of ``result``, which of the times ``t`` its slips are compared over
    (`slips_window`): a segment changes at the robot's centre; half a track earlier (at the
    reference speed) the tracks' front half meets the next friction, and the engine's slips
    while the tracks straddle are neither terrain's. The run's last segment ends at no change."""
    s = result.scenario
    straddle = s.plant.track_length / 2 / abs(s.reference.v_r)
    last = len(result.segments) - 1
    return [slips_window(t, seg.t0, seg.t1, straddle if n < last else 0.0)
            for n, seg in enumerate(result.segments)]


def criteria(segs: list[dict], e_bound: float, a_bound: float, key: str) -> bool:
    """Every counted segment's ``key`` error below ``e_bound``, its slip estimates (when
    recorded) within ``a_bound`` of the measured ones (relative)."""
    return all(s[key] < e_bound and all(err <= a_bound for err in estimate_errors(s))
               for s in counted(segs))


def trace(result: Result) -> dict:
    """Path, â and the measured a every `TRACE_DT` (for the figures)."""
    every = max(1, round(TRACE_DT / result.scenario.sim.output_dt))
    return {name: result.column(name)[::every].round(5).tolist()
            for name in ("t", "X", "Y", "X_r", "Y_r", "a_hat", "a_true")}


def row(start: str, trajectory: str, robot: str, terrain: str, law: str, velocity: str,
        variant: str = "adaptive", seed: int | None = None) -> dict:
    """One row of the study (`scenario`'s arguments)."""
    s = scenario(start, trajectory, robot, terrain, law, velocity, variant, seed)
    out = {"start": start, "trajectory": trajectory, "robot": robot, "terrain": terrain,
           "law": law + VARIANTS[variant], "velocity": velocity,
           "seed": s.measurement.seed, "gains": list(s.controller.k),
           "scenario": TRAJECTORIES[trajectory][ROBOTS.index(robot)],
           "patch": PATCHES[trajectory] if terrain == "patch" else None}
    try:
        result = simulate(s, "c")
    except DivergenceError as error:
        return out | {"diverged": True, "t_diverged": error.t, "message": str(error),
                      "section4": False, "practical": False}
    segs = segments(result)
    data = physics.summary(result)
    errors = [err for s in counted(segs) for err in estimate_errors(s)]
    out |= {"diverged": False, "segments": segs,
            "worst_estimate_error": max(errors, default=None),
            "peak_abs_tau": float(np.abs(result.rows[:, ROW.index("tau_L"):]).max()),
            "section4": criteria(segs, SECTION4_E, SECTION4_A, "max_e_last_second"),
            "practical": criteria(segs, PRACTICAL_E, PRACTICAL_A, "max_e12_last_second"),
            "physics": data["whole"], "mujoco": result.engine.numbers}
    if law == "derived" and velocity == "true" and variant == "adaptive" and seed is None:
        out["trace"] = trace(result)
    return out


def study() -> dict:
    keys = [(*key, "adaptive") for key in itertools.product(STARTS, TRAJECTORIES, ROBOTS, TERRAINS,
                                                            LAWS, VELOCITIES)]
    keys += [(*key, "none") for key in itertools.product(STARTS, TRAJECTORIES, ROBOTS, TERRAINS, LAWS,
                                                         ("true",))]
    keys += [(*key, "paper's k") for key in itertools.product(STARTS, TRAJECTORIES, ("realistic",),
                                                              TERRAINS, ("skid",), VELOCITIES)]
    seeded = [(*key, "adaptive", seed) for key in itertools.product(
        STARTS, TRAJECTORIES, ("realistic",), TERRAINS, ("skid",), ("estimated",)) for seed in SEEDS]
    with ProcessPoolExecutor() as pool:  # the rows are independent runs: one per core
        rows = list(pool.map(row, *zip(*keys, strict=True)))
        seed_rows = list(pool.map(row, *zip(*seeded, strict=True)))
    return {"benchmark": "the shipped controller on the MuJoCo plant", "backend": "c",
            "patch_mu": PATCH_MU, "patches": PATCHES, "common": COMMON,
            "section4": {"max_e": SECTION4_E, "a_relative": SECTION4_A},
            "practical": {"max_e12_m": PRACTICAL_E, "a_relative": PRACTICAL_A},
            "rows": rows, "seed_rows": seed_rows}


def table(result: dict) -> str:
    """The study as one Markdown table (trackslip_gen.report.plant_study renders the page)."""
    from trackslip_gen.report.plant_study import rows_table

    return rows_table(result)


if __name__ == "__main__":
    bench.main(__doc__, "plant_study.json", study, table)
