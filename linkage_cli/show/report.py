"""Solutions -> rich renderables and JSON-ready dicts.  No maths, no I/O."""

from __future__ import annotations

import math
from collections.abc import Sequence

from rich.console import Group
from rich.table import Table
from rich.text import Text

from ..geometry.arcs import TAU, ArcSet, IntervalSet
from ..mechanism.model import Joint
from ..solving.solution import JointResult, Solution


def to_units(value: float, joint: Joint, units: str) -> float:
    return math.degrees(value) if joint.revolute and units == "deg" else value


def format_value(value: float, joint: Joint, units: str) -> str:
    """A quantity (a value as it is, or a width) in the table's units."""
    if joint.revolute:
        if units == "deg":
            return f"{math.degrees(value):.4g}°"
        return f"{value:.5g}"
    return f"{value:.5g}"


def shown_angle(value: float, joint: Joint) -> float:
    """A revolute joint's angle as its ``display`` shows it: [0, 2*pi) ("positive") or
    (-pi, pi] ("signed"); a slider's value as it is."""
    if not joint.revolute:
        return value
    if joint.display == "signed":
        return math.remainder(value, TAU)
    wrapped = value % TAU
    return 0.0 if wrapped == TAU else wrapped


def format_angle(value: float, joint: Joint, units: str) -> str:
    """A joint's value (a position, not a width) as its ``display`` shows it."""
    return format_value(shown_angle(value, joint), joint, units)


#: an arc of an enclosure (``exact`` false) narrower than this is shown as one value:
#: isolated values found by splitting come out about 1e-8 wide
ENCLOSED_POINT = 1e-6


def format_set(s: ArcSet | IntervalSet, joint: Joint, units: str, point: float = 1e-9) -> str:
    """A set as people read it: ``[300°, 60°] ∪ {90°}``; arcs read counter-clockwise.
    An arc narrower than ``point`` is shown as its middle value."""
    if s.is_empty():
        return "∅"
    if s.is_full():
        return "full circle" if joint.revolute else "(-∞, ∞)"
    parts = []
    for lo, hi in s:
        if hi - lo <= point:
            parts.append("{" + format_angle(0.5 * (lo + hi), joint, units) + "}")
        else:
            start, stop = shown_arc(lo, hi, joint)
            parts.append(f"[{format_value(start, joint, units)}, {format_value(stop, joint, units)}]")
    return " ∪ ".join(parts)


def shown_arc(lo: float, hi: float, joint: Joint) -> tuple[float, float]:
    """An arc's ends as its joint's ``display`` shows them, read counter-clockwise: the
    start in the display's range, the end where the arc stops (``[300°, 60°]`` positive,
    ``[-60°, 60°]`` signed; an end at the top of the range stays there: ``[300°, 360°]``)."""
    if not joint.revolute:
        return lo, hi
    start = shown_angle(lo, joint)
    stop = start + (hi - lo)
    top = math.pi if joint.display == "signed" else TAU
    return start, (stop - TAU if stop > top else stop)


def kind(result: JointResult) -> str:
    s = result.feasible
    if s.is_empty():
        return "unreachable"
    if s.is_finite_points() or (not result.exact and all(
            hi - lo <= ENCLOSED_POINT for lo, hi in s)):
        return "isolated values"
    if result.joint.revolute:
        return "full rotation" if s.is_full() else "partial rotation"
    return "slider"


def span(result: JointResult, units: str) -> str:
    """How far the joint moves: each arc's width, ``a + b`` for several (the mechanism
    cannot move from one arc to another: ``SEPARATE_ARCS``); 0 for isolated values."""
    if kind(result) == "isolated values":
        return format_value(0.0, result.joint, units)
    widths = [hi - lo for lo, hi in result.feasible]
    if any(math.isinf(w) for w in widths):
        return "∞"
    return " + ".join(format_value(w, result.joint, units) for w in widths) or format_value(
        0.0, result.joint, units)


#: said once under a table where some set has several arcs
SEPARATE_ARCS = ("a set of several arcs: the joint cannot move from one arc to another (the "
                 "values between them are unreachable); each arc's span is given")


def solution_table(solution: Solution, units: str) -> Group:
    mech = solution.mechanism
    table = Table(title=Text(mech.name), title_style="bold")
    for header in ("joint", "type", "limits", "reachable set", "span", "kind", "witness"):
        table.add_column(header)
    for r in solution.joints:
        j = r.joint
        limits = "none" if not j.limited else format_set(j.limits, j, units)
        w = solution.witness
        wval = format_angle(w[j.name], j, units) if w and j.name in w else "-"
        if j.name in solution.fixed:
            wval += " (fixed)"
        reachable = format_set(r.feasible, j, units,
                               1e-9 if r.exact or r.tested else ENCLOSED_POINT)
        table.add_row(Text(j.name), j.type, Text(limits), Text(reachable),
                      span(r, units), kind(r), Text(wval))
    lines = [table]
    if units == "rad" and any(r.joint.revolute for r in solution.joints):
        lines.append(Text("angles in radians" + (" (slider values in the file's length unit)"
                                                 if any(not r.joint.revolute for r in solution.joints)
                                                 else "")))
    if solution.assembles and any(len(r.feasible) > 1 and kind(r) != "isolated values"
                                  for r in solution.joints):
        lines.append(Text(SEPARATE_ARCS))
    if solution.assembles:
        lines.append(Text(f"assembles: yes    mobility: {solution.mobility}    "
                          f"witness residual: {solution.residual:.1e}"))
        lines += [Text(note) for note in mech.notes]
    elif solution.undecided:
        lines.append(Text(f"assembles: undecided ({solution.undecided}); the sets are outer "
                          "enclosures: nothing outside them assembles", style="bold yellow"))
        if solution.blocked_by is not None:
            lines.append(Text(blocked_message(solution, units)))
    else:
        lines.append(Text("assembles: no", style="bold red"))
        if solution.blocked_by is not None:
            lines.append(Text(blocked_message(solution, units)))
    if solution.assembles:  # after "assembles: no" a four-bar's type says nothing more
        lines += [Text(four_bar_line(fb, solution, units)) for fb in solution.four_bars]
    if solution.isolated:
        rigid = solution.mobility == 0 and all(r.feasible.is_finite_points()
                                               for r in solution.joints)
        lines.append(Text(f"{len(solution.isolated)} assembly mode(s), each a closing "
                          "configuration (rigid: mobility 0):" if rigid else
                          f"{len(solution.isolated)} isolated configuration(s) (rigid: mobility 0) "
                          "besides the family the sets describe:"))
        for config in solution.isolated:
            lines.append(Text("  " + ", ".join(
                f"{q} = {format_angle(v, mech.joint(q), units)}" for q, v in config.items())))
    if solution.assembles and solution.cyclic:
        lines.append(Text("sets are enclosures (the loops share joints in a cycle): nothing "
                          "reachable is left out, but their interiors are not verified (an "
                          "enclosure may hide holes); isolated values shown as {v}"))
        lines.append(Text(tightness_line(solution, units)))
    elif solution.assembles and solution.fix_widened_by:
        lines.append(Text(
            f"not exact: the fixed value is at a flat configuration, where the closed forms "
            f"are known to rounding only; solved with it widened by {solution.fix_widened_by:g} "
            "(radians, or a slider's unit): the other sets hold every configuration within that"))
    elif solution.assembles and solution.enclosed:
        vague = ", ".join(r.joint.name for r in solution.joints if not r.exact)
        lines.append(Text(f"not exact: {vague}: {solution.enclosed}. Those sets are outer "
                          "enclosures: nothing reachable is left out", style="yellow"))
        if solution.reached:
            lines.append(Text(tightness_line(solution, units)))
    elif solution.assembles and solution.merged:
        lines.append(Text(merged_line(solution, units), style="yellow"))
    elif solution.assembles and solution.tested:
        vague = ", ".join(r.joint.name for r in solution.joints if r.tested)
        lines.append(Text(f"not proved: {vague}: their sets come from {solution.tested}. The "
                          "witness is verified; the sets are tested, not proved", style="yellow"))
    elif solution.assembles and not all(r.exact for r in solution.joints):
        vague = ", ".join(r.joint.name for r in solution.joints if not r.exact)
        lines.append(Text(f"not exact: {vague} (a spatial loop solved through its spherical "
                          "indicatrix: a prismatic joint's range is not computed when the rotations "
                          "move; revolute sets are exact only when three prismatic directions are "
                          "fixed relative to each other and span space)"))
    lines.append(Text(f"solved in {solution.seconds * 1000:.1f} ms", style="dim"))
    return Group(*lines)


def merged_line(solution: Solution, units: str) -> str:
    """Why a chain's sets are enclosures: the joints whose sets fragmented, and how many
    gaps were bridged in each."""
    from ..solving.graph import CHAIN_MAX_ARCS

    named = [(r.joint, solution.merged[r.joint.name]) for r in solution.joints
             if r.joint.name in solution.merged]
    which = ", ".join(f"{j.name} ({n} gaps)" for j, n in named) or "angles the solver introduced"
    return (f"not exact: the sets fragment (each loop of the chain splits them), so gaps "
            f"narrower than the precision ({solution.precision:g} rad) and the narrowest beyond "
            f"{CHAIN_MAX_ARCS} arcs were bridged: {which}. Every set is an outer enclosure: "
            "nothing reachable is left out, but a bridged gap is unreachable")


#: an enclosure's end this close to a verified value is reported as tight
TIGHT = 1e-6


def tightness(enclosure: ArcSet | IntervalSet, reached: Sequence[tuple[float, float] | None]
              ) -> float | None:
    """The largest distance from an end of an arc of the enclosure to the reached value
    nearest it in that arc; None when some arc holds no reached value (or a slider's
    enclosure is unbounded)."""
    worst = 0.0
    for (lo, hi), ends in zip(enclosure, reached):
        if ends is None or math.isinf(lo) or math.isinf(hi):
            return None
        worst = max(worst, ends[0] - lo, hi - ends[1])
    return worst


def tight_to(solution: Solution, name: str, s: ArcSet | IntervalSet) -> float | None:
    """How far the ends of an enclosure may be from the truth (``tightness``)."""
    ends = solution.reached.get(name)
    return None if ends is None else tightness(s, ends)


def tightness_line(solution: Solution, units: str) -> str:
    """``ends may reach past the truth by up to: t6 0.0876 rad, ... (every other end is
    within 1e-06 of a value verified configurations reach)``."""
    named = [(r.joint.name, r.joint, r.feasible) for r in solution.joints
             if not r.feasible.is_full()]  # the table's rows; a full circle has no ends
    loose, unknown = [], []
    for name, joint, s in named:
        t = tight_to(solution, name, s)
        if t is None:
            unknown.append(name)
        elif t > TIGHT:
            shown = (f"{math.degrees(t):.3g}°" if units == "deg" else f"{t:.3g} rad") \
                if joint.revolute else f"{t:.3g}"
            loose.append((t, f"{name} {shown}"))
    parts = []
    if loose:
        parts.append("may reach past the truth by up to: " + ", ".join(
            text for _, text in sorted(loose, key=lambda item: -item[0])))
    if unknown:
        parts.append("an arc holds no verified value: " + ", ".join(unknown))
    within = f"end is within {TIGHT:g} of a value verified configurations reach"
    return "ends " + "; ".join(parts) + f" (every other {within})" if parts else f"every {within}"


def full_turns(solution: Solution, joints) -> list[str]:
    """The given joints whose reachable set is the full circle."""
    sets = {r.joint.name: r.feasible for r in solution.joints}
    return [q for q in joints if solution.assembles and sets[q].is_full()]


def four_bar_line(fb, solution: Solution, units: str = "deg") -> str:
    """``four-bar 'loop': crank-rocker by its lengths (s + l = 6 < p + q = 7.5, ground d-a);
    with the limits, the joints that turn fully: a, b``; a spherical four-bar's by its
    arcs (``spherical four-bar 'loop': crank-rocker by its arcs (20°, 60°, 45°, 70°;
    ground d-a); ...``)."""
    turning = full_turns(solution, fb.joints)
    ground = f"ground {fb.joints[3]}-{fb.joints[0]}"
    if fb.spherical:
        arcs = ", ".join(f"{math.degrees(a):.4g}°" if units == "deg" else f"{a:.5g}"
                         for a in fb.lengths)
        by = f"spherical four-bar '{fb.loop}': {fb.kind} by its arcs ({arcs}; {ground})"
    else:
        sl, pq = fb.grashof_sums
        relation = "=" if fb.kind == "change point" else ("<" if sl < pq else ">")
        by = (f"four-bar '{fb.loop}': {fb.kind} by its lengths (s + l = {sl:.5g} {relation} "
              f"p + q = {pq:.5g}, {ground})")
    return (f"{by}; with the limits, the joints that turn fully: "
            f"{', '.join(turning) if turning else 'none'}")


def blocked_message(solution: Solution, units: str) -> str:
    assert solution.blocked_by is not None
    name, free = solution.blocked_by
    mech = solution.mechanism
    if not name:
        return TOGETHER
    joint = mech.joint(name)
    value = format_angle(solution.fixed[name], joint, units)
    point = ENCLOSED_POINT if solution.cyclic else 1e-9
    shown = format_set(free, joint, units, point)
    at = solution.fixed[name]
    if joint.revolute and any(ArcSet.closed(lo, hi).contains(at, 1e-6) and hi - lo <= ENCLOSED_POINT
                              for lo, hi in free):
        return (f"{name} cannot be fixed at {value}, though its feasible set {shown} holds it: "
                "the mechanism is rigid there and closes only at the isolated value itself, "
                "known only to about 1e-7 rad (solve without --fix for its configurations)")
    if free.contains(at):
        return TOGETHER
    if solution.merged:  # the chain's sets fragment: the set shown is an enclosure
        return (f"{name} cannot be fixed at {value}: its feasible set lies within {shown} "
                "(an enclosure: the chain's sets fragment, and their narrowest gaps were bridged)")
    return f"{name} cannot be fixed at {value}: its feasible set is {shown}"


#: why fixed values that are each possible alone cannot be taken together
TOGETHER = "the fixed values cannot be taken together: no configuration closes with all of them"


def pieces(s: ArcSet | IntervalSet) -> list[list[float | None]]:
    """A set as JSON: [[lo, hi], ...] in radians (None for an unbounded end)."""
    out = []
    for lo, hi in s:
        out.append([None if math.isinf(lo) else lo, None if math.isinf(hi) else hi])
    return out


def _reached_fields(solution: Solution, name: str, s: ArcSet | IntervalSet) -> dict:
    """``reached`` (per arc of an enclosure, its lowest and highest verified values, or
    null) and ``tight_to`` (``tightness``), for the sets of a cyclic solve."""
    ends = solution.reached.get(name)
    if ends is None:
        return {}
    return {"reached": [list(e) if e is not None else None for e in ends],
            "tight_to": tightness(s, ends)}


def solution_json(solution: Solution) -> dict:
    """The contract's ``solve --json`` document (radians)."""
    joints = []
    for r in solution.joints:
        j = r.joint
        joints.append({
            "name": j.name,
            "type": j.type,
            "limits": pieces(j.limits),
            "feasible": pieces(r.feasible) if solution.assembles or solution.undecided else [],
            "full": bool(solution.assembles and r.feasible.is_full()),
            "exact": r.exact,
            "proved": not r.tested,
            **({"merged": solution.merged[j.name]} if j.name in solution.merged else {}),
            **_reached_fields(solution, j.name, r.feasible),
        })
    return {
        "name": solution.mechanism.name,
        "file": solution.mechanism.file,
        "assembles": None if solution.undecided else solution.assembles,
        **({"undecided": solution.undecided} if solution.undecided else {}),
        **({"tested": solution.tested} if solution.tested else {}),
        "mobility": solution.mobility,
        "joints": joints,
        "auxiliary": [{"name": a,
                       "feasible": pieces(s) if solution.assembles or solution.undecided else [],
                       "full": bool(solution.assembles and s.is_full()),
                       "exact": all(r.exact for r in solution.joints),
                       **_reached_fields(solution, a, s)}
                      for a, s in solution.auxiliary],
        "isolated_configurations": [dict(c) for c in solution.isolated],
        **({"notes": list(solution.mechanism.notes)} if solution.mechanism.notes else {}),
        "four_bars": [{"loop": fb.loop, "type": fb.kind, "ground": [fb.joints[3], fb.joints[0]],
                       "lengths": list(fb.lengths), "spherical": fb.spherical,
                       "full_turns": full_turns(solution, fb.joints)}
                      for fb in solution.four_bars],
        "witness": solution.witness,
        "residual": solution.residual,
        "precision": solution.precision,
        "seconds": solution.seconds,
    }


def check_table(results) -> Table:
    """Summary of ``linkage check``: a row per file."""
    table = Table(title="linkage check", title_style="bold")
    for header in ("file", "result", "passed", "failed", "time"):
        table.add_column(header)
    for r in results:
        passed = sum(a.passed for a in r.assertions)
        failed = len(r.assertions) - passed + int(bool(r.error))
        verdict = Text("passed", style="green") if r.passed else Text("FAILED", style="bold red")
        table.add_row(Text(r.file), verdict, str(passed), str(failed), f"{r.seconds * 1000:.0f} ms")
    return table


def check_failures(results) -> list[Text]:
    """One block per failing file: its error, or each failed assertion with its line."""
    blocks = []
    for r in results:
        if r.passed:
            continue
        lines = [Text(r.file, style="bold")]
        if r.error:
            lines.append(Text(f"  {r.reason}"))
        for a in r.assertions:
            if not a.passed:
                lines.append(Text(f"  line {a.line}: {a.name}"))
                lines.append(Text(f"    expected: {a.expected}"))
                lines.append(Text(f"    measured: {a.measured}"))
        blocks.append(Text("\n").join(lines))
    return blocks


def undecided_json(file: str, mechanism, message: str) -> dict:
    """``solve --json`` of a solve the work budget stopped: no answer, each joint's set
    its limits (nothing outside them assembles), not exact (no joints when the budget
    ran out before the file was read)."""
    joints = mechanism.joints if mechanism is not None else ()
    return {
        "name": mechanism.name if mechanism is not None else None,
        "file": mechanism.file if mechanism is not None else file,
        "assembles": None,
        "undecided": message,
        "mobility": None,
        "joints": [{"name": j.name, "type": j.type, "limits": pieces(j.limits),
                    "feasible": pieces(j.limits), "full": False, "exact": False,
                    "proved": True}
                   for j in joints],
        "auxiliary": [],
        "isolated_configurations": [],
        "four_bars": [],
        "witness": None,
        "residual": None,
        "precision": None,
        "seconds": None,
    }
