"""Start-up of the everyday commands against the imports any such tool pays.

Medians of fresh processes, with the bytecode cached as an install has it (the
package is compiled first: with ``PYTHONDONTWRITEBYTECODE`` set, an editable checkout
would otherwise compile every module in every process):
``python -c "import numpy, yaml, rich"`` (the baseline), ``linkage --help`` (target
within 1.2x of it) and ``linkage solve`` of the shipped spherical four-bar (target
within 1.5x). The libraries ``solve`` cannot print without (click, rich's console and
table) are timed too: they alone take part of the 1.5x.

Run:  python benchmarks/bench_startup.py [runs]
"""

from __future__ import annotations

import compileall
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CLI = [sys.executable, "-c", "from linkage_cli.cli import main; main()"]


LIBRARIES = "import numpy, yaml, click, rich.console, rich.table"
COMMANDS = (("import numpy, yaml, rich", [sys.executable, "-c", "import numpy, yaml, rich"], None),
            ("the libraries solve prints with", [sys.executable, "-c", LIBRARIES], None),
            ("linkage --help", CLI + ["--help"], 1.2),
            ("linkage solve (four-bar)", CLI + ["solve", "mechanisms/spherical-four-bar.yaml"], 1.5))


def medians(runs: int) -> list[float]:
    """Each command's median over ``runs`` rounds; a round runs every command once, so
    the machine's drift falls on all of them alike."""
    times: list[list[float]] = [[] for _ in COMMANDS]
    for _ in range(runs):
        for spent, (_, command, _) in zip(times, COMMANDS):
            start = time.perf_counter()
            subprocess.run(command, capture_output=True, cwd=ROOT)
            spent.append(time.perf_counter() - start)
    return [statistics.median(spent) for spent in times]


def main() -> None:
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 15
    compileall.compile_dir(ROOT / "linkage_cli", quiet=1)
    base, *others = medians(runs)
    print(f"{COMMANDS[0][0]:32s}  {base * 1000:6.0f} ms")
    for (label, _, target), seconds in zip(COMMANDS[1:], others):
        ratio = seconds / base
        verdict = f"  (target {target}x: {'met' if ratio <= target else 'missed'})" if target else ""
        print(f"{label:32s}  {seconds * 1000:6.0f} ms  {ratio:4.2f}x{verdict}")


if __name__ == "__main__":
    main()
