"""A spatial loop that triangulation cannot reduce: four to seven revolute joints, whole.

A loop of six revolute joints whose translations do not merge to three (a general
6R, as a robot arm's inverse kinematics closed on itself) is rigid: its closing
configurations are isolated, at most 16.  ``ik6r`` finds them all from one
eigenvalue problem; each is checked by the loop's 4x4 product.  A joint's set is
then its values in the configurations inside every limit, and every such
configuration is an isolated configuration of the mechanism.  A 6R whose closure
loses rank at them moves (Bricard's), as do a general 7R and the overconstrained
4R and 5R loops that close at all (Bennett's, Goldberg's): one degree of freedom,
cut at one joint into such problems (``mobile_loop``).

The loop ``... Rx(s_k q_k + c_k) F_k ...`` (F_k the constant factors after joint
k) is written ``Rx(t_1) B_1 ... Rx(t_6) B_6 = I`` from its first joint on, with
``t_k = s_k q_k + c_k`` and B_k the product of F_k, so that ``q_k = s_k (t_k - c_k)``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ..geometry import ik6r
from ..geometry.arcs import TAU, ArcSet, IntervalSet
from ..mechanism.closure import closure_rank, factor_matrix, residuals
from ..mechanism.errors import UnsupportedMechanism
from ..mechanism.model import Loop, Mechanism
from ..mechanism.reduction import is_planar

#: a fixed joint's value and a configuration's agree within this (radians)
FIXED = 1e-9


def general_loop(mechanism: Mechanism) -> Loop | None:
    """The mechanism's loop when it is one spatial loop of four to seven revolute
    joints that triangulation cannot reduce, else None."""
    from ..mechanism.triangulation import triangulable

    if len(mechanism.loops) != 1:
        return None
    (loop,) = mechanism.loops
    if (not 4 <= len(loop.joints) <= 7 or loop.spherical or is_planar(loop)
            or any(not mechanism.joint(q).revolute for q in loop.joints)):
        return None  # others: triangulation solves them or names what it cannot merge
    return None if triangulable(loop) else loop


def loop_form(loop: Loop) -> tuple[np.ndarray, list[tuple[str, int, float]]]:
    """(B_1..B_n, per joint (name, sign s_k, constant c_k)) of a loop (module
    docstring): B_k is the product of the constant factors after joint k (a slider's own
    translation, like a revolute's rotation, is left out of it)."""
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


def rigid_values(mechanism: Mechanism, loop: Loop
                 ) -> tuple[list[dict[str, float]], bool, bool]:
    """The 6R loop's configurations inside every limit, the best closing first, whether
    they were found by deformation, and whether the loop moves: its closure loses rank
    (to 5) at a configuration, an overconstrained loop such as Bricard's (then the
    isolated values are not its sets: ``mobile_sets``).  A closure of rank 4 or less
    (two or more degrees of freedom) is refused."""
    found, deformed = configurations(loop)
    rank = min((closure_rank(mechanism, values) for values in found), default=6)
    if rank < 5:
        raise UnsupportedMechanism(
            f"{mechanism.file}: loop '{loop.name}' (line {loop.line}) has six revolute "
            f"joints and moves with {6 - rank} degrees of freedom at a closing "
            "configuration; a general loop is solved with one degree of freedom at most")
    kept = admitted(mechanism, found, {})
    kept.sort(key=lambda v: residuals(mechanism, v)[1])  # the best closing first
    return kept, deformed, rank == 5


def admitted(mechanism: Mechanism, found: list[dict[str, float]], fix: Mapping[str, float]
             ) -> list[dict[str, float]]:
    """The configurations inside every limit and at every fixed value (within FIXED: on
    the circle for a revolute joint, on the line for a slider)."""
    joints = {j.name: j for j in mechanism.joints}

    def at(q: str, value: float, wanted: float) -> bool:
        gap = math.remainder(value - wanted, TAU) if joints[q].revolute else value - wanted
        return abs(gap) <= FIXED

    return [v for v in found if all(joints[q].limits.contains(x) for q, x in v.items())
            and all(at(q, v[q], x) for q, x in fix.items())]


def joint_sets(mechanism: Mechanism, kept: list[dict[str, float]]
               ) -> dict[str, ArcSet | IntervalSet]:
    """Each joint's values over the kept configurations (empty when there is none): arcs
    of a revolute joint, intervals of a slider, of one value each."""
    return {j.name: type(j.limits)([(v[j.name], v[j.name]) for v in kept])
            for j in mechanism.joints}


def blocked_by(fix: Mapping[str, float], free: Mapping[str, ArcSet | IntervalSet]
               ) -> tuple[str, ArcSet | IntervalSet | None]:
    """Why nothing closes at the fixed values: the first fixed joint whose unfixed set
    ``free`` misses its value, with that set, or ("", None) when only their combination
    is impossible (``Solution.blocked_by``)."""
    name = next((q for q, v in fix.items() if not free[q].contains(v, FIXED)), "")
    return name, free[name] if name else None


def mobile_sets(mechanism: Mechanism, loop: Loop, fix: Mapping[str, float]
                ) -> tuple[dict[str, ArcSet], list[dict[str, float]], str]:
    """A mobile loop's sets under every limit (``mobile_loop``), verified configurations in
    them and why they are tested, not proved ("" when proved); with a fixed joint, the
    rigid 6R left at its value (its configurations: proved unless deformed)."""
    from . import loop_cuts, mobile_loop

    b, joints = loop_form(loop)
    limits = {j.name: j.limits for j in mechanism.joints}
    names = [name for name, _, _ in joints]
    if fix:
        (first, value), *_ = fix.items()
        found = loop_cuts.cut_values(b, joints, names.index(first), [value])[0]
        kept = admitted(mechanism, [dict(zip(names, map(float, q))) for q in found], fix)
        return (joint_sets(mechanism, kept), kept,
                mobile_loop.DEFORMED if loop_cuts.deformed(b, joints) else "")
    sets, configurations, tested = mobile_loop.sets_of(b, joints, limits)
    return sets, [dict(zip(names, map(float, q))) for q in configurations], tested
