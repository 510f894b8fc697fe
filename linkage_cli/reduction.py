"""A loop of the file -> the polygon equation the exact method solves.

- A loop without translations is its own rotation equation (method notes §1).
- A loop whose every twist is 0 or pi is planar (§8b): the joint axes are
  parallel, ``Rz(pi)`` only reverses them (``Rz(pi) Rx(t) = Rx(-t) Rz(pi)``,
  ``Rz(pi) Tx(d) = Tx(-d) Rz(pi)``, ``Rz(pi) Tz(a) = Tz(a) Rz(pi)``), so the
  loop is a planar polygon of turns ``Rx`` and steps ``Tz`` in the y-z plane,
  closing only when the reversals pair up and the offsets ``Tx`` along the
  axes cancel.
- Anything else is outside what this version solves: ``UnsupportedMechanism``
  says which loop and why.
"""

from __future__ import annotations

import math

from .equation import Equation, Factor, normalize
from .errors import UnsupportedMechanism
from .model import Loop, LoopFactor

#: a twist this close to 0 or pi (radians) is exactly that
PLANAR_ATOL = 1e-9
#: a twist this close to 0 or pi, but not within PLANAR_ATOL, is a mistake to report
ALMOST_PLANAR = 1e-3


def loop_equation(loop: Loop) -> Equation:
    """The normal-form polygon equation of a loop (spherical or planar)."""
    if loop.spherical:
        factors = [Factor(f.kind[1], ((f.joint, f.sign),) if f.joint else (), f.const)
                   for f in loop.factors if f.kind in ("Rx", "Rz")]
        return normalize(factors)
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


def _planar_equation(loop: Loop) -> Equation:
    twists = [f for f in loop.factors if f.kind == "Rz"]
    odd = [f for f in twists if _twist_parity(f) is None]
    if odd:
        near = [f for f in odd if min(abs(math.remainder(f.const, math.pi)), 1.0) < ALMOST_PLANAR]
        if near and len(near) == len(odd):
            off = max(abs(math.remainder(f.const, math.pi)) for f in near)
            raise UnsupportedMechanism(
                f"loop '{loop.name}' (line {loop.line}) is almost but not quite planar: a twist "
                f"is {off:.2g} rad from 0 or 180°; write twists of exactly 0 or 180° for a planar "
                "loop (a spatial loop needs twists well away from them)")
        raise UnsupportedMechanism(
            f"loop '{loop.name}' (line {loop.line}) is spatial: it has translations (offsets, "
            "lengths or prismatic joints) and twists other than 0 or 180°; this version solves "
            "spherical loops (no translations) and planar loops (every twist 0 or 180°)")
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
