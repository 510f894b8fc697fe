"""Hypothesis strategies for random rotation equations with degenerate geometry."""

from __future__ import annotations

import math

from hypothesis import strategies as st

from linkage_cli.geometry.arcs import ArcSet
from linkage_cli.geometry.equation import Factor, normalize

from .spherical import RawFactor

TAU = 2 * math.pi
SPECIAL = [0.0, 1e-4, math.pi / 2, math.pi, math.pi - 1e-4, 3 * math.pi / 2, TAU - 1e-4]


@st.composite
def sides(draw):
    if draw(st.integers(0, 4)) == 0:
        return draw(st.sampled_from(SPECIAL))
    return draw(st.floats(0.05, TAU - 0.05))


@st.composite
def raw_equations(draw, min_vars=3, max_vars=9):
    """Cyclic ``Rx(+-q + c) Rz(a) ...`` lists, sometimes with rigid Rx steps."""
    n = draw(st.integers(min_vars, max_vars))
    factors = []
    for k in range(n):
        sign = draw(st.sampled_from([1, -1]))
        const = draw(st.sampled_from([0.0, 0.0, math.pi, draw(st.floats(-4, 4))]))
        factors.append(RawFactor("x", const, f"q{k}", sign))
        factors.append(RawFactor("z", draw(sides())))
        if draw(st.integers(0, 6)) == 0:
            factors.append(RawFactor("x", draw(st.floats(-3, 3))))
            factors.append(RawFactor("z", draw(sides())))
    return factors


@st.composite
def limits_for(draw, names, min_size=0):
    chosen = draw(st.lists(st.sampled_from(names), unique=True, min_size=min_size))
    out = {}
    for q in chosen:
        lo = draw(st.floats(0, TAU))
        width = draw(st.floats(0.2, TAU - 0.2))
        out[q] = [(lo, lo + width)]
    return out


def to_equation(raw):
    factors = [
        Factor(f.axis, ((f.var, f.sign),) if f.var else (), f.const) for f in raw
    ]
    return normalize(factors)


def to_arcsets(limits):
    return {q: ArcSet(arcs) for q, arcs in limits.items()}
