"""The metrics of one run, computed from its `Result` and nothing of the trajectory kept.

Per slip segment k (0, 1, …, in time order, as `Result.segments`): ``a_hat_seg{k}`` and
``a_true_seg{k}`` at the segment's last recorded sample (its end), ``max_e_seg{k}`` the
largest |e_j| over the five components and over the samples of its last second
(t ≥ t_end − 1 s; the whole segment when it is shorter); ``peak_abs_tau`` the largest
|τ_L|, |τ_R| over the recorded samples (as summary.json's); ``diverged`` when the run raised
`DivergenceError`, ``t_diverged`` its time (for CVODES, which reports the segment that
failed, the segment's start; NaN when the run did not diverge), and ``error`` the message of a
failed run (empty otherwise; a configuration that fails validation fails its run only).
A run that failed has NaN for every other metric.

`SUCCESS_MAX_E`: a run succeeds when it did not diverge and its last segment's
``max_e`` is below 1e-3, the paper's §4 criterion (the tests' max|e| < 1e-3 over the last
second before a slip step), applied at the end of the run.
"""

from __future__ import annotations

import math

import numpy as np

from trackslip_gen.sim import config
from trackslip_gen.sim.errors import ConfigError, DivergenceError
from trackslip_gen.sim.run import TAU, E, Result, simulate

LAST_SECOND = 1.0
SUCCESS_MAX_E = 1e-3


def of_result(result: Result) -> dict[str, object]:
    """The metrics of a finished run."""
    t = result.column("t")
    a_hat, a_true = result.column("a_hat"), result.column("a_true")
    e = np.abs(result.rows[:, E]).max(axis=1)
    metrics: dict[str, object] = {"diverged": False, "t_diverged": math.nan,
                                  "peak_abs_tau": float(np.abs(result.rows[:, TAU]).max())}
    for k, (seg, rows) in enumerate(zip(result.segments, result.segment_rows, strict=True)):
        last = rows.stop - 1
        window = t[rows] >= seg.t1 - LAST_SECOND
        metrics[f"a_hat_seg{k}"] = float(a_hat[last])
        metrics[f"a_true_seg{k}"] = float(a_true[last])
        metrics[f"max_e_seg{k}"] = float(e[rows][window].max())
    metrics["error"] = ""
    return metrics


def of_run(base: str, overrides: list[str], backend: str) -> dict[str, object]:
    """Load, simulate and measure one run; a diverged or invalid run is recorded, not raised."""
    try:
        return of_result(simulate(config.load(base, overrides), backend))
    except DivergenceError as error:
        return {"diverged": True, "t_diverged": error.t, "peak_abs_tau": math.nan,
                "error": str(error).splitlines()[0]}
    except ConfigError as error:
        return {"diverged": False, "t_diverged": math.nan, "peak_abs_tau": math.nan,
                "error": f"invalid configuration: {error}"}


def last_segment(columns: list[str]) -> int | None:
    """The index of the last segment that has metrics among ``columns``."""
    ks = [int(c.removeprefix("max_e_seg")) for c in columns if c.startswith("max_e_seg")]
    return max(ks) if ks else None
