"""The plant study's page and figures, rendered from its JSON only.

``python -m trackslip_gen.report.plant_study JSON`` (``make plant-study`` runs it after
trackslip_gen.bench.plant_study) writes ``docs/plant-study/``: README.md (where it was
measured, the findings, the table of every row), the JSON itself (what the page is checked
against) and ``figures/`` (for each trajectory and robot: the path over the terrain map and
â against the engine's measured a, uniform and patch terrain, derived law, true velocity).
Nothing here runs a simulation: every number is the JSON's.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from trackslip_gen import outputs
from trackslip_gen.docs import bench_pages

DOCS = Path("docs") / "plant-study"
JSON_FILE = "plant_study.json"
DPI = 100
A_RANGE = (0.0, 4.0)  # the figures' a axis at least (a measured i near 1 makes a = 1/(1 − i) spike),
# widened to every â


def _g(value: float | None, digits: int = 2) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    return f"{value:.{digits}g}"


PAPER_K = "skid, paper's k"  # the label of the skid law's rows at the paper's gains


def _gains(rows: list[dict], law: str) -> str:
    """The gains the rows of the realistic robot's ``law`` (a label) recorded."""
    (k,) = {tuple(r["gains"]) for r in rows if (r["robot"], r["law"]) == ("realistic", law)}
    return "(" + ", ".join(f"{x:g}" for x in k) + ")"


def _label(row: dict) -> str:
    return (f"{row['start']} | {row['trajectory']} | {row['robot']} | {row['terrain']} | "
            f"{row['law']} | {row['velocity']}")


def rows_table(study: dict) -> str:
    """Every row: errors before the terrain changes and at the end, â against the measured
    a, peak torque, the criteria, the tracks' slips, skid and turning resistance."""
    lines = ["| start | trajectory | robot | terrain | law | η | max\\|e₁\\|,\\|e₂\\| last 1 s: worst before "
             "a change / end (m) | â / measured a over the last second (medians) | peak \\|τ\\| (N·m) "
             "| §4 | 5 cm, 2 % "
             "| i_L, i_R at the end | max \\|v_lat\\| (m/s) | M_res turning / Wong (N·m) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in study["rows"]:
        if row["diverged"]:
            lines.append(f"| {_label(row)} | diverged at {row['t_diverged']:.3g} s | — | — | no | no "
                         "| — | — | — |")
            continue
        segs, p = counted(row["segments"]), row["physics"]
        before = max((s["max_e12_last_second"] for s in segs[:-1]), default=None)
        end = segs[-1]
        lines.append(
            f"| {_label(row)} | {_g(before)} / {_g(end['max_e12_last_second'])} | "
            f"{_estimates(end)} | {row['peak_abs_tau']:.3g} | "
            f"{'yes' if row['section4'] else 'no'} | {'yes' if row['practical'] else 'no'} | "
            f"{_g(p['i_L_end'])}, {_g(p['i_R_end'])} | {_g(p['max_abs_v_lat'])} | "
            f"{_g(p['median_m_res_turning'])} / {_g(p['wong_m_res'])} |")
    return "\n".join(lines)


def counted(segments: list[dict]) -> list[dict]:
    """The segments the criteria and tables count: those ending after the run's first second
    (trackslip_gen.bench.plant_study marks them)."""
    return [s for s in segments if s["counted"]]


def worst_tracking(row: dict) -> float:
    """A row's worst max |e₁|, |e₂| over the last second before each counted terrain change
    and at the end (a row that did not diverge)."""
    return max(s["max_e12_last_second"] for s in counted(row["segments"]))


def estimate_errors(seg: dict) -> list[float]:
    """|estimate / measured − 1| of each slip estimate over a segment's last second (both
    medians): â, or â_L and â_R."""
    pairs = (zip(seg["a_hat_lr_median"], seg["a_lr_measured"], strict=True) if "a_hat_lr_median" in seg
             else [] if seg["a_hat_median"] is None else [(seg["a_hat_median"], seg["a_measured"])])
    return [abs(estimate / measured - 1) for estimate, measured in pairs]


def _estimates(seg: dict) -> str:
    """The slip estimates of a segment's last second against the measured ones (medians):
    â / a, or the skid law's â_L, â_R / a_L, a_R."""
    if "a_hat_lr_median" in seg:
        return (f"{', '.join(_g(x, 3) for x in seg['a_hat_lr_median'])} / "
                f"{', '.join(_g(x, 3) for x in seg['a_lr_measured'])}")
    return f"{_g(seg['a_hat_median'], 4)} / {seg['a_measured']:.3f}"


def tracks_table(study: dict) -> str:
    """The skid law's rows that did not diverge: its two slip estimates against the engine's
    per-track slips over the last second (medians), the worst relative error over the counted
    segments and the widest swing of an estimate over a counted segment's last second."""
    lines = ["| start | trajectory | robot | terrain | law | η | â_L, â_R / a_L, a_R over the last "
             "second (medians) "
             "| worst \\|â/a − 1\\| over the counted segments | widest swing of â_L, â_R "
             "over a last second |", "|---|---|---|---|---|---|---|---|---|"]
    for row in study["rows"]:
        if row["diverged"] or "a_hat_lr_median" not in row["segments"][0]:
            continue
        swing = max(x for s in counted(row["segments"]) for x in s["a_hat_lr_swing"])
        lines.append(f"| {_label(row)} | {_estimates(row['segments'][-1])} | "
                     f"{_g(row['worst_estimate_error'])} | {_g(swing)} |")
    return "\n".join(lines)


def findings(study: dict) -> str:
    """Counts and ranges per robot, from the rows (the page's summary lines)."""
    lines = []
    for start, robot in [(start, robot) for start in ("paper", "on reference")
                         for robot in ("paper", "realistic")]:
        rows = [r for r in study["rows"] if r["robot"] == robot and r["start"] == start]
        done = [r for r in rows if not r["diverged"]]
        mujoco = next((r["mujoco"] for r in done), None)
        practical = sum(r["practical"] for r in rows)
        section4 = sum(r["section4"] for r in rows)
        diverged = [r for r in rows if r["diverged"]]
        worst = max((worst_tracking(r) for r in done), default=None)
        turning = [r for r in done if r["trajectory"] == "circle"]
        m_res = [r["physics"]["median_m_res_turning"] for r in turning
                 if r["physics"]["median_m_res_turning"] is not None]
        skid = max((r["physics"]["max_abs_v_lat"] for r in done), default=None)
        x_icr = [r["physics"]["median_x_icr"] for r in turning if r["physics"]["median_x_icr"] is not None]
        mass = f"{mujoco['mass']:.3g} kg, r = {mujoco['sprocket_radius']:.3g} m" if mujoco else "—"
        where = "at the paper's pose" if start == "paper" else "on the reference"
        line = (f"- **{robot} robot** ({mass}), starting {where}: "
                f"the §4 criterion holds in {section4} of {len(rows)} "
                f"rows, the practical one (5 cm, 2 %) in {practical}; {len(diverged)} rows diverged"
                + (f" (from {min(r['t_diverged'] for r in diverged):.3g} s)" if diverged else "")
                + f"; the largest |e₁|, |e₂| over a last second is {_g(worst)} m; lateral skid up to "
                f"{_g(skid)} m/s")
        if m_res:
            wong = turning[0]["physics"]["wong_m_res"]
            line += (f"; on the circle the turn meets a resisting moment of {_g(min(m_res))}–"
                     f"{_g(max(m_res))} N·m (Wong's μ m g L / 4 at μ = 0.8: {_g(wong)} N·m; the "
                     f"model's: 0), the ICR {_g(min(x_icr))}–{_g(max(x_icr))} m off the axle line")
        lines.append(line + ".")
    return "\n".join(lines)


def laws_table(study: dict) -> str:
    """Per robot, law (with its γ = 0 baseline) and measured velocity: the worst max |e₁|, |e₂|
    over the last second before each terrain change and at the end, over the rows that did
    not diverge, and how many diverged (the comparison of the laws)."""
    lines = ["| robot | law | η | worst max\\|e₁\\|,\\|e₂\\| over the last seconds (m) | rows "
             "within 0.10 m | diverged |", "|---|---|---|---|---|---|"]
    keys = dict.fromkeys((r["robot"], r["law"], r["velocity"]) for r in study["rows"])
    for robot, law, velocity in keys:
        rows = [r for r in study["rows"] if (r["robot"], r["law"], r["velocity"]) == (robot, law, velocity)]
        done = [worst_tracking(r) for r in rows if not r["diverged"]]
        lines.append(f"| {robot} | {law} | {velocity} | {_g(max(done, default=None))} | "
                     f"{sum(e <= 0.10 for e in done)} of {len(rows)} | {len(rows) - len(done)} |")
    return "\n".join(lines)


def seeds_table(study: dict) -> str:
    """The skid law's estimated-velocity rows of the realistic robot at every noise seed:
    per seed the worst tracking and the worst slip-estimate error (or when it diverged)."""
    seeded = [r for r in study["rows"] + study["seed_rows"]
              if (r["law"], r["robot"], r["velocity"]) == ("skid", "realistic", "estimated")]
    seeds = sorted({r["seed"] for r in seeded})
    lines = ["| start | trajectory | terrain | " + " | ".join(f"seed {s}" for s in seeds) + " |",
             "|---|---|---|" + "---|" * len(seeds)]
    by_key = {(r["start"], r["trajectory"], r["terrain"], r["seed"]): r for r in seeded}
    for key in dict.fromkeys(k[:3] for k in by_key):
        cells = [f"diverged at {r['t_diverged']:.3g} s" if r["diverged"]
                 else f"{_g(worst_tracking(r))}, {_g(r['worst_estimate_error'])}"
                 for r in (by_key[(*key, seed)] for seed in seeds)]
        lines.append(f"| {' | '.join(key)} | {' | '.join(cells)} |")
    return "\n".join(lines)


def figures(study: dict, out: Path) -> list[str]:
    """For each trajectory and robot: path over the terrain map, â against the measured a."""
    from matplotlib import style
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle

    names = []
    traced = [r for r in study["rows"] if "trace" in r]
    for start, trajectory, robot in sorted({(r["start"], r["trajectory"], r["robot"]) for r in traced}):
        runs = [r for r in traced
                if (r["start"], r["trajectory"], r["robot"]) == (start, trajectory, robot)]
        with style.context("default"):
            figure = Figure(figsize=(11, 4.5), layout="constrained")
            plane, estimate = figure.subplots(1, 2)
            for r in runs:
                tr = r["trace"]
                if r["patch"]:
                    p = r["patch"]
                    plane.add_patch(Rectangle((p["x"][0], p["y"][0]), p["x"][1] - p["x"][0],
                                              p["y"][1] - p["y"][0], color="tab:cyan", alpha=0.25,
                                              label=f"patch μ = {p['mu']:g}"))
                plane.plot(tr["X"], tr["Y"], linewidth=1.2, label=f"robot, {r['terrain']}")
                estimate.plot(tr["t"], tr["a_true"], linewidth=0.8, alpha=0.7,
                              label=f"measured a, {r['terrain']}")
                estimate.plot(tr["t"], tr["a_hat"], linewidth=1.5, label=f"â, {r['terrain']}")
            plane.plot(runs[0]["trace"]["X_r"], runs[0]["trace"]["Y_r"], "k--", linewidth=1,
                       label="reference")
            plane.set(xlabel="X [m]", ylabel="Y [m]", aspect="equal" if trajectory == "circle" else "auto",
                      title=f"{trajectory}, {robot} robot, start {start}: path (ground μ = 0.8)")
            top = max(A_RANGE[1], 1.05 * max(max(r["trace"]["a_hat"]) for r in runs))
            estimate.set(xlabel="t [s]", ylabel="a [-]", ylim=(A_RANGE[0], top),
                         title="â against the engine's measured a = 1/(1 − i)")
            for axes in (plane, estimate):
                axes.grid(True, alpha=0.4)
                axes.legend(loc="best", fontsize=8)
            name = f"{start.replace(' ', '-')}-{trajectory}-{robot}.png"
            FigureCanvasAgg(figure)
            figure.savefig(out / name, dpi=DPI, metadata={"Software": None})
            names.append(name)
    return names


def page(study: dict, figure_names: list[str]) -> str:
    """docs/plant-study/README.md."""
    images = "\n".join(f"![{n}](figures/{n})" for n in figure_names)
    return "\n".join([
        "# The paper's design on a physics plant (MuJoCo)", "",
        "Rendered by `make plant-study` from [`plant_study.json`](plant_study.json) "
        "(trackslip_gen.bench.plant_study;",
        "the rows and criteria are in its docstring). Do not edit by hand.", "",
        bench_pages.provenance(study), "",
        f"The skid law on the realistic robot runs at k = {_gains(study['rows'], 'skid')} "
        f"(the study's; its rows \"paper's k\" at its scenario's, the paper's k = "
        f"{_gains(study['rows'], PAPER_K)}, as every other row). A terrain "
        "change in a run's first second is not counted (its last second measures the start's "
        "offset, not the law: the paper's pose on the circle begins on the patch's edge).", "",
        findings(study), "", laws_table(study), "",
        "The skid law keeps one slip estimate per track, â_L and â_R (projected onto [a_min, "
        "a_max]), against the engine's per-track a_L, a_R = 1/(1 − i_L), 1/(1 − i_R), both as "
        "medians over each segment's last second before the tracks' front half meets the next "
        "friction (or the run's last second; every estimate is judged so, â too):", "",
        tracks_table(study), "",
        "The skid law with the estimated velocity on the realistic robot at each seed of the "
        "measurement noise (the rows below: seed 0); each cell the worst max|e₁|, |e₂| (m) over "
        "the last seconds and the worst |â/a − 1| over the counted segments:", "",
        seeds_table(study), "",
        rows_table(study), "", images, ""])


def write(study_path: Path, out: Path) -> Path:
    """The page, figures and JSON into ``out`` (a tool-owned folder)."""
    text = study_path.read_text(encoding="utf-8")
    study = json.loads(text)
    with outputs.staged_directory(out) as staging:
        (staging / "figures").mkdir()
        names = figures(study, staging / "figures")
        (staging / "README.md").write_text(page(study, names), encoding="utf-8")
        (staging / JSON_FILE).write_text(text, encoding="utf-8")
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description="render the plant study's page")
    parser.add_argument("study", type=Path, help="the JSON of trackslip_gen.bench.plant_study")
    parser.add_argument("--out", type=Path, default=DOCS)
    args = parser.parse_args()
    try:
        written = write(args.study, args.out)
    except (outputs.OutputError, ValueError, OSError) as error:
        parser.exit(2, f"error: {error}\n")
    print(f"wrote {written}")


if __name__ == "__main__":
    main()
