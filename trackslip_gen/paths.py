"""Where the repository keeps its inputs and outputs."""

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TEMPLATES = ROOT / "templates"
GENERATED = ROOT / "generated"
DERIVATION_OUT = GENERATED / "derivation"
EXPECTED = ROOT / "derive" / "expected.json"
BUILD = ROOT / "build"
