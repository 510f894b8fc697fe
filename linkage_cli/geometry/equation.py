"""One rotation equation in normal form, pinning, and the solutions of a rigid triangle.

A rotation equation is the cyclic product (method notes §1, paper eq. 4)

    Rx(v1) Rz(a1) Rx(v2) Rz(a2) ... Rx(vn) Rz(an) = I

i.e. a spherical polygon with vertices (joint axes) and sides ``a_k`` (the
arc from vertex k to vertex k+1); ``v_k`` is the exterior angle at vertex k.
In *normal form* every vertex holds free variables (``v = sum(s*q) + c``)
and every side lies in (0, pi].

A *planar* equation (``planar=True``, method notes §8b) reads ``Rz(a)`` as the
step ``Tz(a)``: a planar polygon with sides ``a_k > 0``.  Both geometries share
this module's normal form, ``polygon``'s closure test and ``solution_sets``'s
vertex sets; only the closure range, the half-angle bound of the diagonal and the
split of a rigid stretch differ (``planar``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from . import planar as plane
from .arcs import TAU, ArcSet, wrap_angle
from .polygon import half_angle_bound, polygon_closes
from .rotations import decompose_xzx, rotation_residual, rx, rz

#: sides shorter than this (radians) are zero: their two vertices merge
SIDE_ATOL = 1e-12

Term = tuple[str, int]  # (variable name, sign +-1)


@dataclass(frozen=True)
class Vertex:
    """A vertex ``Rx(sum(sign*q for q, sign in terms) + const)``."""

    terms: tuple[Term, ...]
    const: float

    @cached_property
    def variables(self) -> tuple[str, ...]:
        return tuple(name for name, _ in self.terms)

    def angle(self, values: Mapping[str, float]) -> float:
        return self.const + sum(sign * values[name] for name, sign in self.terms)


@dataclass(frozen=True)
class Slide:
    """A planar side of variable length: ``Ty(offset) Tz(sum(sign*q) + const)``.

    The step along z is the slider (a prismatic joint with ``slide: length``);
    ``offset`` is the fixed step perpendicular to it that normal form leaves.
    """

    terms: tuple[Term, ...]
    const: float
    offset: float

    @property
    def variables(self) -> tuple[str, ...]:
        return tuple(name for name, _ in self.terms)

    def length(self, values: Mapping[str, float]) -> float:
        return self.const + sum(sign * values[name] for name, sign in self.terms)


class TooManySlides(ValueError):
    """Two sliders between the same two revolute joints, or a loop of sliders only."""


@dataclass(frozen=True)
class Factor:
    """One factor of an equation as written: ``Rx(...)``, ``Rz(...)`` (``Tz`` when
    planar) or, planar only, ``Ty(...)``.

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
    constant product is the identity.  A planar equation may have ``slides``:
    ``slides[k]`` is None for a fixed side, else the slide that side k is (and
    ``sides[k]`` is NaN).
    """

    vertices: tuple[Vertex, ...]
    sides: tuple[float, ...]
    rigid_closes: bool = True
    planar: bool = False
    slides: tuple[Slide | None, ...] = ()

    @cached_property
    def vertex_sets(self) -> list[ArcSet | None]:
        """``vertex_set`` of each vertex, filled in when first asked for (a stratum
        is often dropped at its first vertex whose set misses its limit)."""
        return [None] * self.n

    @cached_property
    def exterior_ranges(self) -> dict[int, tuple[float, float] | None]:
        """``exterior_range`` of the vertices asked for so far."""
        return {}

    @cached_property
    def triangle_configurations(self) -> list[tuple[float, float, float]] | None:
        """``solve_triangle(self)``, kept (strata and feasibility tests ask again)."""
        return solve_triangle(self)

    def slide(self, k: int) -> Slide | None:
        return self.slides[k] if self.slides else None

    @property
    def has_slides(self) -> bool:
        return any(self.slides)

    def slide_of(self, variable: str) -> int | None:
        """Index of the side whose slide holds ``variable``, or None."""
        for k, slide in enumerate(self.slides):
            if slide is not None and variable in slide.variables:
                return k
        return None

    @property
    def n(self) -> int:
        return len(self.vertices)

    @property
    def variables(self) -> tuple[str, ...]:
        slid = tuple(name for sl in self.slides if sl is not None for name in sl.variables)
        return tuple(name for v in self.vertices for name in v.variables) + slid

    def vertex_of(self, variable: str) -> int:
        """Index of the vertex holding ``variable``."""
        return self.vertex_index[variable]

    @cached_property
    def vertex_index(self) -> dict[str, int]:
        """The index of the (first) vertex holding each variable."""
        index: dict[str, int] = {}
        for k, vertex in enumerate(self.vertices):
            for name, _ in vertex.terms:
                index.setdefault(name, k)  # the first vertex holding it
        return index

    def factors(self) -> list[Factor]:
        out: list[Factor] = []
        for k, (vertex, side) in enumerate(zip(self.vertices, self.sides)):
            out.append(Factor("x", vertex.terms, vertex.const))
            slide = self.slide(k)
            if slide is None:
                out.append(Factor("z", (), side))
            else:
                out += [Factor("y", (), slide.offset), Factor("z", slide.terms, slide.const)]
        return out

    def pin_slide(self, k: int, length: float) -> Equation:
        """The equation with slide ``k`` fixed at the given length (renormalised)."""
        factors = self.factors()
        at = next(i for i, f in enumerate(factors) if f.axis == "z" and f.terms
                  and f.terms == self.slides[k].terms)
        factors[at] = Factor("z", (), length)
        return normalize(factors, self.rigid_closes, self.planar)

    @cached_property
    def _pinned(self) -> dict[tuple[int, float], Equation]:
        """``pin_vertex`` results, kept: the strata of one equation recur across the
        blocks and rounds of a propagation."""
        return {}

    def pin_vertex(self, k: int, angle: float) -> Equation:
        """The equation with vertex ``k`` rigid at ``angle`` (renormalised)."""
        key = (k, angle)
        found = self._pinned.get(key)
        if found is None:
            found = self._pinned[key] = self._pin_vertex(k, angle)
        return found

    def _pin_vertex(self, k: int, angle: float) -> Equation:
        if not self.planar and not self.slides and self.n >= 3:
            fast = _pin_between_sides(self, k, angle)
            if fast is not None:
                return fast
        if self.planar and not self.has_slides and self.n >= 3:
            fast = _pin_between_lengths(self, k, angle)
            if fast is not None:
                return fast
        factors = self.factors()
        at = [i for i, f in enumerate(factors) if f.axis == "x"][k]
        factors[at] = Factor("x", (), angle)
        return normalize(factors, self.rigid_closes, self.planar)

    def pin(self, values: Mapping[str, float]) -> Equation:
        """The equation with the given variables fixed (renormalised): vertex by vertex
        in closed form (``pin_vertex``) while a variable is its vertex's only one."""
        eq = self
        for done, (q, v) in enumerate(values.items()):
            if eq.n == 0 or eq.slide_of(q) is not None:
                return eq._pin_all(dict(list(values.items())[done:]))
            holding = [k for k, vertex in enumerate(eq.vertices) if q in vertex.variables]
            if len(holding) != 1 or len(eq.vertices[holding[0]].terms) != 1:
                return eq._pin_all(dict(list(values.items())[done:]))
            k = holding[0]
            vertex = eq.vertices[k]
            ((_, sign),) = vertex.terms
            eq = eq.pin_vertex(k, vertex.const + sign * v)
        return eq

    def _pin_all(self, values: Mapping[str, float]) -> Equation:
        factors = []
        for f in self.factors():
            free = tuple(t for t in f.terms if t[0] not in values)
            const = f.const + sum(s * values[q] for q, s in f.terms if q in values)
            factors.append(Factor(f.axis, free, const))
        return normalize(factors, self.rigid_closes, self.planar)

    def matrix(self, values: Mapping[str, float]) -> np.ndarray:
        """The product of the equation's factors at the given values: a 3x3 rotation,
        or for a planar equation the 3x3 homogeneous planar motion."""
        if self.planar:
            steps = []
            for k, (vertex, side) in enumerate(zip(self.vertices, self.sides)):
                steps.append(("x", vertex.angle(values)))
                slide = self.slide(k)
                if slide is None:
                    steps.append(("z", side))
                else:
                    steps += [("y", slide.offset), ("z", slide.length(values))]
            return plane.motion_matrix(*plane.compose(steps))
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


def normalize(factors: Sequence[Factor], rigid_closes: bool = True,
              planar: bool = False) -> Equation:
    """Bring a cyclic product of Rx/Rz factors (Rx/Tz when ``planar``) to normal form
    (method notes §1).

    Consecutive constant factors between two variable vertices form one fixed
    rotation ``C = Rx(u) Rz(p) Rx(w)`` (eq. 1/22): u and w are absorbed into
    the neighbouring vertices and p in [0, pi] is the side.  A chain of
    ``Rz`` only is summed exactly instead, a sum in (pi, 2pi) becoming
    ``2pi - a`` with +pi on both end vertices (``Rz(-b) = Rx(pi) Rz(b) Rx(pi)``).
    A zero side merges its two vertices (their angles add).  In the plane a rigid
    stretch becomes ``Rx(u) Tz(d) Rx(w)`` (``planar.split_rigid``).
    """
    variable_at = [k for k, f in enumerate(factors) if f.axis == "x" and f.terms]
    if not variable_at:
        if any(f.terms for f in factors):
            return _rigid_with_slide(list(factors), rigid_closes)
        if planar:
            closes = plane.rigid_is_identity([(f.axis, f.const) for f in factors])
            return Equation((), (), rigid_closes and closes, planar)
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
    slides: list[Slide | None] = []
    for k in range(n):
        slide = None
        if planar and any(f.terms for f in gaps[k]):
            u, slide, w = _split_slide(gaps[k])
            side = math.nan
        elif planar:
            u, side, w = plane.split_rigid([(f.axis, f.const) for f in gaps[k]])
        else:
            u, side, w = _fixed_rotation_as_side(gaps[k])
        vertices[k][1] += u
        vertices[(k + 1) % n][1] += w
        sides.append(side)
        slides.append(slide)
    return _merge_zero_sides(vertices, sides, slides, rigid_closes, planar)


def _pin_between_sides(eq: Equation, k: int, angle: float) -> Equation | None:
    """``pin_vertex`` of a spherical equation in closed form: the stretch
    ``Rz(a) Rx(t) Rz(b)`` around the pinned vertex becomes ``Rx(u) Rz(p) Rx(w)``
    (u and w join the neighbouring vertices), read from the first column and row
    of the product: ``cos p = ca cb - sa sb ct``,
    ``u = atan2(sb st, sa cb + ca sb ct)``, ``w = atan2(sa st, ca sb + sa cb ct)``.
    None when p is 0 or pi (the split of u and w is free: ``normalize`` decides)."""
    n = eq.n
    before, after = (k - 1) % n, (k + 1) % n
    a, b = eq.sides[before], eq.sides[k]
    ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
    ct, st = math.cos(angle), math.sin(angle)
    m10 = sa * cb + ca * sb * ct
    m20 = sb * st
    sin_p = math.hypot(m10, m20)
    if sin_p <= 1e-12:
        return None
    p = math.atan2(sin_p, ca * cb - sa * sb * ct)
    if p <= SIDE_ATOL:
        return None
    vertices = list(eq.vertices)  # the others keep their (wrapped) constants
    u, w = math.atan2(m20, m10), math.atan2(sa * st, ca * sb + sa * cb * ct)
    vertices[before] = Vertex(vertices[before].terms, wrap_angle(vertices[before].const + u))
    vertices[after] = Vertex(vertices[after].terms, wrap_angle(vertices[after].const + w))
    del vertices[k]
    sides = list(eq.sides)
    sides[before] = p
    del sides[k]
    return Equation(tuple(vertices), tuple(sides), eq.rigid_closes)


def _pin_between_lengths(eq: Equation, k: int, angle: float) -> Equation | None:
    """``pin_vertex`` of a planar equation in closed form: the links a and b either side
    of the pinned vertex (turning by t) become one link of length
    ``p = |a + b e^(it)|``, turned by ``u = arg(a + b e^(it))`` at the vertex before it
    and followed by a turn of ``t - u`` more at the vertex after it.  Measured (the
    Stephenson six-bar with a stop): pinning through ``normalize`` was a third of the
    solve.  None when p is about 0 (the split of the turns is free: ``normalize``
    decides)."""
    n = eq.n
    before, after = (k - 1) % n, (k + 1) % n
    a, b = eq.sides[before], eq.sides[k]
    x, y = a + b * math.cos(angle), b * math.sin(angle)
    p = math.hypot(x, y)
    if p <= 1e-9 * (a + b):
        return None
    u = math.atan2(y, x)
    vertices = list(eq.vertices)
    vertices[before] = Vertex(vertices[before].terms, wrap_angle(vertices[before].const + u))
    vertices[after] = Vertex(vertices[after].terms,
                             wrap_angle(vertices[after].const + angle - u))
    del vertices[k]
    sides = list(eq.sides)
    sides[before] = p
    del sides[k]
    return Equation(tuple(vertices), tuple(sides), eq.rigid_closes, True)


def _rigid_with_slide(factors: list[Factor], rigid_closes: bool) -> Equation:
    """A planar loop whose only free variable is one slider: ``Rx(u) Ty(h) Tz(l) Rx(w) = I``
    closes iff ``u + w = 0 (mod 2pi)`` and ``h = 0``, and then only at ``l = 0``."""
    u, slide, w = _split_slide(factors)
    scale = max(1.0, sum(abs(f.const) for f in factors if f.axis != "x"))
    closes = (abs(math.remainder(u + w, TAU)) < 1e-9 and abs(slide.offset) < 1e-9 * scale)
    return Equation((), (), rigid_closes and closes, True, (slide,))


def _split_slide(gap: list[Factor]) -> tuple[float, Slide, float]:
    """``(u, slide, w)`` with ``prod(gap) = Rx(u) Ty(h) Tz(l) Rx(w)``: a planar stretch
    holding one slider ``Tz(sign*q + c)``.

    The product is a translation ``t0 + l e`` (t0: the stretch with the slider at
    0; e: the slider's direction, at the turn u before it) then the total turn;
    t0 splits into h across e and a part along e that joins the slider's const.
    """
    sliders = [i for i, f in enumerate(gap) if f.terms]
    if len(sliders) > 1:
        raise TooManySlides("two sliders between the same two revolute joints")
    (at,) = sliders
    steps = [(f.axis, 0.0 if i == at else f.const) for i, f in enumerate(gap)]
    u = math.fsum(f.const for f in gap[:at] if f.axis == "x")
    turn, ty, tz = plane.compose(steps)
    along = -ty * math.sin(u) + tz * math.cos(u)
    across = ty * math.cos(u) + tz * math.sin(u)
    slider = gap[at]
    return u, Slide(slider.terms, slider.const + along, across), turn - u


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


def _merge_zero_sides(vertices: list[list], sides: list[float], slides: list[Slide | None],
                      rigid_closes: bool, planar: bool) -> Equation:
    while len(vertices) > 1:
        k = next((i for i, s in enumerate(sides) if s <= SIDE_ATOL), None)
        if k is None:
            break
        nxt = (k + 1) % len(vertices)
        merged = [vertices[k][0] + vertices[nxt][0], vertices[k][1] + vertices[nxt][1]]
        vertices[k] = merged
        sides[k] = sides[nxt]
        slides[k] = slides[nxt]
        del vertices[nxt]
        del sides[nxt]
        del slides[nxt]
    if len(vertices) == 1 and sides[0] <= SIDE_ATOL:
        sides[0] = 0.0
    out = tuple(Vertex(tuple(terms), wrap_angle(const)) for terms, const in vertices)
    return Equation(out, tuple(sides), rigid_closes, planar,
                    tuple(slides) if any(slides) else ())


def solve_triangle(eq: Equation) -> list[tuple[float, float, float]] | None:
    """Every solution ``(v1, v2, v3)`` of a rigid spherical triangle
    ``Rx(v1) Rz(a1) Rx(v2) Rz(a2) Rx(v3) Rz(a3) = I``, or None when the equation is
    not one (not three vertices, planar, with slides, or a side of pi, about which
    the triangle turns freely).

    The sides fix each exterior angle up to sign: ``|v_k|`` is the one value of
    ``vertex_set``, the angle at which the diagonal across (a_{k-1}, a_k) equals
    the third side.  The solutions are ``(|v1|, |v2|, |v3|)`` and its mirror
    image ``(-|v1|, -|v2|, -|v3|)`` (the reflection z -> -z turns Rx(v) into
    Rx(-v) and keeps Rz(a)); they are one when the triangle is flat.
    """
    if eq.n != 3 or eq.planar or eq.has_slides:
        return None
    if any(side >= math.pi - SIDE_ATOL for side in eq.sides):
        return None
    if not polygon_closes(eq.sides):
        return []
    angles = []
    sides = eq.sides
    for k in range(3):  # _exterior_range with j1 = j2 = j, where inner = outer
        c = sides[(k + 1) % 3]
        # closure_range((c,)) written out, with its rounding: it reduces c > pi/2 to
        # pi - c and maps the range back through pi - phi (not always c to the last bit)
        j = c if c <= math.pi / 2 else math.pi - (math.pi - c)
        m, p = half_angle_bound(sides[k - 1], sides[k], j)
        if m < 0.0 or p < 0.0:
            return []
        angles.append(2.0 * math.atan2(math.sqrt(m), math.sqrt(p)) if p > 0.0 else math.pi)
    v1, v2, v3 = angles
    mirror = (wrap_angle(-v1), wrap_angle(-v2), wrap_angle(-v3))
    ordinary = (wrap_angle(v1), wrap_angle(v2), wrap_angle(v3))
    return [ordinary] if mirror == ordinary else [ordinary, mirror]


