"""The runtime C of the driver and the sampled loop: templates/sim/runtime/*.c, ordinary C
sources that the templates paste as they are (their glue defines what they use first)."""

from __future__ import annotations

from functools import cache

from trackslip_gen.layout import TEMPLATES

FOLDER = TEMPLATES / "sim" / "runtime"


@cache
def sources() -> dict[str, str]:
    """Each runtime source's text by its name without ``.c``."""
    return {path.stem: path.read_text(encoding="utf-8") for path in sorted(FOLDER.glob("*.c"))}
