"""A campaign spec (TOML or a dict): its validation, and the deterministic list of runs.

```toml
base = "paper-linear"            # a scenario name or a .toml file
runs = 1000                      # samples of the random axes (grid axes multiply them)
seed = 1
[set]                            # fixed overrides, as with --set
"sim.integrator" = "dopri5"
[axes]                           # any scenario key
"slip.level" = { uniform = [0.0, 0.5] }
"controller.law" = { choice = ["derived", "corrected"] }
"reference.v_r" = { grid = [0.3, 0.5, 0.8] }
```

Every value (of ``[set]`` and of the axes) is handed to the scenario as the text of a
``--set`` (`override`), so the schema types it (trackslip_gen.sim.binder) exactly as on the
command line. The random axes are drawn in the order of the spec from
``numpy.random.default_rng(seed)``, ``runs`` values each; the grid axes form their
Cartesian product (in spec order, the last varying fastest), and run
``n = sample * grid_size + grid_point``: every grid point sees the same random samples.
Every mistake is a one-line `ConfigError`, found before any run starts: the base scenario
is loaded with the ``[set]`` entries and each axis at each of its extreme values. A base
scenario file is read relative to the spec file's folder (to the current directory for a
dict) and handed to the workers as an absolute path: workers of a remote cluster need it
at that path.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import os
import tomllib
import typing
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from trackslip_gen.sim import config
from trackslip_gen.sim.errors import ConfigError

DISTRIBUTIONS = ("uniform", "choice", "grid")
TOP_KEYS = ("base", "runs", "seed", "set", "axes", "description")


@dataclass(frozen=True)
class Axis:
    """One swept scenario key: ``kind`` is uniform (``values`` = [low, high]), choice or grid."""

    key: str
    kind: str
    values: tuple

    @property
    def numeric(self) -> bool:
        """True when its values are numbers (what the report plots against)."""
        return all(isinstance(v, int | float) and not isinstance(v, bool) for v in self.values)


@dataclass(frozen=True)
class Spec:
    """A validated campaign: `runs` random samples times the grid points."""

    base: str
    runs: int
    seed: int
    fixed: dict[str, object]
    axes: tuple[Axis, ...]
    description: str = ""

    @property
    def grid_size(self) -> int:
        return math.prod(len(a.values) for a in self.axes if a.kind == "grid")

    @property
    def total(self) -> int:
        """The number of runs of the campaign."""
        return self.runs * self.grid_size

    def as_dict(self) -> dict:
        """The spec as plain data, in its TOML form (for summary.json and the resume check)."""
        return {"base": self.base, "runs": self.runs, "seed": self.seed,
                "set": dict(self.fixed), "description": self.description,
                "axes": {a.key: {a.kind: list(a.values)} for a in self.axes}}

    def points(self) -> list[dict[str, object]]:
        """The axis values of every run, in run order (deterministic from the seed)."""
        rng = np.random.default_rng(self.seed)
        drawn: dict[str, list] = {}
        for a in self.axes:
            if a.kind == "uniform":
                drawn[a.key] = rng.uniform(a.values[0], a.values[1], self.runs).tolist()
            elif a.kind == "choice":
                drawn[a.key] = [a.values[k] for k in rng.integers(len(a.values), size=self.runs)]
        grid = [a for a in self.axes if a.kind == "grid"]
        combos = list(itertools.product(*(a.values for a in grid)))
        order = [a.key for a in self.axes]
        points = []
        for n in range(self.runs):
            for combo in combos:
                values = {key: v[n] for key, v in drawn.items()}
                values.update({a.key: v for a, v in zip(grid, combo, strict=True)})
                points.append({key: values[key] for key in order})
        return points

    def overrides(self, point: dict[str, object]) -> list[str]:
        """The ``key=value`` overrides of one run: the fixed ones, then its axis values."""
        return [override(k, v) for k, v in {**self.fixed, **point}.items()]


def override(key: str, value: object) -> str:
    """``key=text``: a TOML value as the text ``--set`` would take for it."""
    return f"{key}={_text(value)}"


def _text(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)  # round-trips exactly
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_text(v) for v in value) + "]"
    return str(value)


def read(source: str | Path | dict) -> Spec:
    """The validated spec of a TOML file path or of an already parsed table."""
    if isinstance(source, dict):
        table, where = source, "the spec"
    else:
        path = Path(source)
        try:
            table = tomllib.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise ConfigError(f"spec file {str(source)!r} not found") from None
        except (OSError, UnicodeDecodeError) as error:
            raise ConfigError(f"cannot read the spec file {str(source)!r}: {error}") from None
        except tomllib.TOMLDecodeError as error:
            raise ConfigError(f"malformed TOML in {source}: {error}") from None
        where = str(source)
    base = table.get("base")
    if isinstance(base, str) and base.endswith(".toml"):
        # a scenario file: relative to the spec's folder, absolute for the workers
        folder = Path.cwd() if isinstance(source, dict) else Path(source).parent
        table = {**table, "base": os.path.abspath(folder / base)}
    spec = _parse(table, where)
    check(spec)
    return spec


def _parse(table: dict, where: str) -> Spec:
    unknown = sorted(set(table) - set(TOP_KEYS))
    if unknown:
        raise ConfigError(f"unknown key {unknown[0]!r} in {where}; a spec has {', '.join(TOP_KEYS)}")
    base = table.get("base")
    if not isinstance(base, str) or not base:
        raise ConfigError(f"base must be a scenario name or a .toml file, got {base!r}")
    runs, seed = table.get("runs"), table.get("seed", 0)
    if isinstance(runs, bool) or not isinstance(runs, int) or runs <= 0:
        raise ConfigError(f"runs must be an integer > 0, got {runs!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"seed must be an integer >= 0, got {seed!r}")
    fixed, axes_table = table.get("set", {}), table.get("axes", {})
    description = table.get("description", "")
    if not isinstance(description, str):
        raise ConfigError(f"description must be a string, got {description!r}")
    for name, value in (("set", fixed), ("axes", axes_table)):
        if not isinstance(value, dict):
            raise ConfigError(f"[{name}] must be a table of scenario keys, got {value!r}")
    axes = tuple(_axis(key, value) for key, value in axes_table.items())
    both = sorted(set(fixed) & set(axes_table))
    if both:
        raise ConfigError(f"{both[0]} is both an axis and a [set] entry; keep one")
    return Spec(base, runs, seed, dict(fixed), axes, description)


def _axis(key: str, value: object) -> Axis:
    if not isinstance(value, dict) or len(value) != 1:
        raise ConfigError(f"axis {key} must be one of {{ uniform = [lo, hi] }}, {{ choice = [...] }}, "
                          f"{{ grid = [...] }}, got {value!r}")
    (kind, values), = value.items()
    if kind not in DISTRIBUTIONS:
        raise ConfigError(f"axis {key}: unknown distribution {kind!r}; choose one of "
                          f"{', '.join(DISTRIBUTIONS)}")
    if not isinstance(values, list) or not values:
        raise ConfigError(f"axis {key}: {kind} needs a non-empty list of values, got {values!r}")
    if kind == "uniform":
        if len(values) != 2 or not all(isinstance(v, int | float) and not isinstance(v, bool)
                                       and math.isfinite(v) for v in values):
            raise ConfigError(f"axis {key}: uniform needs [low, high], two finite numbers, got {values!r}")
        if values[0] > values[1]:
            raise ConfigError(f"axis {key}: uniform low {values[0]!r} > high {values[1]!r}")
        values = [float(v) for v in values]
    return Axis(key, kind, tuple(values))


def _field_type(key: str) -> object:
    """The schema type of a dotted scenario key (None when it names no field)."""
    cls: object = config.Scenario
    for part in key.split("."):
        if not dataclasses.is_dataclass(cls):
            return None
        hints = typing.get_type_hints(cls)
        if part not in hints:
            return None
        cls = hints[part]
    return cls


def check(spec: Spec) -> None:
    """Load the base scenario with the fixed entries and each axis at each of its extreme
    values (the others at their first): a bad key, type or range is a ConfigError now."""
    for a in spec.axes:
        if a.kind == "uniform" and _field_type(a.key) not in (float, None):
            raise ConfigError(f"axis {a.key}: uniform draws real numbers and {a.key} is not a "
                              "real-valued key; use choice or grid")
    first = {a.key: a.values[0] for a in spec.axes}
    config.load(spec.base, spec.overrides(first))
    for a in spec.axes:
        extremes = a.values if a.kind != "uniform" else (a.values[0], a.values[-1])
        for value in extremes:
            try:
                config.load(spec.base, spec.overrides({**first, a.key: value}))
            except ConfigError as error:
                raise ConfigError(f"axis {a.key} = {value!r}: {error}") from None
