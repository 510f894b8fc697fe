"""Which figures a mechanism has, and writing them (imports matplotlib)."""

from __future__ import annotations

import math
from pathlib import Path

from ..geometry.arcs import ArcSet
from ..mechanism.errors import UnsupportedMechanism, UsageError
from ..mechanism.model import Mechanism
from ..mechanism.reduction import loop_equation, mechanism_equations
from ..mechanism.spec import suggest
from ..solving import graph
from ..solving.limits import arc_limited
from ..solving.propagation import project
from ..solving.solver import MOST_STRATA, solve
from .mappings import cycle_cut, equation_mapping, succ_mapping
from .plots import plot_map, plot_succ


def _limits(mechanism: Mechanism, auxiliary=()) -> dict[str, ArcSet]:
    """Joint limits, and the full circle for the solver's auxiliary angles."""
    return {**{j.name: j.limits for j in mechanism.joints}, **{a: ArcSet.full() for a in auxiliary}}


def _equations(mechanism: Mechanism):
    """The mechanism's rotation equations (``reduction``), or UnsupportedMechanism
    saying why a loop solved whole has none to plot."""
    from ..solving.general_loop import general_loop
    from ..solving.slider_loop import slider_loop

    loop = general_loop(mechanism) or slider_loop(mechanism)
    if loop is not None:
        raise UnsupportedMechanism(
            f"{mechanism.file}: loop '{loop.name}' (line {loop.line}) is solved whole, as an "
            "inverse-kinematics problem of its joints: it has no rotation equations, "
            "so there is no Succ plot or M map of it")
    return mechanism_equations(mechanism)


def succ_plot(mechanism: Mechanism, path: Path, variable: str | None = None, samples: int = 720,
              solution=None) -> tuple[str, Path]:
    """Write the Succ plot of the mechanism's loop of rotation equations; (cut variable, path).

    ``variable`` may be a shared joint or an auxiliary angle of a triangulated loop."""
    reduced = _equations(mechanism)
    equations = list(reduced.equations)
    cut = cycle_cut(equations)
    if cut is None:
        raise UnsupportedMechanism(
            f"{mechanism.file}: no loop of rotation equations to plot: its {len(equations)} "
            f"loop(s) share no joints in a cycle (use plot-map for one loop's mapping)")
    x = variable or cut
    if x not in graph.shared_variables(equations):
        shared = ", ".join(sorted(graph.shared_variables(equations)))
        raise UnsupportedMechanism(
            f"{mechanism.file}: --var {x} is not a joint shared by the loops (shared: {shared})")
    limits = _limits(mechanism, reduced.auxiliary)
    for loop, (lo, hi) in zip(mechanism.loops, reduced.loops):
        most = max((arc_limited(eq, limits) for eq in equations[lo:hi]), default=0)
        if most > MOST_STRATA:
            raise UnsupportedMechanism(
                f"{mechanism.file}: loop '{loop.name}' (line {loop.line}) has {most} limited "
                f"joints: each of the {samples} values of {x} would take a propagation over "
                f"2^{most} combinations of limits met; `linkage solve` gives every joint's set")
    solution = solution or solve(mechanism)
    sets = {**{r.joint.name: r.feasible for r in solution.joints}, **dict(solution.auxiliary)}
    sampled = succ_mapping(equations, limits, x, samples)
    fixed = sets[x]
    return x, plot_succ(mechanism.name, mechanism.units, sampled, fixed, path)


def map_plot(mechanism: Mechanism, a: str, b: str, path: Path, samples: int = 360,
             solution=None) -> Path:
    """Write M_ab of the first loop holding both joints (``solution``: the mechanism's,
    when the caller has it; else it is solved here)."""
    names = [j.name for j in mechanism.joints]
    for option, q in (("--from", a), ("--to", b)):
        if q not in names:
            hint = suggest(q, names)
            raise UsageError(f"{option}: no joint {q!r} in {mechanism.file}"
                             + (f": {hint}" if hint else ""))
    loop = next((lp for lp in mechanism.loops if a in lp.joints and b in lp.joints), None)
    if loop is None or a == b:
        raise UnsupportedMechanism(
            f"{mechanism.file}: no loop holds both {a} and {b} (plot-map needs two joints of one loop; "
            f"loops: " + "; ".join(f"{lp.name}: {', '.join(lp.joints)}" for lp in mechanism.loops) + ")")
    _equations(mechanism)
    eq = loop_equation(loop)
    limits = {q: lim for q, lim in _limits(mechanism).items() if q in eq.variables}
    others = arc_limited(eq, {**limits, a: ArcSet.full()})
    if others > MOST_STRATA:
        raise UnsupportedMechanism(
            f"{mechanism.file}: loop '{loop.name}' (line {loop.line}) has {others} limited joints "
            f"besides {a}: its map under every limit would take, at each of the {samples} "
            f"values of {a}, an exact projection over 2^{others} combinations of limits met; "
            "`linkage solve` gives every joint's set")
    solution = solution or solve(mechanism)  # the bars: the sets solve prints, every limit
    sets = {r.joint.name: r.feasible for r in solution.joints}
    s_a, s_b = sets[a], sets[b]
    span_a, span_b = (None if mechanism.joint(q).revolute else _slider_span(mechanism, q, sets[q])
                      for q in (a, b))
    sampled = equation_mapping(eq, limits, a, b, samples, span_a)
    limited = not limits[a].is_full()
    image = project(eq, {a: limits[a]}, b) if limited else None
    return plot_map(f"{mechanism.name} (loop {loop.name})", mechanism.units, sampled, s_a, s_b,
                    limits[a], image, path, span_a, span_b)


def _slider_span(mechanism: Mechanism, q: str, reachable) -> tuple[float, float]:
    """A slider's axis: its reachable interval (else its limits, else the mechanism's
    size either side of 0) with a tenth of its width either side."""
    for s in (reachable, mechanism.joint(q).limits):
        if not s.is_empty():
            lo, hi = s.intervals[0][0], s.intervals[-1][1]
            if math.isfinite(lo) and math.isfinite(hi):
                pad = 0.1 * max(hi - lo, mechanism.length_scale * 0.1)
                return lo - pad, hi + pad
    size = mechanism.length_scale
    return -size, size


def all_plots(mechanism: Mechanism, solution, folder: str) -> tuple[list[Path], list[str]]:
    """``solve --plots``: the Succ plot of the loop of equations (when there is one)
    and M from the first to the second joint of every loop sharing no joint; (paths
    written, why a plot that does not apply was skipped)."""
    out_dir = Path(folder)
    stem = Path(mechanism.file).stem
    try:
        equations = list(_equations(mechanism).equations)
    except UnsupportedMechanism as exc:
        return [], [f"no Succ plot or M maps: {exc}"]
    written = []
    cut = cycle_cut(equations)
    if cut is not None:
        written.append(succ_plot(mechanism, out_dir / f"{stem}-succ-{cut}.png", cut,
                                 solution=solution)[1])
    shared = graph.shared_variables(equations)
    skipped = []
    for loop in mechanism.loops:
        joints = loop.joints
        if len(joints) >= 2 and not shared & set(joints):
            a, b = joints[0], joints[1]
            try:
                written.append(map_plot(mechanism, a, b, out_dir / f"{stem}-map-{a}-{b}.png",
                                        solution=solution))
            except UnsupportedMechanism as exc:
                skipped.append(f"no M map of loop '{loop.name}': {exc}")
    return written, skipped
