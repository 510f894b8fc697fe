"""The sets of a cycle of equations with one cut: exact over a rigid cut (certified
branches), else the enclosure of ``cycles.refine``, and the verified values reached
at each end of an enclosure's arcs (``reach``).

``refine_rigid`` scans the cut, tries the exact sets over it (``branches``), and
otherwise unites exact propagations over blocks of the cut while a second process
finds the isolated configurations and the closed-form configurations the reach stage
builds from (``BesideUnion``).  ``reached_ends`` gives, per arc of an enclosure, the
lowest and highest values verified configurations reach; arcs none reaches are
dropped where propagation proves them empty (``drop_unreached``) or given a witness
of their own (``witness_unreached``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..geometry.arcs import TAU, ArcSet
from ..geometry.equation import Equation
from ..geometry.rotations import transforms
from ..mechanism.closure import (
    WITNESS_RESIDUAL,
    loop_matrices,
    relative_residual,
    residual,
)
from ..mechanism.model import Mechanism
from . import budget, cut_rows, cycles, graph, reach, rigid_cut
from .forked import meanwhile
from .polish import polish
from .preference import preferred
from .reach import Trajectory


@dataclass(frozen=True)
class BesideUnion:
    """What ``refine_rigid`` finds while the union over blocks runs: the isolated
    configurations, and the configurations in closed form at the cut values reach
    builds from (``_cut_values_built``) of the scanned cut's arcs."""

    isolated: list[dict[str, float]]
    cut_values: list[float]
    points: rigid_cut.Points


def refine_rigid(mechanism: Mechanism, equations, shared, own, cut: str, steps,
                  precision: float, trace: list, blocks: list, certify: bool):
    """The sets where the single cut leaves the equations rigid (``steps``), from
    ``shared`` (the shared variables' propagation): ``(sets, beside, certified)``.

    With ``certify``, the exact sets over the cut are sought first (``_certified``) over
    the propagation's enclosure of the cut, before any scan: the certification covers
    whatever it is given, and the scan cost more than it saved (a ring of six four-bars:
    8.5 s with it, 2.2 s without; the paper's six-bar and Fig. 8 faster too).  When
    found they are the sets (None where one is empty: proved), and nothing else is
    computed.  Otherwise the cut is scanned (``cycles.scan``: its set's enclosure) and
    the exact sets sought again over that where it is much narrower (RETRY_SHRINK),
    then ``cycles.refine``'s enclosure: the union over blocks of the cut, and a
    ``BesideUnion`` computed while it runs, in a second process where there is one
    (``forked.meanwhile``): the private variables' projections under the shared
    domains (``graph.private_projections``: they cut the union's sets), the isolated
    configurations of the scanned domains so cut (each verified: they need no tighter
    domains) and reach's configurations in closed form.  (None, None, None) when the
    sets are empty."""
    if certify:
        budget.stage(f"computing exact sets over the cut {cut}")
        certified = _certified(mechanism, steps, cut, shared, own)
        if certified is not None:
            return _exact(shared, certified)
    scanned = cycles.scan(equations, shared, cut, precision, own=own, trace=trace, steps=steps)
    if scanned is None:
        return None, None, None
    if certify and scanned[cut].measure() < RETRY_SHRINK * shared[cut].measure():
        certified = _certified(mechanism, steps, cut, scanned, own)
        if certified is not None:
            return _exact(scanned, certified)
    if certify:
        budget.stage(f"enclosing the sets over the cut {cut}")

    def beside_union():
        private = graph.private_projections(equations, shared)
        if private is None:
            return None, None
        values = _cut_values_built(scanned[cut], trace, cut)
        return private, BesideUnion(
            isolated_in(mechanism, equations, {**scanned, **private}, cut, precision),
            values, rigid_cut.points(steps, cut, values, own))

    with meanwhile(beside_union) as done:
        sets = cycles.union_over_blocks(equations, scanned, cut, precision, cycles.BLOCK, own,
                                       blocks, steps)
        if sets is None:
            return None, None, None
        private, beside = done()
    if private is None:
        return None, None, None
    return {**sets, **{q: sets[q] & p for q, p in private.items()}}, beside, None


def _exact(enclosure, certified):
    """``refine_rigid``'s answer from exact sets: (sets, None, certified), the sets None
    where one is empty (proved)."""
    empty = any(s.is_empty() for s in certified.sets.values())
    return (None if empty else {**enclosure, **certified.sets}), None, certified


#: the exact sets are sought again over the scanned cut only where the scan shrank it to
#: less than this fraction: over about the same cut a failed certification fails again
#: (random two-loop cycles: 4.4 s each time)
RETRY_SHRINK = 0.5


def isolated_in(mechanism: Mechanism, equations, sets, cut: str, precision: float):
    """``conformations.isolated_configurations`` (imported here: cycles only)."""
    from .conformations import isolated_configurations

    return isolated_configurations(mechanism, equations, sets, cut, precision)


def _certified(mechanism: Mechanism, steps, cut: str, enclosure, limits):
    """``branches.exact_sets`` from the enclosure, when every configuration it reports
    at an end of a set closes every loop (``relative_residual`` below WITNESS_RESIDUAL,
    as a witness must); else None."""
    from . import branches  # cycles only (and slopes with it): not paid by other solves

    found = branches.exact_sets(steps, cut, enclosure, limits)
    if found is None:
        return None
    joints = [j.name for j in mechanism.joints]
    for pairs in found.ends.values():
        for pair in pairs:
            if not all(relative_residual(mechanism, {q: c[q] for q in joints}) < WITNESS_RESIDUAL
                       for c in pair):
                return None
    return found


def rigid_witness(equations, steps, cut: str, sets, limits) -> dict[str, float] | None:
    """Where the cut leaves the equations rigid (``steps``), a configuration in closed
    form (``rigid_cut.points``) at the middle of the cut's longest arc, or of another,
    closing every equation to 1e-12 strictly within the limits (of those, the one
    ``preference.preferred`` takes: uncrossed, away from folds and the sets' ends);
    else None."""
    middles = [0.5 * (lo + hi) for lo, hi in sorted(sets[cut], key=lambda a: a[0] - a[1])]
    found = rigid_cut.points(steps, cut, middles, limits)
    for i in range(len(middles)):
        closing = [config for config in found.at(i) or []
                   if max(eq.residual(config) for eq in equations) < 1e-12 and all(
                       limits[q].contains(v, 0.0) for q, v in config.items())]
        if closing:
            return preferred(closing, equations, sets)
    return None


def drop_unreached(equations, sets, cut: str, blocks, reached, reached_at, precision: float):
    """The enclosure without its arcs that hold no verified value and that propagation
    proves empty (``cycles.excluded``: pieces the union over blocks of the cut kept
    near a branch's end); the others stay, reported as holding no verified value."""
    sets, reached, reached_at = dict(sets), dict(reached), dict(reached_at)
    for q, ends in list(reached.items()):
        arcs = list(sets[q])
        gone = {k for k, e in enumerate(ends) if e is None and cycles.excluded(
            equations, sets, cut, q, ArcSet.closed(*arcs[k]), blocks, precision)}
        if gone:
            sets[q] = type(sets[q])(arc for k, arc in enumerate(arcs) if k not in gone)
            reached[q] = [e for k, e in enumerate(ends) if k not in gone]
            reached_at[q] = [c for k, c in enumerate(reached_at[q]) if k not in gone]
    return sets, reached, reached_at


def _witness_in(equations, sets, own, q: str, arc: ArcSet, precision: float):
    """A configuration with q in ``arc`` (an isolated fixed point of the cut, or an arc
    no trajectory reached): when propagation leaves every variable one thin arc, their
    middles polished onto the equations (``polish``); else a whole-mechanism witness."""
    narrowed = graph.propagate(equations, {**sets, q: arc}, precision)
    if narrowed is None:
        return None
    if all(len(d) == 1 and d.measure() < graph.ISOLATED for d in narrowed.values()):
        room = {q: d.widened(cycles.PROOF_MARGIN) for q, d in narrowed.items()}
        start = {q: d.midpoint_of_largest() for q, d in narrowed.items()}
        polished = polish(list(equations), start, {}, room)
        if polished is not None:
            return polished
    return cycles.mechanism_witness(equations, narrowed, precision, limits=own)


def reached_ends(mechanism: Mechanism, equations: Sequence[Equation], sets, own, trace,
             configurations, cut: str | None, steps, precision: float,
             beside: BesideUnion | None = None):
    """``reach.reached_ends`` of an enclosure: candidates along the traced trajectories
    and the values of verified ``configurations``; a trajectory's candidate counts
    once its configuration closes every loop's 4x4 product and every equation.
    An arc of the ``cut`` that no traced value fell in (an isolated fixed point,
    narrower than the scan's step) gets a whole-mechanism witness of its own
    (``witness_unreached`` gives one to any arc still without a reached value, once
    ``drop_unreached`` and ``reach.join_slivers`` have run).  ``steps``: the cut's
    plan where it leaves the equations rigid (``rigid_cut.plan``), else None; ``beside``:
    the configurations at the cut values built already, if any (``refine_rigid``)."""
    joints = [j.name for j in mechanism.joints]
    configurations = list(configurations)
    near_ends = _near_ends(sets[cut]) if cut is not None else []
    found: list = []
    trace = list(trace)
    if steps is not None:  # the configurations at the traced cut values, in closed form
        values = _cut_values_built(sets[cut], trace, cut)
        built = (beside.points if beside is not None and beside.cut_values == values
                 else rigid_cut.points(steps, cut, values, own))
        found, near_ends = _rigid_candidates(mechanism, equations, values, built, own, sets)
        trace = []
    for p in near_ends:
        exact = cycles.shared_domains_at(equations, sets, cut, p, precision, own)
        if exact is not None:
            trace.append(exact)
    found += reach.candidates(equations, trace, own)
    for lo, hi in sets[cut] if cut is not None else ():
        arc = ArcSet.closed(lo, hi)
        if any(q == cut and arc.contains(v) for q, v, _ in found) or any(
                arc.contains(c[cut]) for c in configurations if cut in c):
            continue
        config = _witness_in(equations, sets, own, cut, arc, precision)
        if config is not None and _loops_close(mechanism, config):
            configurations.append(config)
    found += [(q, v, c) for c in configurations for q, v in c.items() if q in sets]

    def verify(q: str, value: float, how) -> dict[str, float] | None:
        if isinstance(how, _Built):  # strictly within the limits, as a witness is
            return how.values if how.closes else None
        if not isinstance(how, Trajectory):  # a configuration verified already
            return how
        private = q not in how.shared
        values = reach.configuration(equations, how.shared, own, q if private else None, value)
        if values is None or any(j not in values for j in joints):
            return None
        if not _loops_close(mechanism, values) or max(
                eq.residual(values) for eq in equations) >= reach.RESIDUAL:
            return None
        return values

    return reach.reached_ends(sets, found, verify)


#: where the cut leaves the equations rigid, reached values are also sought at cut
#: values this far apart (closed forms at 1/8 degree cost less than the scan's 2 degrees
#: by propagation, and miss less of an extreme between them)
REACH_STEP = TAU / 2880


@dataclass(frozen=True)
class _Built:
    """A configuration built in closed form (``rigid_cut.points``), and whether it closes
    every loop's 4x4 product and every equation strictly within the joints' limits
    (``closing_each``)."""

    values: dict[str, float]
    closes: bool


def _near_ends(cut_set: ArcSet) -> list[float]:
    """Cut values approaching each end of the cut's arcs (``reach.approach``), where a
    branch ends and values go as sqrt; an arc too thin for that (a fixed joint, an
    isolated value) gives its middle."""
    return [p for lo, hi in cut_set for p in reach.approach(lo, hi) or [0.5 * (lo + hi)]]


def _cut_values_built(cut_set: ArcSet, trace, cut: str) -> list[float]:
    """The cut values at which reach builds configurations in closed form, where the
    cut leaves the equations rigid: the traced ones, those near the ends of the cut's
    arcs (``_near_ends``) and every REACH_STEP along them."""
    dense = [lo + (hi - lo) * k / n for lo, hi in cut_set
             for n in [max(1, math.ceil((hi - lo) / REACH_STEP))] for k in range(n + 1)]
    return [d[cut].arcs[0][0] for d in trace] + _near_ends(cut_set) + dense


def _rigid_candidates(mechanism: Mechanism, equations, values: Sequence[float],
                      found: rigid_cut.Points, own, sets):
    """``reach`` candidates (variable, value, ``_Built``) of the configurations ``found``
    at the cut values (``rigid_cut.points``), where the cut leaves the equations rigid:
    per variable, those nearest the ends of each arc of its enclosure in ``sets``
    (``reach.nearest_ends``: the ones ``reach.reached_ends`` may try), verified all at
    once; and the values where a pinning is degenerate, left to trace by propagation."""
    degenerate = [v for i, v in enumerate(values) if found.degenerate[i]]
    nearest = {q: reach.nearest_ends(sets[q], column) for q, column in found.values.items()}
    chosen = cut_rows.distinct(np.concatenate([np.array([], dtype=int), *nearest.values()]))
    configurations = {q: column[chosen] for q, column in found.values.items()}
    closes = closing_each(mechanism, equations, configurations, own)
    built = {r: _Built({q: float(c[k]) for q, c in configurations.items()}, bool(closes[k]))
             for k, r in enumerate(chosen.tolist())}
    candidates = [(q, float(found.values[q][r]), built[r])
                  for q, rows in nearest.items() for r in rows.tolist()]
    return candidates, degenerate


def closing_each(mechanism: Mechanism, equations, configurations: Mapping[str, np.ndarray],
                  own) -> np.ndarray:
    """Which of n configurations (each variable's values an array of length n) close every
    loop's 4x4 product and every equation (spherical: a rigid plan's) to
    ``reach.RESIDUAL``, each joint strictly within its limits: the test of a witness,
    all at once.  None close when a joint has no values (a slider of a §9.1 loop)."""
    n = len(next(iter(configurations.values())))
    if any(j.name not in configurations for j in mechanism.joints):
        return np.zeros(n, dtype=bool)
    closes = np.ones(n, dtype=bool)
    for j in mechanism.joints:
        closes &= np.array([own[j.name].contains(v, 0.0) for v in configurations[j.name].tolist()],
                           dtype=bool)
    products = [loop_matrices(loop, configurations) for loop in mechanism.loops]
    for eq in equations:
        m = np.broadcast_to(np.eye(4), (n, 4, 4))
        for vertex, side in zip(eq.vertices, eq.sides):
            m = m @ transforms("Rx", vertex.angle(configurations)) @ transforms("Rz", np.full(n, side))
        products.append(m)
    for m in products:  # the residual: the largest entry of M - I
        closes &= np.max(np.abs(m - np.eye(4)), axis=(1, 2)) < reach.RESIDUAL
    return closes


def _loops_close(mechanism: Mechanism, values: Mapping[str, float]) -> bool:
    """Whether the joints' values close every loop's 4x4 product (residual below
    ``reach.RESIDUAL``, as witnesses must)."""
    return residual(mechanism, {j.name: values[j.name] for j in mechanism.joints}) < reach.RESIDUAL


def witness_unreached(mechanism: Mechanism, equations, sets, own, reached, reached_at,
                       precision: float):
    """``reached`` and ``reached_at`` with each arc still without a reached value given
    one by a whole-mechanism witness with its variable in the arc (a joint can cross an
    arc between two traced cut values), kept when it closes every loop's 4x4 product
    and lies within the joints' limits; its value is both ends of the arc."""
    reached, reached_at = dict(reached), dict(reached_at)
    joints = [j.name for j in mechanism.joints]
    for q, ends in list(reached.items()):
        if None not in ends:
            continue
        ends, pairs = list(ends), list(reached_at[q])
        for k, (lo, hi) in enumerate(sets[q]):
            if ends[k] is not None:
                continue
            config = _witness_in(equations, sets, own, q, type(sets[q]).closed(lo, hi), precision)
            if config is None or not _loops_close(mechanism, config) or not all(
                    own[j].contains(config[j], 1e-9) for j in joints):
                continue
            at = reach.place(sets[q], lo, hi, config[q])
            if at is not None:
                ends[k], pairs[k] = (at, at), (config, config)
        reached[q], reached_at[q] = ends, pairs
    return reached, reached_at


