"""Throughput of ``linkage sweep``: a grid of planar four-bar variants on the local pool
(target: 10,000 in under 15 s on two cores), and the same sweep on a Dask
``LocalCluster`` of as many one-thread workers (target: throughput per worker within
80% of the local pool's).  Both figures come from the same run, on the same machine.

Run:  python benchmarks/bench_sweep.py [variants]      (default 10000; needs distributed)
"""

from __future__ import annotations

import math
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from linkage_cli.sweep import run as sweep_run  # noqa: E402
from linkage_cli.sweep.variants import parse_vary  # noqa: E402

FILE = str(ROOT / "mechanisms" / "planar-crank-rocker.yaml")


def plan(out: Path, variants: int):
    side = max(1, round(math.sqrt(variants)))
    varies = [f"loops[0].links[1].length=3..6:{side}", f"loops[0].links[3].length=3..5:{side}"]
    return sweep_run.plan(FILE, [parse_vary(v, grid=True) for v in varies], out)


def timed(out: Path, variants: int, **engine) -> tuple[int, float]:
    shutil.rmtree(out, ignore_errors=True)
    start = time.perf_counter()
    table, solved, _ = sweep_run.run(plan(out, variants), **engine)
    assert solved == table.num_rows and all(e == "" for e in table.column("error").to_pylist())
    return solved, time.perf_counter() - start


def main() -> None:
    variants = int(sys.argv[1]) if len(sys.argv) > 1 else 10_000
    workers = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else 2
    folder = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    try:
        n, local = timed(folder / "local", variants, processes=workers)
        print(f"local pool, {workers} processes: {n} four-bar variants in {local:5.1f} s "
              f"({n / local:6.0f}/s)  (target 10,000 in 15 s: "
              f"{'met' if local * 10_000 / n < 15 else 'missed'})")
        try:
            import distributed
        except ImportError:
            print("dask: not installed (pip install -e '.[cluster]')")
            return
        with distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                      processes=True, protocol="tcp", host="127.0.0.1",
                                      dashboard_address=":0") as cluster:
            n, remote = timed(folder / "dask", variants, scheduler=cluster.scheduler_address)
        ratio = local / remote
        print(f"dask LocalCluster, {workers} workers: {n} variants in {remote:5.1f} s "
              f"({n / remote:6.0f}/s), {ratio:.0%} of the local pool per worker  "
              f"(target 80%: {'met' if ratio >= 0.8 else 'missed'})")
    finally:
        shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
