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

``read_joint`` and ``read_link`` read them from a mechanism file, with the file
reader's checks (``spec``).
"""

from __future__ import annotations

import math

from ..geometry.arcs import ArcSet
from .model import Joint, LoopFactor

#: the revolutes of each compound joint type
MEMBERS = {"spherical": 3, "universal": 2}
#: what each axis of a spherical or universal joint may say (``axes``)
AXIS_KEYS = ("limits", "forbidden", "display")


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


def read_joint(reader, name: str, kind: str, fields, where: str, key) -> list[Joint]:
    """The revolutes of a spherical or universal joint (``compound``): each axis's
    limits, forbidden ranges and display under ``axes``, a ball joint's ``cone`` (the
    largest angle between its stem and its socket's axis) on its second."""
    for own in ("limits", "forbidden", "display"):
        if own in fields:
            raise reader.error(fields[own][0], f"'{own}' of a {kind} joint is given per axis",
                               where, f"e.g. axes: [{{{own}: ...}}, {{}}], or cone: 30 for "
                               "a ball joint")
    if "cone" in fields and kind != "spherical":
        raise reader.error(fields["cone"][0], "'cone' applies to spherical joints only", where)
    names = member_names(name, kind)
    axes = reader.sequence(fields["axes"][1], f"{where}.axes") if "axes" in fields else []
    if len(axes) > len(names):
        raise reader.error(fields["axes"][1], f"a {kind} joint has {len(names)} axes, "
                           f"found {len(axes)}", f"{where}.axes")
    line = key.start_mark.line + 1
    members = []
    for k, member in enumerate(names):
        at = f"{where}.axes[{k}]"
        given = axes[k] if k < len(axes) else None
        spec = {} if given is None or given.tag.endswith("null") \
            else reader.mapping(given, at, AXIS_KEYS)
        limits, display = reader.joint_range(spec, at, "revolute")
        if kind == "spherical" and k == 1 and "display" not in spec:
            display = "signed"  # the stem's angle from the socket's axis, either way
        if k == 1 and "cone" in fields:
            cone = reader.number(fields["cone"][1], f"{where}.cone", angle=True)
            if not 0.0 < cone <= math.pi:
                raise reader.error(fields["cone"][1], "a cone must be more than 0 and at most "
                                   "180 degrees (pi)", f"{where}.cone")
            limits = limits & ArcSet.closed(-cone, cone)
        members.append(Joint(member, "revolute", limits, line, display))
    reader.compounds[name] = kind
    return members


def read_link(reader, before, at: str, fields, name: str, sign: int, val
              ) -> list[LoopFactor]:
    """The factors of a link from a spherical or universal joint (``compound``); a
    ball joint after a rod from another (``before``: the previous link, only an
    offset) has its first revolute held: the rod's idle spin."""
    kind = reader.compounds[name]
    if sign < 0:
        raise reader.error(fields["joint"][1], f"a {kind} joint cannot be reversed", at,
                           f"write {name!r} without '-'")
    if "slide" in fields:
        raise reader.error(fields["slide"][0], "'slide' only applies to a prismatic joint", at)
    for k in ("offset", "length"):
        if k in val:
            reader.record_size(fields[k][1], val[k], f"{at}.{k}")
    names: list[str | None] = list(member_names(name, kind))
    _, _, previous, _, rod = before
    if (kind == "spherical" and reader.compounds.get(previous) == "spherical"
            and rod.get("length", 0.0) == 0.0 and rod.get("twist", 0.0) == 0.0
            and rod.get("offset", 0.0) != 0.0):
        reader.idle[names[0]] = idle_note(previous, name)
        names[0] = None
    return factors(names, val.get("angle", 0.0)) + [
        LoopFactor("Tx", val.get("offset", 0.0)), LoopFactor("Tz", val.get("length", 0.0)),
        LoopFactor("Rz", val.get("twist", 0.0))]

