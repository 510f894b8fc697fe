"""Whole-mechanism solve: model -> rotation equations -> exact sets, witness, mobility."""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..geometry.arcs import TAU, ArcSet, IntervalSet
from ..geometry.equation import Equation
from ..geometry.grashof import FourBar, four_bar
from ..geometry.rotations import transforms
from ..mechanism.closure import (
    WITNESS_RESIDUAL,
    closure_rank,
    loop_matrices,
    relative_residual,
    residual,
    residuals,
)
from ..mechanism.errors import UnsupportedMechanism
from ..mechanism.model import Joint, Loop, Mechanism
from ..mechanism.prismatic import complete as prismatic_complete
from ..mechanism.prismatic import configurations as prismatic_configurations
from ..mechanism.prismatic import prismatic_joints, stroke_bounds
from ..mechanism.reduction import mechanism_equations
from . import budget, cut_rows, cycles, graph, reach, rigid_cut
from .feasibility import sampled_solutions
from .forked import meanwhile
from .polish import polish
from .reach import Trajectory


@dataclass(frozen=True)
class JointResult:
    joint: Joint
    feasible: ArcSet | IntervalSet
    exact: bool = True


@dataclass(frozen=True)
class Solution:
    mechanism: Mechanism
    assembles: bool
    mobility: int | None
    joints: tuple[JointResult, ...]
    witness: dict[str, float] | None
    residual: float | None
    precision: float
    seconds: float
    fixed: dict[str, float]
    #: when a --fix value is why it does not assemble: (joint, its unfixed feasible set),
    #: or ("", None) when only the combination of fixed values is impossible
    blocked_by: tuple[str, ArcSet | None] | None = None
    #: the planar four-bar loops, with their Grashof type
    four_bars: tuple[FourBar, ...] = ()
    #: angles the solver introduced (triangulated spatial loops): name -> set
    auxiliary: tuple[tuple[str, ArcSet], ...] = ()
    #: verified rigid configurations (mobility 0) found inside a family (``conformations``)
    isolated: tuple[dict[str, float], ...] = ()
    #: the equations share variables in a cycle: the sets are enclosures found by splitting
    cyclic: bool = False
    #: of an enclosure (``cyclic``): per variable, per arc of its set, the lowest and
    #: highest values verified configurations reach in it, or None (``reach``)
    reached: dict[str, list[tuple[float, float] | None]] = field(default_factory=dict)
    #: the verified configurations (joints and auxiliary angles) at those values
    reached_at: dict[str, list[tuple[dict[str, float], dict[str, float]] | None]] = field(
        default_factory=dict)
    #: how far the fixed values were widened to close (``solve``: rounding at a flat
    #: configuration), or 0
    fix_widened_by: float = 0.0
    #: why neither a witness nor a proof of impossibility was found (exit 3), or ""; the
    #: sets are then outer enclosures (nothing feasible left out), not a proof of anything
    undecided: str = ""


def solve(mechanism: Mechanism, fix: Mapping[str, float] | None = None,
          precision: float = 1e-9) -> Solution:
    """Reachable set of every joint, one verified witness and the mobility.

    The loops become a graph of rotation equations (``graph``): exact when
    they share joints without a cycle; an outer enclosure whose every arc of a
    shared joint holds a witness or is narrower than ``precision`` otherwise.
    ``fix`` pins joints (radians); when the mechanism then cannot be
    assembled, ``blocked_by`` names the fixed joint that cannot take its value.

    A fixed value that its joint's exact set holds, yet at which the pinned
    equations do not close, failed by rounding: at a flat configuration the
    closed forms are known to about sqrt(eps) only (an end point where another
    joint meets its limit, found by hypothesis).  It is solved again with the
    value widened by ``graph.TINY``; the fixed joint's set is then the value, and
    the others' sets, exact for the widened value, are enclosures of those at the
    value itself (``exact`` false).
    """
    start = time.perf_counter()
    solution = _solve(mechanism, dict(fix or {}), precision, 0.0)
    blocked = solution.blocked_by
    if blocked and blocked[1] is not None and not solution.cyclic and blocked[1].contains(
            solution.fixed[blocked[0]]):
        widened = _solve(mechanism, solution.fixed, precision, graph.TINY)
        if widened.assembles:
            fixed = widened.fixed
            joints = tuple(replace(r, exact=False) if r.joint.name not in fixed else
                           replace(r, feasible=type(r.feasible).point(fixed[r.joint.name]))
                           for r in widened.joints)
            solution = replace(widened, joints=joints, fix_widened_by=graph.TINY)
    return replace(solution, seconds=time.perf_counter() - start)


def _solve(mechanism: Mechanism, fix: dict[str, float], precision: float,
           fix_width: float) -> Solution:
    """``solve``, each fixed joint limited to its value widened by ``fix_width``: the
    stages in order, each taking and returning data."""
    start = time.perf_counter()
    problem = _reduce(mechanism, fix, precision, fix_width)
    found = _propagate_and_cut(problem)
    values, res, undecided = _witness(problem, found)
    blocked_by = None
    if values is None and fix:
        blocked_by = _why_fix_fails(mechanism, fix, problem.equations, problem.domains,
                                    precision)
    if undecided:
        sets = found.sets
        results = tuple(JointResult(j, sets[j.name], False) for j in mechanism.joints)
        return Solution(mechanism, False, None, results, None, None, precision,
                        time.perf_counter() - start, fix, blocked_by,
                        auxiliary=tuple((a, sets[a]) for a in problem.reduced.auxiliary),
                        cyclic=not found.exact, undecided=undecided)
    solution = _report(problem, found, values, res)
    return replace(solution, blocked_by=blocked_by, seconds=time.perf_counter() - start)


@dataclass
class _Problem:
    """The reduce stage's result: the mechanism's rotation equations, every variable's
    domain (joint limits, fixed values, full circles for auxiliary angles), and the
    cycle's cut where there is one (``steps``: the cut leaves the equations rigid)."""

    mechanism: Mechanism
    fix: dict[str, float]
    precision: float
    reduced: object  # reduction.Reduced
    equations: list[Equation]
    domains: dict[str, ArcSet | IntervalSet]
    acyclic: bool
    cuts: list[str]
    cut: str | None
    steps: list | None


def _reduce(mechanism: Mechanism, fix: dict[str, float], precision: float,
            fix_width: float) -> _Problem:
    """Reduce: the loops as rotation equations (``reduction``), the domains, the cut."""
    budget.stage("reducing the loops to rotation equations")
    reduced = mechanism_equations(mechanism)
    equations = list(reduced.equations)
    domains = {j.name: j.limits for j in mechanism.joints}
    domains.update({a: ArcSet.full() for a in reduced.auxiliary})
    for name, value in fix.items():
        kind = type(domains[name])
        at = kind.closed(value - fix_width, value + fix_width) if fix_width else kind.point(value)
        domains[name] = domains[name] & at
    acyclic = graph.is_acyclic(equations)
    cuts = cycles.cut_variables(equations) if not acyclic else []
    cut = cuts[0] if len(cuts) == 1 else None
    steps = rigid_cut.plan(equations, cut) if cut is not None else None  # rigid once cut
    return _Problem(mechanism, fix, precision, reduced, equations, domains, acyclic, cuts,
                    cut, steps)


@dataclass
class _Found:
    """The sets stage's result: every variable's set (None: proved empty), whether they
    are exact, and what the cut's scan left for the witness and reach stages."""

    sets: dict[str, ArcSet | IntervalSet] | None
    exact: bool
    certified: object | None  # branches.BranchSets: exact sets over the rigid cut
    beside: _BesideUnion | None
    trace: list[dict[str, ArcSet]]  # domains at cut values that close (``cycles.refine``)
    blocks: list  # the union's blocks of the cut, with their propagated domains
    cut_loops: set  # §9.1 loops whose stroke limits cut moving rotations


def _propagate_and_cut(problem: _Problem) -> _Found:
    """Propagate to a fixed point; on a cycle, cut and branch (exact over a rigid cut,
    certified) or refine (an enclosure); then the stroke limits of §9.1 loops.

    A cycle's fixed point is approached linearly; ``refine`` makes the sets tight.
    Where the cut leaves the equations rigid, the private variables' projections wait
    (``_refine_rigid``: refine takes their own limits, and they only cut its result)."""
    mechanism, equations, domains = problem.mechanism, problem.equations, problem.domains
    precision, cut, steps = problem.precision, problem.cut, problem.steps
    budget.stage(_propagating(mechanism, domains))
    sets = graph.propagate(equations, domains,
                           precision if problem.acyclic else graph.CYCLE_PROGRESS,
                           only=graph.shared_variables(equations) if steps is not None else None)
    trace: list[dict[str, ArcSet]] = []
    blocks: list = []
    beside = certified = None
    if sets is not None and not problem.acyclic:
        budget.stage(f"scanning the cut {problem.cuts[0] if problem.cuts else ''} of the "
                     "cycle of equations")
    if sets is not None and steps is not None:
        sets, beside, certified = _refine_rigid(mechanism, equations, sets, domains, cut, steps,
                                                precision, trace, blocks,
                                                set(problem.fix) <= {cut})
    elif sets is not None and not problem.acyclic:
        sets = cycles.refine(equations, sets, precision, own_limits=domains, trace=trace,
                             blocks=blocks)
    stroked, cut_loops = _within_strokes(mechanism, problem.reduced, sets, domains)
    if stroked is not sets:  # what was found beside the union was sought in other sets
        sets, beside = stroked, None
    if sets is not None:
        domains.update({q: sets[q] for loop, _ in problem.reduced.indicatrix_loops
                        if _binding_strokes(loop, domains) for q in loop.joints})
    return _Found(sets, problem.acyclic or certified is not None, certified, beside, trace,
                  blocks, cut_loops)


def _witness(problem: _Problem, found: _Found) -> tuple[dict[str, float] | None, float, str]:
    """Witness: a closing configuration inside the sets, completed with the sliders of
    §9.1 loops, accepted only when its loops close to WITNESS_RESIDUAL; (values, their
    residual, why it is undecided or "")."""
    mechanism, equations, domains = problem.mechanism, problem.equations, problem.domains
    sets, reduced = found.sets, problem.reduced
    budget.stage("searching a closing configuration")
    values = None if sets is None or problem.steps is None else _rigid_witness(
        equations, problem.steps, problem.cut, sets, domains)
    if values is None and sets is not None and problem.acyclic:
        values = graph.tree_witness(equations, sets, domains)
    if values is None and sets is not None and found.certified is not None:
        values = next(c for pairs in found.certified.ends.values() for pair in pairs
                      for c in pair)
    if values is None and sets is not None:
        values = cycles.mechanism_witness(equations, sets, problem.precision, limits=domains)
    for loop, spans in reduced.indicatrix_loops:  # §9.1: prismatic values by a linear system
        slid = prismatic_complete(loop, values) if values is not None else None
        if values is not None and slid is None and not spans:
            raise UnsupportedMechanism(
                f"loop '{loop.name}' (line {loop.line}): its prismatic directions do not span "
                "space at the indicatrix's configuration, so the paper's §9.1 does not apply")
        values = {**values, **slid} if slid is not None else None
        if values is not None and loop in found.cut_loops and not _within(values, domains):
            rotation = equations[reduced.loops[mechanism.loops.index(loop)][0]]
            values = {**values, **_stroke_witness(loop, rotation, sets, domains)}
    absolute, closure = residuals(mechanism, values) if values is not None else (0.0, 0.0)
    if closure >= WITNESS_RESIDUAL:
        return None, 0.0, (f"the configuration found closes only to {closure:.1e} of the "
                           "length scale")
    if values is None and sets is not None:
        return None, 0.0, ("no closing configuration was found inside the sets, and none "
                           "was proved impossible")
    return values, absolute, ""


def _report(problem: _Problem, found: _Found, values: dict[str, float] | None,
            res: float) -> Solution:
    """Report data: the sets (empty when it cannot be assembled, the sliders' of §9.1
    loops added), exactness, mobility, four-bars, isolated configurations and, for
    enclosures, the verified values reached at their ends."""
    mechanism, equations, domains = problem.mechanism, problem.equations, problem.domains
    precision, cut, steps, reduced = problem.precision, problem.cut, problem.steps, problem.reduced
    sets, beside, certified = found.sets, found.beside, found.certified
    assembles = values is not None
    configuration = values
    if not assembles:
        sets = {q: type(lim).empty() for q, lim in domains.items()}
    else:
        values = {j.name: values[j.name] for j in mechanism.joints}
    inexact: set[str] = set()
    for loop, spans in reduced.indicatrix_loops if assembles else ():  # else all proved empty
        slid = prismatic_values(loop, sets, domains)
        if slid is not None:
            sets.update(slid)
        else:
            inexact.update(prismatic_joints(loop))
            bounds = stroke_bounds(loop) or {}
            sets.update({q: sets[q] & bounds[q] for q in bounds})
        if not spans or loop in found.cut_loops:
            inexact.update(loop.joints)
    results = tuple(JointResult(j, sets[j.name], found.exact and j.name not in inexact)
                    for j in mechanism.joints)
    res = res if assembles else None
    mobility = _mobility(mechanism, values, sets, problem.fix) if assembles else None
    four_bars = tuple(fb for loop, (lo, hi) in zip(mechanism.loops, reduced.loops)
                      if hi - lo == 1 and (fb := four_bar(loop.name, equations[lo])) is not None)
    auxiliary = tuple((a, sets[a]) for a in reduced.auxiliary)
    isolated = () if not assembles else tuple(
        beside.isolated if beside is not None else
        _isolated(mechanism, equations, sets, cut, precision) if cut is not None else ())
    if certified is not None and assembles:
        reached_at = {q: list(pairs) for q, pairs in certified.ends.items()}
        reached = {q: [(lo + math.remainder(pair[0][q] - lo, TAU),
                        hi + math.remainder(pair[1][q] - hi, TAU))
                       for (lo, hi), pair in zip(sets[q].arcs, pairs)]
                   for q, pairs in reached_at.items()}
    else:
        budget.stage("verifying the ends of the enclosures")
        reached, reached_at = (_reached(mechanism, equations, sets, domains, found.trace,
                                        [configuration, *isolated] if res < reach.RESIDUAL
                                        else list(isolated), cut, steps, precision, beside)
                               if assembles and not problem.acyclic else ({}, {}))
    if any(None in ends for ends in reached.values()):
        if found.blocks:  # a single cut
            sets, reached, reached_at = _drop_unreached(equations, sets, cut, found.blocks,
                                                        reached, reached_at, precision)
        sets, reached, reached_at = reach.join_slivers(sets, reached, reached_at)
        reached, reached_at = _witness_unreached(mechanism, equations, sets, domains, reached,
                                                 reached_at, precision)
        results = tuple(JointResult(r.joint, sets[r.joint.name], r.exact) for r in results)
        auxiliary = tuple((a, sets[a]) for a, _ in auxiliary)
    return Solution(mechanism, assembles, mobility, results, values, res, precision, 0.0,
                    problem.fix, None, four_bars, auxiliary, isolated, not found.exact, reached,
                    reached_at)


@dataclass(frozen=True)
class _BesideUnion:
    """What ``_refine_rigid`` finds while the union over blocks runs: the isolated
    configurations, and the configurations in closed form at the cut values reach
    builds from (``_cut_values_built``) of the scanned cut's arcs."""

    isolated: list[dict[str, float]]
    cut_values: list[float]
    points: rigid_cut.Points


def _refine_rigid(mechanism: Mechanism, equations, shared, own, cut: str, steps,
                  precision: float, trace: list, blocks: list, certify: bool):
    """The sets where the single cut leaves the equations rigid (``steps``), from
    ``shared`` (the shared variables' propagation): ``(sets, beside, certified)``.

    The cut is scanned (``cycles.scan``: its set's enclosure).  With ``certify``, the
    exact sets over it are sought first (``_certified``): when found they are the sets
    (None where one is empty: proved), and nothing else is computed.  Otherwise
    ``cycles.refine``'s enclosure: the union over blocks of the cut, and a
    ``_BesideUnion`` computed while it runs, in a second process where there is one
    (``forked.meanwhile``): the private variables' projections under the shared
    domains (``graph.private_projections``: they cut the union's sets), the isolated
    configurations of the scanned domains so cut (each verified: they need no tighter
    domains) and reach's configurations in closed form.  (None, None, None) when the
    sets are empty."""
    scanned = cycles.scan(equations, shared, cut, precision, own=own, trace=trace, steps=steps)
    if scanned is None:
        return None, None, None
    if certify:
        budget.stage(f"computing exact sets over the cut {cut}")
        certified = _certified(mechanism, steps, cut, scanned, own)
        if certified is not None:
            empty = any(s.is_empty() for s in certified.sets.values())
            return (None if empty else {**scanned, **certified.sets}), None, certified
        budget.stage(f"enclosing the sets over the cut {cut}")

    def beside_union():
        private = graph.private_projections(equations, shared)
        if private is None:
            return None, None
        values = _cut_values_built(scanned[cut], trace, cut)
        return private, _BesideUnion(
            _isolated(mechanism, equations, {**scanned, **private}, cut, precision),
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


def _isolated(mechanism: Mechanism, equations, sets, cut: str, precision: float):
    """``conformations.isolated_configurations`` (imported here: cycles only)."""
    from .conformations import isolated_configurations

    return isolated_configurations(mechanism, equations, sets, cut, precision)


def _propagating(mechanism: Mechanism, domains) -> str:
    """The propagation stage, named by the loop with the most limited joints: "propagating
    loop 'L' (line 7): 20 joints, 20 limited" (and how many loops, if several)."""
    def limited(loop: Loop) -> int:
        return sum(not domains[q].is_full() for q in loop.joints)

    loop = max(mechanism.loops, key=lambda lp: (limited(lp), len(lp.joints)))
    more = f" (of {len(mechanism.loops)} loops)" if len(mechanism.loops) > 1 else ""
    return (f"propagating loop '{loop.name}' (line {loop.line}){more}: {len(loop.joints)} "
            f"joints, {limited(loop)} limited")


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


def _rigid_witness(equations, steps, cut: str, sets, limits) -> dict[str, float] | None:
    """Where the cut leaves the equations rigid (``steps``), a configuration in closed
    form (``rigid_cut.points``) at the middle of the cut's longest arc, or of another,
    closing every equation to 1e-12 strictly within the limits; else None."""
    middles = [0.5 * (lo + hi) for lo, hi in sorted(sets[cut], key=lambda a: a[0] - a[1])]
    found = rigid_cut.points(steps, cut, middles, limits)
    for i in range(len(middles)):
        for config in found.at(i) or []:
            if max(eq.residual(config) for eq in equations) < 1e-12 and all(
                    limits[q].contains(v, 0.0) for q, v in config.items()):
                return config
    return None


def _drop_unreached(equations, sets, cut: str, blocks, reached, reached_at, precision: float):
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


def _reached(mechanism: Mechanism, equations: Sequence[Equation], sets, own, trace,
             configurations, cut: str | None, steps, precision: float,
             beside: _BesideUnion | None = None):
    """``reach.reached_ends`` of an enclosure: candidates along the traced trajectories
    and the values of verified ``configurations``; a trajectory's candidate counts
    once its configuration closes every loop's 4x4 product and every equation.
    An arc of the ``cut`` that no traced value fell in (an isolated fixed point,
    narrower than the scan's step) gets a whole-mechanism witness of its own
    (``_witness_unreached`` gives one to any arc still without a reached value, once
    ``_drop_unreached`` and ``reach.join_slivers`` have run).  ``steps``: the cut's
    plan where it leaves the equations rigid (``rigid_cut.plan``), else None; ``beside``:
    the configurations at the cut values built already, if any (``_refine_rigid``)."""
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
    (``_closing_each``)."""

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
    closes = _closing_each(mechanism, equations, configurations, own)
    built = {r: _Built({q: float(c[k]) for q, c in configurations.items()}, bool(closes[k]))
             for k, r in enumerate(chosen.tolist())}
    candidates = [(q, float(found.values[q][r]), built[r])
                  for q, rows in nearest.items() for r in rows.tolist()]
    return candidates, degenerate


def _closing_each(mechanism: Mechanism, equations, configurations: Mapping[str, np.ndarray],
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


def _witness_unreached(mechanism: Mechanism, equations, sets, own, reached, reached_at,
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


def prismatic_values(loop: Loop, sets, limits) -> dict[str, IntervalSet] | None:
    """The exact prismatic sets of a §9.1 loop whose rotations are rigid (one value
    per configuration within the limits, ``prismatic.configurations``), or None."""
    configs = prismatic_configurations(loop, sets)
    if configs is None:
        return None
    configs = [c for c in configs if _within(c, limits)]
    return {q: IntervalSet((c[q], c[q]) for c in configs) for q in prismatic_joints(loop)}


def _within(values: Mapping[str, float], limits) -> bool:
    """Whether every prismatic value given lies within its limit (to 1e-9 relative)."""
    return all(limits[q].contains(v, 1e-9 * (1 + abs(v))) for q, v in values.items()
               if isinstance(limits[q], IntervalSet))


def _binding_strokes(loop: Loop, limits) -> list[str]:
    """The loop's prismatic joints whose limits (or fixed values) ``stroke_bounds``
    cannot prove slack: those may cut the rotations."""
    bounds = stroke_bounds(loop) or {}
    return [q for q in prismatic_joints(loop) if not limits[q].is_full()
            and not (q in bounds and (bounds[q] & limits[q]) == bounds[q])]


def _within_strokes(mechanism: Mechanism, reduced, sets, limits):
    """Sets narrowed by the prismatic limits (fixed sliders too) of §9.1 loops, and
    the loops whose limits may cut moving rotations.

    A limit proved slack by ``stroke_bounds`` changes nothing.  With rigid
    rotations each configuration is kept only if its prismatic values are within
    the limits (exact).  With moving rotations the indicatrix's sets stay (an
    enclosure) and the witness must satisfy the limits (``_stroke_witness``); a
    fixed slider there, or a loop sharing joints, is outside this version.
    """
    cut_loops = []
    for loop, _ in reduced.indicatrix_loops:
        binding = _binding_strokes(loop, limits)
        if not binding or sets is None:
            continue
        bounds = stroke_bounds(loop) or {}
        if any((bounds[q] & limits[q]).is_empty() for q in binding if q in bounds):
            return None, cut_loops  # a limit beyond every value the slider can take
        configs = prismatic_configurations(loop, sets)
        if configs is None:
            point = [q for q in binding if limits[q].is_finite_points()]
            shared = [q for q in loop.joints if sum(q in lp.joints for lp in mechanism.loops) > 1]
            if point or shared:
                raise UnsupportedMechanism(
                    f"loop '{loop.name}' (line {loop.line}): its rotations move, and this version "
                    "does not compute which of them give " + (
                        f"the fixed slider value ({', '.join(point)})" if point else
                        f"slider values within limits when the loop shares joints ({', '.join(shared)})"))
            cut_loops.append(loop)
            continue
        configs = [c for c in configs if _within(c, limits)]
        if not configs:
            return None, cut_loops
        revolute = [q for q in dict.fromkeys(loop.joints) if q not in prismatic_joints(loop)]
        sets = {**sets, **{q: ArcSet.points(c[q] for c in configs) for q in revolute}}
        sets = graph.propagate(list(reduced.equations), sets)
    return sets, cut_loops


#: indicatrix configurations drawn per try when prismatic limits may cut moving rotations
STROKE_SAMPLES = 512


def _stroke_witness(loop: Loop, rotation: Equation, sets, limits) -> dict[str, float]:
    """A configuration of a §9.1 loop (moving rotations, sharing no joint) whose
    prismatic values are within their limits: indicatrix solutions drawn at random
    (``sampling``), completed by the linear system, the first within the limits.
    Raises UnsupportedMechanism when none is found: none may exist, but this
    version cannot prove it."""
    found = sampled_solutions(rotation, sets, STROKE_SAMPLES)
    for values in found:
        slid = prismatic_complete(loop, values)
        if slid is not None and _within(slid, limits):
            return {**values, **slid}
    raise UnsupportedMechanism(
        f"loop '{loop.name}' (line {loop.line}): the limits of "
        f"{', '.join(_binding_strokes(loop, limits))} may cut its moving rotations, and no "
        f"configuration within them was found among {len(found)} indicatrix solutions drawn "
        "at random; this version cannot prove that none exists")


def _why_fix_fails(mechanism: Mechanism, fix: Mapping[str, float], equations, unfixed,
                   precision: float) -> tuple[str, ArcSet | None]:
    """The first fixed joint whose value alone is impossible, with its unfixed set; or
    one whose value is in its set (an isolated value of a rigid cycle, known only to
    rounding: no configuration closes at a value given to a few digits)."""
    domains = {**unfixed, **{j.name: j.limits for j in mechanism.joints}}
    free = graph.propagate(equations, domains, precision)
    if free is not None and not graph.is_acyclic(equations):  # the set, not a first enclosure
        free = cycles.refine(equations, free, precision, own_limits=domains)
    for name, value in fix.items():
        alone = {**domains, name: domains[name] & type(domains[name]).point(value)}
        if graph.propagate(equations, alone, precision) is None:
            return name, free[name] if free is not None else type(domains[name]).empty()
    for name, value in fix.items():  # at an isolated value known to rounding only
        if free is not None and free[name].contains(value, graph.ISOLATED):
            return name, free[name]
    return "", None


def _mobility(mechanism: Mechanism, values: Mapping[str, float], sets, fix) -> int:
    """Free joints minus the rank of the loop-closure Jacobian at the witness.

    A mechanism whose every free joint has isolated values has mobility 0.
    """
    free = [q for q in values if q not in fix]
    if not free or all(sets[q].is_finite_points() for q in free):
        return 0
    return max(len(free) - closure_rank(mechanism, values, free), 0)
