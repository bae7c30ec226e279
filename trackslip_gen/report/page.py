"""``trackslip report``: Section 4 reproduced, its variants, the numerics, and the audit.

One Markdown page (README.md, browsable on a forge) with the figures beside it under
``figures/``: the paper scenarios run on the c backend, a table of every scenario ×
variant against the Section 4 criteria, backend agreement and integrator accuracy, and
the derivation report (generated/derivation/report.md) with its headings moved one down.
"""

from __future__ import annotations

import re
from fractions import Fraction
from pathlib import Path

import numpy as np

from trackslip_gen import __version__, outputs
from trackslip_gen.layout import FIGURES_DIR, PAGE_FILE
from trackslip_gen.report.figures import FIGURES, paper_figures
from trackslip_gen.sim import config
from trackslip_gen.sim.loop import ROW
from trackslip_gen.sim.profile import slip_factor
from trackslip_gen.sim.run import E, Result, simulate, summary
from trackslip_gen.templating import render

PAPER = ("paper-linear", "paper-circular")
FIGURE_NUMBERS = {"paper-linear": (2, 3, 4), "paper-circular": (5, 6, 7)}
TABLE = ("paper-linear", "paper-circular", "paper-linear-as-printed", "paper-circular-as-printed")
VARIANTS = (
    ("default (derived law, true velocity)", ()),
    ("update law (23) as printed", ("controller.law=paper",)),
    ("wheel odometry η̂ = T(î)ξ", ("measurement.velocity=wheel-odometry",)),
    ("corrected design (derive/correction.py)", ("controller.law=corrected",)),
)
# Section 4 as this project checks it (tests/sim/test_paper.py): tracking error at the
# first switch, â just before the second and at the end.
E_TOL, A_TOL = 1e-3, 5e-3
REFERENCE_TOLERANCE = 1e-12  # CVODES's rtol = atol, the reference the RK4 run is measured against
SHORT_T_END = 2  # s: the python and casadi backends are compared with c on this much


def outcome(result: Result) -> dict:
    """max|e| at t = 30 s, â at 60 s and 80 s, relative â errors, and whether §4 holds."""
    s = summary(result)
    first, second = s["segments"][0], s["segments"][1]
    e30 = max(map(abs, first["e_end"]))
    a60, a80 = second["a_hat_end"], s["final"]["a_hat"]
    d60 = abs(a60 / second["a_true_end"] - 1)
    d80 = abs(a80 / s["final"]["a_true"] - 1)
    return {"e30": e30, "a60": a60, "a80": a80, "d60": d60, "d80": d80,
            "ok": e30 < E_TOL and d60 < A_TOL and d80 < A_TOL}


def write_page(out: Path, derivation: Path) -> list[Path]:
    """Run the scenarios and write ``out``/README.md and ``out``/figures/*.png."""
    paper = {name: simulate(config.load(name), "c") for name in PAPER}
    rows = [{"scenario": name, "variant": label,
             **outcome(paper[name] if not overrides and name in paper
                       else simulate(config.load(name, overrides), "c"))}
            for name in TABLE for label, overrides in VARIANTS]
    context = {
        "version": __version__,
        "common": _common([paper[name].scenario for name in PAPER]),
        "scenarios": [_scenario_context(paper[name]) for name in PAPER],
        "rows": rows,
        "accuracy": _accuracy(paper["paper-linear"]),
        "e_tol": E_TOL, "a_tol_percent": 100 * A_TOL,
        "derivation": _demote(derivation.read_text(encoding="utf-8")),
    }
    with outputs.staged_directory(out) as staging:
        (staging / FIGURES_DIR).mkdir()
        for name, result in paper.items():
            paper_figures(result, staging / FIGURES_DIR, prefix=f"{name}-")
        (staging / PAGE_FILE).write_text(render("report/page.md.j2", **context), encoding="utf-8")
        written = sorted(p.relative_to(staging) for p in staging.rglob("*") if p.is_file())
    return [out / p for p in written]


def _common(scenarios: list[config.Scenario]) -> dict:
    """What the paper scenarios share (robot, gains, horizon, initial state, slip, step),
    for the page's common paragraph: read from the scenarios, which must agree on it."""
    def shared(s: config.Scenario) -> dict:
        slip = s.slip
        return {"robot": s.robot, "k": [f"{k:g}" for k in s.controller.k],
                "gamma": f"{s.controller.gamma:g}", "t_end": f"{s.sim.t_end:g}",
                "q_r": [f"{x:g}" for x in s.initial.q_r], "xi": [f"{x:g}" for x in s.initial.xi],
                "a_hat": f"{s.initial.a_hat:g}", "dt_ms": f"{1e3 * s.sim.dt:g}",
                "slip": {"base": f"{slip.base:g}", "level": f"{slip.level:g}",
                         "t_on": f"{slip.t_on:g}", "t_off": f"{slip.t_off:g}"},
                "a_slip": str(slip_factor(Fraction(str(slip.level)))),
                "a_base": str(slip_factor(Fraction(str(slip.base))))}

    first, *others = (shared(s) for s in scenarios)
    if any(other != first for other in others):
        raise ValueError("the paper scenarios no longer share robot, gains, horizon, initial "
                         "state, slip and step: the report's common paragraph needs them equal")
    return first


def _scenario_context(result: Result) -> dict:
    s = result.scenario
    return {"name": s.name, "description": s.description, "v_r": s.reference.v_r,
            "omega_r": s.reference.omega_r, "q0": s.initial.q,
            "figures": [(number, f"{FIGURES_DIR}/{s.name}-{figure}")
                        for number, figure in zip(FIGURE_NUMBERS[s.name], FIGURES, strict=True)],
            **outcome(result)}


def _accuracy(c: Result) -> dict:
    """Deviations from the c backend on the 80 s line: c_f32, CVODES; python and casadi on 2 s."""
    s = c.scenario
    f32 = simulate(s, "c_f32")
    reference = simulate(config.load(s.name, ["sim.integrator=cvodes",
                                              f"sim.rtol={REFERENCE_TOLERANCE}",
                                              f"sim.atol={REFERENCE_TOLERANCE}"]), "casadi")
    short = config.load(s.name, [f"sim.t_end={SHORT_T_END}"])
    c_short = simulate(short, "c").rows
    return {
        "samples": len(c.rows), "tolerance": f"{REFERENCE_TOLERANCE:g}", "short_t_end": SHORT_T_END,
        "f32": _deviation(f32.rows, c.rows),
        "rk4": _deviation(c.rows, reference.rows),
        "python": float(np.abs(simulate(short, "python").rows - c_short).max()),
        "casadi": float(np.abs(simulate(short, "casadi").rows - c_short).max()),
    }


def _deviation(rows: np.ndarray, reference: np.ndarray) -> dict:
    d = np.abs(rows - reference)
    return {"e": float(d[:, E].max()), "a_hat": float(d[:, ROW.index("a_hat")].max()), "all": float(d.max())}


def _demote(markdown: str) -> str:
    """Every ATX heading one level down (the included report sits under a ## section)."""
    return re.sub(r"^(#{1,5}) ", r"#\1 ", markdown, flags=re.MULTILINE)
