"""DIR/report.md of a campaign and its figures (matplotlib optional, as for `simulate`).

The counts of the four outcomes of a run (trackslip_gen.sweep.metrics.STATUSES: succeeded,
diverged, invalid, failed; they add up to the runs) and of the runs that tracked
(trackslip_gen.sweep.campaign.tracked: succeeded, and max|e| over the last second of the
last slip segment below 1e-3, `metrics.TRACKING_MAX_E`). For each numeric axis: the
tracking rate and |â − a_true| at the end of the last segment against the axis (uniform
axes in `BINS` equal bins, grid and choice axes per value); for each pair of numeric axes a
heat map of the tracking rate. A categorical axis (a choice of strings) gets a table of its
tracking rate per value.
"""

from __future__ import annotations

import itertools
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from trackslip_gen import layout, outputs
from trackslip_gen.sweep import campaign, metrics
from trackslip_gen.sweep.spec import Axis, Spec

BINS = 10
HINT = "figures skipped: matplotlib is not installed (pip install 'trackslip-gen[sim]')"


def _slug(key: str) -> str:
    return key.replace(".", "_").replace("/", "_")


def bins(axis: Axis, values: pd.Series) -> tuple[pd.Series, list[float]]:
    """Each run's bin of ``axis`` and the bins' centres (the values themselves off uniform)."""
    if axis.kind == "uniform":
        lo, hi = axis.values
        if hi == lo:
            return pd.Series(0, values.index), [lo]
        edges = np.linspace(lo, hi, BINS + 1)
        codes = np.clip(np.searchsorted(edges, values.to_numpy(float), side="right") - 1, 0, BINS - 1)
        return pd.Series(codes, values.index), list((edges[:-1] + edges[1:]) / 2)
    levels = sorted({float(v) for v in axis.values})
    return pd.Series(np.searchsorted(levels, values.to_numpy(float)), values.index), levels


def write_report(out: Path, spec: Spec, results: pd.DataFrame, summary: dict,
                 figures: bool = True) -> list[Path]:
    """report.md (and the figures under figures/) in the campaign folder ``out``; the paths."""
    target = outputs.target_directory(out)
    ok = campaign.tracked(results)
    error = campaign.final_a_error(results)
    numeric = [a for a in spec.axes if a.numeric]
    outcomes = [*metrics.STATUSES, "tracked"]
    lines = [f"# Campaign on {spec.base}", "", *([spec.description, ""] if spec.description else []),
             "| runs | computed here | workers | wall time (s) | runs/s | " + " | ".join(outcomes) + " |",
             "|---" * (5 + len(outcomes)) + "|",
             f"| {summary['runs']} | {summary['runs_computed']} | {summary['workers']} | "
             f"{summary['wall_time_s']:.3g} | {_rate(summary['runs_per_s'])} | "
             + " | ".join(str(summary[k]) for k in outcomes) + " |", "",
             "Every run is one of succeeded (it ran to its end), diverged (its state left the "
             "bounds or its controller refused a step), invalid (its configuration) or failed (the "
             "tool's own error). A run that succeeded tracked when max|e| over the last second of "
             f"its last slip segment is below {metrics.TRACKING_MAX_E:g} (the paper's §4 criterion, "
             "at the end of the run). |â − a| is taken at the end of the last segment.",
             "", "```json", json.dumps(spec.as_dict(), indent=1), "```", ""]
    for axis in spec.axes:
        lines += _axis_table(axis, results, ok, error)
    written: list[Path] = []
    if figures and numeric and len(results):
        try:
            written = _figures(target, numeric, results, ok, error)
        except ModuleNotFoundError as missing:
            if missing.name != "matplotlib":
                raise
            print(HINT, file=sys.stderr)
    for path in written:
        lines += [f"![{path.stem}]({path.relative_to(target).as_posix()})", ""]
    outputs.register(target, [layout.CAMPAIGN_REPORT_FILE])
    outputs.replace_file(target / layout.CAMPAIGN_REPORT_FILE, "\n".join(lines).rstrip() + "\n")
    return [target / layout.CAMPAIGN_REPORT_FILE, *written]


def value_label(value: object) -> str:
    """A value of an axis as the report prints it (a list, as read back from Parquet, too)."""
    if hasattr(value, "tolist"):
        value = value.tolist()
    if isinstance(value, list | tuple):
        return "[" + ", ".join(value_label(v) for v in value) + "]"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def _label_codes(values: pd.Series, labels: list[str]) -> pd.Series:
    """Each value's index in ``labels`` (by `value_label`), labelled once per distinct value
    (a list, read back from Parquet as an unhashable array, one by one)."""
    try:
        distinct = values.unique()
        return values.map({v: labels.index(value_label(v)) for v in distinct})
    except TypeError:
        return pd.Series([labels.index(value_label(v)) for v in values], values.index)


def _rate(value: float | None) -> str:
    return "—" if value is None else f"{value:.4g}"


def _axis_table(axis: Axis, results: pd.DataFrame, ok: pd.Series, error: pd.Series) -> list[str]:
    values = results[axis.key]
    if axis.numeric:
        codes, centres = bins(axis, values)
        labels = [f"{c:.4g}" for c in centres]
    else:
        labels = list(dict.fromkeys(value_label(v) for v in axis.values))
        codes = _label_codes(values, labels)
    lines = [f"## {axis.key} ({axis.kind})", "", "| value | runs | tracking rate | median |â − a| |",
             "|---|---|---|---|"]
    for k, label in enumerate(labels):
        chosen = codes == k
        n = int(chosen.sum())
        rate = f"{ok[chosen].mean():.3f}" if n else "—"
        med = f"{error[chosen].median():.3g}" if n and error[chosen].notna().any() else "—"
        lines.append(f"| {label} | {n} | {rate} | {med} |")
    return [*lines, ""]


def _figures(target: Path, numeric: list[Axis], results: pd.DataFrame, ok: pd.Series,
             error: pd.Series) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [f"{layout.FIGURES_DIR}/axis_{_slug(a.key)}.png" for a in numeric]
    pairs = list(itertools.combinations(numeric, 2))
    names += [f"{layout.FIGURES_DIR}/heat_{_slug(a.key)}__{_slug(b.key)}.png" for a, b in pairs]
    outputs.register(target, names)
    (target / layout.FIGURES_DIR).mkdir(exist_ok=True)
    written = []
    for axis, name in zip(numeric, names, strict=False):
        codes, centres = bins(axis, results[axis.key])
        rate = [ok[codes == k].mean() if (codes == k).any() else np.nan for k in range(len(centres))]
        fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
        left.plot(centres, rate, "o-")
        left.set(xlabel=axis.key, ylabel="tracking rate", ylim=(-0.05, 1.05),
                 title=f"tracked (max|e| < {metrics.TRACKING_MAX_E:g} at the end)")
        shown = error > 0
        right.scatter(results[axis.key][shown], error[shown], s=6, c=np.where(ok[shown], "C0", "C3"))
        right.set(xlabel=axis.key, ylabel="|â − a| at the end", yscale="log" if shown.any() else "linear",
                  title="estimate error (red: did not track)")
        fig.tight_layout()
        written.append(_save(fig, target / name))
        plt.close(fig)
    for (a, b), name in zip(pairs, names[len(numeric):], strict=True):
        ca, xa = bins(a, results[a.key])
        cb, xb = bins(b, results[b.key])
        grid = np.full((len(xb), len(xa)), np.nan)
        for i, j in itertools.product(range(len(xa)), range(len(xb))):
            chosen = (ca == i) & (cb == j)
            if chosen.any():
                grid[j, i] = ok[chosen].mean()
        fig, ax = plt.subplots(figsize=(6, 5))
        image = ax.imshow(grid, origin="lower", aspect="auto", vmin=0, vmax=1, cmap="viridis")
        ax.set_xticks(range(len(xa)), [f"{x:.3g}" for x in xa], rotation=45)
        ax.set_yticks(range(len(xb)), [f"{x:.3g}" for x in xb])
        ax.set(xlabel=a.key, ylabel=b.key, title="tracking rate")
        fig.colorbar(image, ax=ax)
        fig.tight_layout()
        written.append(_save(fig, target / name))
        plt.close(fig)
    return written


def _save(fig, path: Path) -> Path:
    partial = path.with_name(f".{path.name}.tmp-{path.suffix}")
    try:
        fig.savefig(partial, dpi=100)
        partial.replace(path)
    finally:
        partial.unlink(missing_ok=True)
    return path
