"""The rigid bodies of a mechanism, for pictures: which links are one piece, and the ground.

A loop of n joints has n links: link k runs from its joint k to joint k + 1, link
n - 1 from the last joint back to the first.  A joint turns the link before it
against the link after it; a joint shared by two loops therefore joins the same two
bodies in both, in the same order when both loops write it alike (``q`` and ``q``)
and swapped when one writes it reversed (``-q``).  Joining the links those pairs
name (union-find) gives the bodies.  The ground is the body of the first loop's
last link, the one the file's four-bar convention calls the ground.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..mechanism.model import Loop, Mechanism


@dataclass(frozen=True)
class Body:
    """One rigid body: its links as (loop index, link index), the joints it carries
    (in the order they are met), and whether it is the ground."""

    links: tuple[tuple[int, int], ...]
    joints: tuple[str, ...]
    ground: bool


def joint_signs(loop: Loop) -> list[tuple[str, int]]:
    """The loop's joints in order, each with the sign it is written with (+1 or -1)."""
    return [(f.joint, f.sign) for f in loop.factors if f.joint]


def bodies(mechanism: Mechanism) -> list[Body]:
    """The mechanism's rigid bodies, the ground first, then by their first link."""
    parent: dict[tuple[int, int], tuple[int, int]] = {}

    def find(x):
        while parent.setdefault(x, x) != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    def join(a, b):
        parent[find(a)] = find(b)

    seen: dict[str, tuple[int, int, int]] = {}  # joint -> (loop, index, sign) first met
    for i, loop in enumerate(mechanism.loops):
        named = joint_signs(loop)
        n = len(named)
        for k, (q, sign) in enumerate(named):
            find((i, k))
            if q not in seen:
                seen[q] = (i, k, sign)
                continue
            j, m, first_sign = seen[q]
            before, after = (i, (k - 1) % n), (i, k)
            other_n = len(joint_signs(mechanism.loops[j]))
            first_before, first_after = (j, (m - 1) % other_n), (j, m)
            if sign == first_sign:
                join(before, first_before)
                join(after, first_after)
            else:
                join(before, first_after)
                join(after, first_before)
    groups: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for link in sorted(parent):
        groups.setdefault(find(link), []).append(link)
    ground_root = find((0, len(joint_signs(mechanism.loops[0])) - 1))
    out = []
    for root, links in groups.items():
        joints: list[str] = []
        for i, k in links:
            named = joint_signs(mechanism.loops[i])
            for q in (named[k][0], named[(k + 1) % len(named)][0]):
                if q not in joints:
                    joints.append(q)
        out.append(Body(tuple(links), tuple(joints), root == ground_root))
    return sorted(out, key=lambda b: (not b.ground, b.links[0]))
