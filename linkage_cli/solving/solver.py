"""Whole-mechanism solve: model -> rotation equations -> exact sets, witness, mobility.

The cycle machinery (``cycles``, ``rigid_cut``, ``cycle_sets``, ``reach``) is imported
where a cycle of equations is met: a mechanism without one never loads it (about 15 ms
of a single loop's start-up, ``benchmarks/bench_startup.py``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from ..geometry.arcs import TAU, ArcSet, IntervalSet
from ..geometry.equation import Equation
from ..geometry.grashof import four_bar
from ..mechanism.closure import (
    WITNESS_RESIDUAL,
    closure_rank,
    residuals,
)
from ..mechanism.errors import UnsupportedMechanism
from ..mechanism.model import Loop, Mechanism
from ..mechanism.prismatic import complete as prismatic_complete
from ..mechanism.prismatic import prismatic_joints, stroke_bounds
from ..mechanism.reduction import is_planar, mechanism_equations
from . import budget, graph
from .limits import arc_limited
from .solution import JointResult, Solution
from .strokes import binding_strokes, prismatic_values, stroke_witness, within_limits, within_strokes

if TYPE_CHECKING:
    from .cycle_sets import BesideUnion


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
    if any(not loop.spherical and not is_planar(loop) for loop in mechanism.loops):
        from . import whole_loop
        from .general_loop import general_loop
        from .slider_loop import slider_loop

        loop = general_loop(mechanism)
        if loop is not None:
            return replace(whole_loop.solve_whole(mechanism, loop, fix, precision),
                           seconds=time.perf_counter() - start)
        loop = slider_loop(mechanism)
        if loop is not None:
            return replace(whole_loop.solve_slider(mechanism, loop, fix, precision),
                           seconds=time.perf_counter() - start)
    problem = _reduce(mechanism, fix, precision, fix_width)
    found = _propagate_and_cut(problem)
    values, res, undecided = _witness(problem, found)
    blocked_by, merged = None, {}
    if values is None and fix:
        blocked_by = _why_fix_fails(mechanism, fix, problem.equations, problem.domains,
                                    precision, merged)
    if undecided:
        sets = found.sets
        results = tuple(JointResult(j, sets[j.name], False) for j in mechanism.joints)
        return Solution(mechanism, False, None, results, None, None, precision,
                        time.perf_counter() - start, fix, blocked_by,
                        auxiliary=tuple((a, sets[a]) for a in problem.reduced.auxiliary),
                        cyclic=not found.exact and not found.merged, undecided=undecided)
    solution = _report(problem, found, values, res)
    if merged:  # the blocking joint's set shown is an enclosure
        solution = replace(solution, merged=merged)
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
    cuts, cut, steps = [], None, None
    if not acyclic:
        from . import cycles, rigid_cut
        cuts = cycles.cut_variables(equations)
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
    beside: BesideUnion | None
    trace: list[dict[str, ArcSet]]  # domains at cut values that close (``cycles.refine``)
    blocks: list  # the union's blocks of the cut, with their propagated domains
    cut_loops: set  # §9.1 loops whose stroke limits cut moving rotations
    merged: dict[str, int]  # a chain's fragmented sets: gaps bridged per variable
    bracket: object | None = None  # many_limits.Bracket: one equation's sets, bracketed
    coarse: bool = False  # a rigid cut with too many branches: the propagation's enclosures


def _propagate_and_cut(problem: _Problem) -> _Found:
    """Propagate to a fixed point; on a cycle, cut and branch (exact over a rigid cut,
    certified) or refine (an enclosure); then the stroke limits of §9.1 loops.

    A cycle's fixed point is approached linearly; ``refine`` makes the sets tight.
    Where the cut leaves the equations rigid, the private variables' projections wait
    (``refine_rigid``: refine takes their own limits, and they only cut its result)."""
    mechanism, equations, domains = problem.mechanism, problem.equations, problem.domains
    precision, cut, steps = problem.precision, problem.cut, problem.steps
    bracketed = _bracketed(problem)
    if bracketed is not None:
        return bracketed
    budget.stage(_propagating(mechanism, domains))
    merged: dict[str, int] = {}
    sets = graph.propagate(equations, domains,
                           precision if problem.acyclic else graph.CYCLE_PROGRESS,
                           only=graph.shared_variables(equations) if steps is not None else None,
                           merged=merged if problem.acyclic else None)
    trace: list[dict[str, ArcSet]] = []
    blocks: list = []
    beside = certified = None
    if sets is not None and steps is not None and _too_many_branches(steps):
        return _coarse(problem, sets)
    if sets is not None and not problem.acyclic:
        from . import cycle_sets, cycles
        budget.stage(f"scanning the cut {problem.cuts[0] if problem.cuts else ''} of the "
                     "cycle of equations")
    if sets is not None and steps is not None:
        sets, beside, certified = cycle_sets.refine_rigid(mechanism, equations, sets, domains, cut, steps,
                                                precision, trace, blocks,
                                                set(problem.fix) <= {cut})
    elif sets is not None and not problem.acyclic:
        sets = cycles.refine(equations, sets, precision, own_limits=domains, trace=trace,
                             blocks=blocks)
    stroked, cut_loops = within_strokes(mechanism, problem.reduced, sets, domains)
    if stroked is not sets:  # what was found beside the union was sought in other sets
        sets, beside = stroked, None
    if sets is not None:
        domains.update({q: sets[q] for loop, _ in problem.reduced.indicatrix_loops
                        if binding_strokes(loop, domains) for q in loop.joints})
    return _Found(sets, (problem.acyclic and not merged) or certified is not None, certified,
                  beside, trace, blocks, cut_loops, merged)


def _too_many_branches(steps) -> bool:
    from . import many_branches

    return many_branches.too_many(steps)


def _coarse(problem: _Problem, shared) -> _Found:
    """A rigid cut with too many branches (``many_branches``): the shared variables'
    propagation and the private ones' projections under it, outer enclosures."""
    private = graph.private_projections(problem.equations, shared)
    if private is None:  # proved: no solution within the domains
        return _Found(None, True, None, None, [], [], set(), {})
    return _Found({**shared, **private}, False, None, None, [], [], set(), {}, coarse=True)


#: from this many limits on (arcs, ``limits.arc_limited``), the projections of a single
#: equation are bracketed first (``many_limits``, imported only then): proved there, they
#: cost a fraction of the strata (10 limits: 0.06 s instead of 0.6 s)
BRACKET_FROM = 8
#: past this many limits the strata are not enumerated at all: an unproved bracket is
#: answered as outer enclosures (12 limits took 6 s and 330 MB, 14 over 30 s and 1.5 GB)
MOST_STRATA = 10


def _bracketed(problem: _Problem) -> _Found | None:
    """One equation with many limits (``many_limits``): its sets bracketed, used when
    every one is proved, or when there are too many limits for the strata (the
    unproved sets are then outer enclosures); None: the strata decide."""
    reduced, domains, equations = problem.reduced, problem.domains, problem.equations
    if reduced.indicatrix_loops or reduced.auxiliary:
        return None
    found = _bracket_of(equations, domains)
    if found is None:
        return None
    every = len(found.proved) == len(equations[0].variables)
    if not every and arc_limited(equations[0], domains) <= MOST_STRATA:
        return None
    if not found.configurations:  # proved: no solution within the limits
        return _Found(None, True, None, None, [], [], set(), {})
    return _Found({**domains, **found.outer}, every, None, None, [], [], set(), {}, found)


def _bracket_of(equations, domains):
    """``many_limits.bracket`` of a single equation with BRACKET_FROM limits or more that
    can be bracketed (the module imported only then); else None."""
    if len(equations) != 1 or arc_limited(equations[0], domains) < BRACKET_FROM:
        return None
    from . import many_limits

    return many_limits.bracket(equations[0], domains) if many_limits.applies(
        equations[0]) else None


def _witness(problem: _Problem, found: _Found) -> tuple[dict[str, float] | None, float, str]:
    """Witness: a closing configuration inside the sets, completed with the sliders of
    §9.1 loops, accepted only when its loops close to WITNESS_RESIDUAL; (values, their
    residual, why it is undecided or "")."""
    mechanism, equations, domains = problem.mechanism, problem.equations, problem.domains
    sets, reduced = found.sets, problem.reduced
    budget.stage("searching a closing configuration")
    values = None
    if found.bracket is not None:
        values = dict(found.bracket.configurations[0])
    elif found.coarse:
        from . import many_branches

        values = many_branches.configuration(problem.steps, problem.cut, sets[problem.cut],
                                             domains)
    elif sets is not None and problem.acyclic:
        values = graph.tree_witness(equations, sets, domains)
    if values is None and sets is not None:
        from . import cycle_sets, cycles
        values = None if problem.steps is None else cycle_sets.rigid_witness(
            equations, problem.steps, problem.cut, sets, domains)
        if values is None and found.certified is not None:
            values = next(c for pairs in found.certified.ends.values() for pair in pairs
                          for c in pair)
        if values is None:
            values = cycles.mechanism_witness(equations, sets, problem.precision, limits=domains)
    for loop, spans in reduced.indicatrix_loops:  # §9.1: prismatic values by a linear system
        slid = prismatic_complete(loop, values) if values is not None else None
        if values is not None and slid is None and not spans:
            raise UnsupportedMechanism(
                f"loop '{loop.name}' (line {loop.line}): its prismatic directions do not span "
                "space at the indicatrix's configuration, so the paper's §9.1 does not apply")
        values = {**values, **slid} if slid is not None else None
        if values is not None and loop in found.cut_loops and not within_limits(values, domains):
            rotation = equations[reduced.loops[mechanism.loops.index(loop)][0]]
            values = {**values, **stroke_witness(loop, rotation, sets, domains)}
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
    proved = found.bracket.proved if found.bracket is not None else None
    results = tuple(JointResult(j, sets[j.name], (found.exact or (proved is not None
                                                                 and j.name in proved))
                                and j.name not in inexact)
                    for j in mechanism.joints)
    res = res if assembles else None
    mobility = _mobility(mechanism, values, sets, problem.fix) if assembles else None
    four_bars = tuple(fb for loop, (lo, hi) in zip(mechanism.loops, reduced.loops)
                      if hi - lo == 1 and (fb := four_bar(loop.name, equations[lo],
                                                          loop.spherical)) is not None)
    auxiliary = tuple((a, sets[a]) for a in reduced.auxiliary)
    if problem.acyclic or not assembles or found.coarse:
        isolated, reached, reached_at = (), {}, {}
    else:
        from . import cycle_sets, reach
        isolated = tuple(beside.isolated if beside is not None else cycle_sets.isolated_in(
            mechanism, equations, sets, cut, precision) if cut is not None else ())
    if found.bracket is not None and assembles and not found.exact:
        reached = _reached_inside(sets, found.bracket.inner)
    if certified is not None and assembles:
        reached_at = {q: list(pairs) for q, pairs in certified.ends.items()}
        reached = {q: [(lo + math.remainder(pair[0][q] - lo, TAU),
                        hi + math.remainder(pair[1][q] - hi, TAU))
                       for (lo, hi), pair in zip(sets[q].arcs, pairs)]
                   for q, pairs in reached_at.items()}
    elif assembles and not problem.acyclic and not found.coarse:
        budget.stage("verifying the ends of the enclosures")
        verified = [configuration, *isolated] if res < reach.RESIDUAL else list(isolated)
        reached, reached_at = cycle_sets.reached_ends(mechanism, equations, sets, domains,
                                                      found.trace, verified, cut, steps,
                                                      precision, beside)
    if any(None in ends for ends in reached.values()):
        if found.blocks:  # a single cut
            sets, reached, reached_at = cycle_sets.drop_unreached(
                equations, sets, cut, found.blocks, reached, reached_at, precision)
        sets, reached, reached_at = reach.join_slivers(sets, reached, reached_at)
        reached, reached_at = cycle_sets.witness_unreached(
            mechanism, equations, sets, domains, reached, reached_at, precision)
        results = tuple(JointResult(r.joint, sets[r.joint.name], r.exact) for r in results)
        auxiliary = tuple((a, sets[a]) for a, _ in auxiliary)
    enclosed = ""
    if found.bracket is not None and not found.exact:
        enclosed = (f"too many limited joints ({arc_limited(equations[0], domains)}) for the "
                    "exact strata of one loop; each set is bracketed between verified values "
                    "and relaxed limits")
    elif found.coarse:
        from .many_branches import branch_count

        enclosed = (f"fixing {cut} leaves the loops rigid in {branch_count(steps)} branches "
                    "(each triangle of the cut closes two ways), too many to follow one by "
                    "one; the sets are the propagation's enclosures")
    return Solution(mechanism, assembles, mobility, results, values, res, precision, 0.0,
                    problem.fix, None, four_bars, auxiliary, isolated,
                    not found.exact and not found.merged and not enclosed, reached,
                    reached_at, merged=found.merged if assembles else {},
                    enclosed=enclosed if assembles else "",
                    reachable={r.joint.name: found.bracket.inner[r.joint.name] for r in results
                               if not r.exact} if found.bracket is not None and assembles else {})


def _reached_inside(sets, inner) -> dict[str, list[tuple[float, float] | None]]:
    """Per variable, per arc of its set, the lowest and highest values of its inner set
    (proved reachable) in that arc, unwrapped into the arc; None where it holds none."""
    out = {}
    for q, pieces in inner.items():
        ends = []
        for lo, hi in sets[q].arcs:
            inside = [(a, b) for a, b in (pieces & ArcSet.closed(lo, hi)).arcs]
            if not inside:
                ends.append(None)
                continue
            values = [lo + ((v - lo) % TAU) for arc in inside for v in arc]
            ends.append((min(values), max(values)))
        out[q] = ends
    return out


def _propagating(mechanism: Mechanism, domains) -> str:
    """The propagation stage, named by the loop with the most limited joints: "propagating
    loop 'L' (line 7): 20 joints, 20 limited" (and how many loops, if several)."""
    def limited(loop: Loop) -> int:
        return sum(not domains[q].is_full() for q in loop.joints)

    loop = max(mechanism.loops, key=lambda lp: (limited(lp), len(lp.joints)))
    more = f" (of {len(mechanism.loops)} loops)" if len(mechanism.loops) > 1 else ""
    return (f"propagating loop '{loop.name}' (line {loop.line}){more}: {len(loop.joints)} "
            f"joints, {limited(loop)} limited")


def _why_fix_fails(mechanism: Mechanism, fix: Mapping[str, float], equations, unfixed,
                   precision: float, merged: dict[str, int]) -> tuple[str, ArcSet | None]:
    """The first fixed joint whose value alone is impossible, with its unfixed set; or
    one whose value is in its set (an isolated value of a rigid cycle, known only to
    rounding: no configuration closes at a value given to a few digits).  ``merged`` is
    filled where the unfixed sets fragment (a chain): the set given is then an enclosure."""
    domains = {**unfixed, **{j.name: j.limits for j in mechanism.joints}}
    free = _enclosed(equations, domains, precision, merged)
    if free is not None and not graph.is_acyclic(equations):  # the set, not a first enclosure
        from . import cycles
        free = cycles.refine(equations, free, precision, own_limits=domains)
    for name, value in fix.items():
        alone = {**domains, name: domains[name] & type(domains[name]).point(value)}
        if _enclosed(equations, alone, precision, {}) is None:
            return name, free[name] if free is not None else type(domains[name]).empty()
    for name, value in fix.items():  # at an isolated value known to rounding only
        if free is not None and free[name].contains(value, graph.ISOLATED):
            return name, free[name]
    return "", None


def _enclosed(equations, domains, precision: float, merged: dict[str, int]):
    """``graph.propagate``'s sets (None: proved empty), a chain's merged where they
    fragment (``merged``: filled as ``propagate`` does); for one equation with many
    limits, its bracket's outer sets instead (``many_limits``: the strata would not end)."""
    found = _bracket_of(equations, domains)
    if found is not None:
        return {**domains, **found.outer} if found.configurations else None
    acyclic = graph.is_acyclic(equations)
    return graph.propagate(equations, domains, precision, merged=merged if acyclic else None)


def _mobility(mechanism: Mechanism, values: Mapping[str, float], sets, fix) -> int:
    """Free joints minus the rank of the loop-closure Jacobian at the witness.

    A mechanism whose every free joint has isolated values has mobility 0.
    """
    free = [q for q in values if q not in fix]
    if not free or all(sets[q].is_finite_points() for q in free):
        return 0
    return max(len(free) - closure_rank(mechanism, values, free), 0)
