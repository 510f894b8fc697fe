"""A loop of the file -> the polygon equation the exact method solves.

- A loop without translations is its own rotation equation (method notes §1).
- A loop whose every twist is 0 or pi is planar (§8b): the joint axes are
  parallel, ``Rz(pi)`` only reverses them (``Rz(pi) Rx(t) = Rx(-t) Rz(pi)``,
  ``Rz(pi) Tx(d) = Tx(-d) Rz(pi)``, ``Rz(pi) Tz(a) = Tz(a) Rz(pi)``), so the
  loop is a planar polygon of turns ``Rx`` and steps ``Tz`` in the y-z plane,
  closing only when the reversals pair up and the offsets ``Tx`` along the
  axes cancel.
- Any other loop of revolute joints is triangulated when it can be
  (``triangulation``: a loop of three rotation equations over its joints and
  auxiliary angles, paper §9.2); a spatial loop with three or more
  unlimited prismatic joints becomes its spherical indicatrix (``prismatic``,
  paper §9.1).
- Anything else is outside what this version solves: ``UnsupportedMechanism``
  says which loop and why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..geometry.equation import Equation, Factor, normalize
from .errors import UnsupportedMechanism
from .model import Loop, LoopFactor, Mechanism
from .prismatic import fixed_spanning_triple, indicatrix, prismatic_joints, stroke_bounds

#: a twist this close to 0 or pi (radians) is exactly that
PLANAR_ATOL = 1e-9
#: a twist this close to 0 or pi, but not within PLANAR_ATOL, is a mistake to report
ALMOST_PLANAR = 1e-3


@dataclass(frozen=True)
class Reduced:
    """A mechanism as polygon equations: ``loops[i]`` is the range of ``equations``
    of loop i; ``auxiliary`` the angles triangulation introduced (method notes §8)."""

    equations: tuple[Equation, ...]
    auxiliary: tuple[str, ...]
    loops: tuple[tuple[int, int], ...]
    #: loops solved through their indicatrix (§9.1): their prismatic values come from
    #: a linear system; ``exact`` when three of them span R^3 in every configuration
    indicatrix_loops: tuple[tuple[Loop, bool], ...] = ()


def mechanism_equations(mechanism: Mechanism) -> Reduced:
    """Every loop's equations: one for a spherical or planar loop, three for a
    triangulated spatial loop (auxiliary angles a, b, c; prefixed by the loop's
    name when several loops are triangulated or a joint already has the name)."""
    spatial = [loop for loop in mechanism.loops
               if not loop.spherical and not is_planar(loop)]
    taken = {j.name for j in mechanism.joints}
    equations: list[Equation] = []
    auxiliary: list[str] = []
    ranges = []
    indicatrix_loops = []
    for loop in mechanism.loops:
        start = len(equations)
        if loop in spatial and prismatic_joints(loop):
            _check_indicatrix_loop(mechanism, loop)
            equations.append(indicatrix(loop))
            indicatrix_loops.append((loop, fixed_spanning_triple(loop)))
        elif loop in spatial:
            _refuse_almost_planar(loop)
            names = ("a", "b", "c")
            if len(spatial) > 1 or taken & set(names):
                names = tuple(f"{loop.name}.{n}" for n in names)
            from .triangulation import triangulate  # spatial loops only: 3 ms of start-up

            tri = triangulate(loop, names)
            equations += tri.equations
            auxiliary += tri.auxiliary
        else:
            equations.append(loop_equation(loop))
        ranges.append((start, len(equations)))
    return Reduced(tuple(equations), tuple(auxiliary), tuple(ranges), tuple(indicatrix_loops))


def _check_indicatrix_loop(mechanism: Mechanism, loop: Loop) -> None:
    """A spatial loop with prismatic joints is solved by §9.1 only with at least three
    of them, each in no other loop; limited ones only when ``stroke_bounds``
    applies (three in one stretch with spanning directions), which the solver
    needs to tell whether a limit can cut the rotations."""
    names = prismatic_joints(loop)
    where = f"loop '{loop.name}' (line {loop.line})"
    if len(names) < 3:
        raise UnsupportedMechanism(
            f"{where} is spatial with {len(names)} prismatic joint(s) ({', '.join(names)}): the "
            "exact method needs revolute joints only (triangulation) or at least three prismatic "
            "joints with non-coplanar directions (the paper's §9.1); a mechanism that is one "
            "loop of five revolute joints and one slider is solved with the slider as the cut")
    limited = [q for q in names if mechanism.joint(q).limited]
    if limited and stroke_bounds(loop) is None:
        raise UnsupportedMechanism(
            f"{where}: prismatic limits in a spatial loop ({', '.join(limited)}) can cut its "
            "rotations in a way the spherical indicatrix does not see; this version solves "
            "limited ones (§9.1) only with exactly three prismatic joints, no revolute joint "
            "between them, and directions that span space")
    shared = [q for q in names if sum(q in lp.joints for lp in mechanism.loops) > 1]
    if shared:
        raise UnsupportedMechanism(
            f"{where}: prismatic joints of a §9.1 loop must not be shared with other loops "
            f"({', '.join(shared)})")


def loop_equation(loop: Loop) -> Equation:
    """The normal-form polygon equation of a spherical or planar loop (a spherical
    loop is its own spherical indicatrix)."""
    if loop.spherical:
        return indicatrix(loop)
    return _planar_equation(loop)


def is_planar(loop: Loop) -> bool:
    """A loop with translations whose every twist is 0 or pi."""
    return not loop.spherical and all(_twist_parity(f) is not None
                                      for f in loop.factors if f.kind == "Rz")


def _twist_parity(f: LoopFactor) -> int | None:
    """+1 for a twist of 0, -1 for pi, None for anything else (mod 2pi)."""
    turns = math.remainder(f.const, 2 * math.pi)
    if abs(turns) <= PLANAR_ATOL:
        return 1
    if abs(abs(turns) - math.pi) <= PLANAR_ATOL:
        return -1
    return None


def _refuse_almost_planar(loop: Loop) -> None:
    """A loop whose twists are all within ALMOST_PLANAR of 0 or pi, some not exactly:
    almost certainly a planar design written with a rounding slip."""
    odd = [f for f in loop.factors if f.kind == "Rz" and _twist_parity(f) is None]
    near = [f for f in odd if abs(math.remainder(f.const, math.pi)) < ALMOST_PLANAR]
    if odd and len(near) == len(odd):
        off = max(abs(math.remainder(f.const, math.pi)) for f in near)
        raise UnsupportedMechanism(
            f"loop '{loop.name}' (line {loop.line}) is almost but not quite planar: a twist "
            f"is {off:.2g} rad from 0 or 180°; write twists of exactly 0 or 180° for a planar "
            "loop (a spatial loop needs twists well away from them)")


def _planar_equation(loop: Loop) -> Equation:
    twists = [f for f in loop.factors if f.kind == "Rz"]
    odd = [f for f in twists if _twist_parity(f) is None]
    if odd:
        _refuse_almost_planar(loop)
        raise UnsupportedMechanism(
            f"loop '{loop.name}' (line {loop.line}) is spatial: it has translations (offsets, "
            "lengths or prismatic joints) and twists other than 0 or 180°: it is not one "
            "polygon equation (the solver triangulates it into three), so this needs a "
            "spherical or planar loop")
    for f in loop.factors:
        if f.kind == "Tx" and f.joint:
            raise UnsupportedMechanism(
                f"loop '{loop.name}' (line {loop.line}) is planar but prismatic joint "
                f"'{f.joint}' slides along the revolute axes, out of the plane; an in-plane "
                "slider is written with 'slide: length'")
    sliders = [f.joint for f in loop.factors if f.kind == "Tz" and f.joint]
    if len(sliders) > 1:
        raise UnsupportedMechanism(
            f"loop '{loop.name}' (line {loop.line}) has {len(sliders)} sliders "
            f"({', '.join(sliders)}); this version solves planar loops with at most one slider")
    flip = 1
    offset = 0.0
    factors: list[Factor] = []
    for f in loop.factors:
        if f.kind == "Rz":
            flip *= _twist_parity(f)
        elif f.kind == "Tx":
            offset += flip * f.const
        elif f.kind == "Rx":
            terms = ((f.joint, flip * f.sign),) if f.joint else ()
            factors.append(Factor("x", terms, flip * f.const))
        else:
            terms = ((f.joint, f.sign),) if f.joint else ()
            factors.append(Factor("z", terms, f.const))
    scale = max(1.0, sum(abs(f.const) for f in loop.factors if f.kind in ("Tx", "Tz")))
    closes = flip == 1 and abs(offset) <= 1e-9 * scale
    return normalize(factors, rigid_closes=closes, planar=True)
