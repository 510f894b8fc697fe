"""Multiloop solves vs. the numerical search a user would otherwise write, in one run.

(i)  the paper's Fig. 8 loop of three rotation equations: the fixed points of
     the cut variable (isolated: a rigid loop of equations);
(ii) a two-loop spherical chain with limits (mechanisms/two-loop-chain.yaml);
(iii) the same questions numerically: least squares over every joint of every
     loop from random starts (Fig. 8), and a grid over the output joint with
     least squares from random starts at each grid value (the chain).

Run:  python benchmarks/bench_multiloop.py [starts]
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from linkage_cli.mechanism import spec
from linkage_cli.solving.solver import solve

ROOT = Path(__file__).resolve().parents[1]


def residuals(mechanism, names, fixed):
    limits = {j.name: j.limits.arcs for j in mechanism.joints if not j.limits.is_full()}

    def fun(z):
        vals = {**fixed, **dict(zip(names, z))}
        out = []
        for loop in mechanism.loops:
            m = np.eye(3)
            for f in loop.factors:
                arg = f.const + (f.sign * vals[f.joint] if f.joint else 0.0)
                m = m @ Rotation.from_euler(f.kind[1].lower(), arg).as_matrix()
            out.append((m - np.eye(3)).ravel())
        pen = []
        for q in names:
            if q in limits:
                x = vals[q]
                pen.append(0.0 if any((x - lo) % (2 * math.pi) <= hi - lo for lo, hi in limits[q])
                           else min(abs((x - e + math.pi) % (2 * math.pi) - math.pi)
                                    for arc in limits[q] for e in arc))
        return np.concatenate(out + [np.array(pen)])

    return fun


def numerical_fixed_points(mechanism, starts, rng):
    names = [j.name for j in mechanism.joints]
    fun = residuals(mechanism, names, {})
    found = set()
    for _ in range(starts):
        sol = least_squares(fun, rng.uniform(0, 2 * math.pi, len(names)), xtol=1e-12, ftol=1e-12)
        if np.max(np.abs(sol.fun)) < 1e-9:
            found.add(round(float(sol.x[0] % (2 * math.pi)), 4))
    return sorted(found)


def numerical_range(mechanism, joint, grid, restarts, rng):
    names = [j.name for j in mechanism.joints if j.name != joint]
    own = next(j.limits for j in mechanism.joints if j.name == joint)
    feasible = []
    for x in np.linspace(0, 2 * math.pi, grid, endpoint=False):
        if not own.contains(x):
            continue
        fun = residuals(mechanism, names, {joint: float(x)})
        for _ in range(restarts):
            sol = least_squares(fun, rng.uniform(0, 2 * math.pi, len(names)), xtol=1e-12, ftol=1e-12)
            if np.max(np.abs(sol.fun)) < 1e-8:
                feasible.append(float(x))
                break
    return feasible


def timed(fn):
    start = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - start


def main() -> None:
    starts = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    rng = np.random.default_rng(0)
    fig8 = spec.load(ROOT / "mechanisms" / "paper-fig8-loop.yaml")
    chain = spec.load(ROOT / "mechanisms" / "two-loop-chain.yaml")

    sol8, t8 = timed(lambda: solve(fig8))
    exact8 = [round(lo, 4) for lo, _ in next(r.feasible for r in sol8.joints if r.joint.name == "t31").arcs]
    num8, n8 = timed(lambda: numerical_fixed_points(fig8, starts, rng))
    print(f"Fig. 8 loop, fixed points of t31: linkage {t8 * 1e3:.0f} ms {exact8}")
    print(f"  least squares, {starts} random starts: {n8 * 1e3:.0f} ms {num8}  "
          f"(ratio {n8 / t8:.1f}x; it finds {len(num8)} of {len(exact8)})")

    solc, tc = timed(lambda: solve(chain))
    output = next(r.feasible for r in solc.joints if r.joint.name == "output")
    numc, nc = timed(lambda: numerical_range(chain, "output", 360, 4, rng))
    span = f"[{math.degrees(min(numc)):.1f}, {math.degrees(max(numc)):.1f}] deg" if numc else "none"
    lo, hi = output.arcs[0]
    print(f"two-loop chain, output range: linkage {tc * 1e3:.1f} ms "
          f"[{math.degrees(lo):.4f}, {math.degrees(hi):.4f}] deg (exact)")
    print(f"  grid of 1 deg x 4 restarts: {nc * 1e3:.0f} ms {span} (grid-accurate; "
          f"ratio {nc / tc:.0f}x)")


if __name__ == "__main__":
    main()
