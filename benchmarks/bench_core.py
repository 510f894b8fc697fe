"""Exact core vs. the numerical scan a user would otherwise write, in one run.

(i)   all joint sets of the paper's Fig. 4 equation (no limits);
(ii)  a 7-joint spherical loop with every joint limited;
(iii) the same questions by a grid over each joint with least squares from
      random starts (grid-accurate only).

Run:  python benchmarks/bench_core.py
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from linkage_cli.geometry.arcs import ArcSet
from linkage_cli.geometry.equation import Factor, normalize
from linkage_cli.solving import limits
from linkage_cli.solving.propagation import solve_all

FIG4 = [4.5, 3.5, 6.1, 1.1, 1.8]
SEVEN = [0.9, 1.2, 0.7, 1.4, 0.8, 1.1, 1.0]
SEVEN_LIMITS = [(0.5, 3.0), (4.0, 7.0), (0.3, 2.5), (2.0, 4.5), (5.0, 7.5), (1.0, 3.5), (3.0, 5.5)]


def equation(sides):
    factors = []
    for k, a in enumerate(sides):
        factors += [Factor("x", ((f"t{k + 1}", 1),), 0.0), Factor("z", (), a)]
    return normalize(factors)


def best_of(fn, repeat):
    """Best time of ``repeat`` cold runs: the solver's caches emptied before each
    (vertex sets by sides, sums of limits), as in a fresh process."""
    best = math.inf
    for _ in range(repeat):
        limits.clear_caches()
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def scan(sides, limits, joint, grid=90, restarts=4, seed=0):
    """Feasible grid values of one joint by least squares (limits as penalties)."""
    rng = np.random.default_rng(seed)
    n = len(sides)
    z = [Rotation.from_euler("z", a).as_matrix() for a in sides]

    def residual(x):
        m = np.eye(3)
        for k in range(n):
            m = m @ Rotation.from_euler("x", x[k]).as_matrix() @ z[k]
        pen = []
        for k, (lo, hi) in enumerate(limits):
            d = (x[k] - lo) % (2 * math.pi)
            pen.append(0.0 if d <= hi - lo else min(d - (hi - lo), 2 * math.pi - d))
        return np.concatenate([(m - np.eye(3)).ravel(), pen])

    found = 0
    for value in np.linspace(0, 2 * math.pi, grid, endpoint=False):
        for _ in range(restarts):
            x0 = rng.uniform(0, 2 * math.pi, n)

            def fun(free, value=value):
                x = np.insert(free, joint, value)
                return residual(x)

            sol = least_squares(fun, np.delete(x0, joint))
            if np.max(np.abs(sol.fun)) < 1e-7:
                found += 1
                break
    return found


def main() -> None:
    seven_limits = {f"t{k + 1}": ArcSet([lim]) for k, lim in enumerate(SEVEN_LIMITS)}
    free = [(0.0, 2 * math.pi)] * 5

    # a fresh equation each run too: an equation keeps its pinnings (Equation.pin_vertex)
    t_fig4 = best_of(lambda: solve_all(equation(FIG4), {}), 20)
    t_seven = best_of(lambda: solve_all(equation(SEVEN), seven_limits), 3)
    t_scan_fig4 = best_of(lambda: scan(FIG4, free, 0, grid=60, restarts=3), 1) * 5
    t_scan_seven = best_of(lambda: scan(SEVEN, SEVEN_LIMITS, 0, grid=60, restarts=3), 1) * 7

    print(f"(i)   Fig. 4, all 5 joints, exact       {t_fig4 * 1e3:9.3f} ms   (target < 1 ms)")
    print(f"(ii)  7-joint loop, all limited, exact  {t_seven * 1e3:9.3f} ms   (target < 100 ms)")
    print(f"(iii) scan, Fig. 4 (60-point grid)      {t_scan_fig4 * 1e3:9.1f} ms   "
          f"ratio {t_scan_fig4 / t_fig4:8.0f}x")
    print(f"      scan, 7-joint (60-point grid)     {t_scan_seven * 1e3:9.1f} ms   "
          f"ratio {t_scan_seven / t_seven:8.0f}x")


if __name__ == "__main__":
    main()
