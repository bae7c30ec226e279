"""Robustness campaigns: many closed loops over sampled scenario keys, on Dask.

```python
from trackslip_gen import sweep

if __name__ == "__main__":  # in a script: the LocalCluster spawns its worker processes
    results = sweep.run({"base": "paper-linear", "runs": 8, "seed": 1,
                         "set": {"sim.t_end": 2.0},
                         "axes": {"plant.m": {"uniform": [0.64, 0.96]}}})
    print(results[["run", "plant.m", "max_e_seg0"]])
```

`run` returns a pandas DataFrame (one row per run: ``run``, one column per axis, the
metrics of trackslip_gen.sweep.metrics); with ``out`` it writes (and resumes) the campaign
folder of ``trackslip sweep`` (trackslip_gen.sweep.campaign).
"""

from __future__ import annotations

from pathlib import Path

from trackslip_gen.sweep.spec import Spec, read

__all__ = ["Spec", "read", "run", "succeeded", "tracked"]


def run(spec: str | Path | dict | Spec, out: str | Path | None = None, scheduler: str | None = None,
        backend: str = "c", batch: int | None = None, workers: int | None = None,
        report: bool = True):
    """Run a campaign: ``spec`` is a TOML path, a dict of the same tables, or a `Spec`;
    ``out`` a folder to write and resume (None: nothing is written); ``scheduler`` the
    address of an existing Dask scheduler (None: a LocalCluster, one worker per core).
    Returns the results as a pandas DataFrame sorted by ``run``."""
    from trackslip_gen.sweep import campaign

    spec = spec if isinstance(spec, Spec) else read(spec)
    summary = campaign.execute(spec, None if out is None else Path(out), scheduler,
                               backend, batch or campaign.BATCH, workers)
    if out is None:
        return summary["results"]
    results = campaign.read_results(Path(out))
    if report:
        from trackslip_gen.sweep.report import write_report

        write_report(Path(out), spec, results, summary)
    return results


def succeeded(results):
    """The runs that ran to their end (neither diverged, invalid nor failed)."""
    from trackslip_gen.sweep.campaign import succeeded as of

    return of(results)


def tracked(results):
    """The runs that succeeded and met the paper's §4 criterion at the end
    (trackslip_gen.sweep.metrics.TRACKING_MAX_E)."""
    from trackslip_gen.sweep.campaign import tracked as of

    return of(results)
