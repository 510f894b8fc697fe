"""Batch checks: find mechanism files, solve each, evaluate its ``expect`` block.

Files run on long-lived worker processes; a worker that crashes or overruns
``--timeout`` on a file is replaced, so that file fails alone and the others'
results are never lost; the result order is the sorted file order, whatever the
number of jobs.
"""

from __future__ import annotations

import multiprocessing
import os
import time
from dataclasses import asdict, dataclass, field
from multiprocessing.connection import wait
from pathlib import Path
from xml.etree import ElementTree

from ..geometry.arcs import ArcSet, IntervalSet, angle_distance
from ..mechanism.errors import LinkageError, located
from ..mechanism.model import JointExpectation, Mechanism
from ..solving import budget, forked

#: slack of the set comparisons of ``covers`` and ``within`` (radians or length units)
SET_ATOL = 1e-9


@dataclass(frozen=True)
class AssertionResult:
    name: str  # e.g. "assembles", "joints.t1.covers"
    passed: bool
    expected: str  # for people, in the file's units
    measured: str
    line: int
    #: the same as numbers (radians, as the rest of the JSON): a bool, a value, or a set
    #: as [[lo, hi], ...] (null for an unbounded end); measured: a joint's
    #: {"feasible": set, "exact": bool}, the witness's residual, or null when undecided
    expected_value: object = None
    measured_value: object = None


@dataclass
class FileResult:
    file: str
    passed: bool
    assertions: list[AssertionResult] = field(default_factory=list)
    error: str = ""  # why the file could not be checked (invalid, unsupported, timeout)
    line: int = 0
    seconds: float = 0.0

    @property
    def reason(self) -> str:
        """``error`` without the file's name in front (where the file is said already:
        under its header, in an annotation's ``file=``)."""
        return self.error.removeprefix(f"{self.file}: ")

    def to_json(self) -> dict:
        return asdict(self)


def find_files(paths: list[str]) -> list[Path]:
    """Files as given, and ``*.yaml``/``*.yml`` below folders (recursive), sorted, unique."""
    found: set[Path] = set()
    for p in map(Path, paths):
        if p.is_dir():
            found.update(q for q in p.rglob("*") if q.suffix in (".yaml", ".yml") and q.is_file())
        else:
            found.add(p)
    return sorted(found)


def covers(feasible: ArcSet | IntervalSet, wanted: ArcSet | IntervalSet) -> bool:
    """Every value of ``wanted`` is in ``feasible`` (up to SET_ATOL)."""
    missing = wanted - feasible
    ends_in = all(feasible.contains(e, SET_ATOL) for e in wanted.endpoints())
    return missing.measure() <= SET_ATOL and ends_in


def evaluate(mechanism: Mechanism, solution) -> list[AssertionResult]:
    """Every assertion of the file's ``expect`` block (or ``assembles: true`` without one),
    each judged from a proof (``judge``)."""
    from .report import pieces

    units = mechanism.units
    expect = mechanism.expect
    results = []
    if expect is None or expect.assembles is not None:
        wanted = True if expect is None else expect.assembles
        line = 1 if expect is None else expect.assembles_line
        measured = f"undecided ({solution.undecided})" if solution.undecided else \
            YES_NO[solution.assembles]
        results.append(AssertionResult("assembles", not solution.undecided and
                                       solution.assembles == wanted, YES_NO[wanted], measured, line,
                                       wanted, None if solution.undecided else solution.assembles))
    by_name = {r.joint.name: r for r in solution.joints}
    for item in expect.joints if expect else ():
        joint = mechanism.joint(item.joint)
        result = by_name[item.joint]
        passed, measured = judge(item, result, solution, units)
        measured_value = None if solution.undecided else {
            "feasible": pieces(result.feasible) if solution.assembles else [],
            "exact": result.exact, "proved": not result.tested}
        results.append(AssertionResult(f"joints.{item.joint}.{item.kind}", passed,
                                       _expected_text(item, joint, units), measured, item.line,
                                       _value(item.value), measured_value))
    if expect is not None and expect.witness is not None:
        has = solution.witness is not None  # verified: closes to WITNESS_RESIDUAL of the scale
        if has:
            measured = f"residual {solution.residual:.1e}"
        elif solution.undecided:
            measured = f"undecided ({solution.undecided})"
        else:
            measured = "no closing configuration (proved)"
        results.append(AssertionResult("witness", has == expect.witness and not solution.undecided,
                                       YES_NO[expect.witness], measured, expect.witness_line,
                                       expect.witness, solution.residual if has else None))
    return results


def _value(value) -> object:
    """An expectation's value as JSON: a set's pieces, a number or a bool."""
    from .report import pieces

    return pieces(value) if isinstance(value, (ArcSet, IntervalSet)) else value


YES_NO = {True: "true", False: "false"}

#: the start of what a joint assertion says when it could not be proved either way
UNDECIDED = "cannot be decided: "


def judge(item: JointExpectation, result, solution, units: str) -> tuple[bool, str]:
    """Whether a joint assertion holds, and what was measured.  It passes only when
    proved true and fails as proved false or with ``cannot be decided: ...``.

    An exact set (``result.exact``) decides everything.  An outer enclosure proves
    what lies outside it unreachable, and a verified configuration proves its value
    reachable; so on an enclosure ``within`` passes when the enclosure lies inside,
    and fails when a verified value lies outside; ``reaches v`` is decided by a solve
    with the joint fixed at v (a verified configuration, or a proof that none
    exists); ``covers`` and ``full: true`` fail when part of the asked set lies outside
    the enclosure, and are otherwise undecided: values between two verified ones are
    reachable only along a continuous path, which an enclosure does not certify.  Values
    proved reachable beside it (``Solution.reachable``: a bracket's inner set) decide
    ``reaches`` and ``covers`` inside them.

    A tested set (``result.tested``: neither exact nor an enclosure) proves only its
    verified values: ``within`` fails when one lies outside, ``reaches v`` is decided by
    the verified values or the solve at v; everything else cannot be decided."""
    from .report import format_angle, format_set

    joint = result.joint
    if solution.undecided:
        return False, UNDECIDED + f"the mechanism's assembly is undecided ({solution.undecided})"
    feasible = result.feasible
    shown = format_set(feasible, joint, units)
    if result.exact or not solution.assembles:  # an exact set, or proved empty
        return _holds(item, feasible), shown
    tested = result.tested  # else an outer enclosure
    shown = f"{'tested set' if tested else 'enclosure'} {shown}"
    verified = _verified_values(solution, joint.name)
    reachable = solution.reachable.get(joint.name)
    if tested and solution.witness and joint.name in solution.witness:
        verified.append(solution.witness[joint.name])
    if item.kind == "within":
        if not tested and covers(item.value, feasible):
            return True, shown
        outside = [v for v in verified if not item.value.contains(v, SET_ATOL)]
        if outside:
            return False, f"{shown}; a verified configuration has {format_angle(outside[0], joint, units)}"
        if not tested:
            return False, UNDECIDED + f"the {shown} reaches outside, and no verified configuration does"
    elif item.kind == "reaches":
        value = float(item.value)
        if not tested and not feasible.contains(value, SET_ATOL):
            return False, shown
        if any(_angle_gap(v, value, joint.revolute) <= SET_ATOL for v in verified):
            return True, f"a verified configuration at {format_angle(value, joint, units)}; {shown}"
        if reachable is not None and reachable.contains(value, SET_ATOL):
            return True, f"proved reachable (inner set {format_set(reachable, joint, units)}); {shown}"
        return _reaches_by_fixing(solution, joint, value, units, shown)
    if tested:
        return False, UNDECIDED + f"the {shown} comes from {solution.tested}"
    if item.kind == "full" and not item.value:
        return (True, shown) if not feasible.is_full() else (
            False, UNDECIDED + "the enclosure is the full circle, and it is an outer bound only")
    wanted = type(feasible).full() if item.kind == "full" else item.value
    if not covers(feasible, wanted):
        return False, shown
    if reachable is not None and covers(reachable, wanted):
        inner = format_set(reachable, joint, units)
        return True, f"every asked value proved reachable (inner set {inner}); {shown}"
    return False, UNDECIDED + (f"the asked values lie inside the {shown}, but the enclosure does "
                               "not certify that a continuous motion reaches all of them")


def _verified_values(solution, name: str) -> list[float]:
    """Values of joint ``name`` that verified configurations take: each arc's lowest and
    highest reached values (``Solution.reached``) and the isolated configurations'."""
    values = [v for ends in solution.reached.get(name, ()) if ends for v in ends]
    return values + [c[name] for c in solution.isolated if name in c]


def _reaches_by_fixing(solution, joint, value: float, units: str, shown: str) -> tuple[bool, str]:
    """``reaches`` on an enclosure: solve again with the joint fixed at ``value``."""
    from ..solving.solver import solve
    from .report import format_angle

    fixed = {**solution.fixed, joint.name: value}
    at = solve(solution.mechanism, fixed, solution.precision)
    text = format_angle(value, joint, units)
    if at.assembles and _angle_gap(at.witness[joint.name], value, joint.revolute) <= SET_ATOL:
        return True, f"a verified configuration at {text} (residual {at.residual:.1e}); {shown}"
    if at.assembles:  # solved with the value widened (a flat configuration): not at v itself
        return False, UNDECIDED + (f"configurations close within {at.fix_widened_by:g} of "
                                   f"{joint.name} = {text}, none verified at it; {shown}")
    if at.undecided:
        return False, UNDECIDED + f"with {joint.name} fixed at {text}: {at.undecided}; {shown}"
    return False, f"no configuration with {joint.name} = {text} (proved); {shown}"


def _angle_gap(a: float, b: float, revolute: bool) -> float:
    """|a - b|, on the circle for a revolute joint."""
    return angle_distance(a, b) if revolute else abs(a - b)


def _holds(item: JointExpectation, measured: ArcSet | IntervalSet) -> bool:
    if item.kind == "full":
        return measured.is_full() == item.value
    if item.kind == "reaches":
        return measured.contains(float(item.value), SET_ATOL)
    if item.kind == "covers":
        return covers(measured, item.value)
    return covers(item.value, measured)  # within


def _expected_text(item: JointExpectation, joint, units: str) -> str:
    from .report import format_angle, format_set

    if item.kind == "full":
        return "full circle" if item.value else "not the full circle"
    if item.kind == "reaches":
        return f"reaches {format_angle(float(item.value), joint, units)}"
    return f"{item.kind} {format_set(item.value, joint, units)}"


def check_file(path: str, seconds: float | None = None, memory: int | None = None) -> FileResult:
    """Load, solve and evaluate one file within the work budget (``budget.limited``); every
    failure becomes data, never an exception."""
    from ..mechanism import spec
    from ..solving.solver import solve

    start = time.perf_counter()
    try:
        with budget.limited(seconds, memory):
            mechanism = spec.load(path)
            solution = solve(mechanism)
            assertions = evaluate(mechanism, solution)
    except budget.BudgetSpent as exc:
        return FileResult(path, False, error=f"undecided: {exc}",
                          seconds=time.perf_counter() - start)
    except LinkageError as exc:
        line = getattr(exc, "line", None) or 0
        return FileResult(path, False, error=located(path, exc), line=line,
                          seconds=time.perf_counter() - start)
    except Exception as exc:  # an internal error fails this file only
        return FileResult(path, False, error=f"internal error: {exc!r}",
                          seconds=time.perf_counter() - start)
    return FileResult(path, all(a.passed for a in assertions), assertions,
                      seconds=time.perf_counter() - start)


def _worker(conn, seconds: float | None, memory: int | None) -> None:
    """A long-lived checker: check the paths the parent sends (None: stop), one result
    each."""
    os.environ[forked.JOBS_VARIABLE] = "1"  # the files are what runs at once
    try:
        while (path := conn.recv()) is not None:
            conn.send(check_file(path, seconds, memory))
    except (EOFError, OSError):  # the parent is gone
        pass
    finally:
        conn.close()


def run_checks(files: list[Path], jobs: int, timeout: float | None = None,
               seconds: float | None = None, memory: int | None = None,
               on_done=None) -> list[FileResult]:
    """Check files on up to ``jobs`` long-lived worker processes, each solve within
    ``seconds`` and ``memory`` bytes (``check_file``).  A worker that dies fails its file
    ("the checking process died"); one past ``timeout`` seconds on a file is killed and
    the file fails with that message; either is replaced by a new worker.  The workers
    are forked from a parent that has imported the solver, so none pays for it.
    ``on_done(result)`` reports progress; results come back in the files' order."""
    from ..solving import solver  # noqa: F401  (imported once, before the forks)

    context = multiprocessing.get_context("fork" if os.name == "posix" else "spawn")
    pending = [str(f) for f in files]
    results: dict[str, FileResult] = {}
    idle: list = []
    busy: dict = {}  # connection -> (process, path, started)
    workers: dict = {}

    def start() -> None:
        mine, theirs = context.Pipe()
        proc = context.Process(target=_worker, args=(theirs, seconds, memory), daemon=True)
        proc.start()
        theirs.close()
        workers[mine] = proc
        idle.append(mine)

    def finish(conn, result: FileResult, replace: bool) -> None:
        del busy[conn]
        results[result.file] = result
        if on_done:
            on_done(result)
        if replace:
            proc = workers.pop(conn)
            proc.kill()
            proc.join()
            conn.close()
            if pending:
                start()
        else:
            idle.append(conn)

    for _ in range(min(max(1, jobs), len(pending))):
        start()
    try:
        while pending or busy:
            while pending and idle:
                conn = idle.pop()
                path = pending.pop(0)
                conn.send(path)
                busy[conn] = (workers[conn], path, time.perf_counter())
            now = time.perf_counter()
            deadline = None if timeout is None else min(
                started + timeout for _, _, started in busy.values()) - now
            ready = wait(list(busy), timeout=None if deadline is None else max(deadline, 0.0))
            for conn in ready:
                _, path, started = busy[conn]
                try:
                    finish(conn, conn.recv(), replace=False)
                except (EOFError, OSError):
                    finish(conn, FileResult(path, False, error="the checking process died",
                                            seconds=time.perf_counter() - started), replace=True)
            if timeout is not None:
                for conn, (_, path, started) in list(busy.items()):
                    if time.perf_counter() - started > timeout:
                        finish(conn, FileResult(path, False,
                                                error=f"timed out after {timeout:g} s",
                                                seconds=time.perf_counter() - started),
                               replace=True)
        for conn in idle:
            conn.send(None)
    finally:
        forked.stop(workers)
    return [results[str(f)] for f in files]


def junit_xml(results: list[FileResult]) -> str:
    """JUnit XML: one testsuite per file, one testcase per assertion (or one for an error)."""
    suites = ElementTree.Element("testsuites", name="linkage check")
    for r in results:
        failed = [a for a in r.assertions if not a.passed]
        suite = ElementTree.SubElement(
            suites, "testsuite", name=r.file, tests=str(max(len(r.assertions), 1)),
            failures=str(len(failed)), errors=str(int(bool(r.error))), time=f"{r.seconds:.3f}")
        if r.error:
            case = ElementTree.SubElement(suite, "testcase", classname=r.file, name="load and solve",
                                          time=f"{r.seconds:.3f}")
            ElementTree.SubElement(case, "error", message=r.error).text = r.error
        for a in r.assertions:
            case = ElementTree.SubElement(suite, "testcase", classname=r.file, name=a.name)
            if not a.passed:
                message = failure_text(a)
                ElementTree.SubElement(case, "failure", message=message).text = (
                    f"{r.file}:{a.line}: {message}")
    return ElementTree.tostring(suites, encoding="unicode", xml_declaration=True)


def failure_text(a: AssertionResult) -> str:
    return f"{a.name}: expected {a.expected}, measured {a.measured}"


def github_annotations(results: list[FileResult]) -> list[str]:
    """``::error file=...,line=...::`` lines for GitHub Actions, one per failure."""
    out = []
    for r in results:
        if r.error:
            out.append(_annotation(r.file, r.line or 1, "linkage check", r.reason))
        for a in r.assertions:
            if not a.passed:
                out.append(_annotation(r.file, a.line or 1, a.name, failure_text(a)))
    return out


def _annotation(file: str, line: int, title: str, message: str) -> str:
    def prop(text: str) -> str:
        return (text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")
                .replace(":", "%3A").replace(",", "%2C"))

    data = message.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")
    return f"::error file={prop(file)},line={line},title={prop(title)}::{data}"
