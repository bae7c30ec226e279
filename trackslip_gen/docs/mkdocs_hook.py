"""MkDocs hook (mkdocs.yml ``hooks:``): the committed reports under generated/ become pages
of the site where they are, so the site shows them without a second copy in docs/.

Each file of `GENERATED_PAGES` (and the figures beside it) is added under its own path,
``generated/…``; the hand-written pages link to them there.
"""

from __future__ import annotations

from pathlib import Path

from mkdocs.structure.files import File, Files

ROOT = Path(__file__).resolve().parents[2]
GENERATED_PAGES = ("generated/derivation/report.md", "generated/report/README.md",
                   "generated/misra/compliance.md", "generated/proof/README.md")


def on_files(files: Files, config) -> Files:
    """Add the generated reports and their figures to the site's files."""
    for page in GENERATED_PAGES:
        folder = (ROOT / page).parent
        for path in [ROOT / page, *sorted((folder / "figures").glob("*.png"))]:
            files.append(File.generated(config, path.relative_to(ROOT).as_posix(), abs_src_path=str(path)))
    return files
