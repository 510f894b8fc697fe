"""A spatial loop of five revolute joints and one slider: rigid, solved with the slider as the cut.

Fixing the slider at a value s leaves five revolute joints to close the loop: a 5R,
solved as a 6R padded with one virtual joint ``C Rx(v) C^-1`` (``loop_cuts``).  Its
solutions with v = 0 are the loop's; a rigid loop has them only at isolated values
of s.  So s is scanned over its range (its limits, within the reach of the other
links' translations: |s + c| <= the sum of their lengths and offsets) at SCAN
values, and from every padded solution whose virtual angle is within START of 0,
Newton on the whole loop (five angles and s, a central-difference Jacobian) looks for
a closing configuration nearby.  Every one found is verified by the loop's 4x4
product (relative residual 1e-10).  A closing configuration between two scan values
whose near misses all lead elsewhere would be missed: the answer is tested, not
proved (``TESTED``).
"""

from __future__ import annotations

import math

import numpy as np

from ..geometry import ik6r
from ..geometry.arcs import TAU, IntervalSet
from ..mechanism.closure import loop_matrices, residuals
from ..mechanism.model import Loop, Mechanism
from ..mechanism.reduction import is_planar
from . import general_loop, loop_cuts

#: values of the slider in its scan
SCAN = 240
#: a padded solution whose virtual angle is within this of 0 starts a Newton search
START = 0.3
#: Newton steps on the whole loop
STEPS = 12
#: configurations that close to this (residual relative to the length scale) are kept
CLOSES = 1e-10
#: why the answer is tested, not proved
TESTED = (f"a scan of the slider at {SCAN} values, each cut solved padded with a virtual "
          "joint and Newton run from every near miss, which would miss a configuration "
          "between two scan values whose near misses lead elsewhere")


def slider_loop(mechanism: Mechanism) -> Loop | None:
    """The mechanism's loop when it is one spatial loop of five revolute joints and one
    slider, else None."""
    if len(mechanism.loops) != 1:
        return None
    (loop,) = mechanism.loops
    if loop.spherical or is_planar(loop):
        return None  # planar sliders are the planar equations'
    kinds = [mechanism.joint(q).type for q in loop.joints]
    return loop if len(kinds) == 6 and kinds.count("prismatic") == 1 else None


def _reach(b: np.ndarray, slider: int) -> float:
    """The sum of the other links' translations: the slider's |s + c| cannot exceed it."""
    return float(sum(np.linalg.norm(m[:3, 3]) for k, m in enumerate(b) if k != slider))


def configurations(mechanism: Mechanism, loop: Loop) -> list[dict[str, float]]:
    """Every closing configuration found (module docstring), verified."""
    b, joints = general_loop.loop_form(loop)  # the slider's Tx or Tz kept out of its B
    slider = next(k for k, (q, _, _) in enumerate(joints) if not mechanism.joint(q).revolute)
    name, sign, const = joints[slider]
    kind = next(f.kind for f in loop.factors if f.joint == name)
    reach = _reach(b, slider)  # |sign * q + const| <= reach
    domain = IntervalSet.closed(*sorted((sign * (-reach - const), sign * (reach - const))))
    domain = domain & mechanism.joint(name).limits
    found: list[dict[str, float]] = []
    for lo, hi in domain:
        values = np.linspace(lo, hi, SCAN) if hi > lo else np.array([lo])
        starts = _near_misses(b, joints, slider, kind, values)
        found += _newton(mechanism, loop, starts)
    out: list[dict[str, float]] = []
    names = [j.name for j in mechanism.joints]
    for config in found:
        if not any(_distance(config, other, names, name) < 1e-7 for other in out):
            out.append({q: config[q] for q in names})
    return sorted(out, key=lambda c: c[name])


def _near_misses(b, joints, slider, kind, values) -> list[dict[str, float]]:
    """Padded solutions of the cut at each slider value whose virtual angle is within
    START of 0, as configurations of the loop (the virtual angle dropped).  With the
    slider at s the loop from the joint after it is ``Rx(t) B ... Rx(t) (B X(s) B_s)``."""
    name, sign, const = joints[slider]
    axis = np.array([1.0, 0.0, 0.0]) if kind == "Tx" else np.array([0.0, 0.0, 1.0])
    n = len(joints)
    order = [(slider + 1 + k) % n for k in range(n - 1)]  # the revolutes after the slider
    poses = []
    for value in values:
        shift = np.eye(4)
        shift[:3, 3] = axis * (sign * value + const)
        reduced = b[order].copy()
        reduced[-1] = b[order[-1]] @ shift @ b[slider]
        poses.append(reduced)
    poses = np.array(poses)
    scale = 2.0 * (float(np.max(np.abs(b[:, :3, 3]))) + float(np.max(np.abs(values)))
                   + abs(const))
    out = []
    for value, sol in zip(values, ik6r.solve_poses(loop_cuts.padded(poses, scale), scale=scale)):
        for row in sol.angles:
            if abs(math.remainder(row[5], TAU)) <= START:
                config = {joints[k][0]: float(joints[k][1] * (t - joints[k][2])) % TAU
                          for k, t in zip(order, row[:5])}
                config[name] = float(value)
                out.append(config)
    return out


def _newton(mechanism: Mechanism, loop: Loop, starts: list[dict[str, float]]
            ) -> list[dict[str, float]]:
    """Newton on the loop's closure (12 entries of the 4x4 product, central-difference
    Jacobian in all six joints, least-squares steps) from every start at once; the
    configurations that close to CLOSES."""
    if not starts:
        return []
    names = list(starts[0])
    x = np.array([[s[q] for q in names] for s in starts])
    h = 1e-7

    def error(v):
        m = loop_matrices(loop, {q: v[:, k] for k, q in enumerate(names)})
        return (m - np.eye(4))[:, :3, :].reshape(len(v), 12)

    for _ in range(STEPS):
        f = error(x)
        jac = np.stack([(error(x + h * e) - error(x - h * e)) / (2 * h)
                        for e in np.eye(len(names))], axis=2)
        x = x - np.einsum("nij,nj->ni", np.linalg.pinv(jac), f)
    out = []
    for row in x:
        config = {q: (float(v) % TAU if mechanism.joint(q).revolute else float(v))
                  for q, v in zip(names, row)}
        if residuals(mechanism, config)[1] <= CLOSES and all(
                mechanism.joint(q).limits.contains(v) for q, v in config.items()):
            out.append(config)
    return out


def _distance(a, c, names, slider: str) -> float:
    return max(abs(a[q] - c[q]) if q == slider else abs(math.remainder(a[q] - c[q], TAU))
               for q in names)
