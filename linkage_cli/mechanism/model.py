"""The mechanism model: what a file says, validated, in radians (frozen dataclasses)."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..geometry.arcs import ArcSet, IntervalSet


@dataclass(frozen=True)
class Joint:
    name: str
    type: str  # "revolute" or "prismatic"
    limits: ArcSet | IntervalSet  # full circle / real line when unlimited
    line: int = 0
    #: how its angles are shown (never how they are computed): "positive", [0°, 360°),
    #: or "signed", (-180°, 180°]
    display: str = "positive"

    @property
    def revolute(self) -> bool:
        return self.type == "revolute"

    @property
    def limited(self) -> bool:
        return not self.limits.is_full()


@dataclass(frozen=True)
class LoopFactor:
    """One factor ``R<x|z>(...)`` or ``T<x|z>(...)`` of a loop: ``sign*joint + const``."""

    kind: str  # "Rx", "Rz", "Tx", "Tz"
    const: float
    joint: str | None = None
    sign: int = 1


@dataclass(frozen=True)
class Loop:
    name: str
    factors: tuple[LoopFactor, ...]
    line: int = 0

    @property
    def joints(self) -> tuple[str, ...]:
        return tuple(f.joint for f in self.factors if f.joint)

    @property
    def spherical(self) -> bool:
        """No translations: the loop is its own spherical indicatrix."""
        return all(f.kind in ("Rx", "Rz") for f in self.factors if f.joint or f.const != 0.0)


@dataclass(frozen=True)
class JointExpectation:
    joint: str
    kind: str  # "full", "covers", "within", "reaches"
    value: object  # bool, ArcSet/IntervalSet or float (radians for revolute joints)
    text: str  # as written in the file
    line: int


@dataclass(frozen=True)
class Expectations:
    assembles: bool | None = None
    assembles_line: int = 0
    witness: bool | None = None
    witness_line: int = 0
    joints: tuple[JointExpectation, ...] = ()
    line: int = 0


@dataclass(frozen=True)
class Mechanism:
    name: str
    file: str
    units: str  # "deg" or "rad"
    joints: tuple[Joint, ...]
    loops: tuple[Loop, ...]
    description: str = ""
    expect: Expectations | None = None
    warnings: tuple[str, ...] = field(default=())
    #: what the solve's report says of the mechanism itself (an idle spin, ``compound``)
    notes: tuple[str, ...] = field(default=())

    @property
    def length_scale(self) -> float:
        """The largest length, offset or finite slider limit (1 when there is none): the
        unit of every translational tolerance (a witness closes to 1e-9 of it)."""
        sizes = [abs(f.const) for loop in self.loops for f in loop.factors if f.kind[0] == "T"]
        sizes += [abs(e) for j in self.joints if not j.revolute
                  for e in j.limits.endpoints() if abs(e) != float("inf")]
        largest = max(sizes, default=0.0)
        return largest if largest > 0.0 else 1.0

    def joint(self, name: str) -> Joint:
        for j in self.joints:
            if j.name == name:
                return j
        raise KeyError(name)
