"""Spatial loops with three or more prismatic joints (paper §9.1, method notes §8).

A loop's rotation part does not hold the prismatic values, and its
translation part is affine in them:

    t(q) = t0 + sum_k q_k u_k

with ``u_k`` the direction of prismatic joint k in the base frame (its x
axis, or its z axis for ``slide: length``).  Where the directions span R^3,
every solution of the *spherical indicatrix* (the loop with its
translations deleted) extends to the loop: the prismatic values solve
``sum_k q_k u_k = -t0`` (the least-norm solution when there are more than
three).  So the revolute joints' sets are the indicatrix's, and a witness
is the indicatrix's completed by that linear system.
"""

from __future__ import annotations

from collections.abc import Mapping
from itertools import combinations, product

import numpy as np

from ..geometry.arcs import IntervalSet
from ..geometry.equation import Equation, Factor, normalize
from ..geometry.rotations import rx, rz
from .model import Loop

#: |det| of three unit directions below this counts as coplanar
COPLANAR = 1e-9


def prismatic_joints(loop: Loop) -> list[str]:
    return [f.joint for f in loop.factors if f.joint and f.kind in ("Tx", "Tz")]


def indicatrix(loop: Loop) -> Equation:
    """The loop with every translation deleted: a rotation equation of its revolute joints."""
    return normalize([Factor(f.kind[1], ((f.joint, f.sign),) if f.joint else (), f.const)
                      for f in loop.factors if f.kind in ("Rx", "Rz")])


def _stretches(loop: Loop) -> list[list[tuple[str, np.ndarray]]]:
    """The prismatic joints between consecutive revolute joints, with their
    directions in the frame where the stretch starts (constant: no revolute
    joint moves them relative to each other)."""
    factors = list(loop.factors)
    first_joint = next((i for i, f in enumerate(factors) if f.kind == "Rx" and f.joint), None)
    if first_joint is not None:  # start the walk at a revolute joint: stretches do not wrap
        factors = factors[first_joint:] + factors[:first_joint]
    stretches: list[list[tuple[str, np.ndarray]]] = [[]]
    m = np.eye(3)
    for f in factors:
        if f.kind == "Rx" and f.joint:
            stretches.append([])
            m = np.eye(3)
        elif f.kind == "Rx":
            m = m @ rx(f.const)
        elif f.kind == "Rz":
            m = m @ rz(f.const)
        elif f.joint:
            stretches[-1].append((f.joint, f.sign * m[:, 0 if f.kind == "Tx" else 2].copy()))
    return stretches


def fixed_spanning_triple(loop: Loop) -> bool:
    """Whether three prismatic joints with no revolute joint between them (so their
    relative directions are constant) have non-coplanar directions: then the
    directions span R^3 in every configuration and the indicatrix's sets are exact."""
    return any(abs(np.linalg.det(np.array([u for _, u in triple]))) > COPLANAR
               for stretch in _stretches(loop) for triple in combinations(stretch, 3))


def stroke_bounds(loop: Loop) -> dict[str, IntervalSet] | None:
    """Bounds on the prismatic values over every configuration, for a loop with
    exactly three prismatic joints, in one stretch with spanning directions U
    (None otherwise).

    The values solve ``R U q = -t0`` (R: the rotation where the stretch starts),
    and ``t0``, a sum of the loop's constant translations each rotated, has length
    at most ``r = sum |d|``.  So ``|q_k| <= |row k of U^-1| r``.
    """
    names = prismatic_joints(loop)
    stretch = next((st for st in _stretches(loop) if len(st) == 3), None)
    if len(names) != 3 or stretch is None:
        return None
    directions = np.array([u for _, u in stretch]).T
    if abs(np.linalg.det(directions)) <= COPLANAR:
        return None
    reach = sum(abs(f.const) for f in loop.factors if f.kind in ("Tx", "Tz"))
    rows = np.linalg.norm(np.linalg.inv(directions), axis=1)
    return {q: IntervalSet.closed(-r * reach, r * reach) for (q, _), r in zip(stretch, rows)}


def complete(loop: Loop, values: Mapping[str, float]) -> dict[str, float] | None:
    """The prismatic values closing the loop's translation for the given revolute
    values (which close its rotation): the least-norm solution of the linear
    system, or None when it leaves a translation (directions not spanning R^3
    and the gap outside their span)."""
    from .closure import loop_matrix

    names = prismatic_joints(loop)
    base = {**values, **{q: 0.0 for q in names}}
    t0 = loop_matrix(loop, base)[:3, 3]
    directions = np.array([loop_matrix(loop, {**base, q: 1.0})[:3, 3] - t0 for q in names]).T
    solution, *_ = np.linalg.lstsq(directions, -t0, rcond=None)
    if np.max(np.abs(directions @ solution + t0)) > 1e-9 * (1.0 + np.max(np.abs(t0))):
        return None
    return {q: float(v) for q, v in zip(names, solution)}


#: at most this many isolated values per revolute joint are combined into configurations
MAX_VALUES = 8


def configurations(loop: Loop, sets: Mapping) -> list[dict[str, float]] | None:
    """Every configuration of the loop when its rotations are rigid (each revolute
    joint a few isolated values): the combinations closing the indicatrix,
    completed by the linear system.  None when some revolute joint moves, or the
    directions fail to span space at a combination."""
    revolute = [q for q in dict.fromkeys(loop.joints) if q not in prismatic_joints(loop)]
    if not all(sets[q].is_finite_points() and len(sets[q]) <= MAX_VALUES for q in revolute):
        return None
    rotation = indicatrix(loop)
    out = []
    for combo in product(*[[lo for lo, _ in sets[q]] for q in revolute]):
        values = dict(zip(revolute, combo))
        if rotation.residual(values) > 1e-9:
            continue
        slid = complete(loop, values)
        if slid is None:
            return None
        out.append({**values, **slid})
    return out
