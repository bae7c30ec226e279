"""What the control period and the measurement delay cost: the sampled loop of the MCU API
(controller.period, measurement.delay; trackslip_gen.sim.sil) on both paper scenarios and
both API laws.

For each period (1, 2, 5, 10, 20 ms) and delay (0, 1, 5 periods): max|e| over the last
second before each slip switch and â at each segment's end; then, by bisection, the largest
period (no delay; among the periods the run ends on a sample of, `ending_periods`) and the
largest delay (at 1 ms, on the sim.dt grid) for which the
Section 4 criteria still hold (trackslip_gen.report.page.outcome), and the distance of the
1 kHz loop from the continuous one. Run with ``make sampling`` or ``python -m
trackslip_gen.bench.sampling``; prints Markdown tables and writes
``build/bench/sampling.json``.
"""

from __future__ import annotations

from trackslip_gen import bench
from trackslip_gen.report.page import outcome
from trackslip_gen.sim import config
from trackslip_gen.sim.errors import DivergenceError
from trackslip_gen.sim.run import Result, simulate
from trackslip_gen.sweep import metrics as sweep_metrics

SCENARIOS = ("paper-linear", "paper-circular")
LAWS = ("derived", "corrected")
PERIODS_MS = (1, 2, 5, 10, 20)
DELAYS = (0, 1, 5)  # periods
BISECTION_LIMIT_MS = 400  # the search's upper end, in ms of period or delay


def run(name: str, law: str, period_ms: int, delay_periods: int) -> Result | None:
    """The sampled loop, or None when it diverges."""
    sets = [f"controller.law={law}"]
    if period_ms:
        sets += [f"controller.period={period_ms / 1000}",
                 f"measurement.delay={delay_periods * period_ms / 1000}"]
    try:
        return simulate(config.load(name, sets), "c")
    except DivergenceError:
        return None


def metrics(result: Result | None) -> dict:
    """Per segment: max|e| over its last second, â and the true a at its end (the sweep's
    metrics, trackslip_gen.sweep.metrics); §4's verdict."""
    if result is None:
        return {"diverged": True, "ok": False}
    m = sweep_metrics.of_result(result)
    segments = [{"t_end": seg.t1, "max_e_last_second": m[f"max_e_seg{k}"],
                 "a_hat_end": m[f"a_hat_seg{k}"], "a_true_end": m[f"a_true_seg{k}"]}
                for k, seg in enumerate(result.segments)]
    return {"diverged": False, "ok": bool(outcome(result)["ok"]), "segments": segments}


def largest(holds, limit_ms: int = BISECTION_LIMIT_MS) -> int:
    """The largest n in [0, limit] with holds(n), by bisection (holds(0) must be true and
    holds is taken to be monotone: true up to a threshold, false beyond)."""
    lo, hi = 0, limit_ms
    if holds(hi):
        return hi
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if holds(mid) else (lo, mid)
    return lo


def ending_periods(t_end: float, limit_ms: int = BISECTION_LIMIT_MS) -> list[int]:
    """The periods (ms, up to the limit) a run of ``t_end`` s can end on a sample of (the
    sampled loop refuses others): the divisors of t_end in ms, ascending."""
    t_end_ms = round(t_end * 1000)
    return [n for n in range(1, limit_ms + 1) if t_end_ms % n == 0]


def study() -> dict:
    """Every table of the module docstring, as one JSON-ready dict."""
    grid, limits = [], []
    for name in SCENARIOS:
        periods = ending_periods(config.load(name).sim.t_end)
        for law in LAWS:
            continuous = run(name, law, 0, 0)
            base = metrics(continuous)
            for period in PERIODS_MS:
                for delay in DELAYS:
                    grid.append({"scenario": name, "law": law, "period_ms": period,
                                 "delay_periods": delay, **metrics(run(name, law, period, delay))})
            one_khz = metrics(run(name, law, 1, 0))
            distance = max(max(abs(a["max_e_last_second"] - b["max_e_last_second"]),
                               abs(a["a_hat_end"] - b["a_hat_end"]))
                           for a, b in zip(base["segments"], one_khz["segments"], strict=True))
            limits.append({
                "scenario": name, "law": law,
                "largest_period_ms": periods[largest(lambda k, nm=name, lw=law, ps=periods:
                                                     k == 0 or metrics(run(nm, lw, ps[k], 0))["ok"],
                                                     len(periods) - 1)],
                "largest_delay_ms_at_1ms": largest(lambda n, nm=name, lw=law:
                                                   metrics(run(nm, lw, 1, n))["ok"]),
                "one_khz_vs_continuous": distance,
                "continuous": base})
    return {"benchmark": "sampled controller (controller.period, measurement.delay)",
            "grid": grid, "limits": limits}


def tables(result: dict) -> str:
    """The study as Markdown tables (docs/benchmarks/sampling.md)."""
    lines = ["| scenario | law | period | delay | max\\|e\\| last 1 s before 30 / 60 / 80 s "
             "| â at 30 / 60 / 80 s | §4 |", "|---|---|---|---|---|---|---|"]
    for row in result["grid"]:
        if row["diverged"]:
            cells = "diverged | — | no"
        else:
            e = " / ".join(f"{s['max_e_last_second']:.2g}" for s in row["segments"])
            a = " / ".join(f"{s['a_hat_end']:.4f}" for s in row["segments"])
            cells = f"{e} | {a} | {'yes' if row['ok'] else 'no'}"
        lines.append(f"| {row['scenario']} | {row['law']} | {row['period_ms']} ms | "
                     f"{row['delay_periods']} | {cells} |")
    lines += ["", "| scenario | law | largest period (no delay) | largest delay at 1 ms | "
              "1 kHz vs continuous (max\\|Δ\\| of the above) |", "|---|---|---|---|---|"]
    for row in result["limits"]:
        lines.append(f"| {row['scenario']} | {row['law']} | {row['largest_period_ms']} ms | "
                     f"{row['largest_delay_ms_at_1ms']} ms | {row['one_khz_vs_continuous']:.1e} |")
    return "\n".join(lines)


if __name__ == "__main__":
    bench.main(__doc__, "sampling.json", study, tables)
