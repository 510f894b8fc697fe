"""How tight an enclosure is: the values inside it that verified configurations reach.

When loops share joints in a cycle, every set is an outer enclosure
(``cycles.refine``): nothing reachable is left out, but an end may lie beyond
the truth.  For each arc of each variable's enclosure this module finds the
lowest and highest values inside it that verified configurations reach; the
true ends lie between those and the enclosure's, so their distance bounds how
loose the enclosure is.

The configurations come from the cut values that ``refine`` found to close
(its ``trace``).  With the cut x pinned the rest is acyclic, so the shared
variables' domains there are exact.  A *trajectory* is one value of each
shared variable (an isolated value; of an arc, its ends and middle) that
every equation accepts: with all shared variables fixed the equations
decouple, and each one's projection onto its private variables is exact.
The extreme candidates of each arc are built into configurations and kept
only when every loop's 4x4 product closes (residual below RESIDUAL).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from itertools import islice, product

import numpy as np

from ..geometry.arcs import ATOL, TAU, ArcSet, IntervalSet
from ..geometry.equation import Equation
from ..geometry.solution_sets import closes, vertex_set
from .cut_rows import distinct
from .forked import halves
from .graph import ISOLATED, shared_variables
from .limits import rigid_feasible
from .propagation import solve_all
from .witness import witness

Domains = Mapping[str, ArcSet | IntervalSet]
#: a reached value's configuration must close every loop to this (as witnesses do)
RESIDUAL = 1e-9
#: combinations of shared values tried at one cut value
MAX_TRAJECTORIES = 64
#: candidates tried, nearest the end first, before an end is left without a reached value
TRIES = 3


def _choices(domain) -> list[float]:
    """Values of a shared variable to combine: an isolated value, or an arc's ends and middle."""
    out: list[float] = []
    for lo, hi in domain:
        out += [0.5 * (lo + hi)] if hi - lo < ISOLATED else [lo, 0.5 * (lo + hi), hi]
    return out


def _private_sets(pinned: Equation, own: Domains) -> dict[str, ArcSet | IntervalSet]:
    """Exact set of every variable of an equation whose shared variables are pinned:
    ``solve_all`` under ``own``; without limits, slides or compound vertices, each
    vertex's solution set mapped to its variable (``q = s * (angle - c)``)."""
    limits = {q: own[q] for q in pinned.variables if not own[q].is_full()}
    if limits or pinned.has_slides or any(len(v.terms) != 1 for v in pinned.vertices):
        return solve_all(pinned, limits)
    out = {}
    for k, vertex in enumerate(pinned.vertices):
        ((q, sign),) = vertex.terms
        out[q] = vertex_set(pinned, k).shift(-vertex.const).affine(sign, 0.0)
    return out


def trajectories(equations: Sequence[Equation], exact: Domains, own: Domains
                 ) -> list[tuple[dict[str, float], dict[str, ArcSet | IntervalSet]]]:
    """Combinations of the shared variables' values in ``exact`` (their exact domains
    at a value of the cut) that every equation accepts, each with the exact sets of
    the private variables along it (each equation pinned at its shared values, its
    private variables within ``own``)."""
    shared = sorted(shared_variables(equations))
    pinned_sets: dict[tuple, dict | None] = {}  # (equation, its shared values) -> sets

    def private_sets(k: int, eq: Equation, combo: Mapping[str, float]):
        values = {q: combo[q] for q in eq.variables if q in combo}
        key = (k, tuple(sorted(values.items())))
        if key not in pinned_sets:
            pinned = eq.pin(values)
            if pinned.n == 0:
                pinned_sets[key] = {} if rigid_feasible(pinned, own) else None
            elif not closes(pinned):
                pinned_sets[key] = None
            else:
                sets = _private_sets(pinned, own)
                pinned_sets[key] = None if any(s.is_empty() for s in sets.values()) else sets
        return pinned_sets[key]

    out = []
    for combo_values in islice(product(*(_choices(exact[q]) for q in shared)), MAX_TRAJECTORIES):
        combo = dict(zip(shared, combo_values))
        sets: dict[str, ArcSet | IntervalSet] = {}
        for k, eq in enumerate(equations):
            found = private_sets(k, eq, combo)
            if found is None:
                break
            sets.update(found)
        else:
            out.append((combo, sets))
    return out


def configuration(equations: Sequence[Equation], combo: Mapping[str, float], own: Domains,
                  q: str | None = None, value: float | None = None) -> dict[str, float] | None:
    """Every variable's value along the trajectory ``combo`` (shared values), with the
    private variable ``q`` at ``value``: each equation pinned at its shared values
    and closed by ``witness.witness``.  None when one does not close."""
    values = dict(combo)
    for eq in equations:
        pinned = eq.pin({p: combo[p] for p in eq.variables if p in combo})
        limits = {p: own[p] for p in pinned.variables}
        if q in limits:
            limits[q] = type(own[q]).point(value)
        if pinned.n == 0:
            if not rigid_feasible(pinned, limits):
                return None
            continue
        found = witness(pinned, limits)
        if found is None:
            return None
        values.update(found)
    return values


@dataclass(frozen=True)
class Trajectory:
    """The shared variables' values of a trajectory (see the module docstring)."""

    shared: dict[str, float]


def candidates(equations: Sequence[Equation], trace: Sequence[Domains], own: Domains
               ) -> list[tuple[str, float, Trajectory]]:
    """(variable, value, trajectory) for every value of every variable along every
    trajectory at the traced cut values (of a private variable's set: its end
    points); the traced values in two halves at once (``forked.halves``)."""

    def at(exact: Domains) -> list[tuple[str, float, Trajectory]]:
        out = []
        for combo, sets in trajectories(equations, exact, own):
            along = Trajectory(combo)
            out += [(q, v, along) for q, v in combo.items()]
            out += [(q, end, along) for q, s in sets.items() for arc in s for end in arc
                    if not math.isinf(end)]
        return out

    return [c for found in halves(lambda part: [at(exact) for exact in part], trace)
            for c in found]


#: how close to the ends of the cut's arcs extra trajectories are sought (``approach``)
APPROACH = tuple(10.0 ** -k for k in range(2, 9))


def approach(lo: float, hi: float) -> list[float]:
    """Cut values stepping towards the ends of its arc [lo, hi] by factors of ten.

    Where a branch of trajectories ends, at an end of the cut's set, other
    variables move like the square root of the distance to it: the scan's
    values 2 degrees apart miss the last 0.1 rad or so of their range."""
    if hi - lo <= 2 * APPROACH[0]:
        return []
    return [e for d in APPROACH for e in (lo + d, hi - d)]


def place(s: ArcSet | IntervalSet, lo: float, hi: float, v: float) -> float | None:
    """``v`` in the coordinates of the arc [lo, hi] of ``s`` (turned by whole turns
    for an arc set), or None when it lies outside (by more than ISOLATED)."""
    if isinstance(s, ArcSet):
        v = lo + (v - lo + ISOLATED) % TAU - ISOLATED
    return v if lo - ISOLATED <= v <= hi + ISOLATED else None


def nearest_ends(s: ArcSet, values: np.ndarray, count: int = TRIES) -> np.ndarray:
    """Indices of the values that ``reached_ends`` may try in each arc of ``s``: the
    ``count`` nearest each end among those inside it (placed as ``place`` places them),
    the others cannot be the extreme verified ones while these close."""
    chosen = []
    for lo, hi in s:
        placed = lo + np.remainder(values - lo + ISOLATED, TAU) - ISOLATED
        inside = np.flatnonzero((lo - ISOLATED <= placed) & (placed <= hi + ISOLATED))
        if len(inside) > 2 * count:  # only those at or beyond the count-th from an end
            at = placed[inside]
            bounds = np.partition(at, [count - 1, len(at) - count])
            inside = inside[(at <= bounds[count - 1]) | (at >= bounds[len(at) - count])]
        ordered = inside[np.argsort(placed[inside], kind="stable")]
        chosen += [ordered[:count], ordered[-count:]]
    return distinct(np.concatenate(chosen)) if chosen else np.array([], dtype=int)


Configuration = dict[str, float]
Ends = list[tuple[float, float] | None]


def reached_ends(enclosure: Domains, found: Sequence[tuple[str, float, object]], verify
                 ) -> tuple[dict[str, Ends], dict[str, list[tuple[Configuration, Configuration] | None]]]:
    """Per variable, per arc of its enclosure: the lowest and highest verified values in
    it, and their configurations.

    ``found``: (variable, value, how to build its configuration);
    ``verify(variable, value, how)`` returns a configuration that closes, or None.
    The TRIES candidates nearest each end are tried, nearest first."""
    by_variable: dict[str, list[tuple[float, object]]] = {}
    for q, v, how in found:
        by_variable.setdefault(q, []).append((v, how))
    values: dict[str, Ends] = {}
    configurations: dict[str, list[tuple[Configuration, Configuration] | None]] = {}
    for q, s in enclosure.items():
        values[q], configurations[q] = [], []
        for lo, hi in s:
            inside = sorted((at, idx, how) for idx, (v, how) in enumerate(by_variable.get(q, []))
                            if (at := place(s, lo, hi, v)) is not None)
            low = _first_verified(q, s, lo, hi, inside, verify)
            high = _first_verified(q, s, lo, hi, reversed(inside), verify)
            both = low is not None and high is not None
            values[q].append((low[0], high[0]) if both else None)
            configurations[q].append((low[1], high[1]) if both else None)
    return values, configurations


def _first_verified(q: str, s, lo: float, hi: float, ordered, verify
                    ) -> tuple[float, Configuration] | None:
    """The first of ``ordered`` (at most TRIES) whose configuration closes: q's value
    there in arc coordinates, and the configuration."""
    for at, _, how in islice(ordered, TRIES):
        config = verify(q, at, how)
        if config is not None and (placed := place(s, lo, hi, config[q])) is not None:
            return placed, config
    return None


#: an arc that holds no verified value is joined to a neighbouring arc when a verified
#: value of that arc lies this close to its far end (``join_slivers``): ten times the
#: farthest sliver seen at a fold in random sweeps (1.5e-6)
JOIN = 1e-5


def join_slivers(enclosure: Domains, reached: Mapping[str, Ends],
                 reached_at: Mapping[str, list]) -> tuple[dict, dict, dict]:
    """The enclosure with every arc that holds no verified value inside it joined to
    a neighbouring arc whose verified value nearest it lies within JOIN of its far end
    (the gap between them filled), and the reached values and configurations of the
    arcs that result.

    Where a branch of trajectories ends (a fold of the cut), the values near the end
    are known to about the square root of the rounding: the scan of the cut keeps
    slivers there a few 1e-7 wide and apart that propagation can neither exclude nor
    verification reach (or only at values of the next arc, which ``reached_ends``
    places in the sliver, ISOLATED being its slack).  Joined, the arc's end may lie
    up to JOIN past the truth, as its ``tight_to`` says; nothing is removed.  A
    sliver with a verified value inside it (an isolated configuration) stays."""
    enclosure, reached, reached_at = dict(enclosure), dict(reached), dict(reached_at)
    for q in list(reached):
        while True:  # a run of slivers joins one by one, from the verified arc out
            s = enclosure[q]
            arcs = list(s)
            bridges = _bridges(arcs, reached[q], isinstance(s, ArcSet))
            if not bridges:
                break
            enclosure[q], reached[q], reached_at[q] = _joined(s, arcs, reached[q],
                                                              reached_at[q], bridges)
    return enclosure, reached, reached_at


def _bridges(arcs, ends: Ends, circular: bool) -> list[tuple[float, float]]:
    """``join_slivers``'s gaps to fill: beside each arc without a verified value inside
    it, the gap to a neighbour whose verified value nearest it is within JOIN of the
    arc's far end."""
    m = len(arcs)
    bridges: list[tuple[float, float]] = []
    for k, ((lo, hi), e) in enumerate(zip(arcs, ends) if m > 1 else ()):
        if e is not None and any(lo - ATOL <= v <= hi + ATOL for v in e):
            continue
        after, before = k + 1, k - 1
        if circular or after < m:
            turn = TAU if after == m else 0.0
            near = ends[after % m]
            if near is not None and (near[0] + turn) - lo <= JOIN:
                bridges.append((hi, arcs[after % m][0] + turn))
        if circular or before >= 0:
            turn = TAU if before < 0 else 0.0
            near = ends[before % m]
            if near is not None and hi - (near[1] - turn) <= JOIN:
                bridges.append((arcs[before % m][1] - turn, lo))
    return bridges


def _joined(s, arcs, ends: Ends, configurations: list, bridges):
    """``join_slivers`` of one variable: the set with the bridges added, and per arc of
    it the lowest and highest reached values of the old arcs inside it (turned into its
    coordinates by whole turns)."""
    joined = type(s)(list(arcs) + bridges)
    new_ends: Ends = []
    new_configurations: list = []
    for lo, hi in joined:
        low = high = None
        for (old_lo, _), e, pair in zip(arcs, ends, configurations):
            placed = place(joined, lo, hi, old_lo) if e is not None else None
            if placed is None:
                continue
            turn = TAU * round((placed - old_lo) / TAU)  # old arc coordinates to new
            at_lo, at_hi = e[0] + turn, e[1] + turn
            if low is None or at_lo < low[0]:
                low = (at_lo, pair[0])
            if high is None or at_hi > high[0]:
                high = (at_hi, pair[1])
        both = low is not None and high is not None
        new_ends.append((low[0], high[0]) if both else None)
        new_configurations.append((low[1], high[1]) if both else None)
    return joined, new_ends, new_configurations
