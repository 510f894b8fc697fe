"""Ball (spherical) and universal joints, as revolutes whose axes meet at one point.

A spherical joint NAME is three revolute joints NAME_1, NAME_2, NAME_3:

    Rx(q1) Rz(pi/2) Rx(q2) Rz(-pi/2) Rx(q3)  =  Rx(q1) Ry(q2) Rx(q3),

so its outgoing x axis (the stem) is at angle |q2| from its incoming one (the
socket's axis), whatever q1 and q3: a cone limit beta is ``NAME_2 in [-beta,
beta]``.  The angles are singular at q2 = 0, where NAME_1 and NAME_3 turn about one
axis.  A universal joint NAME is two perpendicular revolutes NAME_1, NAME_2:
``Rx(q1) Rz(pi/2) Rx(q2) Rz(-pi/2) = Rx(q1) Ry(q2)``, the stem along the incoming
axis at q = 0.

*Idle spin.*  Two spherical joints joined by a link that is only an offset (a rod
along the first's stem, which is then the second's socket axis) let the rod spin
about its own line and nothing else move: the first's q3 and the second's q1 turn
together, opposite.  That motion is idle: the second's q1 is held at 0 (a spin takes
every configuration there), so it counts neither in the mobility nor in the sets.
"""

from __future__ import annotations

import math

from .model import LoopFactor

#: the revolutes of each compound joint type
MEMBERS = {"spherical": 3, "universal": 2}


def member_names(name: str, kind: str) -> list[str]:
    """NAME_1, NAME_2(, NAME_3)."""
    return [f"{name}_{k}" for k in range(1, MEMBERS[kind] + 1)]


def factors(names: list[str | None], angle: float) -> list[LoopFactor]:
    """The revolutes ``Rx(q1 + angle) Ry(q2) [Rx(q3)]`` as loop factors (``Ry(q) =
    Rz(pi/2) Rx(q) Rz(-pi/2)``); a name None is a revolute held at 0 (idle)."""
    first, second, *third = names
    out = [LoopFactor("Rx", angle, first), LoopFactor("Rz", math.pi / 2),
           LoopFactor("Rx", 0.0, second), LoopFactor("Rz", -math.pi / 2)]
    return out + [LoopFactor("Rx", 0.0, q) for q in third]


def idle_note(first: str, second: str) -> str:
    """What the report says of a rod between two spherical joints."""
    return (f"the rod between ball joints {first} and {second} spins about its own line: an "
            f"idle motion, not counted in the mobility ({second}_1, that spin, is held at 0)")
