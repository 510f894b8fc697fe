"""``linkage check`` throughput: a few hundred generated mechanism files, 1 and 2 jobs.

Run:  python benchmarks/bench_check.py [COUNT]
"""

from __future__ import annotations

import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TEMPLATE = """\
name: generated loop {i}
units: deg
joints:
{joints}
loops:
  - links:
{links}
expect:
  witness: {witness}
"""


def write_files(folder: Path, count: int, seed: int = 1) -> None:
    rng = random.Random(seed)
    for i in range(count):
        n = rng.randint(3, 6)
        joints, links = [], []
        for k in range(n):
            lim = ""
            if rng.random() < 0.4:
                lo = rng.uniform(0, 360)
                lim = f"limits: [{lo:.1f}, {lo + rng.uniform(60, 300):.1f}]"
            joints.append(f"  q{k}: {{{lim}}}")
            links.append(f"      - {{joint: q{k}, twist: {rng.uniform(10, 170):.1f}}}")
        text = TEMPLATE.format(i=i, joints="\n".join(joints), links="\n".join(links),
                               witness=str(rng.random() < 0.8).lower())
        (folder / f"m{i:04d}.yaml").write_text(text)


def timed(folder: Path, jobs: int) -> tuple[float, int]:
    start = time.perf_counter()
    proc = subprocess.run(["linkage", "check", str(folder), "--json", "--jobs", str(jobs)],
                          capture_output=True, text=True)
    return time.perf_counter() - start, proc.returncode


def main() -> None:
    count = int(sys.argv[1]) if len(sys.argv) > 1 else 300
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        write_files(folder, count)
        start = time.perf_counter()
        subprocess.run(["linkage", "--help"], capture_output=True)
        startup = time.perf_counter() - start
        print(f"linkage --help (startup)      {startup * 1000:7.0f} ms")
        for jobs in (1, 2):
            seconds, code = timed(folder, jobs)
            print(f"check {count} files, --jobs {jobs}   {seconds:7.2f} s   "
                  f"{count / seconds:7.1f} files/s   (exit {code})")


if __name__ == "__main__":
    main()
