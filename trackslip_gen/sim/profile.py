"""The slip profile: its table in a scenario (`Slip`), i(t) as segments between switches,
and the step grid aligned to them.

Each segment carries i(t) = c0 + c1·(t − t0) + c2·sin(c3·(t − t0) + c4), one formula
that every backend evaluates the same way, with its rate di/dt for the plant's Ṡ term:
`SLIP` and `SLIP_RATE` are its text, valid both in C and in Python, rendered into the C
loop's ``sim_slip``/``sim_slip_rate`` (`c_formula`) and compiled into `Segment.slip` and
`Segment.slip_rate`.
RK4 steps never straddle a segment boundary: each segment gets its own whole number of
equal steps (`steps`).
"""

from __future__ import annotations

import csv
import dataclasses
import functools
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from trackslip_gen.sim.errors import ConfigError


def slip_factor(i):
    """a = 1/(1 − i) of a slip i (the paper's definition, T(i) = T(0)/a: claim 3.2-a), for
    any number type: floats, arrays, exact fractions."""
    return 1 / (1 - i)


@dataclass(frozen=True)
class Slip:
    """The true slip i(t): ``base`` outside the window t_on ≤ t < t_off, inside it

    - ``step``: ``level``;
    - ``ramp``: linear from ``base`` to ``level`` over ``rise`` seconds from t_on, and back
      to ``base`` over ``rise`` seconds from t_off;
    - ``sinusoid``: ``level + amplitude·sin(2π(t − t_on)/period)``;
    - ``piecewise``: the CSV ``file`` (header ``t,i``, first t = 0, t increasing) decides
      alone, held from each time to the next (``interpolation = "hold"``) or linear
      between them (``"linear"``).
    """

    profile: Literal["step", "ramp", "sinusoid", "piecewise"] = "step"
    base: float = 0.0
    level: float = 0.0
    t_on: float = 0.0
    t_off: float = 0.0
    rise: float = 1.0
    amplitude: float = 0.0
    period: float = 10.0
    file: str = ""
    interpolation: Literal["hold", "linear"] = "hold"


# (t0, c0, …, c4): a segment's coefficients, in the order the C loop reads them
COEFFICIENTS = ("t0", "c0", "c1", "c2", "c3", "c4")
# i and di/dt at u = t − t0 as (the polynomial part, the sine part); the sine part is added
# only when c2 ≠ 0 (a step or a ramp computes no sine)
SLIP = ("c0 + c1 * u", "c2 * sin(c3 * u + c4)")
SLIP_RATE = ("c1", "c2 * c3 * cos(c3 * u + c4)")


def c_formula(text: str) -> str:
    """A formula in C over ``segment`` (the coefficients) and ``t``."""
    names = {name: f"segment[{k}]" for k, name in enumerate(COEFFICIENTS)}
    names["u"] = f"(t - {names['t0']})"
    return re.sub(r"\b(c[0-4]|t0|u)\b", lambda m: names[m[1]], text)


def _python_formula(formula: tuple[str, str], function: str) -> Callable:
    """``f(segment, t, {function})``: the formula in Python."""
    source = (f"def f(seg, t, {function}):\n"
              f"    c0, c1, c2, c3, c4, u = seg.c0, seg.c1, seg.c2, seg.c3, seg.c4, t - seg.t0\n"
              f"    value = {formula[0]}\n"
              f"    if c2 != 0.0:\n"
              f"        value = value + {formula[1]}\n"
              f"    return value\n")
    namespace: dict = {}
    exec(compile(source, f"<slip formula {formula[0]}>", "exec"), namespace)
    return namespace["f"]


_SLIP, _SLIP_RATE = _python_formula(SLIP, "sin"), _python_formula(SLIP_RATE, "cos")


@dataclass(frozen=True)
class Segment:
    """i(t) on t0 ≤ t ≤ t1; ``source`` names the configuration it came from (for errors)."""

    t0: float
    t1: float
    c0: float
    c1: float = 0.0
    c2: float = 0.0
    c3: float = 0.0
    c4: float = 0.0
    source: str = ""

    def slip(self, t: float, sin: Callable = math.sin) -> float:
        """i(t) (`SLIP`); ``sin`` may be a symbolic sine (CasADi) for the reference integrator."""
        return _SLIP(self, t, sin)

    def slip_rate(self, t: float, cos: Callable = math.cos) -> float:
        """di/dt (`SLIP_RATE`), for the plant with a time-varying slip (its Ṡ term)."""
        return _SLIP_RATE(self, t, cos)

    def coefficients(self) -> list[float]:
        """`COEFFICIENTS`, the layout the C loop reads."""
        return [getattr(self, name) for name in COEFFICIENTS]

    def bounds(self) -> tuple[float, float]:
        """The least and greatest slip on the segment (the sine counted at its extremes)."""
        ends = (self.c0, self.c0 + self.c1 * (self.t1 - self.t0) if self.c1 else self.c0)
        return min(ends) - abs(self.c2), max(ends) + abs(self.c2)


def segments(slip: Slip, t_end: float) -> list[Segment]:
    """The profile on [0, t_end] as segments; raises ConfigError if i leaves [0, 1).
    Remembered for the profiles given by their keys (a campaign asks for each run's twice,
    validating and packing it); a piecewise file is read every time."""
    if slip.profile == "piecewise":
        return list(_segments(slip, t_end))
    return list(_remembered(slip, t_end))


@functools.lru_cache(maxsize=4096)
def _remembered(slip: Slip, t_end: float) -> tuple[Segment, ...]:
    return _segments(slip, t_end)


def _segments(slip: Slip, t_end: float) -> tuple[Segment, ...]:
    pieces = _pieces(slip)
    whole = [Segment(start, pieces[n + 1][0] if n + 1 < len(pieces) else math.inf, c0, c1, c2, c3,
                     0.0, source)
             for n, (start, c0, c1, c2, c3, source) in enumerate(pieces)]
    for seg in whole:  # beyond t_end too: a slip outside [0, 1) is an error wherever it is
        low, high = seg.bounds()
        if not (low >= -1e-12 and high < 1.0):  # a ramp may end a rounding error below 0
            values = f"i = {low:g}" if low == high else f"i from {low:g} to {high:g}"
            raise ConfigError(f"the slip must stay in [0, 1): {seg.source} gives {values} "
                              f"on {seg.t0:g} s ≤ t < {seg.t1:g} s")
    return tuple(dataclasses.replace(seg, t1=min(seg.t1, t_end)) for seg in whole if seg.t0 < t_end)


def steps(seg: Segment, dt: float, output_dt: float) -> tuple[int, float, int]:
    """(n, h, every): n equal steps h ≤ dt (h = dt when dt divides the segment), and a
    recorded sample every ``every`` steps."""
    ratio = (seg.t1 - seg.t0) / dt
    n = round(ratio) if abs(ratio - round(ratio)) <= 1e-9 * max(ratio, 1.0) else math.ceil(ratio)
    n = max(n, 1)
    h = (seg.t1 - seg.t0) / n
    return n, h, max(1, round(output_dt / h))


Piece = tuple[float, float, float, float, float, str]  # start, c0, c1, c2, c3, source


def _pieces(s: Slip) -> list[Piece]:
    """Pieces (start, c0, c1, c2, c3, source) on [0, ∞), each until the next one's start."""
    base = (0.0, s.base, 0.0, 0.0, 0.0, f"slip.base = {s.base!r}")
    after = (s.t_off, s.base, 0.0, 0.0, 0.0, f"slip.base = {s.base!r}")
    level = f"slip.level = {s.level!r}"
    if s.profile == "step":
        pieces = [base, (s.t_on, s.level, 0.0, 0.0, 0.0, level), after]
    elif s.profile == "ramp":
        if s.rise > s.t_off - s.t_on:
            raise ConfigError(f"slip.rise must not exceed slip.t_off − slip.t_on = "
                              f"{s.t_off - s.t_on!r} for a ramp, got {s.rise!r}")
        slope = (s.level - s.base) / s.rise
        ramp = f"slip.base = {s.base!r} → slip.level = {s.level!r}"
        pieces = [base, (s.t_on, s.base, slope, 0.0, 0.0, ramp),
                  (s.t_on + s.rise, s.level, 0.0, 0.0, 0.0, level),
                  (s.t_off, s.level, -slope, 0.0, 0.0, ramp),
                  (s.t_off + s.rise, s.base, 0.0, 0.0, 0.0, f"slip.base = {s.base!r}")]
    elif s.profile == "sinusoid":
        wave = f"slip.level ± slip.amplitude = {s.level!r} ± {s.amplitude!r}"
        pieces = [base, (s.t_on, s.level, 0.0, s.amplitude, 2 * math.pi / s.period, wave), after]
    else:
        pieces = _file_pieces(Path(s.file), s.interpolation)
    # a window that starts at 0 or has no length leaves empty pieces: keep the last of equals
    return [p for n, p in enumerate(pieces) if n + 1 == len(pieces) or pieces[n + 1][0] > p[0]]


def _file_pieces(path: Path, interpolation: str) -> list[Piece]:
    where = f"slip.file = {str(path)!r}"
    try:
        with path.open(newline="", encoding="utf-8") as handle:
            rows = list(csv.reader(handle))
    except OSError as error:
        raise ConfigError(f"{where}: cannot read it ({error.strerror})") from None
    except UnicodeDecodeError as error:
        raise ConfigError(f"{where}: not UTF-8 text (byte {error.object[error.start]:#04x} "
                          f"at offset {error.start})") from None
    if not rows or [c.strip() for c in rows[0]] != ["t", "i"]:
        raise ConfigError(f"{where}: the first line must be the header t,i")
    points = []
    for line, row in enumerate(rows[1:], start=2):
        try:
            t, i = (float(c) for c in row)
        except ValueError:
            raise ConfigError(f"{where}: line {line} must be two numbers t,i, got {row!r}") from None
        if not (math.isfinite(t) and math.isfinite(i)):
            raise ConfigError(f"{where}: line {line} must be finite, got {row!r}")
        if points and t <= points[-1][0]:
            raise ConfigError(f"{where}: line {line}: t must increase, got {t!r} after "
                              f"{points[-1][0]!r}")
        points.append((t, i, f"{where} line {line}"))
    if not points or points[0][0] != 0.0:
        raise ConfigError(f"{where}: the first point must be at t = 0")
    pieces = []
    for n, (t, i, source) in enumerate(points):
        slope = 0.0
        if interpolation == "linear" and n + 1 < len(points):
            slope = (points[n + 1][1] - i) / (points[n + 1][0] - t)
        pieces.append((t, i, slope, 0.0, 0.0, source))
    return pieces


def recorded(n: int, every: int) -> list[int]:
    """The step counts after which a row is recorded: every ``every``-th, and the last."""
    return [*range(every, n + 1, every), *([n] if n % every else [])]


def sample_times(seg: Segment, dt: float, output_dt: float) -> np.ndarray:
    """The times after seg.t0 at which RK4 records a row (what the adaptive integrators
    sample too, so rows compare one to one); the last is seg.t1 up to rounding."""
    n, h, every = steps(seg, dt, output_dt)
    counts = np.arange(every, n + 1, every, dtype=float)  # `recorded`, without a list
    if n % every:
        counts = np.append(counts, float(n))
    return seg.t0 + counts * h
