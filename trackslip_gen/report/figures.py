"""PNG figures of a run, after the paper's Figures 2–7 (deterministic bytes).

For each trajectory: the posture errors e_c = (e1, e2, e3) and velocity errors
e_d = (e4, e5) (Figs 2 and 5), reference and robot paths in the plane (Figs 3 and 6),
and â against the true a = 1/(1 − i) (Figs 4 and 7).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from trackslip_gen.sim.run import Result

FIGURES = ("errors.png", "path.png", "a_hat.png")
DPI = 110


def paper_figures(result: Result, out: Path, prefix: str = "") -> list[Path]:
    """Write the three figures of ``result`` into ``out`` (names `FIGURES`, after ``prefix``)."""
    from matplotlib import style
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    title = result.scenario.name
    t = result.column("t")
    written = []
    with style.context("default"):
        errors = Figure(figsize=(8, 6), layout="constrained")
        posture, velocity = errors.subplots(2, 1, sharex=True)
        for name, label in (("e1", "$e_1$ [m]"), ("e2", "$e_2$ [m]"), ("e3", "$e_3$ [rad]")):
            posture.plot(t, result.column(name), label=label, linewidth=1.2)
        for name, label in (("e4", "$e_4$ [rad/s]"), ("e5", "$e_5$ [rad/s]")):
            velocity.plot(t, result.column(name), label=label, linewidth=1.2)
        posture.set(ylabel="posture error $e_c$", title=f"{title}: tracking errors")
        velocity.set(xlabel="time $t$ [s]", ylabel="velocity error $e_d$ [rad/s]")
        for axes in (posture, velocity):
            axes.grid(True, alpha=0.4)
            axes.legend(loc="upper right")
        xs = np.concatenate([result.column("X"), result.column("X_r")])
        ys = np.concatenate([result.column("Y"), result.column("Y_r")])
        spans = sorted((np.ptp(xs), np.ptp(ys)))
        square = spans[0] > 0.25 * spans[1]  # equal axes unless that would flatten the path
        path = Figure(figsize=(7, 6) if square else (9, 4), layout="constrained")
        plane = path.subplots()
        plane.plot(result.column("X_r"), result.column("Y_r"), "r-", linewidth=1.5, label="reference $q_r$")
        plane.plot(result.column("X"), result.column("Y"), "bo", markersize=3, fillstyle="none",
                   markevery=max(1, len(t) // 160), linestyle="none", label="robot $q$")
        plane.set(xlabel="$X$ [m]", ylabel="$Y$ [m]", title=f"{title}: path in the plane",
                  aspect="equal" if square else "auto")
        plane.grid(True, alpha=0.4)
        plane.legend(loc="best")
        estimate = Figure(figsize=(8, 4), layout="constrained")
        axes = estimate.subplots()
        measured = result.engine is not None  # the MuJoCo plant's slip is measured, not set
        axes.plot(t, result.column("a_true"), "r--", linewidth=1.5,
                  label=f"{'measured' if measured else 'true'} $a = 1/(1-i)$")
        axes.plot(t, result.column("a_hat"), "b-", linewidth=1.2, label="estimate $\\hat a$")
        axes.set(xlabel="time $t$ [s]", ylabel="slip parameter $a$ [-]",
                 title=f"{title}: estimated slip parameter")
        if measured:  # a slipping start (i near 1) makes the measured a spike: keep â in view
            axes.set_ylim(0.0, max(4.0, 1.05 * float(np.nanmax(result.column("a_hat")))))
        axes.grid(True, alpha=0.4)
        axes.legend(loc="best")
        for figure, name in zip((errors, path, estimate), FIGURES, strict=True):
            FigureCanvasAgg(figure)
            target = out / f"{prefix}{name}"
            figure.savefig(target, dpi=DPI, metadata={"Software": None})
            written.append(target)
    return written
