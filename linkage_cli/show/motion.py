"""Configurations for pictures: joint axes, the polygon of a loop, and sweeps along one branch.

No matplotlib here.  A sweep drives one joint through the arc of its reachable
set that holds the starting configuration, and follows the assembly branch by
Gauss-Newton continuation from frame to frame (least-norm steps), so
consecutive frames are close; every frame is checked by its loop residual.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ..geometry.arcs import TAU, ArcSet, angle_distance
from ..geometry.rotations import rx, rz
from ..mechanism.closure import residual
from ..mechanism.model import Loop, Mechanism
from ..solving.graph import ISOLATED


def joint_axes(loop: Loop, values: Mapping[str, float]) -> list[tuple[str, np.ndarray]]:
    """Unit vectors of the loop's joint axes (the x axis where each joint acts)."""
    m = np.eye(3)
    axes = []
    for f in loop.factors:
        arg = f.const + (f.sign * values[f.joint] if f.joint else 0.0)
        if f.kind == "Rx":
            if f.joint:
                axes.append((f.joint, m[:, 0].copy()))
            m = m @ rx(arg)
        elif f.kind == "Rz":
            m = m @ rz(arg)
    return axes


def polygon(loop: Loop, values: Mapping[str, float], step: float = 0.02) -> np.ndarray:
    """Points of the spherical polygon traced by the x axis round the loop (N x 3).

    Each ``Rz(a)`` moves the x axis along a great circle by the arc a; each
    ``Rx`` turns the frame about the x axis without moving it.
    """
    m = np.eye(3)
    points = [m[:, 0].copy()]
    for f in loop.factors:
        arg = f.const + (f.sign * values[f.joint] if f.joint else 0.0)
        if f.kind == "Rx":
            m = m @ rx(arg)
        elif f.kind == "Rz":
            count = max(2, int(abs(arg) / step) + 1)
            for s in np.linspace(0.0, 1.0, count)[1:]:
                points.append((m @ rz(s * arg))[:, 0])
            m = m @ rz(arg)
    return np.array(points)


def planar_points(loop: Loop, values: Mapping[str, float]
                  ) -> tuple[list[tuple[str, np.ndarray]],
                             list[tuple[np.ndarray, np.ndarray, str | None, int]]]:
    """A planar loop in its plane (the (y, z) coordinates of the base frame).

    Walks the loop's 4x4 product: returns each revolute joint's position, and each
    link as a segment (start, end, the slider's name when the segment is a slide, the
    index of the loop's link it lies on: link k runs from joint k to joint k + 1, and a
    slide lies on the link after its prismatic joint, the guide's).
    """
    from ..mechanism.closure import factor_matrix

    m = np.eye(4)
    joints: list[tuple[str, np.ndarray]] = []
    links: list[tuple[np.ndarray, np.ndarray, str | None, int]] = []
    count = len(loop.joints)
    met = 0
    for f in loop.factors:
        here = m[1:3, 3].copy()
        met += bool(f.joint)
        if f.kind == "Rx" and f.joint:
            joints.append((f.joint, here))
        m = m @ factor_matrix(f, values)
        if f.kind == "Tz" and (f.joint or abs(f.const) > 0.0):
            links.append((here, m[1:3, 3].copy(), f.joint, (met - 1) % count))
    return joints, links


def spatial_points(loop: Loop, values: Mapping[str, float]
                   ) -> tuple[list[tuple[str, np.ndarray, np.ndarray]], np.ndarray,
                              list[tuple[str, np.ndarray, np.ndarray]]]:
    """A spatial loop in its base frame, from its 4x4 product: each revolute joint's
    (name, position, axis direction), the polyline of the frame origin (N x 3), and
    each prismatic joint's (name, start, end) of the translation it is part of."""
    from ..mechanism.closure import factor_matrix

    m = np.eye(4)
    joints, sliders = [], []
    path = [m[:3, 3].copy()]
    for f in loop.factors:
        if f.kind == "Rx" and f.joint:
            joints.append((f.joint, m[:3, 3].copy(), m[:3, 0].copy()))
        start = m[:3, 3].copy()
        m = m @ factor_matrix(f, values)
        if f.kind in ("Tx", "Tz") and (f.joint or f.const != 0.0):
            path.append(m[:3, 3].copy())
            if f.joint:
                sliders.append((f.joint, start, m[:3, 3].copy()))
    return joints, np.array(path), sliders


def planar_placements(mechanism: Mechanism, values: Mapping[str, float]
                      ) -> list[tuple[np.ndarray, np.ndarray]]:
    """A 2-D rigid motion (rotation R, translation t; ``p -> R p + t``) per planar loop,
    placing each so that joints shared with loops placed before coincide: one
    shared joint by a translation, two by the motion matching both."""
    placed: dict[str, np.ndarray] = {}
    out = []
    for loop in mechanism.loops:
        joints, _ = planar_points(loop, values)
        common = [(q, p) for q, p in joints if q in placed]
        r, t = np.eye(2), np.zeros(2)
        if len(common) > 1:
            (q1, p1), (q2, p2) = common[:2]
            a, b = p2 - p1, placed[q2] - placed[q1]
            turn = math.atan2(a[0] * b[1] - a[1] * b[0], a @ b)
            c, s_ = math.cos(turn), math.sin(turn)
            r = np.array([[c, -s_], [s_, c]])
        if common:
            q1, p1 = common[0]
            t = placed[q1] - r @ p1
        for q, p in joints:
            placed.setdefault(q, r @ p + t)
        out.append((r, t))
    return out


def _rotation_about(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues: ``I + sin(t) K + (1 - cos(t)) K^2`` with K the cross-product matrix of the unit axis."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def _rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation taking unit vector a to unit vector b."""
    v = np.cross(a, b)
    sine = float(np.linalg.norm(v))
    if sine < 1e-12:
        if np.dot(a, b) > 0:
            return np.eye(3)
        perp = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
        return _rotation_about(perp / np.linalg.norm(perp), math.pi)
    return _rotation_about(v / sine, math.atan2(sine, float(np.dot(a, b))))


def loop_frames(mechanism: Mechanism, values: Mapping[str, float]) -> list[np.ndarray]:
    """One rotation per loop placing its picture so that joints shared with loops
    placed before it sit on the same axis (the file does not say how loops'
    base frames relate; this keeps a shared joint at one point).

    With two shared joints at the same angular distance in both loops, both
    coincide: the first is matched by the smallest rotation, then the loop is
    turned about that axis to bring the second onto its place.
    """
    placed: dict[str, np.ndarray] = {}
    frames = []
    for loop in mechanism.loops:
        axes = joint_axes(loop, values)
        common = [(name, axis) for name, axis in axes if name in placed]
        r = np.eye(3)
        if common:
            name, axis = common[0]
            r = _rotation_between(axis, placed[name])
            if len(common) > 1:
                pivot = placed[name]
                a2, b2 = r @ common[1][1], placed[common[1][0]]
                pa = a2 - pivot * np.dot(a2, pivot)
                pb = b2 - pivot * np.dot(b2, pivot)
                if np.linalg.norm(pa) > 1e-9 and np.linalg.norm(pb) > 1e-9:
                    angle = math.atan2(np.dot(np.cross(pa, pb), pivot), np.dot(pa, pb))
                    r = _rotation_about(pivot, angle) @ r
        for name, axis in axes:
            placed.setdefault(name, r @ axis)
        frames.append(r)
    return frames


def _closure_vector(mechanism: Mechanism, values: Mapping[str, float]) -> np.ndarray:
    from ..mechanism.closure import loop_matrix

    return np.concatenate([(loop_matrix(loop, values) - np.eye(4))[:3, :].ravel()
                           for loop in mechanism.loops])


#: singular values of the closure Jacobian below this fraction of the largest are dropped
#: (a truncated SVD: finite differences leave noise where the true value is 0, and
#: inverting it would step by hundreds of radians)
SINGULAR_CUT = 1e-6
#: the largest Gauss-Newton step (radians, or length scales for a slider)
MAX_STEP = 0.5


def close_near(mechanism: Mechanism, start: Mapping[str, float], fixed: Mapping[str, float],
               iterations: int = 30) -> dict[str, float] | None:
    """Gauss-Newton from ``start`` to a closing configuration with ``fixed`` joints held:
    each step the minimum-norm one (the free joints stay as near their values as closure
    allows, which is what continuation needs where more than one joint is free), from
    the central-difference Jacobian by a truncated SVD (SINGULAR_CUT), at most MAX_STEP
    long.  Returns the configuration when its residual is below 1e-12, else None."""
    values = dict(start)
    values.update(fixed)
    free = [q for q in values if q not in fixed]
    h = 1e-6
    for _ in range(iterations):
        r = _closure_vector(mechanism, values)
        if np.max(np.abs(r)) < 1e-13 or not free:
            break
        jac = np.empty((r.size, len(free)))
        for i, q in enumerate(free):
            plus, minus = dict(values), dict(values)
            plus[q] += h
            minus[q] -= h
            jac[:, i] = (_closure_vector(mechanism, plus) - _closure_vector(mechanism, minus)) / (
                2 * h)
        step, *_ = np.linalg.lstsq(jac, -r, rcond=SINGULAR_CUT)
        longest = float(np.max(np.abs(step))) if len(step) else 0.0
        if longest > MAX_STEP:
            step *= MAX_STEP / longest
        for q, d in zip(free, step):
            values[q] += float(d)
    if residual(mechanism, values) >= 1e-12:
        return None
    return {q: v % TAU if mechanism.joint(q).revolute else v for q, v in values.items()}


#: halvings of a frame's step tried where the whole step does not close (a fold nearby)
SUBSTEPS = 4


def driven_arc(mechanism: Mechanism, joint: str, value: float, reachable: ArcSet
               ) -> tuple[float, float, float]:
    """(lo, hi, value) of the arc (interval, for a slider) of ``reachable`` that holds
    ``value``, with ``value`` lifted into [lo, hi]."""
    if mechanism.joint(joint).revolute:
        if reachable.is_full():
            return value, value + TAU, value
        lo, hi = next(((a, b) for a, b in reachable.arcs if ArcSet([(a, b)]).contains(value)),
                      (value, value))
        return lo, hi, value + TAU if value < lo else value
    lo, hi = next(((a, b) for a, b in reachable if a - 1e-9 <= value <= b + 1e-9),
                  (value, value))
    return lo, hi, value


def sweep(mechanism: Mechanism, joint: str, start: Mapping[str, float], reachable: ArcSet,
          frames: int = 48, held: Mapping[str, float] | None = None) -> list[dict[str, float]]:
    """Configurations with ``joint`` driven through the arc of ``reachable`` that holds
    ``start[joint]``, continued along the branch of ``start`` (``close_near``: the other
    free joints stay near their previous values), the ``held`` joints (``--fix``) kept.

    ``frames`` configurations, the start among them, when every step closes; frames
    that leave a joint limit or fail to close end the sweep in that direction.
    An arc narrower than ``graph.ISOLATED`` is an isolated value: the joint cannot
    move there, and the sweep is ``start`` alone.
    """
    limits = {j.name: j.limits for j in mechanism.joints}
    revolute = mechanism.joint(joint).revolute
    lo, hi, value = driven_arc(mechanism, joint, start[joint], reachable)
    if hi - lo < ISOLATED:
        return [dict(start)]
    margin = 1e-9 * (hi - lo)
    steps_ahead = round((frames - 1) * (hi - value) / (hi - lo))  # frames - 1 steps in all
    ahead = np.linspace(value, hi - margin, steps_ahead + 1)
    behind = np.linspace(value, lo + margin, frames - steps_ahead)
    held = dict(held or {})

    def reach(current, t0: float, t1: float, depth: int):
        """(configuration, t) continued from ``current`` at t0 towards t1, through halved
        steps (down to 2**-SUBSTEPS of a frame) where a whole step does not close: t1
        itself, or the farthest value reached before it (None when not even the first
        substep closes)."""
        driven = t1 % TAU if revolute else t1
        nxt = close_near(mechanism, current, {**held, joint: driven})
        if nxt is not None and all(limits[q].contains(v) for q, v in nxt.items()):
            return nxt, t1
        if depth == 0:
            return None
        t_mid = 0.5 * (t0 + t1)
        middle = reach(current, t0, t_mid, depth - 1)
        if middle is None or middle[1] != t_mid:
            return middle
        return reach(middle[0], t_mid, t1, depth - 1) or middle

    def follow(targets) -> list[dict[str, float]]:
        path = []
        current = dict(start)
        for t0, t1 in zip(targets[:-1], targets[1:]):
            got = reach(current, float(t0), float(t1), SUBSTEPS)
            if got is None:
                break
            path.append(got[0])
            current = got[0]
            if got[1] != float(t1):  # stopped short of this frame
                break
        return path

    forward = follow(ahead)
    backward = follow(behind)
    return list(reversed(backward)) + [dict(start)] + forward


def unreached_ends(mechanism: Mechanism, joint: str, start: Mapping[str, float],
                   reachable: ArcSet, configurations: list[Mapping[str, float]], frames: int
                   ) -> list[tuple[str, float, float]] | None:
    """The ends of the driven arc a sweep did not reach (farther than two steps), as
    ("down" or "up", the value reached, the set's end); None when the joint's value is
    isolated (it cannot move)."""
    lo, hi, _ = driven_arc(mechanism, joint, start[joint], reachable)
    if hi - lo < ISOLATED:
        return None
    step = (hi - lo) / max(frames, 2)
    values = [c[joint] for c in configurations]
    if mechanism.joint(joint).revolute:  # lifted into [lo, hi] as the sweep drove them
        values = [v + TAU * math.ceil((lo - v) / TAU) if v < lo else v for v in values]
    ends = (("down", min(values), lo), ("up", max(values), hi))
    return [(towards, reached, end) for towards, reached, end in ends
            if abs(reached - end) > 2 * step]


def largest_step(configurations: list[Mapping[str, float]]) -> float:
    """The largest change of any joint between consecutive configurations (radians)."""
    steps = [angle_distance(a[q], b[q]) for a, b in zip(configurations, configurations[1:])
             for q in a]
    return max(steps, default=0.0)


def at_limits(mechanism: Mechanism, solution) -> list[tuple[str, float, dict[str, float]]]:
    """A verified configuration at each end point of each joint's reachable set.

    Of an enclosure (loops sharing joints in a cycle), whose ends may be beyond
    the truth: the configurations at the reached values nearest them
    (``Solution.reached_at``)."""
    from ..solving.solver import solve

    joints = [j.name for j in mechanism.joints]
    out = []
    for r in solution.joints:
        if r.feasible.is_full() or r.feasible.is_empty():
            continue
        if solution.reached_at:
            for pair in solution.reached_at.get(r.joint.name, []):
                for config in pair or ():
                    out.append((r.joint.name, config[r.joint.name],
                                {q: config[q] for q in joints}))
            continue
        for end in r.feasible.endpoints():
            fixed = solve(mechanism, {**solution.fixed, r.joint.name: end})
            if fixed.witness is not None and fixed.residual is not None and fixed.residual < 1e-9:
                out.append((r.joint.name, end, fixed.witness))
    return out

