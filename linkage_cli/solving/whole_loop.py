"""A mechanism that is one spatial loop solved whole, not through rotation equations.

A loop of four to seven revolute joints that triangulation cannot reduce
(``general_loop``): a rigid 6R by its assembly modes; a loop that moves (a general 7R,
Bricard's 6R, the 4R and 5R that close) by its joints' sweeps (``mobile_loop``);
Bennett's 4R in closed form (``bennett``).  And five revolute joints with a slider
(``slider_loop``).  Each returns the ``Solution`` the solver reports; sets found by
sweeps or scans are tested, not proved, and finding nothing is undecided.
"""

from __future__ import annotations

from ..mechanism.closure import closure_rank, residuals
from ..mechanism.errors import UnsupportedMechanism
from ..mechanism.model import Loop, Mechanism
from . import budget, general_loop
from .solution import JointResult, Solution


def solve_whole(mechanism: Mechanism, loop: Loop, fix: dict[str, float],
                precision: float) -> Solution:
    """A spatial loop triangulation cannot reduce (``general_loop``).  Six revolute
    joints are solved whole, every closing configuration an isolated one (mobility 0),
    the sets exact unless the loop had to be deformed (then tested, not proved), unless
    the loop moves; a loop that moves (Bricard's 6R), a general 7R, and the 4R and 5R
    loops that close at all (overconstrained: Bennett's, Goldberg's) go to
    ``solve_mobile`` (Bennett's to ``solve_bennett``)."""
    from . import mobile_loop

    if len(loop.joints) == 4:
        from . import bennett

        relations = bennett.relations(loop)
        if relations is not None:
            return solve_bennett(mechanism, loop, relations, fix, precision)
    if len(loop.joints) != 6:
        return solve_mobile(mechanism, loop, fix, precision)
    budget.stage(f"solving loop '{loop.name}' (line {loop.line}) whole: six revolute joints")
    inside, deformed, moves = general_loop.rigid_values(mechanism, loop)
    if moves:
        return solve_mobile(mechanism, loop, fix, precision)
    kept = general_loop.admitted(mechanism, inside, fix)
    tested = mobile_loop.DEFORMED if deformed else ""
    if not kept and tested:
        return _not_found(mechanism, fix, precision, tested)
    sets = general_loop.joint_sets(mechanism, kept)
    results = tuple(JointResult(j, sets[j.name], not tested, bool(tested))
                    for j in mechanism.joints)
    witness = kept[0] if kept else None
    blocked = None
    if witness is None and fix:  # the unfixed sets, from the same configurations
        blocked = general_loop.blocked_by(fix, general_loop.joint_sets(mechanism, inside))
    return Solution(mechanism, witness is not None, 0 if witness else None, results, witness,
                    residuals(mechanism, witness)[0] if witness else None, precision, 0.0,
                    fix, blocked, isolated=tuple(kept), tested=tested)


def solve_mobile(mechanism: Mechanism, loop: Loop, fix: dict[str, float],
                 precision: float) -> Solution:
    """A loop of four to seven revolute joints with one degree of freedom
    (``mobile_loop``): every set under every limit (tested, not proved); with a joint
    fixed, the rigid loop left.  A loop found to move with more is refused."""
    limited = sum(1 for q in loop.joints if mechanism.joint(q).limited)
    budget.stage(f"sweeping the joints of loop '{loop.name}' (line {loop.line}): "
                 f"{len(loop.joints)} joints, {limited} limited")
    sets, configurations, tested = general_loop.mobile_sets(mechanism, loop, fix)
    if not configurations and tested:
        return _not_found(mechanism, fix, precision, tested)
    witness = configurations[0] if configurations else None
    mobility = None
    if witness is not None:
        mobility = _mobility_at(mechanism, witness, fix)
        if mobility > 1 and not fix:  # (fixed, a witness at a fold loses rank: no sign)
            raise UnsupportedMechanism(
                f"{mechanism.file}: loop '{loop.name}' (line {loop.line}) moves with "
                f"{mobility} degrees of freedom; a general loop is solved with one degree "
                "of freedom at most")
    results = tuple(JointResult(j, sets[j.name], not tested, bool(tested))
                    for j in mechanism.joints)
    return Solution(mechanism, witness is not None, mobility, results, witness,
                    residuals(mechanism, witness)[0] if witness else None, precision, 0.0,
                    fix, None, isolated=tuple(configurations) if fix else (), tested=tested)


def solve_bennett(mechanism: Mechanism, loop: Loop, relations, fix: dict[str, float],
                  precision: float) -> Solution:
    """A Bennett linkage (``bennett``): every set exact, in closed form."""
    from . import bennett

    sets = bennett.sets(mechanism, loop, relations, fix)
    first = loop.joints[0]
    witness = bennett.witness(mechanism, loop, relations, sets[first])
    results = tuple(JointResult(j, sets[j.name] if witness else type(j.limits).empty())
                    for j in mechanism.joints)
    mobility = blocked = None
    if witness is not None:
        mobility = _mobility_at(mechanism, witness, fix)
    elif fix:  # the unfixed sets say which fixed value is why
        blocked = general_loop.blocked_by(fix, bennett.sets(mechanism, loop, relations, {}))
    return Solution(mechanism, witness is not None, mobility, results, witness,
                    residuals(mechanism, witness)[0] if witness else None, precision, 0.0,
                    fix, blocked)


def solve_slider(mechanism: Mechanism, loop: Loop, fix: dict[str, float],
                 precision: float) -> Solution:
    """Five revolute joints and a slider in one spatial loop (``slider_loop``): rigid,
    its closing configurations found with the slider as the cut (tested, not proved)."""
    from . import slider_loop

    budget.stage(f"scanning the slider of loop '{loop.name}' (line {loop.line})")
    found = slider_loop.configurations(mechanism, loop)
    if any(closure_rank(mechanism, c) < 6 for c in found):
        raise UnsupportedMechanism(
            f"{mechanism.file}: loop '{loop.name}' (line {loop.line}) has five revolute "
            "joints and a slider and moves (its closure loses rank at a closing "
            "configuration); such a loop is solved when it is rigid only")
    kept = general_loop.admitted(mechanism, found, fix)
    tested = slider_loop.TESTED
    if not kept:
        return _not_found(mechanism, fix, precision, tested)
    sets = general_loop.joint_sets(mechanism, kept)
    results = tuple(JointResult(j, sets[j.name], False, True) for j in mechanism.joints)
    witness = min(kept, key=lambda c: residuals(mechanism, c)[1])
    return Solution(mechanism, True, 0, results, witness, residuals(mechanism, witness)[0],
                    precision, 0.0, fix, None, isolated=tuple(kept), tested=tested)


def _mobility_at(mechanism: Mechanism, witness: dict[str, float], fix) -> int:
    """The free joints less the rank of the closure Jacobian over them at the witness."""
    free = [j.name for j in mechanism.joints if j.name not in fix]
    return max(len(free) - closure_rank(mechanism, witness, free), 0)


def _not_found(mechanism: Mechanism, fix: dict[str, float], precision: float,
               tested: str) -> Solution:
    """Undecided (exit 3): tests that can miss a narrow piece found no configuration,
    which proves nothing; each joint's limits (its fixed value) stand as its enclosure."""
    results = tuple(JointResult(j, type(j.limits).point(fix[j.name]) if j.name in fix
                                else j.limits, False) for j in mechanism.joints)
    return Solution(mechanism, False, None, results, None, None, precision, 0.0, fix,
                    undecided=f"no closing configuration was found by {tested}")
