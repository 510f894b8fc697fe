"""Grashof classification of planar four-bar loops (closed form, from the link lengths).

With s the shortest link, l the longest and p, q the others (method notes §8b):

- ``s + l < p + q`` (Grashof): the shortest link turns fully relative to every
  other link.  Taking the *ground* to be the link that closes the loop (from
  its last joint back to its first): shortest = ground -> double-crank;
  shortest beside the ground -> crank-rocker; shortest opposite -> double-rocker.
- ``s + l = p + q``: change point (the links can all line up; parallelograms
  and kites are the familiar cases).
- ``s + l > p + q``: non-Grashof, no link turns fully (a triple rocker,
  reported as a double-rocker).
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


def four_bar(loop_name: str, eq: Equation) -> FourBar | None:
    """The four-bar a planar equation is, or None (other loops, sliders, compound joints)."""
    if not eq.planar or eq.n != 4 or any(len(v.terms) != 1 for v in eq.vertices):
        return None
    joints = tuple(v.terms[0][0] for v in eq.vertices)
    lengths = tuple(eq.sides)
    return FourBar(loop_name, joints, lengths, classify(lengths))
