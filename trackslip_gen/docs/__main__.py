"""``python -m trackslip_gen.docs [--take build/bench/NAME.json …]``: copy benchmark JSON
into docs/data/bench/ (when given), then write every generated page (``make docs``)."""

from __future__ import annotations

import argparse
from pathlib import Path

from trackslip_gen import outputs
from trackslip_gen.docs import site


def main() -> None:
    parser = argparse.ArgumentParser(description="write the documentation site's generated pages")
    parser.add_argument("--take", type=Path, nargs="+", default=[], metavar="JSON",
                        help="benchmark JSON files to copy into docs/data/bench/ first")
    args = parser.parse_args()
    try:
        written = [*site.take(args.take), *site.write()]
    except (outputs.OutputError, ValueError, OSError) as error:
        parser.exit(2, f"error: {error}\n")
    print("wrote " + ", ".join(map(str, written)))


if __name__ == "__main__":
    main()
