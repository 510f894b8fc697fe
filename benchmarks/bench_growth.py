"""How time and peak memory grow with the size of generated mechanisms (benchmarks/families.py).

Each size is solved by ``linkage solve`` in a fresh process under a work budget, so
that a size past it stops cleanly (exit 3) instead of taking the machine: the table
gives the seconds, the peak resident memory (``resource.getrusage`` of the child)
and the outcome.

Run:  python benchmarks/bench_growth.py [budget seconds] [memory GB]
"""

from __future__ import annotations

import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.families import four_bar_chain, limited_loop  # noqa: E402

FAMILIES = {
    "spherical loop, every joint limited": (limited_loop, [6, 8, 10, 12, 14, 20]),
    "chain of spherical four-bars": (four_bar_chain, [2, 4, 6, 8, 10, 12]),
}


def measure(text: str, seconds: float, memory: float) -> tuple[float, float, str]:
    """(wall seconds, peak resident MB, outcome) of one solve in a fresh process."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "mechanism.yaml"
        path.write_text(text)
        before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        start = time.perf_counter()
        done = subprocess.run([sys.executable, "-c", "from linkage_cli.cli import main; main()",
                               "solve", str(path), "--budget", str(seconds), "--memory",
                               str(memory)], capture_output=True, text=True)
        wall = time.perf_counter() - start
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    outcome = {0: "assembles", 1: "no", 3: "stopped (budget)"}.get(done.returncode,
                                                                    f"exit {done.returncode}")
    # ru_maxrss of children is the largest child so far: a smaller one shows as the max
    return wall, max(peak, before) / 1024, outcome


def main() -> None:
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 30.0
    memory = float(sys.argv[2]) if len(sys.argv) > 2 else 4.0
    print(f"budget {seconds:g} s, memory ceiling {memory:g} GB; peak MB is the largest child so far")
    for family, (make, sizes) in FAMILIES.items():
        print(f"\n{family}\n| n | seconds | peak MB (so far) | outcome |\n|---|---|---|---|")
        for n in sizes:
            wall, peak, outcome = measure(make(n), seconds, memory)
            print(f"| {n} | {wall:.2f} | {peak:.0f} | {outcome} |", flush=True)


if __name__ == "__main__":
    main()
