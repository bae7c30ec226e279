"""The metrics of a run, computed on the fly in the C driver (`of_runs`, through
trackslip_gen.sim.batch) or from its `Result` (`of_result`); no trajectory is kept.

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
import typing
from collections.abc import Sequence

import numpy as np

from trackslip_gen.sim import batch, binder, config
from trackslip_gen.sim.errors import ConfigError, DivergenceError
from trackslip_gen.sim.run import TAU, E, Result, simulate

LAST_SECOND = 1.0
TRACKING_MAX_E = 1e-3
STATUSES = ("succeeded", "diverged", "invalid", "failed")


def of_result(result: Result) -> dict[str, object]:
    """The metrics of a finished run."""
    t = result.column("t")
    a_hat, a_true = result.column("a_hat"), result.column("a_true")
    e = np.abs(result.rows[:, E]).max(axis=1)
    metrics: dict[str, object] = {"status": "succeeded", "diverged": False, "t_diverged": math.nan,
                                  "peak_abs_tau": float(np.abs(result.rows[:, TAU]).max())}
    for k, (seg, rows) in enumerate(zip(result.segments, result.segment_rows, strict=True)):
        last = rows.stop - 1
        window = t[rows] >= seg.t1 - LAST_SECOND
        metrics[f"a_hat_seg{k}"] = float(a_hat[last])
        metrics[f"a_true_seg{k}"] = float(a_true[last])
        metrics[f"max_e_seg{k}"] = float(e[rows][window].max())
    metrics["error"] = ""
    return metrics


def of_runs(base: str, runs: Sequence[Sequence[str]], backend: str,
            fixed: Sequence[str] = ()) -> list[dict[str, object]]:
    """Load, simulate and measure the runs (each the overrides of ``base`` after the
    overrides ``fixed`` they share), in order; a diverged, invalid or failed run is
    recorded, not raised.

    The base scenario is read and ``fixed`` applied once. The runs that `batch.batchable`
    takes (DOPRI5 on a C backend, continuous controller) are integrated in one call of the
    C driver, which measures them as it goes (`batch.run`); every other run is `simulate`d
    and measured from its `Result` (`of_result`). Any other exception of a run (or of the
    batched call, for its runs) is recorded as the tool's own failure, not raised."""
    try:
        table = binder.apply_overrides(config.Scenario, config.read_table(base),
                                       [binder.parse_override(o) for o in fixed])
    except ConfigError as error:
        return [_invalid(error) for _ in runs]
    measured: list[dict[str, object] | None] = [None] * len(runs)
    batched: list[tuple[int, config.Scenario]] = []
    memo: dict = {}  # the base's tables no override of a run touches, built once
    for n, overrides in enumerate(runs):
        try:
            s = config.from_table(table, base, overrides, memo)
        except ConfigError as error:
            measured[n] = _invalid(error)
            continue
        if batch.batchable(s, backend):
            batched.append((n, s))
            continue
        try:
            measured[n] = of_result(simulate(s, backend))
        except DivergenceError as error:
            measured[n] = _diverged(error)
        except ConfigError as error:
            measured[n] = _invalid(error)
        except Exception as error:  # recorded as the tool's own failure of this run
            measured[n] = _failed(error)
    if batched:
        try:
            for (n, _), outcome in zip(batched, batch.run([s for _, s in batched], backend, LAST_SECOND),
                                       strict=True):
                measured[n] = of_outcome(outcome)
        except Exception as error:  # every run of the call failed with it
            for n, _ in batched:
                measured[n] = _failed(error)
    return typing.cast(list[dict[str, object]], measured)


def of_outcome(outcome: batch.Outcome) -> dict[str, object]:
    """The metrics of a run measured in the C driver (`batch.run`)."""
    if outcome.failure is not None:
        return _diverged(outcome.failure)
    metrics: dict[str, object] = {"status": "succeeded", "diverged": False, "t_diverged": math.nan,
                                  "peak_abs_tau": outcome.peak_abs_tau}
    for k, (a_hat, a_true, max_e) in enumerate(outcome.segments):
        metrics[f"a_hat_seg{k}"] = a_hat
        metrics[f"a_true_seg{k}"] = a_true
        metrics[f"max_e_seg{k}"] = max_e
    metrics["error"] = ""
    return metrics


def _diverged(error: DivergenceError) -> dict[str, object]:
    return {"status": "diverged", "diverged": True, "t_diverged": error.t, "peak_abs_tau": math.nan,
            "error": str(error).splitlines()[0]}


def _invalid(error: ConfigError) -> dict[str, object]:
    return {"status": "invalid", "diverged": False, "t_diverged": math.nan, "peak_abs_tau": math.nan,
            "error": f"invalid configuration: {error}"}


def _failed(error: Exception) -> dict[str, object]:
    text = (str(error).strip().splitlines() or [""])[0]
    return {"status": "failed", "diverged": False, "t_diverged": math.nan, "peak_abs_tau": math.nan,
            "error": f"failed: {type(error).__name__}: {text}"}


def last_segment(columns: list[str]) -> int | None:
    """The index of the last segment that has metrics among ``columns``."""
    ks = [int(c.removeprefix("max_e_seg")) for c in columns if c.startswith("max_e_seg")]
    return max(ks) if ks else None
