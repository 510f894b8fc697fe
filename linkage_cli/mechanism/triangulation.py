"""Triangulable spatial loops -> loops of three rotation equations (method notes §8, paper §9.2).

A spatial loop of revolute joints is a cyclic product of ``Rx`` (joints and
constants), ``Rz`` (twists) and translations.  Every ``Tz(a)`` is written as
``C Tx(a) C^-1`` with ``C = Rx(pi/2) Rz(pi/2)`` (C takes x to z), so every
translation runs along a local x axis.  Then:

- ``Tx(d) Rx(t) = Rx(t) Tx(d)`` (eq. 19): a joint beside a translation can be
  moved across it;
- ``Tx(d1) Rz(f1) Tx(d2) = Rz(f2) Tx(d3) Rz(f3)`` (eq. 20) with
  ``d3 = sqrt(d1^2 + d2^2 + 2 d1 d2 cos f1)``,
  ``f2 = atan2(d2 sin f1, d1 + d2 cos f1)``, ``f3 = atan2(d1 sin f1, d2 + d1 cos f1)``:
  two translations with only constant rotations between them (a constant
  rotation is ``Rx(u) Rz(p) Rx(w)``, and its Rx parts move out) become one.

When at most three translations remain the loop is ``Tx(d1) R1 Tx(d2) R2 Tx(d3) R3 = I``
(eq. 21): the translations close a plane triangle with exterior angles
F1, F2, F3 (``cos F1 = (d3^2 - d1^2 - d2^2) / (2 d1 d2)``, ..., summing to 2pi), and
every solution has ``R1 = Rx(-a) Rz(-F1) Rx(b)``, ``R2 = Rx(-b) Rz(-F2) Rx(c)``,
``R3 = Rx(-c) Rz(-F3) Rx(a)`` for auxiliary angles a, b, c (eqs. 27-29: the
triangle's plane turned by a about the first side, ...).  So the loop is the
loop of three rotation equations (the paper's signs, §10)

    R1 Rx(-b) Rz(F1) Rx(a) = I,   R2 Rx(-c) Rz(F2) Rx(b) = I,   R3 Rx(-a) Rz(F3) Rx(c) = I

solved by the multiloop machinery.  Two translations left must be equal and
opposite (a "triangle" with F1 = F2 = pi); one must be zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry.equation import Equation, Factor, normalize
from ..geometry.rotations import decompose_xzx, rx, rz
from .errors import UnsupportedMechanism
from .model import Loop

#: translations shorter than this (length units, relative to the loop's size) are 0
LENGTH_RTOL = 1e-12


@dataclass(frozen=True)
class Step:
    """One factor of the loop on the way to eq. 21.

    ``axis`` "x" or "z" for a rotation (``terms`` its joint, if any), "t" for a
    translation ``Tx(const)``; ``origin`` names the links a translation came from.
    """

    axis: str
    const: float
    terms: tuple[tuple[str, int], ...] = ()
    origin: tuple[str, ...] = ()
    link: int = 0  # a translation: the first link it came from

    @property
    def variable(self) -> bool:
        return bool(self.terms)


def _steps(loop: Loop) -> list[Step]:
    """The loop as rotations and x-translations (``Tz(a) = C Tx(a) C^-1``)."""
    out: list[Step] = []
    entry = 0
    for f in loop.factors:
        terms = ((f.joint, f.sign),) if f.joint else ()
        if f.kind == "Rx":
            entry += 1
            out.append(Step("x", f.const, terms))
        elif f.kind == "Rz":
            out.append(Step("z", f.const))
        elif f.joint:
            raise UnsupportedMechanism(
                f"loop '{loop.name}' (line {loop.line}) is spatial with prismatic joint "
                f"'{f.joint}': this version triangulates spatial loops of revolute joints only")
        elif abs(f.const) > 0.0:
            what = "offset" if f.kind == "Tx" else "length"
            label = f"{what} {f.const:.6g} of link {entry}"
            if f.kind == "Tx":
                out.append(Step("t", f.const, origin=(label,), link=entry))
            else:
                out += [Step("x", math.pi / 2), Step("z", math.pi / 2),
                        Step("t", f.const, origin=(label,), link=entry),
                        Step("z", -math.pi / 2), Step("x", -math.pi / 2)]
    return out


def merge_pair(d1: float, f1: float, d2: float) -> tuple[float, float, float]:
    """Eq. 20: ``(f2, d3, f3)`` with ``Tx(d1) Rz(f1) Tx(d2) = Rz(f2) Tx(d3) Rz(f3)``
    (``d3 = 0``: the translations cancel, and then ``f2 = f1``, ``f3 = 0``)."""
    d3 = math.sqrt(max(0.0, d1 * d1 + d2 * d2 + 2 * d1 * d2 * math.cos(f1)))
    if d3 <= LENGTH_RTOL * (abs(d1) + abs(d2)):
        return f1, 0.0, 0.0
    f2 = math.atan2(d2 * math.sin(f1), d1 + d2 * math.cos(f1))
    f3 = math.atan2(d1 * math.sin(f1), d2 + d1 * math.cos(f1))
    return f2, d3, f3


def _rotation(steps: list[Step]) -> np.ndarray:
    m = np.eye(3)
    for s in steps:
        m = m @ (rx(s.const) if s.axis == "x" else rz(s.const))
    return m


def _merge_after(steps: list[Step], i: int) -> list[Step] | None:
    """Merge translation ``steps[i]`` with the next translation (cyclically), or None
    when a joint sits between them away from both (eq. 19 cannot move it out)."""
    n = len(steps)
    order = [(i + k) % n for k in range(n)]
    j = next(k for k in order[1:] if steps[k].axis == "t")
    between = [steps[k] for k in order[1:order.index(j)]]
    lead = 0
    while lead < len(between) and between[lead].axis == "x":
        lead += 1
    trail = len(between)
    while trail > lead and between[trail - 1].axis == "x":
        trail -= 1
    middle = between[lead:trail]
    if any(s.variable for s in middle):
        return None
    first, second = steps[i], steps[j]
    u, f1, w = decompose_xzx(_rotation(middle))
    d1, d2 = first.const, second.const
    f2, d3, f3 = merge_pair(d1, f1, d2)
    origin = first.origin + second.origin
    if d3 == 0.0:  # they cancel
        merged = [Step("x", u), Step("z", f2), Step("x", w)]
    else:
        link = min(first.link, second.link)
        merged = [Step("x", u), Step("z", f2), Step("t", d3, origin=origin, link=link), Step("z", f3),
                  Step("x", w)]
    replaced = between[:lead] + merged + between[trail:]
    rest = [steps[k] for k in order[order.index(j) + 1:]]
    return replaced + rest


def _translations(steps: list[Step]) -> int:
    return sum(s.axis == "t" for s in steps)


#: merge orders tried before a loop is taken as not triangulable: the shipped
#: triangulable loops find theirs within 5 merges, while proving that a general 6R
#: (twelve translations) cannot be triangulated visits 12,000 orders in 0.6 s (100 take 15 ms); such a
#: loop is then solved whole (``solving.general_loop``)
MAX_ORDERS = 100


def merge_translations(steps: list[Step]) -> list[Step]:
    """Merge translations (eqs. 19, 20) until at most three remain, trying every order
    (merging one pair can block another) up to MAX_ORDERS; the fewest reached if not."""
    best = steps
    seen: set[tuple] = set()

    def search(current: list[Step]) -> bool:
        nonlocal best
        if _translations(current) < _translations(best):
            best = current
        if _translations(current) <= 3:
            return True
        key = tuple((s.axis, s.variable, s.origin) for s in current)
        if key in seen or len(seen) >= MAX_ORDERS:
            return False
        seen.add(key)
        for i, s in enumerate(current):
            if s.axis == "t":
                merged = _merge_after(current, i)
                if merged is not None and search(merged):
                    return True
        return False

    search(steps)
    return best


def _exterior_angles(d: list[float]) -> list[float] | None:
    """Exterior angles of the polygon of the translations (2 or 3 sides), or None
    when they cannot close (triangle inequality, or unequal opposite sides)."""
    scale = sum(d)
    if len(d) == 2:
        return [math.pi, math.pi] if abs(d[0] - d[1]) <= 1e-12 * scale else None
    if 2 * max(d) > scale * (1 + 1e-12):
        return None
    out = []
    for k in range(3):
        a, b, c = d[k], d[(k + 1) % 3], d[(k + 2) % 3]
        cos_f = (c * c - a * a - b * b) / (2 * a * b)
        out.append(math.acos(max(-1.0, min(1.0, cos_f))))
    return out


@dataclass(frozen=True)
class Triangulated:
    """A loop as rotation equations over its joints and auxiliary angles."""

    equations: tuple[Equation, ...]
    auxiliary: tuple[str, ...]
    sides: tuple[float, ...]  # the merged translations
    exterior: tuple[float, ...]  # the triangle's exterior angles F_i


def triangulable(loop: Loop) -> bool:
    """Whether the loop's translations merge to three or fewer (``triangulate``
    applies): False for a general spatial loop such as a 6R."""
    return _translations(merge_translations(_steps(loop))) <= 3


def triangulate(loop: Loop, names: tuple[str, str, str]) -> Triangulated:
    """The loop of rotation equations of a triangulable loop (``names``: the auxiliary
    angles a, b, c), or ``UnsupportedMechanism`` naming what could not be merged."""
    steps = merge_translations(_steps(loop))
    count = _translations(steps)
    if count > 3:
        left = "; ".join(", ".join(s.origin) for s in steps if s.axis == "t")
        raise UnsupportedMechanism(
            f"loop '{loop.name}' (line {loop.line}) is not triangulable: {count} translations "
            f"(lengths and offsets) remain after merging those that can be merged ({left}); "
            "a joint between twists separates each pair. The exact method needs at most three, "
            "which make a triangle; a mechanism that is one loop of four to seven revolute "
            "joints is solved whole instead (a general 6R or 7R, or an overconstrained loop "
            "that moves: Bennett's, Goldberg's, Bricard's), but such a loop sharing joints "
            "with other loops, or one of eight or more joints, is not solved yet")
    if count == 0:  # the translations cancel: a spherical loop
        return Triangulated((normalize([Factor(s.axis, s.terms, s.const) for s in steps]),),
                            (), (), ())
    unsigned: list[Step] = []
    for s in steps:  # Tx(-d) = Rz(pi) Tx(d) Rz(pi)
        if s.axis == "t" and s.const < 0:
            unsigned += [Step("z", math.pi), Step("t", -s.const, origin=s.origin, link=s.link),
                         Step("z", math.pi)]
        else:
            unsigned.append(s)
    # start at the translation from the loop's first link (the paper's order for §10)
    start = min((k for k, s in enumerate(unsigned) if s.axis == "t"), key=lambda k: unsigned[k].link)
    unsigned = unsigned[start:] + unsigned[:start]
    pieces: list[list[Step]] = []
    sides: list[float] = []
    for s in unsigned:
        if s.axis == "t":
            sides.append(s.const)
            pieces.append([])
        else:
            pieces[-1].append(s)
    angles = _exterior_angles(sides) if len(sides) > 1 else None
    aux = names[: len(sides)]
    if angles is None:
        return Triangulated((Equation((), (), rigid_closes=False),), (), tuple(sides), ())
    equations = []
    k = len(sides)
    for i, (piece, f) in enumerate(zip(pieces, angles)):
        mine, nxt = aux[i], aux[(i + 1) % k]
        factors = [Factor(s.axis, s.terms, s.const) for s in piece]
        factors += [Factor("x", ((nxt, -1),), 0.0), Factor("z", (), f), Factor("x", ((mine, 1),), 0.0)]
        equations.append(normalize(factors))
    return Triangulated(tuple(equations), aux, tuple(sides), tuple(angles))
