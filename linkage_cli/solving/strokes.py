"""Sliders of spatial loops with three or more prismatic joints (method notes §9.1):
their values from the indicatrix's rotations, and the stroke limits that cut them.

``prismatic_values``: the sliders' exact sets where the rotations are rigid.
``within_strokes``: where stroke limits bind while the rotations move, the
rotation sets within them (an enclosure), and a witness inside the strokes
(``stroke_witness``, from STROKE_SAMPLES indicatrix configurations per try).
"""

from __future__ import annotations

from collections.abc import Mapping

from ..geometry.arcs import ArcSet, IntervalSet
from ..geometry.equation import Equation
from ..mechanism.errors import UnsupportedMechanism
from ..mechanism.model import Loop, Mechanism
from ..mechanism.prismatic import complete as prismatic_complete
from ..mechanism.prismatic import configurations as prismatic_configurations
from ..mechanism.prismatic import prismatic_joints, stroke_bounds
from . import graph
from .feasibility import sampled_solutions


def prismatic_values(loop: Loop, sets, limits) -> dict[str, IntervalSet] | None:
    """The exact prismatic sets of a §9.1 loop whose rotations are rigid (one value
    per configuration within the limits, ``prismatic.configurations``), or None."""
    configs = prismatic_configurations(loop, sets)
    if configs is None:
        return None
    configs = [c for c in configs if within_limits(c, limits)]
    return {q: IntervalSet((c[q], c[q]) for c in configs) for q in prismatic_joints(loop)}


def within_limits(values: Mapping[str, float], limits) -> bool:
    """Whether every prismatic value given lies within its limit (to 1e-9 relative)."""
    return all(limits[q].contains(v, 1e-9 * (1 + abs(v))) for q, v in values.items()
               if isinstance(limits[q], IntervalSet))


def binding_strokes(loop: Loop, limits) -> list[str]:
    """The loop's prismatic joints whose limits (or fixed values) ``stroke_bounds``
    cannot prove slack: those may cut the rotations."""
    bounds = stroke_bounds(loop) or {}
    return [q for q in prismatic_joints(loop) if not limits[q].is_full()
            and not (q in bounds and (bounds[q] & limits[q]) == bounds[q])]


def within_strokes(mechanism: Mechanism, reduced, sets, limits):
    """Sets narrowed by the prismatic limits (fixed sliders too) of §9.1 loops, and
    the loops whose limits may cut moving rotations.

    A limit proved slack by ``stroke_bounds`` changes nothing.  With rigid
    rotations each configuration is kept only if its prismatic values are within
    the limits (exact).  With moving rotations the indicatrix's sets stay (an
    enclosure) and the witness must satisfy the limits (``stroke_witness``); a
    fixed slider there, or a loop sharing joints, is outside this version.
    """
    cut_loops = []
    for loop, _ in reduced.indicatrix_loops:
        binding = binding_strokes(loop, limits)
        if not binding or sets is None:
            continue
        bounds = stroke_bounds(loop) or {}
        if any((bounds[q] & limits[q]).is_empty() for q in binding if q in bounds):
            return None, cut_loops  # a limit beyond every value the slider can take
        configs = prismatic_configurations(loop, sets)
        if configs is None:
            point = [q for q in binding if limits[q].is_finite_points()]
            shared = [q for q in loop.joints if sum(q in lp.joints for lp in mechanism.loops) > 1]
            if point or shared:
                raise UnsupportedMechanism(
                    f"loop '{loop.name}' (line {loop.line}): its rotations move, and this version "
                    "does not compute which of them give " + (
                        f"the fixed slider value ({', '.join(point)})" if point else
                        f"slider values within limits when the loop shares joints ({', '.join(shared)})"))
            cut_loops.append(loop)
            continue
        configs = [c for c in configs if within_limits(c, limits)]
        if not configs:
            return None, cut_loops
        revolute = [q for q in dict.fromkeys(loop.joints) if q not in prismatic_joints(loop)]
        sets = {**sets, **{q: ArcSet.points(c[q] for c in configs) for q in revolute}}
        sets = graph.propagate(list(reduced.equations), sets)
    return sets, cut_loops


#: indicatrix configurations drawn per try when prismatic limits may cut moving rotations
STROKE_SAMPLES = 512


def stroke_witness(loop: Loop, rotation: Equation, sets, limits) -> dict[str, float]:
    """A configuration of a §9.1 loop (moving rotations, sharing no joint) whose
    prismatic values are within their limits: indicatrix solutions drawn at random
    (``sampling``), completed by the linear system, the first within the limits.
    Raises UnsupportedMechanism when none is found: none may exist, but this
    version cannot prove it."""
    found = sampled_solutions(rotation, sets, STROKE_SAMPLES)
    for values in found:
        slid = prismatic_complete(loop, values)
        if slid is not None and within_limits(slid, limits):
            return {**values, **slid}
    raise UnsupportedMechanism(
        f"loop '{loop.name}' (line {loop.line}): the limits of "
        f"{', '.join(binding_strokes(loop, limits))} may cut its moving rotations, and no "
        f"configuration within them was found among {len(found)} indicatrix solutions drawn "
        "at random; this version cannot prove that none exists")


