"""Triangulated spatial loops vs. the numerical scan a user would otherwise write, in one run.

(i)  the paper's six-bar (mechanisms/spatial-six-bar.yaml): every joint's set;
(ii) cyclohexane (mechanisms/cyclohexane.yaml): every torsion's set;
(iii) the same questions numerically: for each joint, a grid of values, each
     tried by least squares on the full 4x4 loop equation from random starts.

The exact solve is timed cold (the solver's caches emptied), best of three, in one
process (LINKAGE_JOBS=1) and on two CPUs (its default where there are two).

Run:  python benchmarks/bench_spatial.py [grid] [restarts]
"""

from __future__ import annotations

import math
import os
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from linkage_cli.mechanism import spec
from linkage_cli.mechanism.closure import loop_matrix
from linkage_cli.solving import forked, limits
from linkage_cli.solving.solver import solve

ROOT = Path(__file__).resolve().parents[1]


def scan(mechanism, grid: int, restarts: int, rng) -> int:
    """Grid values of every joint at which least squares closes the loop."""
    names = [j.name for j in mechanism.joints]
    hits = 0
    for joint in names:
        others = [q for q in names if q != joint]
        for x in np.linspace(0, 2 * math.pi, grid, endpoint=False):
            def fun(z, x=x, joint=joint, others=others):
                values = {joint: float(x), **dict(zip(others, z))}
                return np.concatenate([(loop_matrix(loop, values) - np.eye(4))[:3].ravel()
                                       for loop in mechanism.loops])

            for _ in range(restarts):
                sol = least_squares(fun, rng.uniform(0, 2 * math.pi, len(others)),
                                    xtol=1e-12, ftol=1e-12)
                if np.max(np.abs(sol.fun)) < 1e-8:
                    hits += 1
                    break
    return hits


def cold_solve(mech, jobs: str, runs: int = 3):
    """(solution, seconds) of the best of ``runs`` solves, each with the solver's caches
    emptied, as in a fresh process, with LINKAGE_JOBS set to ``jobs`` ("1": one
    process; "": the default).  The best of a few: one run of 0.1 s varies by half
    with the machine's minute."""
    best = None
    for _ in range(runs):
        limits.clear_caches()
        os.environ[forked.JOBS_VARIABLE] = jobs
        start = time.perf_counter()
        solution = solve(mech)
        seconds = time.perf_counter() - start
        os.environ.pop(forked.JOBS_VARIABLE)
        if best is None or seconds < best[1]:
            best = solution, seconds
    return best


def main() -> None:
    grid = int(sys.argv[1]) if len(sys.argv) > 1 else 60
    restarts = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    rng = np.random.default_rng(0)
    for name in ("spatial-six-bar", "cyclohexane"):
        mech = spec.load(ROOT / "mechanisms" / f"{name}.yaml")
        _, one = cold_solve(mech, "1")
        solution, exact = cold_solve(mech, "")
        start = time.perf_counter()
        hits = scan(mech, grid, restarts, rng)
        numerical = time.perf_counter() - start
        print(f"{name:16s} exact {exact * 1000:9.1f} ms on two CPUs, {one * 1000:7.1f} ms in one "
              "(target < 100 ms)   "
              f"scan ({grid}-point grid x {len(mech.joints)} joints, {restarts} starts) "
              f"{numerical * 1000:9.1f} ms, {hits} grid values closed   ratio {numerical / exact:6.1f}x"
              f"   witness residual {solution.residual:.1e}")


if __name__ == "__main__":
    main()
