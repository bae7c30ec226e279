"""Wall time of ``trackslip derive`` in fresh processes (imports included).

Run with ``make bench`` or ``python -m trackslip_gen.bench.derive_time [--repeats N]``;
prints the median and range and writes ``build/bench/derive.json``.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time

from trackslip_gen import outputs
from trackslip_gen.layout import BENCH_OUT


def measure(repeats: int) -> list[float]:
    """Seconds per run of ``trackslip derive`` into a scratch directory."""
    times = []
    with tempfile.TemporaryDirectory() as out:
        for _ in range(repeats):
            start = time.perf_counter()
            subprocess.run([sys.executable, "-m", "trackslip_gen.cli", "derive", "--out", out],
                           check=True, capture_output=True)
            times.append(time.perf_counter() - start)
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    times = measure(args.repeats)
    result = {"benchmark": "trackslip derive (fresh process)", "repeats": args.repeats,
              "median_s": statistics.median(times), "min_s": min(times), "max_s": max(times),
              "times_s": times}
    print(f"trackslip derive: median {result['median_s']:.2f} s over {args.repeats} runs "
          f"(min {result['min_s']:.2f} s, max {result['max_s']:.2f} s); goal: under 6 s")
    print(f"wrote {outputs.write_json(BENCH_OUT / 'derive.json', result)}")


if __name__ == "__main__":
    main()
