"""A campaign on Dask: one task per batch of runs, results written per batch, resumable.

The runs (`spec.Spec.points`) are cut into batches of ``batch`` runs; each batch is one
Dask task (`run_batch` → `metrics.of_runs` on the worker, which compiles the C driver on
first use into its cache) returning one table: the base scenario is read once per batch,
the runs that DOPRI5 integrates on a C backend with a continuous controller go through one
call of the driver's batched entry point, which measures them on the fly
(trackslip_gen.sim.batch), and any other run (RK4, controller.period > 0, the python and
casadi backends) through ``simulate()`` one by one. The client gathers them with
``as_completed`` and writes each as ``DIR/batches/batch-NNNNN.parquet`` through a temporary
file and ``os.replace``: a task that Dask reruns (its worker died) yields one result, and a
file is either whole or absent, so no run is written twice. A rerun with the same ``--out``
and the same spec, backend and batch size (``campaign.json``) skips the batches whose file
exists. At the end: ``results.parquet`` (one row per run, sorted by ``run``),
``summary.json``, ``report.md`` and its figures.

The folder follows trackslip_gen.outputs: it must be new, empty or hold only
trackslip-gen's files; every file is listed in its marker before it is written, so that an
interrupted campaign's partial output is the tool's own and may be resumed.
"""

from __future__ import annotations

import json
import logging
import math
import os
import time
import uuid
from collections.abc import Callable
from pathlib import Path

import pandas as pd

from trackslip_gen import outputs
from trackslip_gen.layout import (
    BATCHES_DIR,
    CAMPAIGN_FILE,
    CAMPAIGN_REPORT_FILE,
    FIGURES_DIR,
    RESULTS_FILE,
    SUMMARY_FILE,
)
from trackslip_gen.sweep import metrics
from trackslip_gen.sweep.spec import Spec

BATCH = 200
FIXED_METRICS = ("diverged", "t_diverged", "peak_abs_tau")
SEGMENT_METRICS = ("a_hat_seg", "a_true_seg", "max_e_seg")

Progress = Callable[[int, int], None]


def batch_name(b: int) -> str:
    return f"{BATCHES_DIR}/batch-{b:05d}.parquet"


def run_batch(base: str, runs: list[tuple[int, dict, list[str]]], backend: str) -> list[dict]:
    """One Dask task: the rows (run, axis values, metrics) of a batch of runs."""
    measured = metrics.of_runs(base, [overrides for _, _, overrides in runs], backend)
    return [{"run": n, **point, **m} for (n, point, _), m in zip(runs, measured, strict=True)]


def columns(spec: Spec, names: set[str]) -> list[str]:
    """The canonical column order: run, the axes, the fixed metrics, per segment, error."""
    segments = sorted({int(c.removeprefix(p)) for c in names for p in SEGMENT_METRICS
                       if c.startswith(p) and c.removeprefix(p).isdigit()})
    return (["run", *(a.key for a in spec.axes), *FIXED_METRICS]
            + [f"{p}{k}" for p in SEGMENT_METRICS for k in segments] + ["error"])


def table(spec: Spec, rows: list[dict]) -> pd.DataFrame:
    """Rows as a DataFrame in the canonical column order (NaN for a segment a run lacks)."""
    frame = pd.DataFrame(rows)
    frame = frame.reindex(columns=columns(spec, set(frame.columns)))
    frame["diverged"] = frame["diverged"].astype(bool)
    frame["error"] = frame["error"].fillna("").astype(str)
    return frame.sort_values("run").reset_index(drop=True)


def plan(spec: Spec, batch: int) -> list[list[tuple[int, dict, list[str]]]]:
    """The batches: lists of (run, axis values, overrides)."""
    points = spec.points()
    runs = [(n, point, spec.overrides(point)) for n, point in enumerate(points)]
    return [runs[i:i + batch] for i in range(0, len(runs), batch)]


def prepare(out: Path, identity: dict, n_batches: int) -> Path:
    """The campaign folder, checked and marked: new, or an earlier campaign's partial or
    finished output of the same identity (resume); anything else is an OutputError."""
    target = Path(os.path.abspath(out)).resolve()
    if (target / outputs.MARKER).is_file() and (target / CAMPAIGN_FILE).is_file():
        for folder in (target, target / BATCHES_DIR, target / FIGURES_DIR):
            _remove_partials(folder)  # left by a killed run (SIGKILL)
    target = outputs.target_directory(out)
    previous = target / CAMPAIGN_FILE
    if previous.is_file():
        try:
            recorded = json.loads(previous.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            recorded = None
        if recorded != json.loads(json.dumps(identity)):
            raise outputs.OutputError(f"{out} holds a campaign of another spec, backend or batch "
                                      f"size ({CAMPAIGN_FILE}); choose a new --out or remove it")
    elif target.is_dir() and any(target.iterdir()):
        raise outputs.OutputError(f"{out} holds another output of trackslip-gen, not a campaign; "
                                  "choose a new or empty folder")
    try:
        (target / BATCHES_DIR).mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise outputs.OutputError(f"cannot create {out}: a parent folder is a file") from None
    outputs.register(target, [CAMPAIGN_FILE, RESULTS_FILE, SUMMARY_FILE, CAMPAIGN_REPORT_FILE]
                     + [batch_name(b) for b in range(n_batches)])
    if not previous.is_file():
        _write_text(previous, json.dumps(identity, indent=1) + "\n")
    return target


def _remove_partials(folder: Path) -> None:
    """Remove the temporary files (``.NAME.tmp-XXXX``) a killed campaign left in ``folder``."""
    if folder.is_dir() and not folder.is_symlink():
        for path in folder.iterdir():
            if path.name.startswith(".") and ".tmp-" in path.name and path.is_file():
                path.unlink(missing_ok=True)


def _write_text(path: Path, text: str) -> None:
    partial = path.with_name(f".{path.name}.tmp-{uuid.uuid4().hex[:8]}")
    try:
        partial.write_text(text, encoding="utf-8")
        os.replace(partial, path)
    finally:
        partial.unlink(missing_ok=True)


def write_parquet(frame: pd.DataFrame, path: Path) -> None:
    """``frame`` to ``path`` atomically (a temporary sibling renamed onto it)."""
    partial = path.with_name(f".{path.name}.tmp-{uuid.uuid4().hex[:8]}")
    try:
        frame.to_parquet(partial, index=False)
        os.replace(partial, path)
    finally:
        partial.unlink(missing_ok=True)


def client(scheduler: str | None, workers: int | None):
    """A Dask client: of the cluster at ``scheduler``, or of a new LocalCluster with
    ``workers`` single-threaded worker processes (default: one per core)."""
    from dask.distributed import Client, LocalCluster

    if scheduler is not None:
        return Client(scheduler, timeout="30s"), None
    cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                           processes=True, dashboard_address=":0", silence_logs=logging.ERROR)
    return Client(cluster), cluster


def execute(spec: Spec, out: Path | None = None, scheduler: str | None = None,
            backend: str = "c", batch: int = BATCH, workers: int | None = None,
            progress: Progress | None = None) -> tuple[pd.DataFrame, dict]:
    """Run the campaign (resuming into ``out`` if given); the results and the summary."""
    if batch <= 0:
        from trackslip_gen.sim.errors import ConfigError

        raise ConfigError(f"batch must be an integer > 0, got {batch!r}")
    batches = plan(spec, batch)
    identity = {"spec": spec.as_dict(), "backend": backend, "batch": batch}
    target = prepare(out, identity, len(batches)) if out is not None else None
    done: dict[int, pd.DataFrame] = {}
    todo = [b for b in range(len(batches))
            if target is None or not (target / batch_name(b)).is_file()]
    finished = sum(len(batches[b]) for b in range(len(batches)) if b not in todo)
    n_workers, wall, computed = 0, 0.0, 0
    if progress is not None:
        progress(finished, spec.total)
    if todo:
        from dask.distributed import as_completed

        dask_client, cluster = client(scheduler, workers)
        try:
            if cluster is not None:
                dask_client.wait_for_workers(len(cluster.workers))
            n_workers = len(dask_client.scheduler_info()["workers"])
            start = time.perf_counter()
            futures = {dask_client.submit(run_batch, spec.base, batches[b], backend, pure=False,
                                          key=f"trackslip-batch-{b:05d}-{uuid.uuid4().hex}"): b
                       for b in todo}
            for future in as_completed(futures):
                b = futures[future]
                frame = table(spec, future.result())
                if target is not None:
                    write_parquet(frame, target / batch_name(b))
                else:
                    done[b] = frame
                computed += len(frame)
                finished += len(frame)
                if progress is not None:
                    progress(finished, spec.total)
            wall = time.perf_counter() - start
        finally:
            dask_client.close()
            if cluster is not None:
                cluster.close()
    if target is not None:
        frames = [pd.read_parquet(target / batch_name(b)) for b in range(len(batches))]
    else:
        frames = [done[b] for b in range(len(batches))]
    results = table(spec, [row for f in frames for row in f.to_dict("records")])
    summary = {"runs": len(results), "runs_computed": computed, "wall_time_s": wall,
               "workers": n_workers, "runs_per_s": computed / wall if wall > 0 else None,
               "backend": backend, "batch": batch, "batches": len(batches),
               "batches_resumed": len(batches) - len(todo),
               "diverged": int(results["diverged"].sum()),
               "failed": int((results["error"] != "").sum()),
               "succeeded": int(success(results).sum()),
               "success_max_e": metrics.SUCCESS_MAX_E, "spec": spec.as_dict()}
    if target is not None and not todo:  # nothing run now: keep the timing of the run that was
        try:
            earlier = json.loads((target / SUMMARY_FILE).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            earlier = {}
        for key in ("runs_computed", "wall_time_s", "workers", "runs_per_s"):
            if key in earlier:
                summary[key] = earlier[key]
    if target is not None:
        write_parquet(results, target / RESULTS_FILE)
        outputs.write_json(target / SUMMARY_FILE, summary)
    return results, summary


def final_max_e(results: pd.DataFrame) -> pd.Series:
    """Each run's ``max_e`` of its last segment (NaN for a failed run)."""
    cols = [c for c in results.columns if c.startswith("max_e_seg")]
    return results[cols].ffill(axis=1).iloc[:, -1] if cols else pd.Series(math.nan, results.index)


def final_a_error(results: pd.DataFrame) -> pd.Series:
    """|â − a_true| at the end of each run's last segment."""
    hat = [c for c in results.columns if c.startswith("a_hat_seg")]
    true = [c for c in results.columns if c.startswith("a_true_seg")]
    if not hat:
        return pd.Series(math.nan, results.index)
    a_hat = results[hat].ffill(axis=1).iloc[:, -1]
    a_true = results[true].ffill(axis=1).iloc[:, -1]
    return (a_hat - a_true).abs()


def success(results: pd.DataFrame) -> pd.Series:
    """Not diverged, no error, and the last segment's max|e| below `metrics.SUCCESS_MAX_E`."""
    return (~results["diverged"].astype(bool)) & (results["error"] == "") \
        & (final_max_e(results) < metrics.SUCCESS_MAX_E)
