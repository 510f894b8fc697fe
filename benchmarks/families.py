"""Generated families of mechanisms whose cost grows with their size (issue: bounded cost).

- ``limited_loop(n, seed)``: one spherical loop of n joints, random twists in
  [20, 100] degrees, every joint limited to +-40 degrees about a closing
  configuration (the solver's witness of the same loop without limits, verified
  by its loop product), so every one assembles;
- ``limited_planar_loop(n, seed)``: the same for a planar loop, random lengths in
  [1, 3];
- ``four_bar_chain(n)``: n copies of the shipped spherical four-bar, each loop's
  rocker the next one's crank, no limits;
- ``four_bar_ring(n)``: the same closed into a ring (the last rocker is the first
  crank), n >= 2: a cycle of loops.

Each returns the mechanism file's text (YAML, degrees).
"""

from __future__ import annotations

import math
import random

from linkage_cli.mechanism import spec
from linkage_cli.solving.solver import solve

#: half the width of each joint's limits about the closing configuration (degrees), unless
#: a generator is given another
HALF_RANGE = 40.0


def _loop_text(name: str, twists: list[float], limits: dict[str, tuple[float, float]],
               side: str = "twist") -> str:
    names = [f"q{k}" for k in range(len(twists))]
    joints = "\n".join(f"  {q}: {{limits: [{limits[q][0]!r}, {limits[q][1]!r}]}}" if q in limits
                       else f"  {q}: {{}}" for q in names)
    links = "\n".join(f"      - {{joint: {q}, {side}: {t!r}}}" for q, t in zip(names, twists))
    return f"name: {name}\nunits: deg\njoints:\n{joints}\nloops:\n  - name: L\n    links:\n{links}\n"


def limited_loop(n: int, seed: int = 0, half: float = HALF_RANGE) -> str:
    """One spherical loop of n joints, every joint limited to +-half degrees about a
    closing configuration."""
    return _limited(n, seed, "twist", 20.0, 100.0, "spherical", half)


def limited_planar_loop(n: int, seed: int = 0, half: float = HALF_RANGE) -> str:
    """One planar loop of n joints, every joint limited to +-half degrees about a closing
    configuration."""
    return _limited(n, seed, "length", 1.0, 3.0, "planar", half)


def _limited(n: int, seed: int, side: str, low: float, high: float, kind: str,
             half: float) -> str:
    rng = random.Random(seed)
    for _ in range(100):
        sides = [rng.uniform(low, high) for _ in range(n)]
        free = solve(spec.loads(_loop_text("free", sides, {}, side)))
        if free.witness is not None:
            break
    else:
        raise RuntimeError(f"no closing {n}-joint loop drawn from seed {seed}")
    limits = {}
    for q, value in free.witness.items():
        centre = math.degrees(value)
        limits[q] = (centre - half, centre + half)
    return _loop_text(f"{n}-joint {kind} loop, every joint limited (seed {seed})", sides,
                      limits, side)


def four_bar_chain(n: int) -> str:
    """n spherical four-bars in a chain (loop i: s_i 20, e_i 60, w_i 45, s_{i+1} 70)."""
    return _four_bars(n, ring=False)


def four_bar_ring(n: int) -> str:
    """n spherical four-bars in a ring: ``four_bar_chain``'s loops with s_n = s_0."""
    return _four_bars(n, ring=True)


def _four_bars(n: int, ring: bool) -> str:
    shared = n if ring else n + 1
    joints = [f"  s{i}: {{}}" for i in range(shared)]
    joints += [f"  {q}{i}: {{}}" for i in range(n) for q in ("e", "w")]
    loops = []
    for i in range(n):
        loops.append(f"  - name: L{i}\n    links:\n"
                     f"      - {{joint: s{i}, twist: 20}}\n      - {{joint: e{i}, twist: 60}}\n"
                     f"      - {{joint: w{i}, twist: 45}}\n"
                     f"      - {{joint: s{(i + 1) % shared}, twist: 70}}")
    kind = "ring" if ring else "chain"
    return (f"name: {kind} of {n} spherical four-bars\nunits: deg\njoints:\n" + "\n".join(joints)
            + "\nloops:\n" + "\n".join(loops) + "\n")
