"""How time and peak memory grow with the size of generated mechanisms (benchmarks/families.py).

Each size is solved by ``linkage solve`` in a fresh process under a work budget, so
that a size past it stops cleanly (exit 3) instead of taking the machine: the table
gives the seconds, the child's peak resident memory and the outcome.

Run:  python benchmarks/bench_growth.py [budget seconds] [memory GB]
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.families import (  # noqa: E402
    four_bar_chain,
    four_bar_ring,
    limited_loop,
    limited_planar_loop,
)

FAMILIES = {
    "spherical loop, every joint limited": (limited_loop, [6, 8, 10, 12, 14, 20, 30, 40]),
    "planar loop, every joint limited": (limited_planar_loop, [6, 8, 10, 12, 20]),
    "chain of spherical four-bars": (four_bar_chain, [2, 4, 8, 12, 20, 50]),
    "ring of spherical four-bars": (four_bar_ring, [2, 3, 4, 6, 7, 8, 12, 20]),
}


def measure(text: str, seconds: float, memory: float) -> tuple[float, float, str]:
    """(wall seconds, peak resident MB, outcome and how many sets are exact) of one solve in
    a fresh process (its own peak: ``os.wait4``'s resource usage of that child)."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "mechanism.yaml"
        path.write_text(text)
        start = time.perf_counter()
        child = subprocess.Popen([sys.executable, "-c", "from linkage_cli.cli import main; main()",
                                  "solve", str(path), "--budget", str(seconds), "--memory",
                                  str(memory), "--json"], stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE)
        stdout = child.stdout.read().decode() if child.stdout else ""  # stderr: a line or two
        stderr = child.stderr.read().decode() if child.stderr else ""
        _, status, usage = os.wait4(child.pid, 0)
        wall = time.perf_counter() - start
    code = os.waitstatus_to_exitcode(status)
    outcome = {0: "assembles", 1: "no"}.get(code, f"exit {code}")
    if code in (0, 1):
        doc = json.loads(stdout)
        joints = doc["joints"]
        outcome += f", {sum(j['exact'] for j in joints)} of {len(joints)} sets exact"
        if doc["residual"] is not None:  # the witness's loop products, multiplied out
            outcome += f", witness residual {doc['residual']:.0e}"
    if code == 3:
        outcome = "stopped: " + ("memory" if "memory ceiling" in stderr else "seconds")
    return wall, usage.ru_maxrss / 1024, outcome


def main() -> None:
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 30.0
    memory = float(sys.argv[2]) if len(sys.argv) > 2 else 4.0
    print(f"budget {seconds:g} s, memory ceiling {memory:g} GB")
    for family, (make, sizes) in FAMILIES.items():
        print(f"\n{family}\n| n | seconds | peak MB | outcome |\n|---|---|---|---|")
        for n in sizes:
            wall, peak, outcome = measure(make(n), seconds, memory)
            print(f"| {n} | {wall:.2f} | {peak:.0f} | {outcome} |", flush=True)


if __name__ == "__main__":
    main()
