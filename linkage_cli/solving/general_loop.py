"""A spatial loop that triangulation cannot reduce: six or seven revolute joints, whole.

A loop of six revolute joints whose translations do not merge to three (a general
6R, as a robot arm's inverse kinematics closed on itself) is rigid: its closing
configurations are isolated, at most 16.  ``ik6r`` finds them all from one
eigenvalue problem; each is checked by the loop's 4x4 product.  A joint's set is
then its values in the configurations inside every limit, and every such
configuration is an isolated configuration of the mechanism.  A loop of seven
(one degree of freedom) is cut at one joint into such problems (``seven_r``).

The loop ``... Rx(s_k q_k + c_k) F_k ...`` (F_k the constant factors after joint
k) is written ``Rx(t_1) B_1 ... Rx(t_6) B_6 = I`` from its first joint on, with
``t_k = s_k q_k + c_k`` and B_k the product of F_k, so that ``q_k = s_k (t_k - c_k)``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ..geometry import ik6r
from ..geometry.arcs import TAU, ArcSet
from ..mechanism.closure import closure_rank, factor_matrix, residuals
from ..mechanism.errors import UnsupportedMechanism
from ..mechanism.model import Loop, Mechanism
from ..mechanism.reduction import is_planar

#: a fixed joint's value and a configuration's agree within this (radians)
FIXED = 1e-9


def general_loop(mechanism: Mechanism) -> Loop | None:
    """The mechanism's loop when it is one spatial loop of six or seven revolute joints
    that triangulation cannot reduce, else None."""
    from ..mechanism.triangulation import triangulable

    if len(mechanism.loops) != 1:
        return None
    (loop,) = mechanism.loops
    if (len(loop.joints) not in (6, 7) or loop.spherical or is_planar(loop)
            or any(not mechanism.joint(q).revolute for q in loop.joints)):
        return None  # others: triangulation solves them or names what it cannot merge
    return None if triangulable(loop) else loop


def loop_form(loop: Loop) -> tuple[np.ndarray, list[tuple[str, int, float]]]:
    """(B_1..B_n, per joint (name, sign s_k, constant c_k)) of a loop of revolute
    joints (module docstring)."""
    factors = list(loop.factors)
    first = next(i for i, f in enumerate(factors) if f.joint)
    factors = factors[first:] + factors[:first]
    joints: list[tuple[str, int, float]] = []
    constants: list[np.ndarray] = []
    for f in factors:
        if f.joint:
            joints.append((f.joint, f.sign, f.const))
            constants.append(np.eye(4))
        else:
            constants[-1] = constants[-1] @ factor_matrix(f, {})
    return np.array(constants), joints


def configurations(loop: Loop) -> tuple[list[dict[str, float]], bool]:
    """Every closing configuration of a 6R loop (joint values in [0, 2 pi)), and
    whether the solver had to deform it (``ik6r``: then completeness is tested, not
    proved)."""
    b, joints = loop_form(loop)
    found = ik6r.solve(b)
    out = [{name: (sign * (t - const)) % TAU for (name, sign, const), t in zip(joints, row)}
           for row in found.angles]
    return out, found.deformed


def rigid_values(mechanism: Mechanism, loop: Loop) -> tuple[list[dict[str, float]], bool]:
    """The 6R loop's configurations inside every limit, the best closing first, and
    whether they were found by deformation.  A configuration where the loop's
    Jacobian loses rank means the loop moves (an overconstrained loop, such as
    Bricard's): refused, as the isolated values would not be its sets."""
    found, deformed = configurations(loop)
    for values in found:
        if closure_rank(mechanism, values) < 6:
            raise UnsupportedMechanism(
                f"{mechanism.file}: loop '{loop.name}' (line {loop.line}) has six revolute "
                "joints yet moves (its closure loses rank at a configuration): an "
                "overconstrained loop such as Bricard's, which this version does not solve yet")
    kept = admitted(mechanism, found, {})
    kept.sort(key=lambda v: residuals(mechanism, v)[1])  # the best closing first
    return kept, deformed


def admitted(mechanism: Mechanism, found: list[dict[str, float]], fix: Mapping[str, float]
             ) -> list[dict[str, float]]:
    """The configurations inside every limit and at every fixed value (within FIXED)."""
    limits = {j.name: j.limits for j in mechanism.joints}
    return [v for v in found if all(limits[q].contains(x) for q, x in v.items())
            and all(abs(math.remainder(v[q] - x, TAU)) <= FIXED for q, x in fix.items())]


def joint_sets(mechanism: Mechanism, kept: list[dict[str, float]]) -> dict[str, ArcSet]:
    """Each joint's values over the kept configurations (empty when there is none)."""
    return {j.name: ArcSet.points([v[j.name] for v in kept]) if kept else ArcSet.empty()
            for j in mechanism.joints}


def mobile_sets(mechanism: Mechanism, loop: Loop, fix: Mapping[str, float]
                ) -> tuple[dict[str, ArcSet], list[dict[str, float]], str]:
    """A 7R loop's sets under every limit (``seven_r``), verified configurations in
    them and why they are tested, not proved ("" when proved); with a fixed joint, the
    rigid 6R left at its value (its configurations: proved unless deformed)."""
    from . import seven_r

    b, joints = loop_form(loop)
    limits = {j.name: j.limits for j in mechanism.joints}
    names = [name for name, _, _ in joints]
    if fix:
        (first, value), *_ = fix.items()
        found = seven_r.cut_values(b, joints, names.index(first), [value])[0]
        kept = admitted(mechanism, [dict(zip(names, map(float, q))) for q in found], fix)
        return (joint_sets(mechanism, kept), kept,
                seven_r.DEFORMED if seven_r.deformed(b, joints) else "")
    sets, configurations, tested = seven_r.sets_of(b, joints, limits)
    return sets, [dict(zip(names, map(float, q))) for q in configurations], tested
