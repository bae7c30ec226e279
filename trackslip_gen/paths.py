"""Where trackslip-gen reads its shipped data and where it writes.

Read-only inputs are package data, found through `importlib.resources` so that a wheel
installed anywhere works: the jinja templates (`templates/` in the repository), the
committed generated sources the backends compile (`generated/`) and the recorded
expectations of the derivation (`derive/expected.json`). Outputs are relative paths, so
that without ``--out`` they land under the current directory, never inside the package;
compiled libraries are cached in the user's cache directory.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

MODEL_BASENAME = "trackslip_model"  # the generated kernels: trackslip_model.{c,h,py}


def _package_dir(package: str) -> Path:
    """The directory of an installed package (a real directory: wheels install unzipped)."""
    return Path(str(resources.files(package)))


TEMPLATES = _package_dir("trackslip_gen.templates")
GENERATED = _package_dir("trackslip_gen.generated")  # the committed tree, as shipped
EXPECTED = _package_dir("trackslip_gen.derive") / "expected.json"
DERIVATION_REPORT = GENERATED / "derivation" / "report.md"

# default outputs, relative to the current directory
GENERATED_OUT = Path("generated")
DERIVATION_OUT = GENERATED_OUT / "derivation"
REPORT_OUT = GENERATED_OUT / "report"
BUILD = Path("build")


def cache_dir() -> Path:
    """Compiled drivers and libraries: ``$TRACKSLIP_CACHE_DIR``, else the XDG cache."""
    explicit = os.environ.get("TRACKSLIP_CACHE_DIR")
    if explicit:
        return Path(explicit).resolve()
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base).resolve() / "trackslip-gen"
