"""One rotation equation in normal form: closure test and closed-form solution sets.

A rotation equation is the cyclic product (method notes §1, paper eq. 4)

    Rx(v1) Rz(a1) Rx(v2) Rz(a2) ... Rx(vn) Rz(an) = I

i.e. a spherical polygon with vertices (joint axes) and sides ``a_k`` (the
arc from vertex k to vertex k+1); ``v_k`` is the exterior angle at vertex k.
In *normal form* every vertex holds free variables (``v = sum(s*q) + c``)
and every side lies in (0, pi].
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .arcs import TAU, ArcSet, wrap_angle
from .rotations import decompose_xzx, rotation_residual, rx, rz

#: sides shorter than this (radians) are zero: their two vertices merge
SIDE_ATOL = 1e-12
#: slack of the closure inequalities (radians)
CLOSURE_ATOL = 1e-12
#: half-sums of sides this close to 0 or pi are exactly 0 or pi: half the closure slack, so
#: that a polygon the closure test accepts as (just) closing gets non-empty vertex sets
HALF_SUM_ATOL = CLOSURE_ATOL / 2

Term = tuple[str, int]  # (variable name, sign +-1)


@dataclass(frozen=True)
class Vertex:
    """A vertex ``Rx(sum(sign*q for q, sign in terms) + const)``."""

    terms: tuple[Term, ...]
    const: float

    @property
    def variables(self) -> tuple[str, ...]:
        return tuple(name for name, _ in self.terms)

    def angle(self, values: Mapping[str, float]) -> float:
        return self.const + sum(sign * values[name] for name, sign in self.terms)


@dataclass(frozen=True)
class Factor:
    """One factor of an equation as written: ``Rx(...)`` or ``Rz(...)``.

    ``terms`` is empty for a constant factor.
    """

    axis: str  # "x" or "z"
    terms: tuple[Term, ...]
    const: float


@dataclass(frozen=True)
class Equation:
    """A rotation equation in normal form.

    ``vertices[k]`` is followed by ``sides[k]``; sides are in (0, pi] except for
    the one-vertex equation ``Rx(v) Rz(a) = I`` whose side may be 0.  With no
    vertex at all the equation is rigid and ``rigid_closes`` says whether the
    constant product is the identity.
    """

    vertices: tuple[Vertex, ...]
    sides: tuple[float, ...]
    rigid_closes: bool = True

    @property
    def n(self) -> int:
        return len(self.vertices)

    @property
    def variables(self) -> tuple[str, ...]:
        return tuple(name for v in self.vertices for name in v.variables)

    def vertex_of(self, variable: str) -> int:
        """Index of the vertex holding ``variable``."""
        for k, vertex in enumerate(self.vertices):
            if variable in vertex.variables:
                return k
        raise KeyError(variable)

    def factors(self) -> list[Factor]:
        out: list[Factor] = []
        for vertex, side in zip(self.vertices, self.sides):
            out.append(Factor("x", vertex.terms, vertex.const))
            out.append(Factor("z", (), side))
        return out

    def pin_vertex(self, k: int, angle: float) -> Equation:
        """The equation with vertex ``k`` rigid at ``angle`` (renormalised)."""
        factors = self.factors()
        factors[2 * k] = Factor("x", (), angle)
        return normalize(factors, rigid_closes=self.rigid_closes)

    def pin(self, values: Mapping[str, float]) -> Equation:
        """The equation with the given variables fixed (renormalised)."""
        factors = []
        for f in self.factors():
            free = tuple(t for t in f.terms if t[0] not in values)
            const = f.const + sum(s * values[q] for q, s in f.terms if q in values)
            factors.append(Factor(f.axis, free, const))
        return normalize(factors, rigid_closes=self.rigid_closes)

    def matrix(self, values: Mapping[str, float]) -> np.ndarray:
        """The product of the equation's rotations at the given values (3x3)."""
        m = np.eye(3)
        for vertex, side in zip(self.vertices, self.sides):
            m = m @ rx(vertex.angle(values)) @ rz(side)
        return m

    def residual(self, values: Mapping[str, float]) -> float:
        return rotation_residual(self.matrix(values))

    def __str__(self) -> str:
        parts = []
        for vertex, side in zip(self.vertices, self.sides):
            arg = " ".join(f"{'-' if s < 0 else '+'}{q}" for q, s in vertex.terms)
            arg = arg.lstrip("+")
            if vertex.const:
                arg += f" + {vertex.const:.6g}"
            parts.append(f"Rx({arg}) Rz({side:.6g})")
        return " ".join(parts) + " = I"


# ---------------------------------------------------------------------------
# normal form


def normalize(factors: Sequence[Factor], rigid_closes: bool = True) -> Equation:
    """Bring a cyclic product of Rx/Rz factors to normal form (method notes §1).

    Consecutive constant factors between two variable vertices form one fixed
    rotation ``C = Rx(u) Rz(p) Rx(w)`` (eq. 1/22): u and w are absorbed into
    the neighbouring vertices and p in [0, pi] is the side.  A chain of
    ``Rz`` only is summed exactly instead, a sum in (pi, 2pi) becoming
    ``2pi - a`` with +pi on both end vertices (``Rz(-b) = Rx(pi) Rz(b) Rx(pi)``).
    A zero side merges its two vertices (their angles add).
    """
    variable_at = [k for k, f in enumerate(factors) if f.axis == "x" and f.terms]
    if not variable_at:
        m = np.eye(3)
        for f in factors:
            m = m @ (rx(f.const) if f.axis == "x" else rz(f.const))
        return Equation((), (), rigid_closes and rotation_residual(m) < 1e-9)
    start = variable_at[0]
    cyclic = list(factors[start:]) + list(factors[:start])
    vertices: list[list] = []  # [terms, const]
    gaps: list[list[Factor]] = []
    for f in cyclic:
        if f.axis == "x" and f.terms:
            vertices.append([f.terms, f.const])
            gaps.append([])
        else:
            gaps[-1].append(f)
    n = len(vertices)
    sides: list[float] = []
    for k in range(n):
        u, side, w = _fixed_rotation_as_side(gaps[k])
        vertices[k][1] += u
        vertices[(k + 1) % n][1] += w
        sides.append(side)
    return _merge_zero_sides(vertices, sides, rigid_closes)


def _fixed_rotation_as_side(gap: list[Factor]) -> tuple[float, float, float]:
    """``(u, p, w)`` with ``prod(gap) = Rx(u) Rz(p) Rx(w)`` and p in [0, pi]."""
    lead = 0.0
    trail = 0.0
    body = list(gap)
    while body and body[0].axis == "x":
        lead += body.pop(0).const
    while body and body[-1].axis == "x":
        trail += body.pop().const
    if all(f.axis == "z" for f in body):
        side = wrap_angle(sum(f.const for f in body))
        if side > math.pi:
            return lead + math.pi, TAU - side, trail + math.pi
        return lead, side, trail
    m = np.eye(3)
    for f in body:
        m = m @ (rx(f.const) if f.axis == "x" else rz(f.const))
    u, p, w = decompose_xzx(m)
    return lead + u, p, trail + w


def _merge_zero_sides(vertices: list[list], sides: list[float], rigid_closes: bool) -> Equation:
    while len(vertices) > 1:
        k = next((i for i, s in enumerate(sides) if s <= SIDE_ATOL), None)
        if k is None:
            break
        nxt = (k + 1) % len(vertices)
        merged = [vertices[k][0] + vertices[nxt][0], vertices[k][1] + vertices[nxt][1]]
        vertices[k] = merged
        sides[k] = sides[nxt]
        del vertices[nxt]
        del sides[nxt]
    if len(vertices) == 1 and sides[0] <= SIDE_ATOL:
        sides[0] = 0.0
    out = tuple(Vertex(tuple(terms), wrap_angle(const)) for terms, const in vertices)
    return Equation(out, tuple(sides), rigid_closes)


# ---------------------------------------------------------------------------
# closure (method notes §2)


def closure_range(sides: Iterable[float]) -> tuple[float, float]:
    """Range ``[j1, j2]`` of the arc that closes a polygon with the given sides.

    Sides s_i in [0, pi] are reduced (``s -> pi - s`` for ``s > pi/2``, k of
    them); eq. 15 bounds the reduced closing side by
    ``phiM - sum(others) <= phi <= sum(phi_i)`` (clipped to [0, pi]); an odd k
    maps the range back through ``pi - phi``.  No sides: the range is [0, 0].
    """
    reduced = []
    flips = 0
    for s in sides:
        if s > math.pi / 2:
            reduced.append(math.pi - s)
            flips += 1
        else:
            reduced.append(s)
    if not reduced:
        return 0.0, 0.0
    total = math.fsum(reduced)
    biggest = max(reduced)
    lo = max(0.0, biggest - (total - biggest))
    hi = min(math.pi, total)
    if flips % 2:
        return math.pi - hi, math.pi - lo
    return lo, hi


def polygon_closes(sides: Sequence[float], tol: float = CLOSURE_ATOL) -> bool:
    """Whether sides in [0, pi] close into a spherical polygon (Theorem 1)."""
    if not sides:
        return True
    lo, hi = closure_range(sides[:-1])
    return lo - tol <= sides[-1] <= hi + tol


def closes(eq: Equation) -> bool:
    """Whether the equation has a solution (all variables free)."""
    if eq.n == 0:
        return eq.rigid_closes
    if eq.n == 1:
        return eq.sides[0] == 0.0
    return polygon_closes(eq.sides)


# ---------------------------------------------------------------------------
# the solution set of one vertex (method notes §3)


def _snap_sine(h: float) -> float:
    """``sin(h)`` for a half-sum h of sides in [0, pi], exactly 0 where h is 0 or pi
    up to the rounding of the sum (this keeps flat configurations exact)."""
    if abs(h) <= HALF_SUM_ATOL or abs(h - math.pi) <= HALF_SUM_ATOL:
        return 0.0
    return math.sin(h)


def _half_angle_bound(a: float, b: float, j: float) -> tuple[float, float]:
    """``(m, p)`` with ``1 - cos v = 2m/(sin a sin b)``, ``1 + cos v = 2p/(sin a sin b)``.

    Here v is the exterior angle at which the diagonal ``psi(v)`` of the
    triangle (a, b) equals j (cosine law ``cos psi = cos a cos b - sin a sin b
    cos v``).  Products of sines instead of ``acos`` keep flat configurations
    exact: ``m = sin((a+b+j)/2) sin((a+b-j)/2)``,
    ``p = sin((j+a-b)/2) sin((j-a+b)/2)``; note ``m + p = sin a sin b``.
    """
    m = _snap_sine((a + b + j) / 2) * _snap_sine((a + b - j) / 2)
    p = _snap_sine((j + a - b) / 2) * _snap_sine((j - a + b) / 2)
    return m, p


def vertex_set_from_sides(a: float, b: float, others: Sequence[float]) -> ArcSet:
    """The set of exterior angles v at a vertex between sides a and b.

    The remaining sides plus the diagonal psi(v) must close: psi in
    ``J = closure_range(others)``.  Since psi decreases in |v| on [0, pi],
    ``psi >= j1`` iff ``|v| <= v(j1)`` and ``psi <= j2`` iff ``|v| >= v(j2)``,
    with ``v(j) = 2 atan2(sqrt(m), sqrt(p))`` (see ``_half_angle_bound``).
    The result is empty, the full circle, an arc centred on 0 or on pi, two
    arcs symmetric about 0, or isolated values.
    """
    j1, j2 = closure_range(others)
    if a >= math.pi - SIDE_ATOL or b >= math.pi - SIDE_ATOL:
        # a side of pi: the diagonal is pi - (other side) whatever v is
        if a >= math.pi - SIDE_ATOL and b >= math.pi - SIDE_ATOL:
            psi = 0.0
        elif a >= math.pi - SIDE_ATOL:
            psi = math.pi - b
        else:
            psi = math.pi - a
        ok = j1 - CLOSURE_ATOL <= psi <= j2 + CLOSURE_ATOL
        return ArcSet.full() if ok else ArcSet.empty()
    outer = math.pi  # |v| <= outer, from psi >= j1
    m, p = _half_angle_bound(a, b, j1)
    if m < 0.0:
        return ArcSet.empty()
    if p > 0.0:
        outer = 2.0 * math.atan2(math.sqrt(m), math.sqrt(p))
    inner = 0.0  # |v| >= inner, from psi <= j2
    m, p = _half_angle_bound(a, b, j2)
    if p < 0.0:
        return ArcSet.empty()
    if m > 0.0:
        inner = 2.0 * math.atan2(math.sqrt(m), math.sqrt(p))
    if inner > outer:
        return ArcSet.empty()
    if inner <= 0.0 and outer >= math.pi:
        return ArcSet.full()
    if inner <= 0.0:
        return ArcSet([(-outer, outer)])
    if outer >= math.pi:
        return ArcSet([(inner, TAU - inner)])
    return ArcSet([(inner, outer), (-outer, -inner)])


def vertex_set(eq: Equation, k: int) -> ArcSet:
    """``S`` of the angle of vertex k: every value for which the equation closes."""
    n = eq.n
    if n == 1:
        return ArcSet.point(0.0) if eq.sides[0] == 0.0 else ArcSet.empty()
    a = eq.sides[k - 1]
    b = eq.sides[k]
    others = [eq.sides[i] for i in range(n) if i != k and i != (k - 1) % n]
    return vertex_set_from_sides(a, b, others)
