"""A campaign on Dask: one task per batch of runs, results streamed to a file per batch,
resumable, in bounded memory.

The runs are cut into batches of ``batch`` consecutive run numbers (`batch_size`: a task of
`TASK_S` seconds at the measured marginal cost of a run). The client makes a batch's
`spec.Block` only when it submits the batch (the axis values of its runs as columns: a
uniform axis's draws, a choice or grid axis's indices; a few bytes a run, no Python object
of its own, and no list of all runs is ever built) and keeps at most `IN_FLIGHT` tasks a
worker in flight. Each task (`run_block` on the worker, which compiles the C driver on
first use into its cache) makes the batch's points and its table: the base scenario is
read once per batch and the tables no run's override touches are built once (the memo of
trackslip_gen.sim.binder.build); the runs that DOPRI5 integrates on a C backend with a
continuous controller go through one call of the driver's batched entry point, which
measures them on the fly (trackslip_gen.sim.batch), and any other run (RK4,
controller.period > 0, the python and casadi backends) through ``simulate()`` one by one
(`metrics.of_runs`). The task returns the table as Parquet bytes, which the client writes as
``DIR/batches/batch-NNNNN.parquet`` through a temporary file and ``os.replace``: a task
that Dask reruns (its worker died) yields one result, and a file is either whole or
absent, so no run is written twice. A rerun with the same ``--out`` and the same spec,
backend and batch size (``campaign.json``) skips the batches whose file exists. At the end
``results.parquet`` (one row per run, in run order) is streamed from the batch files one
at a time in Arrow, and the counts of `metrics.STATUSES` are taken on the way: the client's
memory does not grow with the number of runs (a choice axis keeps a byte a sample).

The folder follows trackslip_gen.outputs: it must be new, empty or hold only
trackslip-gen's files; every file is listed in its marker before it is written, so that an
interrupted campaign's partial output is the tool's own and may be resumed. The cluster's
logs go to ``DIR/dask.log`` (`LOG_FILE`), not to the terminal.
"""

from __future__ import annotations

import contextlib
import gc
import importlib.util
import io
import json
import logging
import math
import os
import re
import resource
import signal
import socket
import statistics
import time
import uuid
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pandas as pd
from distributed.diagnostics.plugin import WorkerPlugin

from trackslip_gen import outputs
from trackslip_gen.layout import (
    BATCHES_DIR,
    CAMPAIGN_FILE,
    CAMPAIGN_REPORT_FILE,
    FIGURES_DIR,
    RESULTS_FILE,
    SUMMARY_FILE,
)
from trackslip_gen.sim.errors import ConfigError
from trackslip_gen.sweep import metrics
from trackslip_gen.sweep.spec import Block, Spec, override

BATCH = 200  # runs a task of the Python API, unless given
TASK_S, TASKS_PER_WORKER, MIN_BATCH, MAX_BATCH = 0.5, 20, 10, 5000  # `batch_size`
MAX_RUNS = 10**7
IN_FLIGHT = 2  # tasks a worker: one running, one queued
LOG_FILE = "dask.log"
CONNECT_TIMEOUT_S = 10
FIXED_METRICS = ("status", "diverged", "t_diverged", "peak_abs_tau")
SEGMENT_METRICS = ("a_hat_seg", "a_true_seg", "max_e_seg")
CALIBRATION_RUNS, CALIBRATION_REPEATS = 8, 5  # `calibrate`: runs a task, the median of repeats
# The LocalCluster's workers do not sample their own stacks every 10 ms for the dashboard's
# profile: measured, that sampling cost about 8 % of a worker's CPU time per run.
WORKER_CONFIG = {"distributed.worker.profile.enabled": False}

Progress = Callable[[int, int], None]
Notice = Callable[[str], None]


class SchedulerError(ConfigError):
    """The Dask scheduler named by --scheduler cannot be reached (bad input: exit 2)."""


def batch_name(b: int) -> str:
    return f"{BATCHES_DIR}/batch-{b:05d}.parquet"


def run_batch(base: str, fixed: list[str], first: int, points: list[dict], backend: str,
              axes: tuple[str, ...] = ()) -> pd.DataFrame:
    """One Dask task: the table (run, axis values ``axes``, metrics) of runs ``first``,
    ``first`` + 1, … (their axis values ``points``; ``fixed`` the spec's [set] overrides),
    made on the worker: the client only writes it."""
    runs = [[override(k, v) for k, v in point.items()] for point in points]
    measured = metrics.of_runs(base, runs, backend, fixed)
    return table(axes, [{"run": first + j, **point, **m}
                        for j, (point, m) in enumerate(zip(points, measured, strict=True))])


def run_block(base: str, fixed: list[str], block: Block, backend: str) -> bytes:
    """One Dask task: `run_batch` on the runs of ``block`` (their points made here, on the
    worker), the table as Parquet bytes (made here too: the client only writes them)."""
    buffer = io.BytesIO()
    run_batch(base, fixed, block.start, block.points(), backend, block.keys).to_parquet(buffer, index=False)
    return buffer.getvalue()


def columns(axes: tuple[str, ...], names: set[str]) -> list[str]:
    """The canonical column order: run, the axes, the fixed metrics, per segment, error."""
    segments = sorted({int(c.removeprefix(p)) for c in names for p in SEGMENT_METRICS
                       if c.startswith(p) and c.removeprefix(p).isdigit()})
    return (["run", *axes, *FIXED_METRICS]
            + [f"{p}{k}" for p in SEGMENT_METRICS for k in segments] + ["error"])


def table(axes: tuple[str, ...], rows: list[dict] | pd.DataFrame,
          names: list[str] | None = None) -> pd.DataFrame:
    """Rows as a DataFrame in the canonical column order (``names``, default from the rows;
    NaN for a segment a run lacks)."""
    frame = pd.DataFrame(rows)
    frame = frame.reindex(columns=names or columns(axes, set(frame.columns)))
    frame["diverged"] = frame["diverged"].astype(bool)
    frame["status"] = frame["status"].astype(str)
    frame["error"] = frame["error"].fillna("").astype(str)
    return frame.sort_values("run").reset_index(drop=True)


def worker_count(requested: int | None) -> tuple[int, str | None]:
    """The LocalCluster's workers: ``requested`` (default one per core), at most one per
    core (more only contend for them); the notice when it was clamped."""
    cores = os.cpu_count() or 1
    if requested is None or requested <= cores:
        return requested or cores, None
    return cores, f"notice: --workers {requested} clamped to the {cores} cores of this machine"


def calibrate(spec: Spec, backend: str, points: list[dict] | None = None) -> float:
    """Seconds a run of ``spec`` takes on one core: the marginal cost, the difference
    between a task of ``points`` (default: the campaign's first 1 + `CALIBRATION_RUNS`) and
    a task of its first point, per further point, the median of `CALIBRATION_REPEATS` (a
    task's fixed cost, a few milliseconds of reading the base and writing the table, would
    otherwise count as the runs')."""
    points = points or spec.points(0, 1 + CALIBRATION_RUNS)
    fixed = spec.overrides({})

    def task(chosen: list[dict]) -> float:
        start = time.perf_counter()
        run_batch(spec.base, fixed, 0, chosen, backend)
        return time.perf_counter() - start

    task(points[:1])  # compiles or loads the driver
    marginal = [task(points) - task(points[:1]) for _ in range(CALIBRATION_REPEATS)]
    return max(statistics.median(marginal), 1e-9) / max(1, len(points) - 1)


def check_size(spec: Spec, backend: str, workers: int, max_runs: int = MAX_RUNS) -> None:
    """A ConfigError naming the campaign's size and its estimated time when it has more than
    ``max_runs`` runs."""
    if spec.total <= max_runs:
        return
    # at each axis's first value: a campaign too large to run is refused before it draws
    seconds = spec.total * calibrate(spec, backend, [{a.key: a.values[0] for a in spec.axes}]
                                     * (1 + CALIBRATION_RUNS)) / workers
    raise ConfigError(f"the campaign has {spec.total:.3g} runs, more than --max-runs {max_runs:.3g}: "
                      f"about {_duration(seconds)} on {workers} workers at the measured "
                      f"{1e3 * seconds * workers / spec.total:.2g} ms a run; raise --max-runs or "
                      "shrink the spec")


def _duration(seconds: float) -> str:
    for unit, size in (("days", 86400), ("hours", 3600), ("minutes", 60)):
        if seconds >= 2 * size:
            return f"{seconds / size:.3g} {unit}"
    return f"{seconds:.3g} s"


def prepare(out: Path, identity: dict, n_batches: int) -> Path:
    """The campaign folder, checked (`check_folder`), made and marked: every file the
    campaign may write is listed in the marker before any is written."""
    check_folder(out, identity)
    target = outputs.target_directory(out)
    try:
        (target / BATCHES_DIR).mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise outputs.OutputError(f"cannot create {out}: a parent folder is a file") from None
    outputs.register(target, [CAMPAIGN_FILE, RESULTS_FILE, SUMMARY_FILE, CAMPAIGN_REPORT_FILE, LOG_FILE]
                     + [batch_name(b) for b in range(n_batches)])
    if not (target / CAMPAIGN_FILE).is_file():
        _write_text(target / CAMPAIGN_FILE, json.dumps(identity, indent=1) + "\n")
    return target


def _remove_partials(folder: Path) -> None:
    """Remove the temporary files (``.NAME.tmp-XXXX``) a killed campaign left in ``folder``."""
    if folder.is_dir() and not folder.is_symlink():
        for path in folder.iterdir():
            if path.name.startswith(".") and ".tmp-" in path.name and path.is_file():
                path.unlink(missing_ok=True)


def _partial(path: Path) -> Path:
    return path.with_name(f".{path.name}.tmp-{uuid.uuid4().hex[:8]}")


def _write_text(path: Path, text: str) -> None:
    partial = _partial(path)
    try:
        partial.write_text(text, encoding="utf-8")
        os.replace(partial, path)
    finally:
        partial.unlink(missing_ok=True)


def write_bytes(data: bytes, path: Path) -> None:
    """``data`` to ``path`` atomically (a temporary sibling renamed onto it)."""
    partial = _partial(path)
    try:
        partial.write_bytes(data)
        os.replace(partial, path)
    finally:
        partial.unlink(missing_ok=True)


@contextlib.contextmanager
def logs_to(path: Path | None) -> Iterator[None]:
    """Dask's log records of this process into ``path`` (appended; None: dropped), none on
    the terminal, for the duration; the handlers come back after."""
    logger = logging.getLogger("distributed")
    saved = logger.handlers[:], logger.propagate
    handler = _route(logger, path)
    try:
        yield
    finally:
        logger.handlers[:], logger.propagate = saved
        handler.close()


def _route(logger: logging.Logger, path: Path | str | None) -> logging.Handler:
    """``logger``'s records into the file ``path`` (appended; None: dropped) and nowhere
    else; the handler."""
    handler = logging.NullHandler() if path is None else logging.FileHandler(path)
    handler.setFormatter(logging.Formatter("%(asctime)s %(process)d %(name)s %(levelname)s %(message)s"))
    logger.handlers[:] = [handler]
    logger.propagate = False
    return handler


class _LogToFile(WorkerPlugin):
    """The worker process's Dask logs into the campaign's log file (None: dropped)."""

    def __init__(self, path: str | None) -> None:
        self.path = path

    def setup(self, worker: object) -> None:
        _route(logging.getLogger("distributed"), self.path)


def client(scheduler: str | None, workers: int | None, dashboard: bool = False):
    """A Dask client: of the cluster at ``scheduler`` (a `SchedulerError` when it cannot be
    reached within `CONNECT_TIMEOUT_S`), or of a new LocalCluster with ``workers``
    single-threaded worker processes (default: one per core) listening on 127.0.0.1 only,
    its dashboard off unless ``dashboard`` (then on 127.0.0.1 too). The worker processes
    are started with SIGINT ignored (a disposition they keep across exec, and which spares
    them asyncio's handler): a Ctrl-C at the terminal reaches the whole process group, and
    only this process should answer it, by stopping the cluster. A Ctrl-C during the
    cluster's start-up (about 2 s) is ignored with them."""
    import dask
    from dask.distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            _probe(scheduler)  # a refused connection fails now, not after Dask's retries
            return Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s"), None
        except (OSError, TimeoutError) as error:
            reason = (error.strerror or type(error).__name__) if isinstance(error, OSError) else "timed out"
            raise SchedulerError(f"cannot reach the Dask scheduler at {scheduler}: {reason}") from None
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with dask.config.set(WORKER_CONFIG):  # handed to the worker processes as they start
            cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                                   processes=True, host="127.0.0.1",
                                   dashboard_address="127.0.0.1:0",  # its HTTP server (health) too
                                   scheduler_kwargs={"dashboard": dashboard},
                                   silence_logs=logging.WARNING)
        dask_client = Client(cluster)
    finally:
        signal.signal(signal.SIGINT, previous)
    return dask_client, cluster


def check_folder(out: Path, identity: dict) -> None:
    """An OutputError unless ``out`` is new, empty, or a campaign of this ``identity`` (to
    resume); nothing is written but the removal of the temporary files a killed run of a
    campaign left in its own folder."""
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


def _probe(address: str) -> None:
    """Open and close a TCP connection to the scheduler's host and port (an OSError when it
    is refused or times out)."""
    match = re.fullmatch(r"(?:(?:tcp|tls)://)?\[?([^\]/]+?)\]?:(\d+)", address)
    if match:
        with socket.create_connection((match[1], int(match[2])), timeout=CONNECT_TIMEOUT_S):
            pass


def batch_size(spec: Spec, backend: str, workers: int, out: Path | None = None) -> int:
    """The runs a task: those of the campaign already in ``out`` (so that it resumes), else
    enough for a task of `TASK_S` seconds at the cost per run measured now (`calibrate`),
    so that Dask's overhead of a few milliseconds a task stays near 1 %, but at least
    `TASKS_PER_WORKER` tasks a worker (the last tasks do not keep the others idle long),
    within [`MIN_BATCH`, `MAX_BATCH`]."""
    if out is not None:
        try:
            recorded = json.loads((Path(os.path.abspath(out)) / CAMPAIGN_FILE).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            recorded = {}
        if (isinstance(recorded, dict) and recorded.get("backend") == backend
                and recorded.get("spec") == json.loads(json.dumps(spec.as_dict()))
                and isinstance(recorded.get("batch"), int)):
            return recorded["batch"]
    wanted = min(TASK_S / calibrate(spec, backend), spec.total / (TASKS_PER_WORKER * max(1, workers)))
    return int(min(MAX_BATCH, max(MIN_BATCH, wanted)))


def execute(spec: Spec, out: Path | None = None, scheduler: str | None = None,
            backend: str = "c", batch: int = BATCH, workers: int | None = None,
            progress: Progress | None = None, dashboard: Notice | None = None) -> dict:
    """Run the campaign (resuming into ``out`` if given) and return its summary; with
    ``out`` None the results too, as a DataFrame under ``"results"`` (else `read_results`).
    The folder is checked before the cluster starts and made only once the cluster (or the
    scheduler at ``scheduler``) answers. ``dashboard``: serve Dask's dashboard on 127.0.0.1
    and call this with its address."""
    if batch <= 0:
        raise ConfigError(f"batch must be an integer > 0, got {batch!r}")
    n_batches = math.ceil(spec.total / batch)
    identity = {"spec": spec.as_dict(), "backend": backend, "batch": batch}
    folder = None
    if out is not None:
        check_folder(out, identity)
        folder = outputs.target_directory(out)
    todo = [b for b in range(n_batches) if folder is None or not (folder / batch_name(b)).is_file()]
    frames: dict[int, pd.DataFrame] = {}
    n_workers, computed, wall = 0, 0, 0.0
    with contextlib.ExitStack() as stack:
        if todo:
            stack.enter_context(logs_to(None))  # nothing of Dask on the terminal, ever
            dask_client, cluster = client(scheduler, workers, dashboard is not None)
            stack.callback(_close, dask_client, cluster)
        target = prepare(out, identity, n_batches) if out is not None else None
        if todo:
            log = None if target is None else target / LOG_FILE
            if log is not None:
                stack.enter_context(logs_to(log))
            if cluster is not None:  # a remote cluster's workers keep their own logs
                dask_client.register_plugin(_LogToFile(None if log is None else str(log)),
                                            name="trackslip-logs")
            if dashboard is not None:
                has_bokeh = importlib.util.find_spec("bokeh") is not None
                dashboard(dask_client.dashboard_link if has_bokeh else "none: Dask's dashboard needs "
                          "bokeh (pip install bokeh)")
            n_workers, computed, wall = _stream(spec, dask_client, cluster, todo, batch, backend,
                                                target, frames, progress)
        elif progress is not None:
            progress(spec.total, spec.total)
    summary = {"runs": spec.total, "runs_computed": computed, "wall_time_s": wall,
               "workers": n_workers, "runs_per_s": computed / wall if wall > 0 else None,
               "backend": backend, "batch": batch, "batches": n_batches,
               "batches_resumed": n_batches - len(todo)}
    if target is None:
        results = table(spec.keys, pd.concat([frames[b] for b in range(n_batches)], ignore_index=True),
                        columns(spec.keys, {c for f in frames.values() for c in f.columns}))
        summary.update(counts(results))
    else:
        summary.update(assemble(spec, target, n_batches))
        if not todo:  # nothing run now: keep the timing of the run that was
            _keep_earlier_timing(target, summary)
    summary.update({"tracking_max_e": metrics.TRACKING_MAX_E, "spec": spec.as_dict(),
                    "client_peak_rss_mb": peak_rss_mb()})
    if target is not None:
        outputs.write_json(target / SUMMARY_FILE, summary)
    else:
        summary["results"] = results
    return summary


def _stream(spec: Spec, dask_client, cluster, todo: list[int], batch: int, backend: str,
            target: Path | None, frames: dict[int, pd.DataFrame],
            progress: Progress | None) -> tuple[int, int, float]:
    """Submit the batches ``todo`` (at most `IN_FLIGHT` a worker at a time, each batch's
    points made as it is submitted) and write each result as it arrives; (workers, runs
    computed, seconds from the first task submitted to the last result, after every worker
    has loaded the driver: `warm_up`)."""
    from dask.distributed import as_completed

    if cluster is not None:
        dask_client.wait_for_workers(len(cluster.workers))
    n_workers = len(dask_client.scheduler_info()["workers"])
    dask_client.run(warm_up, backend)  # start-up, not the runs: the rate is of steady state
    finished = spec.total - sum(min(batch, spec.total - b * batch) for b in todo)
    if progress is not None:
        progress(finished, spec.total)
    fixed, queue, futures, running = spec.overrides({}), iter(todo), {}, as_completed()

    def submit() -> None:
        b = next(queue, None)
        if b is not None:
            first = b * batch
            future = dask_client.submit(run_block, spec.base, fixed, spec.block(first, first + batch),
                                        backend, pure=False,
                                        key=f"trackslip-batch-{b:05d}-{uuid.uuid4().hex}")
            futures[future] = b
            running.add(future)

    start = time.perf_counter()
    for _ in range(max(1, n_workers) * IN_FLIGHT):
        submit()
    computed = 0
    for future in running:
        b = futures.pop(future)
        data = future.result()
        submit()
        if target is not None:
            write_bytes(data, target / batch_name(b))
        else:
            frames[b] = pd.read_parquet(io.BytesIO(data))
        n = min(batch, spec.total - b * batch)
        computed += n
        finished += n
        if progress is not None:
            progress(finished, spec.total)
    return n_workers, computed, time.perf_counter() - start


def warm_up(backend: str) -> None:
    """On a worker: import the simulation and load the backend's compiled driver (from the
    cache, compiling it on the first use of the machine), before its first task; then move
    every object made so far out of the garbage collector's sight (``gc.freeze``: the
    modules' objects live as long as the process, and a full collection would walk them
    all; measured, the collector took 3.6 % of a task's time before, 1.1 % after)."""
    from trackslip_gen.layout import C_BACKENDS
    from trackslip_gen.sim import cdriver

    if backend in C_BACKENDS:
        cdriver.library(backend)
    gc.collect()
    gc.freeze()


def _close(dask_client, cluster) -> None:
    dask_client.close()
    if cluster is not None:
        cluster.close()


def assemble(spec: Spec, target: Path, n_batches: int) -> dict[str, int]:
    """``results.parquet`` from the batch files, one batch in memory at a time, in run order
    (written to a temporary sibling and renamed), in Arrow: each batch's columns in the
    canonical order, a segment it lacks as nulls; the counts of its runs (`counts`)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    paths = [target / batch_name(b) for b in range(n_batches)]
    types: dict[str, pa.DataType] = {}
    for path in paths:
        for field in pq.read_schema(path):
            types.setdefault(field.name, field.type)
    schema = pa.schema([(name, types[name]) for name in columns(spec.keys, set(types))])
    counted = ["status", *(name for name in schema.names if name.startswith("max_e_seg"))]
    total = dict.fromkeys([*metrics.STATUSES, "tracked"], 0)
    partial = _partial(target / RESULTS_FILE)
    try:
        with pq.ParquetWriter(partial, schema) as writer:
            for path in paths:
                chunk = pq.read_table(path)
                chunk = pa.table([chunk[name] if name in chunk.column_names
                                  else pa.nulls(len(chunk), field.type) for name, field
                                  in zip(schema.names, schema, strict=True)], names=schema.names)
                for key, n in counts(chunk.select(counted).to_pandas()).items():
                    total[key] += n
                writer.write_table(chunk.cast(schema))
        os.replace(partial, target / RESULTS_FILE)
    finally:
        partial.unlink(missing_ok=True)
    return total


def counts(results: pd.DataFrame) -> dict[str, int]:
    """How many runs have each of `metrics.STATUSES` (they add up to the runs), and how many
    of those that succeeded tracked (`tracked`)."""
    by_status = results["status"].value_counts()
    return {**{status: int(by_status.get(status, 0)) for status in metrics.STATUSES},
            "tracked": int(tracked(results).sum())}


def read_results(out: Path, columns: list[str] | None = None) -> pd.DataFrame:
    """The results of the campaign in ``out`` (``columns`` only, when given)."""
    return pd.read_parquet(outputs.target_directory(out) / RESULTS_FILE, columns=columns)


def peak_rss_mb() -> float:
    """This process's peak resident memory by its own accounting (the LocalCluster's scheduler
    runs in it): the kernel's high-water mark of its address space (VmHWM), else ru_maxrss,
    which Linux carries over from the parent across fork and exec."""
    try:
        status = Path("/proc/self/status").read_text(encoding="ascii")
        return next(int(line.split()[1]) for line in status.splitlines() if line.startswith("VmHWM:")) / 1024
    except (OSError, StopIteration, ValueError, IndexError):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def batches_written(out: Path) -> int:
    """How many batch files the campaign folder ``out`` holds (0 when there is none)."""
    folder = Path(os.path.abspath(out)) / BATCHES_DIR
    return sum(1 for _ in folder.glob("batch-*.parquet")) if folder.is_dir() else 0


def _keep_earlier_timing(target: Path, summary: dict) -> None:
    try:
        earlier = json.loads((target / SUMMARY_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        earlier = {}
    for key in ("runs_computed", "wall_time_s", "workers", "runs_per_s"):
        if key in earlier:
            summary[key] = earlier[key]


def _last_valid(results: pd.DataFrame, prefix: str) -> pd.Series:
    """Each run's value of its last segment among the columns ``prefix``0, 1, … (the last
    that is not NaN; NaN when none is, as for a failed run)."""
    names = sorted((c for c in results.columns if c.startswith(prefix) and c[len(prefix):].isdigit()),
                   key=lambda c: int(c[len(prefix):]))
    if not names:
        return pd.Series(math.nan, results.index)
    values = results[names].to_numpy(float)
    last = values[:, -1].copy()
    for k in range(len(names) - 2, -1, -1):
        missing = np.isnan(last)
        last[missing] = values[missing, k]
    return pd.Series(last, results.index)


def final_max_e(results: pd.DataFrame) -> pd.Series:
    """Each run's ``max_e`` of its last segment (NaN for a failed run)."""
    return _last_valid(results, "max_e_seg")


def final_a_error(results: pd.DataFrame) -> pd.Series:
    """|â − a_true| at the end of each run's last segment."""
    return (_last_valid(results, "a_hat_seg") - _last_valid(results, "a_true_seg")).abs()


def succeeded(results: pd.DataFrame) -> pd.Series:
    """The runs that ran to their end (status ``succeeded``)."""
    return results["status"] == "succeeded"


def tracked(results: pd.DataFrame) -> pd.Series:
    """The runs that succeeded with the last segment's max|e| below `metrics.TRACKING_MAX_E`
    (the paper's §4 criterion at the end of the run)."""
    return succeeded(results) & (final_max_e(results) < metrics.TRACKING_MAX_E)
