"""Start-up of the everyday commands against the imports any such tool pays.

Medians of fresh processes (bytecode cached, as an install has it):
``python -c "import numpy, yaml, rich"`` (the baseline), ``linkage --help`` (target
within 1.2x of it) and ``linkage solve`` of the shipped spherical four-bar (target
within 1.5x).

Run:  python benchmarks/bench_startup.py [runs]
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CLI = [sys.executable, "-c", "from linkage_cli.cli import main; main()"]


def median_seconds(command: list[str], runs: int) -> float:
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run(command, capture_output=True, cwd=ROOT)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 9
    base = median_seconds([sys.executable, "-c", "import numpy, yaml, rich"], runs)
    print(f"import numpy, yaml, rich      {base * 1000:6.0f} ms")
    for label, args, target in (("linkage --help", ["--help"], 1.2),
                                ("linkage solve (four-bar)",
                                 ["solve", "mechanisms/spherical-four-bar.yaml"], 1.5)):
        seconds = median_seconds(CLI + args, runs)
        ratio = seconds / base
        print(f"{label:28s}  {seconds * 1000:6.0f} ms  {ratio:4.2f}x  (target {target}x: "
              f"{'met' if ratio <= target else 'missed'})")


if __name__ == "__main__":
    main()
