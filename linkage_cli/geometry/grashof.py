"""Grashof classification of four-bar loops, planar and spherical (closed form, from
the link lengths).

With s the shortest link, l the longest and p, q the others (method notes §8b):

- ``s + l < p + q`` (Grashof): the shortest link turns fully relative to every
  other link.  Taking the *ground* to be the link that closes the loop (from
  its last joint back to its first): shortest = ground -> double-crank;
  shortest beside the ground -> crank-rocker; shortest opposite -> double-rocker.
- ``s + l = p + q``: change point (the links can all line up; parallelograms
  and kites are the familiar cases).
- ``s + l > p + q``: non-Grashof, no link turns fully (a triple rocker,
  reported as a double-rocker).

A spherical four-bar's links are arcs a, b, c, d on the unit sphere, each in
(0, pi].  Its joint between links a and b turns fully exactly when the arc
between their far ends, which runs through [|a - b|, min(a + b, 2 pi - a - b)]
as the joint turns (spherical law of cosines), can always be closed by the other
two links, whose reach is [|c - d|, min(c + d, 2 pi - c - d)]: the first range
within the second (``turns_fully``).  The type then names the ground pivots:
both turn fully -> double-crank, one -> crank-rocker, none -> double-rocker; an
end of the two ranges in common is a change point (the links can lie flat on one
great circle).  The same test with the planar reach [|a - b|, a + b] is Grashof's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .equation import Equation

#: relative tolerance of the Grashof equality s + l = p + q
GRASHOF_RTOL = 1e-9


@dataclass(frozen=True)
class FourBar:
    loop: str
    joints: tuple[str, str, str, str]  # in loop order; link k runs from joint k to k+1
    lengths: tuple[float, float, float, float]  # link k; lengths[3] is the ground
    kind: str  # crank-rocker, double-crank, double-rocker, change point
    spherical: bool = False  # lengths are then arcs (radians) on the unit sphere

    @property
    def grashof_sums(self) -> tuple[float, float]:
        """``(s + l, p + q)``."""
        ordered = sorted(self.lengths)
        return ordered[0] + ordered[3], ordered[1] + ordered[2]

    def shortest_link_joints(self) -> tuple[str, str]:
        """The two joints at the ends of the shortest link."""
        k = min(range(4), key=lambda i: self.lengths[i])
        return self.joints[k], self.joints[(k + 1) % 4]


def classify(lengths: tuple[float, float, float, float]) -> str:
    """Grashof type of a four-bar whose ground is ``lengths[3]``."""
    ordered = sorted(lengths)
    short_long = ordered[0] + ordered[3]
    others = ordered[1] + ordered[2]
    if math.isclose(short_long, others, rel_tol=GRASHOF_RTOL):
        return "change point"
    if short_long > others:
        return "double-rocker"
    shortest = min(range(4), key=lambda i: lengths[i])
    if shortest == 3:
        return "double-crank"
    if shortest in (0, 2):
        return "crank-rocker"
    return "double-rocker"


def _reach(a: float, b: float) -> tuple[float, float]:
    """The arcs between the far ends of two spherical links a, b as their joint turns."""
    return abs(a - b), min(a + b, 2 * math.pi - a - b)


def turns_fully(arcs: tuple[float, float, float, float], k: int) -> bool | None:
    """Whether joint k of a spherical four-bar (between links k - 1 and k) turns fully:
    True, False, or None at a change point (an end of the ranges shared)."""
    inner = _reach(arcs[k - 1], arcs[k])
    outer = _reach(arcs[(k + 1) % 4], arcs[(k + 2) % 4])
    if any(math.isclose(x, y, rel_tol=GRASHOF_RTOL, abs_tol=GRASHOF_RTOL)
           for x in inner for y in outer):
        return None
    return outer[0] < inner[0] and inner[1] < outer[1]


def classify_spherical(arcs: tuple[float, float, float, float]) -> str:
    """Type of a spherical four-bar whose ground is ``arcs[3]`` (its pivots joints 3, 0)."""
    full = [turns_fully(arcs, k) for k in range(4)]
    if None in full:
        return "change point"
    cranks = full[0] + full[3]
    return ("double-rocker", "crank-rocker", "double-crank")[cranks]


def four_bar(loop_name: str, eq: Equation, spherical: bool = False) -> FourBar | None:
    """The four-bar a planar equation (or, with ``spherical``, the equation of a loop
    without translations) is, or None (other loops, sliders, compound joints)."""
    if not (eq.planar or spherical) or eq.n != 4 or any(len(v.terms) != 1
                                                         for v in eq.vertices):
        return None
    joints = tuple(v.terms[0][0] for v in eq.vertices)
    lengths = tuple(eq.sides)
    if eq.planar:
        return FourBar(loop_name, joints, lengths, classify(lengths))
    return FourBar(loop_name, joints, lengths, classify_spherical(lengths), spherical=True)
