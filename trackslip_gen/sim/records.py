"""The records of the C driver's batch entry point ``trackslip_sim_batch``, as data.

Each record is a flat run of doubles with named fields of fixed sizes (`Layout`): `RUN`
and `SEGMENT` go in, `RESULT` and `SEGMENT_RESULT` come back (`batch.run` fills and reads
them). The driver (templates/sim/driver.c.j2) is rendered with their sizes and offsets
(`context`), so each layout is defined here only.
"""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass

from trackslip_gen import contract
from trackslip_gen.sim import profile
from trackslip_gen.sim.loop import CLOSED_LOOPS, NZ
from trackslip_gen.wiring import ports


def _n_constants() -> int:
    """The most constant inputs of a law's closed loop (the driver's SIM_NC)."""
    return max(sum(size for name, size in ports(kernel)[0] if name not in contract.DRIVEN)
               for kernel in CLOSED_LOOPS.values())


@dataclass(frozen=True)
class Layout:
    """A record of doubles: named fields of fixed sizes, in order."""

    prefix: str  # the driver's names: SIM_<PREFIX> (the size), SIM_<PREFIX>_<FIELD> (offsets)
    fields: tuple[tuple[str, int], ...]

    @property
    def size(self) -> int:
        return sum(n for _, n in self.fields)

    @functools.cached_property
    def _slices(self) -> dict[str, slice]:
        ends = itertools.accumulate(n for _, n in self.fields)
        return {field: slice(end - n, end) for (field, n), end in zip(self.fields, ends, strict=True)}

    def at(self, name: str) -> slice:
        """The field ``name``'s place in one record."""
        try:
            return self._slices[name]
        except KeyError:
            raise KeyError(f"{self.prefix} has no field {name!r}; it has "
                           f"{', '.join(f for f, _ in self.fields)}") from None

    def defines(self) -> list[tuple[str, int]]:
        """(C name, value): the record's size and each field's offset."""
        return [(f"SIM_{self.prefix}", self.size),
                *((f"SIM_{self.prefix}_{name.upper()}", self.at(name).start) for name, _ in self.fields)]

    def lengths(self) -> list[tuple[str, int]]:
        """(C name, value): each field's length, SIM_<PREFIX>_N_<FIELD>."""
        return [(f"SIM_{self.prefix}_N_{name.upper()}", n) for name, n in self.fields]


# One run: its law (an index of loop.LAWS), its number of segments, (h_min, max_steps,
# state_bound) as trackslip_sim_dopri5's limits, the tolerances per component, z(0), and
# the closed loop's constant inputs (loop.Loop.array; a law with fewer leaves the rest).
RUN = Layout("RUN", (("law", 1), ("n_segments", 1), ("limits", 3), ("rtol", NZ), ("atol", NZ),
                     ("z0", NZ), ("constants", _n_constants())))
# One slip segment of a run: its formula's coefficients (`profile.COEFFICIENTS`), where its
# sample times start in the times array and how many there are, and the start of the
# window of max_e.
SEGMENT = Layout("SEGMENT", (("coefficients", len(profile.COEFFICIENTS)), ("times_at", 1), ("n_times", 1),
                             ("window", 1)))
# What a run returns: 0 or trackslip_sim_dopri5's failure code (cdriver.ADAPTIVE_FAILURES)
# with its time, and the largest |tau| over its rows; then one SEGMENT_RESULT a segment.
RESULT = Layout("RESULT", (("status", 1), ("t_fail", 1), ("peak_abs_tau", 1)))
SEGMENT_RESULT = Layout("SEGMENT_RESULT", (("a_hat", 1), ("a_true", 1), ("max_e", 1)))
LAYOUTS = (RUN, SEGMENT, RESULT, SEGMENT_RESULT)


def context() -> list[tuple[str, int]]:
    """The layouts as the driver's #defines."""
    return [d for layout in LAYOUTS for d in layout.defines()]
