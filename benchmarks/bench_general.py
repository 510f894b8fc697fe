"""General spatial loops solved whole (6R and 7R), against the alternatives, in one run.

(i)   6R assembly modes: ``ik6r.solve`` on the shipped general 6R
      (mechanisms/spatial-6r-loop.yaml), one pose, and 720 poses of a 7R cut batched;
      the reference prototype's ``Chain6R.solve`` on the same pose when
      ``../shared/prototypes/general6r.py`` is at hand (target: under 10 ms);
(ii)  whole solves, in one process: the 6R, the 7R with every joint limited
      (mechanisms/spatial-7r-loop.yaml), cycloheptane, the line-symmetric Bricard, the
      Bennett linkage, the RSSR and RSUR four-bars and five revolutes with a slider
      (target: each under 300 ms);
(iii) a least-squares scan of the 7R's first joint (a 10-degree grid, four random
      starts per value): what a user would otherwise run, and what it finds.

Run:  python benchmarks/bench_general.py
"""

from __future__ import annotations

import importlib.util
import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from linkage_cli.geometry import ik6r  # noqa: E402
from linkage_cli.mechanism import spec  # noqa: E402
from linkage_cli.mechanism.closure import loop_matrix  # noqa: E402
from linkage_cli.solving import general_loop, loop_cuts  # noqa: E402
from linkage_cli.solving.solver import solve  # noqa: E402

PROTOTYPE = ROOT.parent / "shared" / "prototypes" / "general6r.py"


def best(function, runs: int = 3) -> float:
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def six_r() -> None:
    mech = spec.load(ROOT / "mechanisms" / "spatial-6r-loop.yaml")
    b, _ = general_loop.loop_form(mech.loops[0])
    count = len(ik6r.solve(b).angles)
    one = best(lambda: ik6r.solve(b), 5)
    print(f"6R, one pose: {one * 1000:7.1f} ms, {count} modes  (target 10 ms: "
          f"{'met' if one < 0.010 else 'missed'})")
    seven = spec.load(ROOT / "mechanisms" / "spatial-7r-loop.yaml")
    b7, joints = general_loop.loop_form(seven.loops[0])
    values = np.linspace(0.0, 2 * math.pi, 720, endpoint=False)
    many = best(lambda: loop_cuts.cut_values(b7, joints, 0, values), 1)
    print(f"6R, 720 poses of the 7R cut, batched: {many / 720 * 1000:6.3f} ms a pose")
    if PROTOTYPE.exists():
        found = importlib.util.spec_from_file_location("general6r", PROTOTYPE)
        module = importlib.util.module_from_spec(found)
        found.loader.exec_module(module)
        chain = module.Chain6R(np.array(_links(mech)))
        spent = best(lambda: chain.solve(np.eye(4)), 5)
        print(f"prototype Chain6R.solve, one pose: {spent * 1000:7.1f} ms, "
              f"{len(chain.solve(np.eye(4)))} modes")
    else:
        print("prototype: not at hand (../shared/prototypes/general6r.py)")


def _links(mech):
    """(offset, length, twist) per link of a loop written in the links form."""
    out, current = [], None
    for f in mech.loops[0].factors:
        if f.kind == "Rx" and f.joint:
            if current is not None:
                out.append(current)
            current = [0.0, 0.0, 0.0]
        elif f.kind == "Tx":
            current[0] = f.const
        elif f.kind == "Tz":
            current[1] = f.const
        elif f.kind == "Rz":
            current[2] = f.const
    out.append(current)
    return out


def whole() -> None:
    for name in ("spatial-6r-loop", "spatial-7r-loop", "cycloheptane", "bricard-line-symmetric",
                 "bennett", "rssr", "rsur", "spatial-5r-slider"):
        mech = spec.load(ROOT / "mechanisms" / f"{name}.yaml")
        spent = best(lambda mech=mech: solve(mech), 1)
        print(f"linkage solve {name:22s} {spent * 1000:8.0f} ms  (target 300 ms: "
              f"{'met' if spent < 0.3 else 'missed'})")


def scan() -> None:
    mech = spec.load(ROOT / "mechanisms" / "spatial-7r-loop.yaml")
    names = [j.name for j in mech.joints]
    limits = {j.name: list(j.limits)[0] for j in mech.joints}
    rng = np.random.default_rng(0)
    hits, start = [], time.perf_counter()
    for x in np.radians(np.arange(0, 360, 10)):
        def fun(z, x=x):
            values = {"q1": x, **dict(zip(names[1:], z))}
            m = loop_matrix(mech.loops[0], values)
            over = [max(0.0, (values[q] - limits[q][0]) % (2 * math.pi)
                        - (limits[q][1] - limits[q][0])) for q in names]
            return np.concatenate([(m - np.eye(4))[:3].ravel(), over])
        for _ in range(4):
            sol = least_squares(fun, rng.uniform(0, 2 * math.pi, 6))
            if np.max(np.abs(sol.fun)) < 1e-8:
                hits.append(math.degrees(x))
                break
    spent = time.perf_counter() - start
    print(f"least-squares scan of q1 (10° grid, 4 starts): {spent:6.1f} s, closes at "
          f"{min(hits, default=float('nan')):.0f}°..{max(hits, default=float('nan')):.0f}°")


if __name__ == "__main__":
    six_r()
    whole()
    scan()
