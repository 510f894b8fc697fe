"""Gauss-Newton refinement of a nearly closing configuration onto exact closure.

Used only where the exact constructions meet rounding (flat configurations,
isolated solutions of loops of equations).  Its result is accepted only when
every equation closes to 1e-12 and every variable is within its limits, so it
never adds an unverified configuration.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from ..geometry.arcs import ArcSet, wrap_angle
from ..geometry.equation import Equation
from ..geometry.rotations import rotation_residual, rx, rz

#: residual (largest entry of M - I) below which a polished configuration is accepted
ACCEPT = 1e-12


def _residual_and_jacobian(eq: Equation, values: Mapping[str, float],
                           column: Mapping[str, int]) -> tuple[np.ndarray, np.ndarray, float]:
    """Rotation vector w of the product M (w ~ vee(M - M^T)/2 near I) and its Jacobian.

    d M = [u_i]x M d(theta_i), u_i the axis of vertex i in the base frame, so the
    column of variable q is the sum of ``sign * u_i`` over the vertices i containing q.
    """
    m = np.eye(3)
    jac = np.zeros((3, len(column)))
    for vertex, side in zip(eq.vertices, eq.sides):
        axis = m[:, 0].copy()
        for q, sign in vertex.terms:
            if q in column:
                jac[:, column[q]] += sign * axis
        m = m @ rx(vertex.angle(values)) @ rz(side)
    skew = 0.5 * (m - m.T)
    return np.array([skew[2, 1], skew[0, 2], skew[1, 0]]), jac, rotation_residual(m)


def _planar_residual_and_jacobian(eq: Equation, values: Mapping[str, float],
                                  column: Mapping[str, int]
                                  ) -> tuple[np.ndarray, np.ndarray, float]:
    """Residual ``(phi, ty, tz)`` of a planar product and its Jacobian.

    Turning vertex i (at position p_i) by d(theta) turns everything after it about
    p_i: ``d phi = d theta``, ``d t = d theta * J (t - p_i)`` with J the quarter turn.
    """
    phi, position = 0.0, np.zeros(2)
    pivots = []
    jac = np.zeros((3, len(column)))
    for k, (vertex, side) in enumerate(zip(eq.vertices, eq.sides)):
        pivots.append((vertex, position.copy()))
        phi += vertex.angle(values)
        along = np.array([-math.sin(phi), math.cos(phi)])
        slide = eq.slide(k)
        if slide is None:
            position += side * along
            continue
        # a slide: d t = sign * (its direction) * d q, whatever turns come after
        position += slide.offset * np.array([math.cos(phi), math.sin(phi)])
        position += slide.length(values) * along
        for q, sign in slide.terms:
            if q in column:
                jac[1:, column[q]] += sign * along
    for vertex, pivot in pivots:
        arm = position - pivot
        for q, sign in vertex.terms:
            if q in column:
                jac[:, column[q]] += sign * np.array([1.0, -arm[1], arm[0]])
    turn = math.remainder(phi, 2 * math.pi)
    residual = np.array([turn, position[0], position[1]])
    return residual, jac, rotation_residual(eq.matrix(values))


def polish(equations: Sequence[Equation], start: Mapping[str, float],
           fixed: Mapping[str, float], limits: Mapping[str, ArcSet],
           iterations: int = 60) -> dict[str, float] | None:
    """Gauss-Newton (least-norm steps) from ``start`` onto every equation with
    ``fixed`` values held; the configuration when the residual falls below
    ACCEPT, else None.

    A variable that a step takes out of its limits is put back on the nearest
    end point and held there from then on (an active set).  At a flat
    configuration the Jacobian loses rank and convergence is only linear,
    hence the many iterations.
    """
    values = {**start, **fixed}
    free = [q for q in values if q not in fixed]
    lengths = {q for eq in equations for sl in eq.slides if sl for q in sl.variables}
    for _ in range(iterations):
        column = {q: i for i, q in enumerate(free)}
        parts = [(_planar_residual_and_jacobian if eq.planar else _residual_and_jacobian)(
            eq, values, column) for eq in equations]
        if max(r for _, _, r in parts) < 1e-15 or not free:
            break
        w = np.concatenate([p[0] for p in parts])
        jac = np.vstack([p[1] for p in parts])
        step, *_ = np.linalg.lstsq(jac, -w, rcond=1e-12)
        for q, d in zip(free, step):
            values[q] += float(d)
        for q in list(free):
            if q in limits and not limits[q].contains(values[q]):
                values[q] = min(limits[q].endpoints(),
                                key=lambda e: limits[q].distance(e, values[q]))
                free.remove(q)
    if max(eq.residual(values) for eq in equations) >= ACCEPT:
        return None
    return {q: v if q in lengths else wrap_angle(v) for q, v in values.items()}
