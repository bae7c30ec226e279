"""Where the firmware sources live and where build outputs go."""

from __future__ import annotations

from pathlib import Path

from trackslip_gen.paths import BUILD, TEMPLATES

TEMPLATE_DIR = TEMPLATES / "mcu"
BUILD_ROOT = BUILD / "mcu"


def template(name: str) -> Path:
    """Path of a file in templates/mcu/, which must exist."""
    path = TEMPLATE_DIR / name
    if not path.is_file():
        raise FileNotFoundError(f"firmware template {name!r} not found in {TEMPLATE_DIR}")
    return path
